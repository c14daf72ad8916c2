"""Throw-away probe of the twenty-second session (docs/results.md); prints one JSON row a seed.

Probe: a second random stream of `tuned-ugv`'s refinement (fresh draws of 80 scenarios
from train-large every iteration, the preset's env steps, final mean) after a genetic
stage that also trained on draws from train-large (benchmarks/generalization.py
--train-suite train-large), from the same first pick as the benchmark's run of that seed.

Per seed: `tuned-ugv` with the schedule of argv[1], learn(n_generations=75) as
benchmarks/generalization.py calls it, the refinement held back (its step budget kept);
then the trainer's own refinement of the first pick with the generator (seed, 3000).
Usage: python second_stream.py single 0 2 4 6 8"""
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


def main(schedule: str, seed: int) -> None:
    torch.set_num_threads(1)
    model = MENTOR(ENV, preset="tuned-ugv", schedule=schedule, objectives=OBJECTIVES[schedule], seed=seed, n_workers=1,
                   env_kwargs={"scenarios": "train-large"})
    refine, held = model._refine, {}
    model._refine = lambda step_budget, seconds_until, progress_bar=False: held.update(step_budget=step_budget)
    t0 = time.perf_counter()
    model.learn(n_generations=75)
    row = {"schedule": schedule, "seed": seed, "ga_seconds": round(time.perf_counter() - t0, 1), **held}
    report = assess(model, ENV, None, 0, SUITES)
    row["start"] = [report[s]["mean_is_success"] for s in SUITES]
    model.rng = np.random.default_rng([seed, 3000])
    t0 = time.perf_counter()
    refine(held["step_budget"], None)
    row["refine_seconds"] = round(time.perf_counter() - t0, 1)
    row["iterations"] = len(model.refinement["history"])
    report = assess(model, ENV, None, 0, SUITES)
    row["stream2"] = [report[s]["mean_is_success"] for s in SUITES]
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    for s in sys.argv[2:]:
        main(sys.argv[1], int(s))
