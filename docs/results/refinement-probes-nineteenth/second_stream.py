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

``--outcomes`` (the twenty-third session's last probe): the row also holds, per suite,
the second stream's episodes by outcome (success / collision / time limit) and their
median length in moves.
Usage: python second_stream.py --outcomes dual 1 3"""
import dataclasses
import json
import sys
import time

import numpy as np
import torch

import mentor_envs  # noqa: F401
from mentor_trainer import MENTOR
from mentor_trainer.cli import assess

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]
OBJECTIVES = {"single": ["performance"], "dual": ["performance", "experience"]}


def outcomes(model: MENTOR) -> dict:
    """Per suite: [successes, collisions, time limits, median moves] of the model's episodes."""
    from mentor_trainer.assessment import evaluate_seeded, fresh_seeds
    from mentor_trainer.cli import _suite_size

    kwargs = {k: v for k, v in model.env_kwargs.items() if k != "scenarios"}
    table = {}
    for suite in SUITES:
        n = _suite_size(ENV, {**kwargs, "scenarios": suite})
        result = evaluate_seeded(model, ENV, fresh_seeds(n), env_kwargs={**kwargs, "scenarios": suite},
                                 scenarios=list(range(n)), info_keys=("is_success", "collision"))
        success, collision = result.info["is_success"] > 0.5, result.info["collision"] > 0.5
        table[suite] = [int(success.sum()), int(collision.sum()), int((~success & ~collision).sum()),
                        float(np.median(result.lengths))]
    return table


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
        model.rng = np.random.default_rng([seed, 3000])
        t0 = time.perf_counter()
        refine(held["step_budget"], None)
        row["refine_seconds"] = round(time.perf_counter() - t0, 1)
        row["iterations"] = len(model.refinement["history"])
        report = assess(model, ENV, None, 0, SUITES)
        row["stream2"] = [report[s]["mean_is_success"] for s in SUITES]
        if with_outcomes:
            row["outcomes"] = outcomes(model)
        print(json.dumps(row), flush=True)
        return
    start, preset_config = model.best_genome.copy(), model.config
    for name, changes in variants.items():
        model.config = dataclasses.replace(preset_config, **changes)
        row[name], row[f"{name}_iterations"], row[f"{name}_seconds"] = [], [], []
        for i in range(streams):
            model.best_genome, model._best_network = start.copy(), None
            model.rng = np.random.default_rng([seed, 3000 + i])
            t0 = time.perf_counter()
            refine(held["step_budget"], None)
            row[f"{name}_seconds"].append(round(time.perf_counter() - t0, 1))
            row[f"{name}_iterations"].append(len(model.refinement["history"]))
            report = assess(model, ENV, None, 0, SUITES)
            row[name].append([report[s]["mean_is_success"] for s in SUITES])
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    env_kwargs, variants, streams, with_outcomes = {}, {}, 1, False
    while args[0].startswith("--"):
        if args[0] == "--outcomes":
            with_outcomes, args = True, args[1:]
            continue
        option, value, args = args[0], args[1], args[2:]
        if option == "--train-suite":
            env_kwargs = {"scenarios": value}
        elif option == "--variant":
            name, _, settings = value.partition(":")
            variants[name] = {k: json.loads(v) for k, v in (item.split("=", 1) for item in settings.split(","))}
        elif option == "--streams":
            streams = int(value)
        else:
            raise SystemExit(f"unknown option {option}")
    for s in args[1:]:
        main(args[0], int(s), env_kwargs, variants, streams, with_outcomes)
