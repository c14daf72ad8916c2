"""MENTOR on the Gymnasium benchmarks: score of the final policy on 100 fresh seeds.

For each task, trains within a wall-time budget (and/or a generation cap), then replays
the best genome on 100 seeds that training never drew (``assessment.fresh_seeds``) and
prints generations, env steps, wall time and the fresh-seed mean +- std.

    python benchmarks/gym_quality.py                        # all tasks, default settings
    python benchmarks/gym_quality.py --tasks lunarlander --seconds 180
    python benchmarks/gym_quality.py --tasks lunarlander-thesis --seconds 180
    python benchmarks/gym_quality.py --tasks pendulum --seconds 420 --validation-champions 0   # without the pick
    python benchmarks/gym_quality.py --tasks pendulum --seconds 150 --set population_size=50   # another setting
    python benchmarks/gym_quality.py --tasks lunarlander --seconds 1e9 --generations 40   # reproducible

``--seconds`` bounds the whole run, the validation pick included: training stops when
the next generation and the pick would not fit in what is left (:class:`WallClockLimit`).
A wall-time budget makes the generation count depend on the machine's load, so two runs
of one seed can end far apart on fresh seeds (docs/results.md); ``--generations N`` caps
the run at N generations as well, and with a budget that never binds the run is the same
on every machine.

``--validation-champions K`` ends training with the validation pick
(:mod:`mentor_trainer.run.validation`): the last K generations' bests replayed on 30
episodes of their own, the best kept (the tasks with a tuned preset use it; 0 turns it
off); its env steps are printed apart from the training steps, and its time is inside
the wall-time column.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds

#: name -> (env id, MENTOR keyword arguments, generation cap, goal on fresh seeds).
#: The non-thesis settings were chosen by the short sweeps recorded in docs/results.md.
#: The lunarlander, lunarlander-continuous and pendulum tasks use the presets
#: ``tuned-lunarlander`` (NEAT's minimal start and the validation pick among the last 12
#: generations' bests), ``tuned-lunarlander-continuous`` (the same with 30 genomes and
#: tournaments of 3) and ``tuned-pendulum`` (6 episodes per genome, a hidden layer of 5
#: instead of 2 neurons, the pick), whose values and reasons are in
#: ``presets.yaml`` (:func:`mentor_trainer.presets.get_preset`).
TASKS = {
    "cartpole": ("CartPole-v1", {}, 20, 475.0),
    "lunarlander": ("LunarLander-v3", dict(preset="tuned-lunarlander"), None, 200.0),
    "lunarlander-thesis": ("LunarLander-v3", dict(preset="thesis-lunarlander"), None, 200.0),
    "lunarlander-continuous": ("LunarLanderContinuous-v3", dict(preset="tuned-lunarlander-continuous"), None, 275.0),
    "pendulum": ("Pendulum-v1", dict(preset="tuned-pendulum"), None, -200.0),
}


class WallClockLimit(BaseCallback):
    """Stops training so that the whole run, validation pick included, ends within
    ``seconds`` of wall time.

    Checked once per generation: training stops when the next generation (assumed to
    take as long as the last one) and the validation pick (its episodes at the last
    generation's steps per second and episode length) would not fit in what is left.
    A first version stopped only once ``seconds`` had passed, so runs overshot the
    budget by up to a generation plus the pick (182-197 s for "3 minutes").
    """

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds
        self.started = time.perf_counter()

    def _on_training_start(self) -> None:
        self.started = time.perf_counter()

    def _on_step(self) -> bool:
        last = self.model.history[-1]
        config = self.model.config
        validation_seconds = 0.0
        if config.validation_champions > 0:
            champions = min(config.validation_champions, self.model.generation + 1)
            steps = champions * config.validation_episodes * last["ep_len_mean"]
            validation_seconds = steps / max(last["steps_per_second"], 1e-9)
        elapsed = time.perf_counter() - self.started
        return elapsed + last["generation_seconds"] + validation_seconds <= self.seconds


def parse_settings(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` items as MENTOR keyword arguments; a value is read as JSON when it
    parses (``3``, ``0.5``, ``true``, ``[1, 2]``), as a string otherwise."""
    settings: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.isidentifier():
            raise ValueError(f"--set takes KEY=VALUE with KEY a MENTOR keyword, got {item!r}")
        try:
            settings[key] = json.loads(text)
        except json.JSONDecodeError:
            settings[key] = text
    return settings


def run_task(
    name: str, seconds: float, seed: int, episodes: int, champions: int | None = None, generations: int | None = None,
    settings: dict[str, Any] | None = None,
) -> dict:
    env_id, kwargs, generation_cap, goal = TASKS[name]
    if generations is not None:
        generation_cap = min(generation_cap or generations, generations)
    kwargs = {**kwargs, **(settings or {})}
    if champions is not None:
        kwargs = {**kwargs, "validation_champions": champions}
    model = MENTOR(env_id, seed=seed, **kwargs)
    started = time.perf_counter()
    if model.config.refinement_fraction > 0:
        # The refinement takes its share of a time budget itself (and ends with its own
        # pick): learn's max_seconds plans it; a callback's stop would skip it.
        model.learn(n_generations=generation_cap or 10_000, max_seconds=seconds)
    else:
        model.learn(n_generations=generation_cap or 10_000, callback=WallClockLimit(seconds))
    wall = time.perf_counter() - started
    result = evaluate_seeded(model, env_id, fresh_seeds(episodes))
    model.close()
    return {
        "task": name,
        "env": env_id,
        "population": model.config.population_size,
        "generations": model.generation,
        "env_steps": int(model.num_timesteps),
        "validation_steps": int(model.validation_timesteps),
        "picked_generation": None if model.validation is None else model.validation["picked_generation"],
        "wall_seconds": wall,
        "train_best": model.history[-1]["objectives"]["return"]["best"],
        "fresh_mean": result.mean_return,
        "fresh_std": result.std_return,
        "goal": goal,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["cartpole", "lunarlander", "pendulum"], choices=list(TASKS))
    parser.add_argument("--seconds", type=float, default=180.0, help="wall-time budget per task")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=100, help="fresh evaluation episodes")
    parser.add_argument("--generations", type=int, default=None,
                        help="also stop after this many generations (the task's own cap when smaller)")
    parser.add_argument("--validation-champions", type=int, default=None,
                        help="end with the validation pick among the last K generations' bests (0: off; "
                        "default: the task's setting)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a MENTOR keyword argument over the task's settings (repeatable), e.g. "
                        "--set population_size=50 --set refinement_fraction=0.3")
    args = parser.parse_args()
    if args.generations is not None and args.generations < 1:
        parser.error(f"--generations must be a positive integer, got {args.generations}")
    try:
        settings = parse_settings(args.set)
    except ValueError as error:
        parser.error(str(error))
    rows = []
    for name in args.tasks:
        row = run_task(name, args.seconds, args.seed, args.episodes, args.validation_champions, args.generations,
                       settings)
        rows.append(row)
        print(row, flush=True)
    print("\n| task | pop | generations | env steps (+ validation) | picked generation | wall s | best train | "
          f"fresh {args.episodes} seeds | goal |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['task']} | {r['population']} | {r['generations']} | {r['env_steps']:,} (+ {r['validation_steps']:,}) "
            f"| {r['picked_generation'] or 'last'} | {r['wall_seconds']:.0f} "
            f"| {r['train_best']:.1f} | {r['fresh_mean']:.1f} +- {r['fresh_std']:.1f} | {r['goal']:g} |"
        )


if __name__ == "__main__":
    main()
