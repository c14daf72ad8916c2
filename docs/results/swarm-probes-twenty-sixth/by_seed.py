"""Throw-away probe of the twenty-sixth session (docs/results.md): `tuned-swarm` rows by seed.

The stored `tuned-swarm` runs (benchmarks/generalization.py, one machine kind): seeds 0-4
from docs/results/generalization-tuned-proximity/results.csv, 5-9 from its
swarm-seeds5-9-seventeenth-session.csv, 10-19 from base-seeds10-19.csv here.

``python by_seed.py``: single against dual over every stored seed, train / unseen /
unseen-large success and the dual - single difference by seed (mean +- standard error).
``python by_seed.py ROWS [SCHEDULE]``: a probe's rows (a results.csv or JSON lines with the
same keys) against the stored runs of its schedule (default dual), on the seeds it has.
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
STORED = HERE.parent / "generalization-tuned-proximity"
KEYS = ("train_success", "unseen_success", "unseen_large_success")


def read(path: Path) -> list[dict]:
    if path.suffix == ".csv":
        return list(csv.DictReader(path.open()))
    return [json.loads(line) for line in path.open() if line.strip()]


def stored() -> dict[tuple[str, int], dict]:
    rows = {}
    for path, seeds in ((STORED / "results.csv", range(0, 5)),
                        (STORED / "swarm-seeds5-9-seventeenth-session.csv", range(5, 10)),
                        (HERE / "base-seeds10-19.csv", range(10, 20))):
        if not path.exists():
            continue
        for r in read(path):
            if r["robot"] == "swarm" and int(r["seed"]) in seeds and r["preset"] == "tuned-swarm":
                rows[(r["schedule"], int(r["seed"]))] = r
    return rows


def fmt(r: dict) -> str:
    return " / ".join(f"{float(r[k]):.2f}" for k in KEYS)


def compare(a: dict[int, dict], b: dict[int, dict], name_a: str, name_b: str) -> None:
    seeds = sorted(set(a) & set(b))
    print(f"| seed | {name_a} | {name_b} |\n|---|---|---|")
    for s in seeds:
        print(f"| {s} | {fmt(a[s])} | {fmt(b[s])} |")
    va = np.array([[float(a[s][k]) for k in KEYS] for s in seeds])
    vb = np.array([[float(b[s][k]) for k in KEYS] for s in seeds])
    print(f"| **mean** | {' / '.join(f'{v:.2f}' for v in va.mean(0))} | {' / '.join(f'{v:.2f}' for v in vb.mean(0))} |")
    d = vb - va
    se = d.std(axis=0, ddof=1) / np.sqrt(len(seeds)) if len(seeds) > 1 else np.zeros(3)
    print(f"\n{name_b} - {name_a} by seed ({len(seeds)} seeds), train / unseen / unseen-large: "
          + " / ".join(f"{m:+.2f} +- {e:.2f}" for m, e in zip(d.mean(0), se))
          + f"; unseen higher / level / lower on {np.sum(d[:, 1] > 0)} / {np.sum(d[:, 1] == 0)} / {np.sum(d[:, 1] < 0)}"
          + f" seeds, unseen-large on {np.sum(d[:, 2] > 0)} / {np.sum(d[:, 2] == 0)} / {np.sum(d[:, 2] < 0)}")


def main() -> None:
    base = stored()
    if len(sys.argv) == 1:
        single = {s: r for (sch, s), r in base.items() if sch == "single"}
        dual = {s: r for (sch, s), r in base.items() if sch == "dual"}
        compare(single, dual, "single", "dual")
        return
    schedule = sys.argv[2] if len(sys.argv) > 2 else "dual"
    probe = {int(r["seed"]): r for r in read(Path(sys.argv[1])) if r["schedule"] == schedule}
    compare({s: r for (sch, s), r in base.items() if sch == schedule}, probe, f"tuned-swarm {schedule}", Path(sys.argv[1]).stem)


if __name__ == "__main__":
    main()
