"""Core of the experience-gain objective: length of the Euclidean minimum spanning tree.

A genome's experience points (``[U(t), A(t), U(t+1)]`` rows, thesis eq. 4.5) form
a point set; its experience gain is the total edge length of the minimum spanning tree
(MST) of the complete graph over the set with Euclidean edge lengths (thesis eq. 4.6;
docs/method.md, "Experience gain").

Duplicated points are removed first. Their edges have length 0, so this does not change
the exact MST length, but scipy's dense ``csgraph`` treats a zero in a distance matrix
as a missing edge and over-counts the length, and fewer
points are cheaper. Only exactly equal rows are merged.

MST length grows with the number of points, so compare genomes whose sets were capped
the same way (:func:`subsample_points`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import torch

__all__ = ["unique_points", "distinct_point_sets", "mst_length", "batched_mst_lengths", "subsample_points",
           "cap_points"]

_DEFAULT_MATRIX_BYTES = 256 * 2**20
# On the CPU a step of the batched Prim costs a fixed number of small torch calls whatever
# the group size, so a group of fewer sets than this runs faster as separate mst_length calls.
_MIN_CPU_GROUP = 8


def _check_points(points: np.ndarray, name: str = "points") -> np.ndarray:
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array of shape [n, d], got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return array


def unique_points(points: np.ndarray) -> np.ndarray:
    """The distinct rows of ``points`` (``[n, d]``), in lexicographic order, as float64."""
    array = _check_points(points)
    if array.shape[0] <= 1:
        return array.copy()
    return np.unique(array, axis=0)


def distinct_point_sets(points: np.ndarray, owners: np.ndarray, n_sets: int) -> list[np.ndarray]:
    """``[unique_points(points[owners == k]) for k in range(n_sets)]``, with one sort for
    all the sets (a generation's genomes: one ``np.unique`` call each would cost more than
    their MSTs).

    :param points: ``[N, d]`` finite coordinates, the rows of every set.
    :param owners: ``[N]`` the set of each row, in ``[0, n_sets)``.
    :param n_sets: how many sets; a set that owns no row comes back as ``[0, d]``.
    :returns: per set, its distinct rows in lexicographic order, as float64.
    """
    array = _check_points(points)
    owners = np.asarray(owners, dtype=np.int64)
    if owners.shape != (array.shape[0],):
        raise ValueError(f"owners must have shape ({array.shape[0]},), one set per row, got {owners.shape}")
    if isinstance(n_sets, bool) or not isinstance(n_sets, (int, np.integer)) or n_sets < 0:
        raise ValueError(f"n_sets must be a non-negative integer, got {n_sets!r}")
    if len(owners) and (owners.min() < 0 or owners.max() >= n_sets):
        raise ValueError(f"owners must lie in [0, n_sets) = [0, {n_sets}), got {owners.min()}..{owners.max()}")
    # np.lexsort's last key is the primary one: by set, then column 0, column 1, ...
    order = np.lexsort((*(array[:, k] for k in range(array.shape[1] - 1, -1, -1)), owners))
    rows, owners = array[order], owners[order]
    first = np.ones(len(rows), dtype=bool)  # the first row of each run of equal rows in a set
    first[1:] = (owners[1:] != owners[:-1]) | np.any(rows[1:] != rows[:-1], axis=1)
    rows, owners = rows[first], owners[first]
    return np.split(rows, np.cumsum(np.bincount(owners, minlength=n_sets))[:-1]) if n_sets else []


def mst_length(points: np.ndarray) -> float:
    """Exact total edge length of the Euclidean MST over the distinct rows of ``points``.

    Prim's algorithm without a distance matrix: O(n^2 d) time, O(n d) memory. Fewer than
    two distinct points give 0.

    :param points: ``[n, d]`` finite coordinates.
    """
    return _prim_length(unique_points(points))


def _prim_length(remaining: np.ndarray) -> float:
    """:func:`mst_length` of distinct rows, which it reorders in place."""
    n = remaining.shape[0]
    if n <= 1:
        return 0.0
    # Points outside the tree live in remaining[:size]; a point joining the tree is
    # swapped with the last of them, so each step only scans points still outside.
    nearest = np.full(n, np.inf)  # squared distance of each outside point to the tree
    joined = remaining[0].copy()
    remaining[0] = remaining[n - 1]
    total = 0.0
    for size in range(n - 1, 0, -1):
        outside = remaining[:size]
        offset = outside - joined
        np.minimum(nearest[:size], np.einsum("ij,ij->i", offset, offset), out=nearest[:size])
        j = int(np.argmin(nearest[:size]))
        total += float(np.sqrt(nearest[j]))
        joined = outside[j].copy()
        last = size - 1
        outside[j] = outside[last]
        nearest[j] = nearest[last]
    return total


def batched_mst_lengths(
    point_sets: Sequence[np.ndarray],
    device: str | torch.device = "cpu",
    *,
    max_matrix_bytes: int = _DEFAULT_MATRIX_BYTES,
    distinct: bool = False,
) -> np.ndarray:
    """:func:`mst_length` of many point sets at once (one per genome), in torch float64.

    Each set is deduplicated; sets are sorted by size and grouped so that a group's
    padded ``[g, m, m]`` Gram matrices fit in ``max_matrix_bytes``. A group runs Prim's
    algorithm on all its sets in lockstep: ``m`` steps, each a ``[g, m]`` update. The
    Gram matrix only bounds distances from below; every distance that can change the tree
    is measured from coordinates, so the tree is exact and the lengths agree with
    :func:`mst_length` to rounding (about 1e-15 relative), also for points 1e-7 apart or
    far from the origin. A set too large for the budget on its own (``8 n^2`` bytes),
    and on the CPU a group of fewer than 8 sets (there the numpy loop is faster), runs
    through :func:`mst_length` instead.

    :param point_sets: ``P`` arrays ``[n_p, d]`` (sizes may differ, ``d`` may not), or one
        ``[P, n, d]`` array.
    :param device: torch device for the work, e.g. ``"cpu"`` or ``"cuda"``.
    :param max_matrix_bytes: memory for one group's Gram matrices (default 256 MiB).
    :param distinct: the sets are already finite distinct rows (from
        :func:`distinct_point_sets` or :func:`unique_points`): they are neither checked
        nor de-duplicated again.
    :returns: ``float64 [P]`` MST lengths (0 for sets with fewer than two distinct points).

    Uses torch's current thread setting. Cost is about ``P n^2`` float64 reads and
    writes plus ``n`` small steps per group; see ``benchmarks/mst_cost.py``.
    """
    if isinstance(point_sets, np.ndarray) and point_sets.ndim == 3:
        point_sets = list(point_sets)
    if distinct:
        sets = [np.asarray(s, dtype=np.float64) for s in point_sets]
    else:
        sets = [unique_points(_check_points(s, f"point_sets[{i}]")) for i, s in enumerate(point_sets)]
    dims = {s.shape[1] for s in sets}
    if len(dims) > 1:
        raise ValueError(f"point_sets must all have the same number of columns, got {sorted(dims)}")
    if isinstance(max_matrix_bytes, bool) or not isinstance(max_matrix_bytes, int) or max_matrix_bytes <= 0:
        raise ValueError(f"max_matrix_bytes must be a positive integer, got {max_matrix_bytes!r}")
    device = torch.device(device)
    lengths = np.zeros(len(sets))
    sizes = np.array([s.shape[0] for s in sets], dtype=np.int64)
    order = [int(i) for i in np.argsort(-sizes, kind="stable") if sizes[i] > 1]
    groups: list[list[int]] = []
    start = 0
    while start < len(order):
        left = len(order) - start
        capacity = max_matrix_bytes // (8 * int(sizes[order[start]]) ** 2)
        # Even groups: 100 sets of a capacity of 33 run as 4 x 25, not 33, 33, 33, 1.
        size = math.ceil(left / math.ceil(left / capacity)) if capacity else 1
        group = order[start : start + size]
        start += size
        if capacity == 0 or (device.type == "cpu" and len(group) < _MIN_CPU_GROUP):
            for i in group:
                lengths[i] = _prim_length(sets[i].copy())
        else:
            groups.append(group)
    if groups:
        # One scratch buffer for every group's Gram matrices.
        largest = max(len(group) * int(sizes[group[0]]) ** 2 for group in groups)
        gram = torch.empty(largest, dtype=torch.float64, device=device)
        for group in groups:
            lengths[group] = _group_mst_lengths([sets[i] for i in group], gram, device)
    return lengths


def _group_mst_lengths(sets: list[np.ndarray], gram: torch.Tensor, device: torch.device) -> np.ndarray:
    """Prim's algorithm in lockstep over ``g`` sets, the first the largest (>= 2 points).

    ``gram`` is scratch space for at least ``g * m * m`` float64 values.
    """
    g, m, d = len(sets), sets[0].shape[0], sets[0].shape[1]
    points = torch.zeros((g, m, d), dtype=torch.float64, device=device)
    for i, s in enumerate(sets):
        points[i, : s.shape[0]] = torch.from_numpy(s).to(device)
    counts = torch.tensor([s.shape[0] for s in sets], device=device)
    padding = torch.arange(m, device=device) >= counts[:, None]  # [g, m], at the end

    # Prim's algorithm needs, per step, the distances from the joining point to every
    # point outside the tree. Reading them as rows of a precomputed Gram matrix is much
    # cheaper than recomputing them from coordinates, but |a|^2 + |b|^2 - 2 a.b cancels:
    # for points 1e-7 apart it picks wrong edges. So the Gram value only *filters*: its
    # rounding error is below (4 d + 32) eps (|a|^2 + |b|^2) for centred coordinates (a
    # Higham-style bound, about twice what the operations below need), and only pairs
    # whose lower bound beats the current nearest distance are measured from
    # coordinates. The tree is thus the one Prim's algorithm picks on exact distances.
    centred = points - (points.sum(1) / counts[:, None])[:, None]
    centred.masked_fill_(padding[..., None], 0.0)
    squared = (centred * centred).sum(-1)
    dot = torch.bmm(centred, centred.mT, out=gram[: g * m * m].view(g, m, m))
    dot_rows = dot.view(g * m, m)
    row_base = torch.arange(g, device=device) * m
    shrink = 1.0 - (4 * d + 32) * torch.finfo(torch.float64).eps
    half_low = (squared * (shrink / 2)).view(-1)  # |a - b|^2 >= 2 (half_low_a + half_low_b - a.b)
    # Point c outside the tree is a candidate when that bound is below nearest_c, i.e.
    # a_j.a_c - half_low_j > threshold_c = half_low_c - nearest_c / 2; +inf for padding
    # and tree members, so one comparison per step finds the candidates.
    nearest = torch.full((g * m,), torch.inf, dtype=torch.float64, device=device)  # exact
    threshold = torch.full((g * m,), -torch.inf, dtype=torch.float64, device=device)
    threshold.masked_fill_(padding.view(-1), torch.inf)
    flat_points = points.view(g * m, d)
    joined_d2 = torch.zeros((g, m), dtype=torch.float64, device=device)
    joining = row_base  # flat index of the joining point; every tree starts at point 0
    # The loop works on flat [g * m] views: index_select / index_copy_ on one dimension
    # cost a fraction of two-dimensional advanced indexing.
    for step in range(m):
        if step > 0:
            joining, joined_d2[:, step] = _row_argmin(nearest.view(g, m))
            joining.add_(row_base)
        nearest.index_fill_(0, joining, torch.inf)
        threshold.index_fill_(0, joining, torch.inf)
        if step == m - 1:
            break
        row = dot_rows.index_select(0, joining).sub_(half_low.index_select(0, joining)[:, None])
        candidate = _flat_nonzero(row > threshold.view(g, m))
        offset = flat_points.index_select(0, candidate) - flat_points.index_select(0, joining.index_select(0, candidate // m))
        exact = torch.minimum(nearest.index_select(0, candidate), (offset * offset).sum(-1))
        nearest.index_copy_(0, candidate, exact)
        threshold.index_copy_(0, candidate, torch.sub(half_low.index_select(0, candidate), exact, alpha=0.5))

    # A set of n points is done after n - 1 steps; its later steps join padding and are
    # dropped (every point left is padding or in the tree, so those steps read inf).
    real_step = torch.arange(m, device=device) <= (counts - 1)[:, None]
    real_step[:, 0] = False
    return torch.where(real_step, joined_d2, 0.0).sqrt().sum(1).cpu().numpy()


# On the CPU, numpy's argmin and flatnonzero are several times faster than torch's for
# [g, m] arrays of tens of thousands of entries, and these two calls dominate a step.
def _row_argmin(values: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Index and value of each row's minimum (the first on ties)."""
    if values.device.type == "cpu":
        array = values.numpy()
        index = array.argmin(1)
        return torch.from_numpy(index), torch.from_numpy(array[np.arange(array.shape[0]), index])
    minimum = values.min(1)
    return minimum.indices, minimum.values


def _flat_nonzero(mask: torch.Tensor) -> torch.Tensor:
    """Flat indices of the true entries of ``mask``, ascending."""
    if mask.device.type == "cpu":
        return torch.from_numpy(np.flatnonzero(mask.numpy()))
    return mask.view(-1).nonzero().squeeze(1)


def subsample_points(rng: np.random.Generator, points: np.ndarray, max_points: int) -> np.ndarray:
    """The distinct rows of ``points``, then at most ``max_points`` of them at random.

    The MST costs O(n^2) per genome, so capping ``n`` bounds a generation's objective
    time. MST length grows with ``n``: genomes are comparable only when their sets were
    capped alike, so use one ``max_points`` for a whole population. A uniform subset
    without replacement is taken when more than ``max_points`` distinct rows remain
    (rows keep :func:`unique_points` order); otherwise all distinct rows are returned.

    :param rng: the only source of randomness.
    :param points: ``[n, d]`` finite coordinates.
    :param max_points: the cap, ``>= 1``.
    """
    return cap_points(rng, unique_points(points), max_points)


def cap_points(rng: np.random.Generator, distinct: np.ndarray, max_points: int) -> np.ndarray:
    """:func:`subsample_points` of rows that are already distinct (``distinct``, in
    :func:`unique_points` order): at most ``max_points`` of them, drawn as it draws."""
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) or max_points < 1:
        raise ValueError(f"max_points must be a positive integer, got {max_points!r}")
    if distinct.shape[0] <= max_points:
        return distinct
    keep = np.sort(rng.choice(distinct.shape[0], size=int(max_points), replace=False))
    return distinct[keep]
