"""Throw-away table of the twenty-third session (docs/results.md): the variants' rows
(second_stream.py --variant ... --streams 2) paired by seed with `tuned-ugv`'s dual stage
over its two stored streams (the benchmark run of the eighteenth session's command in
docs/results/generalization-refinement/ugv-dual-75-generations-train-large-fresh-80.csv and
probe E in docs/results/refinement-probes-eighteenth/more-layouts.jsonl), from the same
first picks (checked). Usage: python pair.py episodes160-popsize24.jsonl"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent.parent
eighteenth = [json.loads(line) for line in open(RESULTS / "refinement-probes-eighteenth/more-layouts.jsonl")]
probe_e = {r["seed"]: r["E"] for r in eighteenth}
first_pick = {r["seed"]: r["start"] for r in eighteenth}
benchmark = {int(r["seed"]): [float(r[k]) for k in ("train_success", "unseen_success", "unseen_large_success")]
             for r in csv.DictReader(open(RESULTS / "generalization-refinement/ugv-dual-75-generations-train-large-fresh-80.csv"))}
rows = sorted((json.loads(line) for line in open(sys.argv[1])), key=lambda r: r["seed"])
variants = [k for k, v in rows[0].items() if isinstance(v, list) and k != "start" and not k.endswith(("_iterations", "_seconds"))]


def cell(values) -> str:
    return " / ".join(f"{x:.2f}" for x in values)


print("| seed | start (first pick) | `tuned-ugv`, 2 streams | " + " | ".join(f"{v}, 2 streams" for v in variants)
      + f" | iterations a stream ({', '.join(variants)}) |")
print("|---" * (4 + len(variants)) + "|")
preset, means = [], {v: [] for v in variants}
for r in rows:
    seed = r["seed"]
    assert r["start"] == first_pick[seed], f"seed {seed}: another first pick than the stored runs'"
    preset.append(np.mean([benchmark[seed], probe_e[seed]], axis=0))
    for v in variants:
        means[v].append(np.mean(r[v], axis=0))
    iterations = "; ".join(", ".join(map(str, r[v + "_iterations"])) for v in variants)
    print(f"| {seed} | {cell(r['start'])} | {cell(preset[-1])} | " + " | ".join(cell(means[v][-1]) for v in variants)
          + f" | {iterations} |")
preset = np.array(preset)
print(f"| **mean** | | **{cell(preset.mean(0))}** | " + " | ".join(f"**{cell(np.mean(means[v], 0))}**" for v in variants)
      + " | |")
for v in variants:
    d = np.array(means[v]) - preset
    se = d.std(0, ddof=1) / np.sqrt(len(d))
    print(f"{v} - tuned-ugv (train / unseen / unseen-large): "
          + ", ".join(f"{m:+.2f} +- {s:.2f}" for m, s in zip(d.mean(0), se))
          + f"; on the 50 higher on {(d[:, 2] > 0).sum()}, lower on {(d[:, 2] < 0).sum()};"
          + " per stream " + ", ".join(cell(m) for m in np.array([r[v] for r in rows]).mean(0)))
