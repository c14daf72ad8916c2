"""Would a pick among several refinements help? From the twenty-third session's rows.

For every seed, the eight refinements of its first pick stored in
docs/results/refinement-probes-twenty-third/ (four variants, two streams each: all at the
preset's env steps, all level on average) are ranked by their success on the training
suite; the script prints, per seed, the rank correlation of train with unseen-large
success across the eight, and what picking the best on train gains over their mean on
the 10 and the 50 unseen pairs (ties to the later refinement), and what an oracle picking
the best on the 50 pairs would gain there.
Usage: python pick_by_train.py"""
import json
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

ROWS = Path(__file__).resolve().parent.parent / "refinement-probes-twenty-third"
VARIANTS = ("e160", "p24", "e40", "s02")

by_seed: dict[int, list] = {}
for name in ("episodes160-popsize24.jsonl", "episodes40-sigma02.jsonl"):
    for line in (ROWS / name).read_text().splitlines():
        row = json.loads(line)
        by_seed.setdefault(row["seed"], []).extend(s for v in VARIANTS for s in row.get(v, []))
print("| seed | refinements | rho(train, unseen-large) | pick gain on 10 | pick gain on 50 | oracle gain on 50 |")
print("|---|---|---|---|---|---|")
gains = []
for seed, streams in sorted(by_seed.items()):
    a = np.array(streams)
    best = int(np.flatnonzero(a[:, 0] == a[:, 0].max())[-1])
    rho = spearmanr(a[:, 0], a[:, 2]).correlation
    gains.append((rho, a[best, 1] - a[:, 1].mean(), a[best, 2] - a[:, 2].mean(), a[:, 2].max() - a[:, 2].mean()))
    print(f"| {seed} | {len(a)} | {rho:+.2f} | {gains[-1][1]:+.3f} | {gains[-1][2]:+.3f} | {gains[-1][3]:+.3f} |")
g = np.array(gains)
print(f"| mean | | {g[:, 0].mean():+.2f} | {g[:, 1].mean():+.3f} +- {g[:, 1].std(ddof=1) / len(g) ** 0.5:.3f} "
      f"| {g[:, 2].mean():+.3f} +- {g[:, 2].std(ddof=1) / len(g) ** 0.5:.3f} | {g[:, 3].mean():+.3f} |")
