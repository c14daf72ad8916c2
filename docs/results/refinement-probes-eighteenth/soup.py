"""Throw-away probe of the eighteenth session (docs/results.md); writes /tmp/exp18/*.json.

Probe: weight soups of refinements from one start (tuned-ugv dual, 50 generations).

Per seed, from the first pick, each refinement on the train suite (the preset's) with its
own stream: Y1, Y2 (the preset's budget), H1, H2 (half of it); SF = mean of Y1, Y2
weights (twice the budget), SH = mean of H1, H2 weights (the preset's budget)."""
import copy, json, os, sys, time
import numpy as np, torch
import mentor_envs  # noqa
from mentor_trainer import MENTOR
from mentor_trainer.refinement import WeightSearch
from mentor_trainer.cli import assess
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from more_layouts_probe import refine  # noqa: E402

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]


def weights(genome, keys):
    return np.array([genome.connections[k].weight for k in keys])


def main(seed):
    torch.set_num_threads(1)
    model = MENTOR(ENV, preset="tuned-ugv", schedule="dual", objectives=["performance", "experience"], seed=seed,
                   n_workers=1)
    captured = {}
    model._refine = lambda step_budget, seconds_until, progress_bar=False: captured.update(step_budget=step_budget)
    t0 = time.perf_counter()
    model.learn(n_generations=75)
    os.makedirs("/tmp/exp18/models", exist_ok=True)
    model.save(f"/tmp/exp18/models/dual-seed{seed}.zip")
    budget = captured["step_budget"]
    start = model.best_genome.copy()
    keys = sorted(k for k, c in start.connections.items() if c.enabled)
    row = {"seed": seed, "ga_seconds": round(time.perf_counter() - t0, 1), "budget": budget}
    out = {}
    for i, (name, frac) in enumerate((("Y1", 1.0), ("Y2", 1.0), ("H1", 0.5), ("H2", 0.5))):
        model.best_genome = start.copy()
        model.rng = np.random.default_rng([seed, 1000 + i])
        it, used = refine(model, int(frac * budget), lambda rng: np.arange(80))
        out[name] = weights(model.best_genome, keys)
        row[name + "_iters"] = it
    for name, w in (("start", weights(start, keys)), *out.items(), ("SF", (out["Y1"] + out["Y2"]) / 2),
                    ("SH", (out["H1"] + out["H2"]) / 2)):
        g = start.copy()
        for k, x in zip(keys, w):
            g.connections[k].weight = float(x)
        model.best_genome, model._best_network = g, None
        r = assess(model, ENV, None, 0, SUITES)
        row[name] = [r[s]["mean_is_success"] for s in SUITES]
    print(json.dumps(row), flush=True)
    with open(f"/tmp/exp18/soup-{seed}.json", "w") as f:
        json.dump(row, f)


if __name__ == "__main__":
    for s in sys.argv[1:]:
        main(int(s))
