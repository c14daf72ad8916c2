"""Selection: non-dominated sorting, crowding distance, tournaments, ranking, elitism.

Conventions shared by every function here:

- Objectives are MAXIMISED. ``objectives`` is a float matrix ``F`` of shape ``[n, k]``
  (one row per genome, ``k >= 1`` columns); all values must be finite.
- A *score* is one float per genome, higher is better. :func:`multi_objective_scores`
  turns an objective matrix into scores; for a single objective the objective itself
  (or those scores) can be used directly.
- Ties are broken by the lower index, so every result is reproducible; the only
  randomness comes from the ``rng`` argument (a ``numpy.random.Generator``).
- Constraints: ``violation`` is an optional ``[n]`` array of total constraint violations,
  ``>= 0``, ``0`` for a feasible genome. With it, sorting uses Deb's constrained
  domination (Deb 2000; NSGA-II's constraint handling): a feasible genome dominates an
  infeasible one, of two infeasible genomes the smaller violation dominates, and genomes
  of equal violation (two feasible ones, say) compare by Pareto dominance, as pymoo's
  ``Dominator.get_relation`` does. Scores put every feasible genome first (by rank and
  crowding) and the infeasible ones after, by violation, as pymoo's constrained
  ``RankAndCrowding`` survival does.
"""

from __future__ import annotations

import bisect

import numpy as np
from scipy.stats import rankdata

__all__ = [
    "non_dominated_ranks",
    "crowding_distance",
    "multi_objective_scores",
    "ranking",
    "tournament_select",
    "rank_proportionate_select",
    "elite_indices",
]


def _check_objectives(objectives: np.ndarray) -> np.ndarray:
    F = np.asarray(objectives, dtype=float)
    if F.ndim != 2 or F.shape[1] < 1:
        raise ValueError(
            f"objectives must be a 2-D array of shape [n, k] with k >= 1, got shape {F.shape}"
        )
    if not np.all(np.isfinite(F)):
        raise ValueError("objectives must be finite (no NaN or inf)")
    return F


def _check_violation(violation: np.ndarray | None, n: int) -> np.ndarray | None:
    if violation is None:
        return None
    v = np.asarray(violation, dtype=float)
    if v.shape != (n,):
        raise ValueError(f"violation must be a 1-D array with one entry per row of objectives ({n}), got shape {v.shape}")
    if not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError("violation must be finite and >= 0 (0 for a feasible genome)")
    return v


def _check_scores(scores: np.ndarray) -> np.ndarray:
    s = np.asarray(scores, dtype=float)
    if s.ndim != 1:
        raise ValueError(f"scores must be a 1-D array, got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError("scores must be finite (no NaN or inf)")
    return s


def _check_candidates(candidates: np.ndarray | None, n: int) -> np.ndarray:
    if candidates is None:
        if n == 0:
            raise ValueError("scores must not be empty")
        return np.arange(n)
    c = np.asarray(candidates)
    if c.ndim != 1 or c.size == 0 or not np.issubdtype(c.dtype, np.integer):
        raise ValueError("candidates must be a non-empty 1-D array of integer indices into scores")
    if c.min() < 0 or c.max() >= n:
        raise ValueError(f"candidates must be indices in [0, {n}), got range [{c.min()}, {c.max()}]")
    if np.unique(c).size != c.size:
        raise ValueError("candidates must not contain repeated indices")
    return c


def _check_count(value: int, name: str, upper: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    if upper is not None and value > upper:
        raise ValueError(f"{name} must be at most {upper}, got {value}")
    return int(value)


def _best_first_order(scores: np.ndarray) -> np.ndarray:
    """Indices sorted by score descending, ties by lower index (a stable sort)."""
    return np.argsort(-scores, kind="stable")


def non_dominated_ranks(objectives: np.ndarray, violation: np.ndarray | None = None) -> np.ndarray:
    """Pareto rank of every row of a maximised objective matrix (NSGA-II fast sort).

    Row ``i`` dominates row ``j`` when it is ``>=`` in every objective and ``>`` in at
    least one; equal rows do not dominate each other and share a rank. With
    ``violation``, domination is Deb's constrained domination (module docstring): every
    feasible row ranks before every infeasible one.

    :param objectives: ``[n, k]`` finite values, maximised.
    :param violation: ``[n]`` total constraint violations (``>= 0``), or ``None``.
    :returns: ``int64 [n]``: 0 for the first (non-dominated) front, 1 for the front that is
        non-dominated once front 0 is removed, and so on.

    Cost: with one objective a sort, O(n log n); with two a sort and a sweep, O(n log n)
    (:func:`_ranks_of_two_objectives`); with more an ``[n, n]`` boolean dominance matrix
    (1 MB at n = 1000), O(k n^2) time.
    """
    F = _check_objectives(objectives)
    n = F.shape[0]
    v = _check_violation(violation, n)
    if F.shape[1] == 1:
        return _ranks_of_one_objective(F[:, 0], v)
    if F.shape[1] == 2:
        return _ranks_of_two_objectives(F, v)
    return _ranks_by_domination(F, v)


def _ranks_of_one_objective(f: np.ndarray, v: np.ndarray | None) -> np.ndarray:
    """:func:`non_dominated_ranks` of one objective: domination is then a total preorder
    (a smaller violation first, then a higher value), so a row's rank is the number of
    distinct (violation, value) pairs before its own."""
    v = np.zeros_like(f) if v is None else v
    order = np.lexsort((-f, v))  # the last key first: violation, then the value descending
    fs, vs = f[order], v[order]
    # != rather than bytes: 0.0 and -0.0 are one value, as the domination test has it.
    new = np.concatenate([[False], (fs[1:] != fs[:-1]) | (vs[1:] != vs[:-1])])
    ranks = np.empty(len(f), dtype=np.int64)
    ranks[order] = np.cumsum(new)
    return ranks


def _ranks_of_two_objectives(F: np.ndarray, v: np.ndarray | None) -> np.ndarray:
    """:func:`non_dominated_ranks` of two objectives by a sweep (Jensen 2003), O(n log n).

    Deb's rule layers the fronts: every row of a smaller violation dominates every row of
    a larger one, so each group of equal violation, smallest first, ranks after the last
    front of the groups before it. Within a group, equal rows share a rank, and the
    distinct ones are swept in order of the first objective, then the second, both
    descending: a row is dominated by an earlier one exactly when that row's second
    objective is at least its own, so front ``k`` dominates it when the largest second
    objective in ``k``, the one of the row it took last, is. Those values do not increase
    with ``k``: a binary search finds the first front that does not dominate the row.
    """
    n = F.shape[0]
    ranks = np.empty(n, dtype=np.int64)
    if v is None:
        groups = [np.arange(n)]
    else:  # the rows of each violation value, smallest first
        order = np.argsort(v, kind="stable")
        starts = np.flatnonzero(np.concatenate([[True], v[order][1:] != v[order][:-1]]))
        groups = np.split(order, starts[1:])
    base = 0
    for rows in groups:
        if len(rows) == 1:  # a violation no other row has: a front of its own
            ranks[rows] = base
            base += 1
            continue
        # + 0.0 turns -0.0 into 0.0: signed zeros are one value, as the domination test has them.
        points, inverse = np.unique(F[rows] + 0.0, axis=0, return_inverse=True)
        order = np.lexsort((-points[:, 1], -points[:, 0]))
        fronts: list[float] = []  # per front, minus the largest second objective in it
        point_rank = np.empty(len(points), dtype=np.int64)
        for i in order.tolist():
            key = -float(points[i, 1])
            k = bisect.bisect_right(fronts, key)
            if k == len(fronts):
                fronts.append(key)
            else:
                fronts[k] = key
            point_rank[i] = k
        ranks[rows] = base + point_rank[inverse.reshape(-1)]
        base += len(fronts)
    return ranks


def _ranks_by_domination(F: np.ndarray, v: np.ndarray | None) -> np.ndarray:
    """:func:`non_dominated_ranks` by the dominance matrix (NSGA-II's fast sort)."""
    n = F.shape[0]
    # dominates[i, j]: row i dominates row j. Built one objective at a time so memory
    # stays [n, n] whatever k is.
    all_geq = np.ones((n, n), dtype=bool)
    any_gt = np.zeros((n, n), dtype=bool)
    for column in F.T:
        all_geq &= column[:, None] >= column[None, :]
        any_gt |= column[:, None] > column[None, :]
    dominates = all_geq & any_gt
    if v is not None:
        # A smaller violation dominates; at equal violation, Pareto dominance decides.
        dominates = (v[:, None] < v[None, :]) | ((v[:, None] == v[None, :]) & dominates)

    ranks = np.full(n, -1, dtype=np.int64)
    dominated_by = dominates.sum(axis=0)  # how many rows dominate each row
    front = np.flatnonzero(dominated_by == 0)
    rank = 0
    while front.size:
        ranks[front] = rank
        dominated_by -= dominates[front].sum(axis=0)
        dominated_by[front] = -1  # never selected again
        front = np.flatnonzero(dominated_by == 0)
        rank += 1
    return ranks


def crowding_distance(objectives: np.ndarray, ranks: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance of every row, computed within its own front.

    For each objective, the points of a front are sorted (stably, so equal values keep
    index order) and each interior point gets ``(next - previous) / range``, the range
    taken over that front; the sum over objectives is the distance (Deb et al. 2002; pymoo
    divides this by ``k``, which does not change any order). The two boundary points of
    a non-constant objective get ``inf``; a constant objective contributes 0, and every
    point of a front with at most 2 members is ``inf``.

    :param objectives: ``[n, k]`` finite values, maximised (the sign does not matter here).
    :param ranks: ``[n]`` front labels, usually from :func:`non_dominated_ranks`.
    :returns: ``float64 [n]``, larger means less crowded.
    """
    F = _check_objectives(objectives)
    r = np.asarray(ranks)
    if r.shape != (F.shape[0],) or not np.issubdtype(r.dtype, np.integer):
        raise ValueError(
            f"ranks must be a 1-D integer array with one entry per row of objectives "
            f"({F.shape[0]}), got shape {r.shape} and dtype {r.dtype}"
        )
    distance = np.zeros(F.shape[0])
    for front_rank in np.unique(r):
        members = np.flatnonzero(r == front_rank)
        distance[members] = _front_crowding(F[members])
    return distance


def _front_crowding(F: np.ndarray) -> np.ndarray:
    m, k = F.shape
    if m <= 2:
        return np.full(m, np.inf)
    order = np.argsort(F, axis=0, kind="stable")  # [m, k]
    sorted_F = np.take_along_axis(F, order, axis=0)
    span = sorted_F[-1] - sorted_F[0]
    varies = span > 0
    gap = np.zeros((m, k))
    gap[1:-1] = (sorted_F[2:] - sorted_F[:-2]) / np.where(varies, span, 1.0)
    gap[[0, -1]] = np.where(varies, np.inf, 0.0)
    distance = np.zeros(m)
    for j in range(k):
        distance[order[:, j]] += gap[:, j]
    return distance


def ranking(objectives: np.ndarray, violation: np.ndarray | None = None) -> np.ndarray:
    """The project's one ranking rule, "feasible first, then by rank and crowding": the
    indices of the rows of ``objectives``, best first.

    Without ``violation`` (or with none positive) rows are ordered by Pareto rank
    ascending, then crowding distance descending (inside a front), then index ascending.
    With one objective this is the objective's order, ties by index (no O(n^2) sort).

    With ``violation``, the feasible rows (violation 0) come first, in the order above
    computed among them alone; the infeasible ones follow by violation ascending
    (pymoo's constrained rank-and-crowding survival order), and rows of equal violation
    in the order above computed among them.

    Selection's scores (:func:`multi_objective_scores`), the best genome and the champion
    archive of a generation, and the validation pick all use it.

    :param objectives: ``[n, k]`` finite values, maximised.
    :param violation: ``[n]`` total constraint violations (``>= 0``), or ``None``.
    :returns: ``int64 [n]``, a permutation of ``0 .. n-1``.
    """
    F = _check_objectives(objectives)
    v = _check_violation(violation, F.shape[0])
    if v is None or not np.any(v > 0):
        return _unconstrained_order(F).astype(np.int64)
    feasible = np.flatnonzero(v == 0)
    head = feasible[_unconstrained_order(F[feasible])] if feasible.size else feasible
    infeasible = np.flatnonzero(v > 0)
    tail = infeasible[np.argsort(v[infeasible], kind="stable")]
    # Only runs of equal violation need the order among them (continuous violations
    # rarely tie): no per-genome work for the rest.
    _, starts, counts = np.unique(v[tail], return_index=True, return_counts=True)
    for start, count in zip(starts[counts > 1], counts[counts > 1], strict=True):
        tied = tail[start:start + count]
        tail[start:start + count] = tied[_unconstrained_order(F[tied])]
    return np.concatenate([head, tail]).astype(np.int64)


def multi_objective_scores(objectives: np.ndarray, violation: np.ndarray | None = None) -> np.ndarray:
    """One score per genome, higher is better: the reversed position in :func:`ranking`'s
    order, ``n - 1`` for the best down to ``0`` for the worst. Feed the scores to
    :func:`tournament_select`, :func:`elite_indices` or :func:`rank_proportionate_select`.

    :param objectives: ``[n, k]`` finite values, maximised.
    :param violation: ``[n]`` total constraint violations (``>= 0``), or ``None``.
    :returns: ``float64 [n]``, a permutation of ``0 .. n-1``.
    """
    order = ranking(objectives, violation)
    n = len(order)
    scores = np.empty(n)
    scores[order] = np.arange(n - 1, -1, -1, dtype=float)
    return scores


def _unconstrained_order(F: np.ndarray) -> np.ndarray:
    """Best-first order of the rows of ``F`` by (rank, crowding, index)."""
    n = F.shape[0]
    if F.shape[1] == 1:
        return _best_first_order(F[:, 0])
    ranks = non_dominated_ranks(F)
    crowding = crowding_distance(F, ranks)
    # lexsort uses the last key first: rank, then -crowding, then index.
    return np.lexsort((np.arange(n), -crowding, ranks))


#: The largest ``n_select x candidates`` random matrix :func:`tournament_select` draws.
DENSE_TOURNAMENT_DRAWS = 1 << 22


def _distinct_draws(rng: np.random.Generator, m: int, rows: int, size: int) -> np.ndarray:
    """``[rows, size]`` indices in ``[0, m)``, distinct within a row, uniform: rows with a
    repeat are drawn again (rare when ``size`` is much smaller than ``m``)."""
    drawn = rng.integers(0, m, size=(rows, size))
    while True:
        ordered = np.sort(drawn, axis=1)
        repeat = np.flatnonzero((ordered[:, 1:] == ordered[:, :-1]).any(axis=1))
        if repeat.size == 0:
            return drawn
        drawn[repeat] = rng.integers(0, m, size=(repeat.size, size))


def tournament_select(
    rng: np.random.Generator,
    scores: np.ndarray,
    n_select: int,
    tournament_size: int = 3,
    candidates: np.ndarray | None = None,
) -> np.ndarray:
    """Tournament selection: ``n_select`` winners, each the best of a random tournament.

    Each tournament draws ``min(tournament_size, m)`` *distinct* candidates uniformly
    (``m`` = number of candidates); tournaments are independent, so a genome can win
    several times. Drawing without replacement inside a tournament makes
    ``tournament_size >= m`` deterministic (every winner is the best candidate), so a
    niche smaller than the tournament simply passes on its best. The winner of a
    tournament is its highest score, ties by lower index.

    :param rng: the only source of randomness.
    :param scores: ``[n]`` finite, higher is better.
    :param n_select: number of winners (>= 0).
    :param tournament_size: candidates per tournament (>= 1).
    :param candidates: distinct indices into ``scores`` to select from (default: all).
    :returns: ``int64 [n_select]`` indices into ``scores``.

    Cost: an ``[n_select, m]`` random matrix (draws without replacement, vectorised) up
    to :data:`DENSE_TOURNAMENT_DRAWS` numbers; past that (populations in the thousands
    in one niche) ``tournament_size`` integers per tournament, a tournament with a repeat
    drawn again, so the cost stays linear in ``n_select``. Both draw every set of
    distinct candidates alike; they use the generator differently, so the switch is a
    fixed size, not a choice.
    """
    s = _check_scores(scores)
    pool = _check_candidates(candidates, s.size)
    n_select = _check_count(n_select, "n_select")
    if _check_count(tournament_size, "tournament_size") < 1:
        raise ValueError(f"tournament_size must be at least 1, got {tournament_size}")
    m = pool.size
    size = min(int(tournament_size), m)
    # Position of each candidate in best-first order: a lower position wins.
    position = np.empty(m, dtype=np.int64)
    position[_best_first_order(s[pool])] = np.arange(m)
    if size == m:
        return np.full(n_select, pool[np.argmin(position)], dtype=np.int64)
    if n_select * m <= DENSE_TOURNAMENT_DRAWS or 4 * size > m:
        keys = rng.random((n_select, m))
        drawn = np.argpartition(keys, size - 1, axis=1)[:, :size]  # size distinct per row
    else:
        drawn = _distinct_draws(rng, m, n_select, size)
    winner = np.take_along_axis(drawn, np.argmin(position[drawn], axis=1)[:, None], axis=1)
    return pool[winner[:, 0]].astype(np.int64)


def rank_proportionate_select(
    rng: np.random.Generator,
    scores: np.ndarray,
    n_select: int,
    candidates: np.ndarray | None = None,
) -> np.ndarray:
    """Linear rank-based proportionate selection, with replacement.

    Among the ``m`` candidates the worst gets weight 1 and the best weight ``m``
    (selection probability ``2 r / (m (m + 1))`` for rank ``r``); equal scores share
    the average of their ranks, so ties are treated alike. Used by stage 2 of the
    dual-stage framework.

    :param rng: the only source of randomness.
    :param scores: ``[n]`` finite, higher is better.
    :param n_select: number of draws (>= 0).
    :param candidates: distinct indices into ``scores`` to select from (default: all).
    :returns: ``int64 [n_select]`` indices into ``scores``.
    """
    s = _check_scores(scores)
    pool = _check_candidates(candidates, s.size)
    n_select = _check_count(n_select, "n_select")
    weights = rankdata(s[pool], method="average")  # 1 = worst .. m = best
    chosen = rng.choice(pool.size, size=n_select, replace=True, p=weights / weights.sum())
    return pool[chosen].astype(np.int64)


def elite_indices(scores: np.ndarray, n_elite: int) -> np.ndarray:
    """The ``n_elite`` best genomes, best first, ties by lower index.

    :param scores: ``[n]`` finite, higher is better.
    :param n_elite: how many, ``0 <= n_elite <= n``.
    :returns: ``int64 [n_elite]`` indices into ``scores``.
    """
    s = _check_scores(scores)
    n_elite = _check_count(n_elite, "n_elite", upper=s.size)
    return _best_first_order(s)[:n_elite].astype(np.int64)
