"""Throw-away probe of the nineteenth session (docs/results.md); prints one JSON row a seed.

Probe: a second random stream of `tuned-ugv`'s refinement (fresh draws of 80 scenarios
from train-large every iteration, the preset's env steps, final mean), from the same
first pick as the benchmark's run of that seed.

Per seed: `tuned-ugv` with the schedule given first, learn(n_generations=75) as
benchmarks/generalization.py calls it, the refinement held back (its step budget kept);
then the trainer's own refinement of the first pick with the generator (seed, 3000).
Usage: python second_stream.py single 0 2 4 6 8

``--train-suite train-large`` first (the twenty-second session's probe, rows in
docs/results/refinement-probes-twenty-second/): the genetic stage also trains on draws
from train-large, as benchmarks/generalization.py --train-suite train-large does;
without it the run trains on the train suite, as before.
Usage: python second_stream.py --train-suite train-large dual 0 2 4 6 8

``--variant NAME:KEY=VALUE[,KEY=VALUE...]`` (repeatable; the twenty-third session's probe,
rows in docs/results/refinement-probes-twenty-third/) and ``--streams N``: instead of the
one second stream, every variant's refinement settings (config fields, JSON values) from
the same first pick, N streams each with the generators (seed, 3000 + i); the row holds,
per variant, the success of each stream and its CMA-ES iterations.
Usage: python second_stream.py --variant e160:refinement_episodes=160 --streams 2 dual 0 2

A variant's ``objective="capped"`` (the twenty-fourth session's probe, rows in
docs/results/refinement-probes-twenty-fourth/) makes the refinement's fitness the thesis's
f capped at 1 per episode (``CappedPerformance``): every success counts 1, whatever time it
took, so the search gains nothing from faster, tighter paths; the genetic stage and the
pick keep f.
Usage: python second_stream.py --variant cap:objective='"capped"' --streams 2 dual 0 2

A variant's ``margin=M`` (the twenty-fourth session's last probe): during the refinement
the collision test sweeps the body grown by M metres on every side (the sensors and the
goal test unchanged), so candidates are scored as if their corners reached M further;
the policy is then assessed on the true body.
Usage: python second_stream.py --variant m05:margin=0.05 --streams 2 dual 0 2

``--outcomes`` (the twenty-third session's last probe): the row also holds, per suite,
the second stream's episodes by outcome (success / collision / time limit) and their
median length in moves.
Usage: python second_stream.py --outcomes dual 1 3

``--env-kwargs JSON`` (the twenty-fifth session's probe, rows in
docs/results/memory-probes-twenty-fifth/): env kwargs for the whole run, on top of the
preset's, e.g. remembered readings; a no-op variant then gives two refinement streams.
Usage: python second_stream.py --env-kwargs '{"sensor_memory": 1}' --variant mem:refinement_episodes=80 --streams 2 dual 0 2"""
import argparse
import contextlib
import dataclasses
import json
import time

import numpy as np
import torch

import mentor_envs  # noqa: F401
import mentor_envs.simulation
from mentor_envs.layouts import ScenarioSuite
from mentor_trainer import MENTOR
from mentor_trainer.assessment import evaluate_seeded, fresh_seeds
from mentor_trainer.cli import assess

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]
OBJECTIVES = {"single": ["performance"], "dual": ["performance", "experience"]}


class CappedPerformance:
    """The thesis's f with its time bonus removed: min(f, 1) per episode, averaged."""

    name = "performance-capped"
    info_keys = ("performance",)
    needs_transitions = False

    def __call__(self, record) -> np.ndarray:
        return record.per_genome_mean(np.minimum(record.info["performance"], 1.0))


REFINEMENT_OBJECTIVES = {"capped": CappedPerformance}


def outcomes(model: MENTOR) -> dict:
    """Per suite: [successes, collisions, time limits, median moves] of the model's episodes."""
    kwargs = {k: v for k, v in model.env_kwargs.items() if k != "scenarios"}
    table = {}
    for suite in SUITES:
        n = len(ScenarioSuite.builtin(suite, "ugv"))
        result = evaluate_seeded(model, ENV, fresh_seeds(n), env_kwargs={**kwargs, "scenarios": suite},
                                 scenarios=list(range(n)), info_keys=("is_success", "collision"))
        success, collision = result.info["is_success"] > 0.5, result.info["collision"] > 0.5
        table[suite] = [int(success.sum()), int(collision.sum()), int((~success & ~collision).sum()),
                        float(np.median(result.lengths))]
    return table


@contextlib.contextmanager
def collision_margin(margin: float):
    """The simulator's collision test on a body grown by ``margin`` m on every side, inside the block."""
    original = mentor_envs.simulation.sweep_collisions

    def grown(x, y, cos_h, sin_h, distance, half_length, half_width, *rest):
        return original(x, y, cos_h, sin_h, distance, half_length + margin, half_width + margin, *rest)

    mentor_envs.simulation.sweep_collisions = grown if margin else original
    try:
        yield
    finally:
        mentor_envs.simulation.sweep_collisions = original


def refine_and_assess(model: MENTOR, refine, step_budget: int, generator_seed: list[int],
                      margin: float = 0.0) -> tuple[float, int, list]:
    """One refinement stream of the model's best genome (its collision test on a body grown
    by ``margin``): its seconds, CMA-ES iterations and success on each of SUITES."""
    model.rng = np.random.default_rng(generator_seed)
    t0 = time.perf_counter()
    with collision_margin(margin):
        refine(step_budget, None)
    seconds = round(time.perf_counter() - t0, 1)
    report = assess(model, ENV, None, 0, SUITES)
    return seconds, len(model.refinement["history"]), [report[s]["mean_is_success"] for s in SUITES]


def main(schedule: str, seed: int, env_kwargs: dict, variants: dict, streams: int, with_outcomes: bool = False) -> None:
    torch.set_num_threads(1)
    model = MENTOR(ENV, preset="tuned-ugv", schedule=schedule, objectives=OBJECTIVES[schedule], seed=seed, n_workers=1,
                   env_kwargs=env_kwargs)
    refine, held = model._refine, {}
    model._refine = lambda step_budget, seconds_until, progress_bar=False: held.update(step_budget=step_budget)
    t0 = time.perf_counter()
    model.learn(n_generations=75)
    row = {"schedule": schedule, "seed": seed, "ga_seconds": round(time.perf_counter() - t0, 1), **held}
    report = assess(model, ENV, None, 0, SUITES)
    row["start"] = [report[s]["mean_is_success"] for s in SUITES]
    if not variants:
        row["refine_seconds"], row["iterations"], row["stream2"] = refine_and_assess(
            model, refine, held["step_budget"], [seed, 3000])
        if with_outcomes:
            row["outcomes"] = outcomes(model)
        print(json.dumps(row), flush=True)
        return
    start, preset_config, preset_objective = model.best_genome.copy(), model.config, model.objectives[0]
    for name, changes in variants.items():
        changes = dict(changes)
        objective, margin = changes.pop("objective", None), float(changes.pop("margin", 0.0))
        model.objectives[0] = preset_objective if objective is None else REFINEMENT_OBJECTIVES[objective]()
        model.config = dataclasses.replace(preset_config, **changes)
        row[name], row[f"{name}_iterations"], row[f"{name}_seconds"] = [], [], []
        for i in range(streams):
            model.best_genome, model._best_network = start.copy(), None
            seconds, iterations, success = refine_and_assess(model, refine, held["step_budget"], [seed, 3000 + i],
                                                             margin)
            row[f"{name}_seconds"].append(seconds)
            row[f"{name}_iterations"].append(iterations)
            row[name].append(success)
    print(json.dumps(row), flush=True)


def variant(text: str) -> tuple[str, dict]:
    """NAME:KEY=VALUE[,KEY=VALUE...] -> (NAME, {KEY: JSON value})."""
    name, _, settings = text.partition(":")
    return name, {k: json.loads(v) for k, v in (item.split("=", 1) for item in settings.split(","))}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train-suite", help="the suite the genetic stage trains on (default: the env's train)")
    parser.add_argument("--env-kwargs", type=json.loads, default={},
                        help="JSON env kwargs for the whole run, e.g. '{\"sensor_memory\": 1}'")
    parser.add_argument("--variant", type=variant, action="append", default=[], help="NAME:KEY=VALUE[,KEY=VALUE...]")
    parser.add_argument("--streams", type=int, default=1, help="refinement streams per variant")
    parser.add_argument("--outcomes", action="store_true", help="episodes by outcome (without --variant)")
    parser.add_argument("schedule", choices=sorted(OBJECTIVES))
    parser.add_argument("seeds", type=int, nargs="+")
    args = parser.parse_args()
    env_kwargs = dict(args.env_kwargs) if args.train_suite is None else {**args.env_kwargs, "scenarios": args.train_suite}
    for s in args.seeds:
        main(args.schedule, s, env_kwargs, dict(args.variant), args.streams, args.outcomes)
