"""Cost of the experience-gain MST: numpy Prim, batched torch Prim, scipy's dense graph.

Prints one row per point count: the median of ``--repeats`` runs of ``mst_length`` on
one set and of ``batched_mst_lengths`` on P sets of that size (uniform points in 18-D),
and, for n <= 2000, one run of scipy's dense ``csgraph.minimum_spanning_tree`` on the
full distance matrix (``cdist`` included). Torch runs on one thread ("one core").

    python benchmarks/mst_cost.py                      # n = 500 .. 4000, P = 1 and 100
    python benchmarks/mst_cost.py --sizes 500 1000 --repeats 1
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from mentor_trainer.method.experience import batched_mst_lengths, mst_length


def seconds(run, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000, 4000])
    parser.add_argument("--sets", type=int, nargs="+", default=[1, 100], help="P values")
    parser.add_argument("--dims", type=int, default=18)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--scipy-max", type=int, default=2000, help="largest n for scipy")
    parser.add_argument("--device", default="cpu")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)

    header = ["n", "mst_length s"] + [f"batched P={p} s" for p in args.sets]
    header += [f"P={max(args.sets)} per set ms", "scipy dense s"]
    print(f"{args.dims}-D uniform points, median of {args.repeats}, torch threads: 1, device: {args.device}")
    print(" | ".join(f"{h:>16}" for h in header))
    for n in args.sizes:
        sets = [rng.random((n, args.dims)) for _ in range(max(args.sets))]
        row = [f"{n:>16d}", f"{seconds(lambda sets=sets: mst_length(sets[0]), args.repeats):>16.3f}"]
        batched = {p: seconds(lambda sets=sets, p=p: batched_mst_lengths(sets[:p], args.device), args.repeats)
                   for p in args.sets}
        row += [f"{batched[p]:>16.3f}" for p in args.sets]
        row.append(f"{1000 * batched[max(args.sets)] / max(args.sets):>16.1f}")
        if n <= args.scipy_max:
            scipy_s = seconds(lambda sets=sets: minimum_spanning_tree(cdist(sets[0], sets[0])).sum(), 1)
            row.append(f"{scipy_s:>16.3f}")
        else:
            row.append(f"{'-':>16}")
        print(" | ".join(row), flush=True)


if __name__ == "__main__":
    main()
