"""The two-objective non-dominated sort on its own: the sweep against the dominance matrix.

``mentor_trainer.method.selection.non_dominated_ranks`` ranks two objectives by a sort and a
sweep (O(n log n)); the dominance matrix it used before (``_ranks_by_domination``,
O(n^2) time and memory) is timed beside it up to ``--matrix-max`` genomes, and the two
are checked equal there. Objectives are standard normal, with Deb's violations on a
third of the genomes, as a constrained run has them.

    OPENBLAS_NUM_THREADS=1 python benchmarks/nondominated_sort.py [--sizes 1000 10000 100000] [--matrix-max 10000]

The table: seconds per sort (the best of ``--repeats``) and the growth exponent from the
previous size (1 for linear, about 1.1 for n log n over a decade, 2 for quadratic).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from mentor_trainer.method.selection import _ranks_by_domination, non_dominated_ranks


def best_seconds(fn, repeats: int) -> float:
    """The fastest of ``repeats`` calls of ``fn``."""
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def growth(now: float | None, before: float | None, n: int, n0: int) -> str:
    """The exponent ``log(now / before) / log(n / n0)``, or "-" without both times."""
    if now is None or before is None or n == n0:
        return "-"
    return f"{math.log(now / before) / math.log(n / n0):.2f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--matrix-max", type=int, default=10000, help="largest size the dominance matrix is timed at")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    print("| genomes | sweep s | growth | dominance matrix s | growth | matrix / sweep |")
    print("|---:|---:|---:|---:|---:|---:|")
    previous: tuple[int, float, float | None] | None = None
    for n in args.sizes:
        F = rng.normal(size=(n, 2))
        violation = np.where(rng.random(n) < 1 / 3, rng.exponential(size=n), 0.0)
        sweep = best_seconds(lambda F=F, v=violation: non_dominated_ranks(F, v), args.repeats)
        matrix = None
        if n <= args.matrix_max:
            matrix = best_seconds(lambda F=F, v=violation: _ranks_by_domination(F, v), args.repeats)
            if not np.array_equal(non_dominated_ranks(F, violation), _ranks_by_domination(F, violation)):
                raise SystemExit(f"the sweep and the dominance matrix differ at n = {n}")

        n0 = previous[0] if previous else n
        cells = [f"{n:,}", f"{sweep:.4f}", growth(sweep, previous[1] if previous else None, n, n0),
                 "-" if matrix is None else f"{matrix:.4f}", growth(matrix, previous[2] if previous else None, n, n0),
                 "-" if matrix is None else f"{matrix / sweep:.1f}"]
        print("| " + " | ".join(cells) + " |", flush=True)
        previous = (n, sweep, matrix)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
