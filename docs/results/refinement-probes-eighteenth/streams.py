"""Throw-away probe of the eighteenth session (docs/results.md); writes /tmp/exp18/*.json.

Probe: the preset's refinement from one start with several random streams.

Per seed: tuned-ugv (schedule from argv[1]), its 50 generations, then the preset's
refinement of the first pick (train suite, the preset's env steps, final mean) twice,
each with its own generator (seed, 2000 + i)."""
import json, os, sys, time
import numpy as np, torch
import mentor_envs  # noqa
from mentor_trainer import MENTOR
from mentor_trainer.cli import assess
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from more_layouts_probe import refine  # noqa: E402

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]
OBJECTIVES = {"single": ["performance"], "dual": ["performance", "experience"]}


def main(schedule, seed):
    torch.set_num_threads(1)
    model = MENTOR(ENV, preset="tuned-ugv", schedule=schedule, objectives=OBJECTIVES[schedule], seed=seed, n_workers=1)
    captured = {}
    model._refine = lambda step_budget, seconds_until, progress_bar=False: captured.update(step_budget=step_budget)
    t0 = time.perf_counter()
    model.learn(n_generations=75)
    os.makedirs("/tmp/exp18/models", exist_ok=True)
    model.save(f"/tmp/exp18/models/{schedule}-seed{seed}.zip")
    start = model.best_genome.copy()
    row = {"schedule": schedule, "seed": seed, "ga_seconds": round(time.perf_counter() - t0, 1),
           "budget": captured["step_budget"]}
    r = assess(model, ENV, None, 0, SUITES)
    row["start"] = [r[s]["mean_is_success"] for s in SUITES]
    for i in range(2):
        model.best_genome, model._best_network = start.copy(), None
        model.rng = np.random.default_rng([seed, 2000 + i])
        row[f"R{i + 1}_iters"] = refine(model, captured["step_budget"], lambda rng: np.arange(80))[0]
        r = assess(model, ENV, None, 0, SUITES)
        row[f"R{i + 1}"] = [r[s]["mean_is_success"] for s in SUITES]
    print(json.dumps(row), flush=True)
    with open(f"/tmp/exp18/streams-{schedule}-{seed}.json", "w") as f:
        json.dump(row, f)


if __name__ == "__main__":
    for s in sys.argv[2:]:
        main(sys.argv[1], int(s))
