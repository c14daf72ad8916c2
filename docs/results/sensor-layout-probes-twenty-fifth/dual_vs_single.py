"""Throw-away table of the twenty-fifth session (docs/results.md): on the UGV with fanned
sensor pairs, the dual stage (splay15-dual.jsonl) against the single stage
(fanned-single.jsonl), two refinement streams each, paired by seed over the seeds both have.
Usage: python dual_vs_single.py"""
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def streams(name: str, key: str) -> dict:
    return {r["seed"]: np.mean(r[key], axis=0) for r in map(json.loads, open(HERE / name))}


dual, single = streams("splay15-dual.jsonl", "splay15"), streams("fanned-single.jsonl", "fanned")
seeds = sorted(set(dual) & set(single))
d, s = np.array([dual[k] for k in seeds]), np.array([single[k] for k in seeds])
cell = lambda v: " / ".join(f"{x:.2f}" for x in v)  # noqa: E731
print(f"seeds {seeds}: dual {cell(d.mean(0))}, single {cell(s.mean(0))} (train / unseen / unseen-large)")
diff = d - s
se = diff.std(0, ddof=1) / np.sqrt(len(diff))
print("dual - single: " + ", ".join(f"{m:+.2f} +- {e:.2f}" for m, e in zip(diff.mean(0), se))
      + f"; on the 10 pairs dual higher on {(diff[:, 1] > 0).sum()}, lower on {(diff[:, 1] < 0).sum()};"
      + f" on the 50 higher on {(diff[:, 2] > 0).sum()}, lower on {(diff[:, 2] < 0).sum()}")
