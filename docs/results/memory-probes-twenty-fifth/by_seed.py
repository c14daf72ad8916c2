"""Throw-away table of the twenty-fifth session (docs/results.md): a run's rows
(second_stream.py --env-kwargs ... --variant NAME:... --streams 2) against `tuned-ugv`'s
own two streams of the same schedule and seed. The genetic stage differs (other inputs),
so the pairs share a seed, not a first pick.

`tuned-ugv`'s streams: dual, the benchmark run in
docs/results/generalization-refinement/ugv-dual-75-generations-train-large-fresh-80.csv and
probe E of docs/results/refinement-probes-eighteenth/more-layouts.jsonl; single, the
benchmark run in ugv-single-75-generations-train-large-fresh-80.csv and the nineteenth
session's second stream (refinement-probes-nineteenth/second-stream-single.jsonl).
Usage: python by_seed.py memory1.jsonl"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent.parent
KEYS = ("train_success", "unseen_success", "unseen_large_success")


def benchmark(schedule: str) -> dict:
    path = RESULTS / f"generalization-refinement/ugv-{schedule}-75-generations-train-large-fresh-80.csv"
    return {int(r["seed"]): [float(r[k]) for k in KEYS] for r in csv.DictReader(open(path))}


def second_streams(schedule: str) -> tuple[dict, dict]:
    """Per seed: the other stored stream, and the first pick (before the refinement)."""
    if schedule == "dual":
        rows = [json.loads(line) for line in open(RESULTS / "refinement-probes-eighteenth/more-layouts.jsonl")]
        return {r["seed"]: r["E"] for r in rows}, {r["seed"]: r["start"] for r in rows}
    rows = [json.loads(line) for line in open(RESULTS / "refinement-probes-nineteenth/second-stream-single.jsonl")]
    return {r["seed"]: r["stream2"] for r in rows}, {r["seed"]: r["start"] for r in rows}


def cell(values) -> str:
    return " / ".join(f"{x:.2f}" for x in values)


rows = sorted((json.loads(line) for line in open(sys.argv[1])), key=lambda r: r["seed"])
schedule = rows[0]["schedule"]
variant = next(k for k, v in rows[0].items()
               if isinstance(v, list) and k != "start" and not k.endswith(("_iterations", "_seconds")))
first, other = benchmark(schedule), second_streams(schedule)
print(f"| seed | first pick, `tuned-ugv` | first pick, {variant} | `tuned-ugv`, 2 streams | {variant}, 2 streams "
      "| genetic stage, s |")
print("|---" * 6 + "|")
preset, runs, starts, preset_starts = [], [], [], []
for r in rows:
    seed = r["seed"]
    preset.append(np.mean([first[seed], other[0][seed]], axis=0))
    runs.append(np.mean(r[variant], axis=0))
    starts.append(r["start"])
    preset_starts.append(other[1][seed])
    print(f"| {seed} | {cell(preset_starts[-1])} | {cell(starts[-1])} | {cell(preset[-1])} | {cell(runs[-1])} "
          f"| {r['ga_seconds']:.0f} |")
preset, runs = np.array(preset), np.array(runs)
print(f"| **mean** | {cell(np.mean(preset_starts, 0))} | {cell(np.mean(starts, 0))} | **{cell(preset.mean(0))}** "
      f"| **{cell(runs.mean(0))}** | |")
for name, a, b in (("refined", runs, preset), ("first pick", np.array(starts), np.array(preset_starts))):
    d = a - b
    se = d.std(0, ddof=1) / np.sqrt(len(d))
    print(f"{variant} - tuned-ugv, {name} (train / unseen / unseen-large): "
          + ", ".join(f"{m:+.2f} +- {s:.2f}" for m, s in zip(d.mean(0), se))
          + f"; on the 50 higher on {(d[:, 2] > 0).sum()}, lower on {(d[:, 2] < 0).sum()} of {len(d)} seeds")
print("per stream: " + ", ".join(cell(m) for m in np.array([r[variant] for r in rows]).mean(0)))
