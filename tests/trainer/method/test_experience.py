"""Tests for mentor_trainer.method.experience: exact Euclidean MST lengths."""

import numpy as np
import pytest
import torch
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from mentor_trainer.method import experience
from mentor_trainer.method.experience import (
    batched_mst_lengths,
    cap_points,
    distinct_point_sets,
    mst_length,
    subsample_points,
    unique_points,
)

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def scipy_mst_length(points: np.ndarray) -> float:
    """scipy on a dense distance matrix: right only when no two points coincide."""
    return float(minimum_spanning_tree(cdist(points, points)).sum())


@pytest.fixture(params=["torch", "default"])
def batched_path(request, monkeypatch):
    """Run a batched test twice: every group through the torch Prim, and with the
    default CPU dispatch (groups of fewer than 8 sets go through mst_length)."""
    if request.param == "torch":
        monkeypatch.setattr(experience, "_MIN_CPU_GROUP", 1)
    return request.param


def random_sets(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    sets = [rng.normal(size=(int(n), 5)) for n in rng.integers(2, 120, size=12)]
    sets[2] = np.vstack([sets[2], sets[2][:30], sets[2][:10]])  # duplicates
    sets[5] = rng.integers(0, 3, size=(80, 5)).astype(float)  # mostly duplicates
    return sets + [np.zeros((0, 5)), np.ones((1, 5)), np.ones((7, 5))]


# --- hand-computed cases ------------------------------------------------------------


def test_unit_square_is_three():
    assert mst_length(UNIT_SQUARE) == pytest.approx(3.0, abs=1e-12)
    embedded = np.hstack([UNIT_SQUARE, np.full((4, 3), 2.5)])  # same square in 5-D
    assert mst_length(embedded) == pytest.approx(3.0, abs=1e-12)


def test_collinear_points_span_their_extent():
    t = np.array([3.0, 0.0, 7.0, 1.0, 4.5])
    direction = np.array([1.0, 2.0, 2.0]) / 3.0  # unit vector
    assert mst_length(t[:, None] * direction) == pytest.approx(7.0, abs=1e-12)


def test_grid_of_nine_points():
    grid = np.array([[i, j] for i in range(3) for j in range(3)], dtype=float) * 0.5
    assert mst_length(grid) == pytest.approx(8 * 0.5, abs=1e-12)


def test_fewer_than_two_distinct_points_give_zero(batched_path):
    assert mst_length(np.zeros((0, 4))) == 0.0
    assert mst_length(np.ones((1, 4))) == 0.0
    assert mst_length(np.ones((50, 4))) == 0.0
    np.testing.assert_array_equal(
        batched_mst_lengths([np.zeros((0, 4)), np.ones((1, 4)), np.ones((50, 4))]), [0, 0, 0]
    )
    assert batched_mst_lengths([]).shape == (0,)


def test_duplicates_do_not_change_the_length_but_fool_dense_scipy(batched_path):
    rng = np.random.default_rng(0)
    distinct = rng.normal(size=(40, 3))
    duplicated = np.vstack([distinct, distinct[:25], distinct[:5]])[rng.permutation(70)]
    expected = scipy_mst_length(distinct)
    assert mst_length(duplicated) == pytest.approx(expected, rel=1e-12)
    assert batched_mst_lengths([duplicated])[0] == pytest.approx(expected, rel=1e-12)
    # The trap: a zero in scipy's dense matrix means "no edge", so every duplicate is
    # joined by a positive edge and the total comes out too high.
    assert scipy_mst_length(duplicated) > 1.2 * expected


# --- against scipy -------------------------------------------------------------------


@pytest.mark.parametrize("n,d", [(2, 1), (3, 2), (30, 1), (60, 2), (100, 18), (150, 4)])
def test_matches_scipy_on_distinct_random_points(n, d):
    points = np.random.default_rng(n * 100 + d).uniform(-1, 1, size=(n, d))
    assert mst_length(points) == pytest.approx(scipy_mst_length(unique_points(points)), rel=1e-12)


def test_matches_scipy_after_dedupe_on_random_sets():
    for points in random_sets(1):
        distinct = unique_points(points)
        expected = scipy_mst_length(distinct) if len(distinct) > 1 else 0.0
        assert mst_length(points) == pytest.approx(expected, rel=1e-12, abs=1e-300)


def test_does_not_modify_its_input():
    points = np.random.default_rng(2).normal(size=(20, 3))
    before = points.copy()
    mst_length(points)
    batched_mst_lengths([points])
    np.testing.assert_array_equal(points, before)


# --- batched == single ---------------------------------------------------------------


def test_batched_equals_single(batched_path):
    sets = random_sets(3)
    expected = np.array([mst_length(s) for s in sets])
    np.testing.assert_allclose(batched_mst_lengths(sets), expected, rtol=1e-9, atol=0)


@pytest.mark.parametrize("max_matrix_bytes", [8 * 60**2, 8 * 3 * 120**2, 1])
def test_batched_equals_single_for_any_memory_budget(max_matrix_bytes, batched_path):
    # Small budgets split the sets into many groups; 1 byte sends every set to the
    # O(n)-memory fallback.
    sets = random_sets(4)
    expected = np.array([mst_length(s) for s in sets])
    lengths = batched_mst_lengths(sets, max_matrix_bytes=max_matrix_bytes)
    np.testing.assert_allclose(lengths, expected, rtol=1e-9, atol=0)


def test_batched_accepts_a_3d_array_and_a_torch_device(batched_path):
    stacked = np.random.default_rng(5).normal(size=(4, 30, 6))
    expected = [mst_length(s) for s in stacked]
    np.testing.assert_allclose(batched_mst_lengths(stacked, torch.device("cpu")), expected, rtol=1e-9)


def test_batched_is_accurate_far_from_the_origin_and_for_close_points(batched_path):
    # The batched path picks edges with the Gram identity |a|^2 + |b|^2 - 2 a.b, which
    # cancels badly for large offsets and tiny distances; centring and recomputing each
    # chosen edge from coordinates keep it exact.
    rng = np.random.default_rng(6)
    centres = rng.normal(size=(10, 4))
    close = np.vstack([c + 1e-7 * rng.normal(size=(15, 4)) for c in centres])
    sets = [close, close + 1e6, rng.normal(size=(200, 4)) + 1e8]
    expected = np.array([mst_length(s) for s in sets])
    np.testing.assert_allclose(batched_mst_lengths(sets), expected, rtol=1e-9, atol=0)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")
def test_batched_on_cuda_equals_single():
    sets = random_sets(7)
    expected = np.array([mst_length(s) for s in sets])
    np.testing.assert_allclose(batched_mst_lengths(sets, device="cuda"), expected, rtol=1e-9, atol=0)


# --- one de-duplication for many sets --------------------------------------------------


def test_distinct_point_sets_equals_unique_points_of_each_set():
    rng = np.random.default_rng(4)
    sizes = [0, 1, 7, 40, 3, 0, 25]
    sets = [rng.integers(-2, 3, size=(n, 3)).astype(float) * 0.5 for n in sizes]  # many duplicates
    sets[3][:5] = -0.0  # signed zeros merge with zeros, as np.unique merges them
    owners = np.concatenate([np.full(len(s), k) for k, s in enumerate(sets)])
    shuffle = rng.permutation(len(owners))
    together = distinct_point_sets(np.concatenate(sets)[shuffle], owners[shuffle], len(sets))
    assert len(together) == len(sets)
    for alone, mixed in zip(sets, together, strict=True):
        np.testing.assert_array_equal(mixed, unique_points(alone))
        assert mixed.shape[1] == 3


def test_distinct_point_sets_rejects_rows_of_no_set():
    with pytest.raises(ValueError, match="owners must lie in"):
        distinct_point_sets(np.zeros((2, 2)), np.array([0, 2]), 2)
    with pytest.raises(ValueError, match="owners must have shape"):
        distinct_point_sets(np.zeros((2, 2)), np.array([0]), 2)
    with pytest.raises(ValueError, match="finite"):
        distinct_point_sets(np.array([[0.0, np.nan]]), np.array([0]), 1)


def test_batched_lengths_of_distinct_sets_skip_nothing_they_need(batched_path):
    sets = random_sets(5)
    distinct = [unique_points(s) for s in sets]
    np.testing.assert_array_equal(batched_mst_lengths(distinct, distinct=True), batched_mst_lengths(sets))


def test_cap_points_draws_as_subsample_points():
    points = np.random.default_rng(6).integers(0, 4, size=(300, 3)).astype(float)
    np.testing.assert_array_equal(cap_points(np.random.default_rng(7), unique_points(points), 15),
                                  subsample_points(np.random.default_rng(7), points, 15))


# --- sub-sampling --------------------------------------------------------------------


def test_subsample_keeps_everything_under_the_cap():
    points = np.vstack([UNIT_SQUARE, UNIT_SQUARE])
    np.testing.assert_array_equal(subsample_points(np.random.default_rng(0), points, 4), unique_points(points))


def test_subsample_draws_distinct_rows_without_replacement():
    rng = np.random.default_rng(1)
    points = rng.integers(0, 4, size=(500, 3)).astype(float)  # 64 distinct rows at most
    distinct = unique_points(points)
    sample = subsample_points(np.random.default_rng(2), points, 20)
    assert sample.shape == (20, 3)
    assert len(unique_points(sample)) == 20
    assert {tuple(r) for r in sample} <= {tuple(r) for r in distinct}
    np.testing.assert_array_equal(sample, unique_points(sample))  # keeps sorted order
    again = subsample_points(np.random.default_rng(2), points, 20)
    np.testing.assert_array_equal(sample, again)
    other = subsample_points(np.random.default_rng(3), points, 20)
    assert not np.array_equal(sample, other)


def test_subsample_is_uniform():
    points = np.arange(10.0)[:, None]
    rng = np.random.default_rng(4)
    counts = np.zeros(10)
    for _ in range(2000):
        counts[subsample_points(rng, points, 3)[:, 0].astype(int)] += 1
    expected = 2000 * 3 / 10
    assert np.all(np.abs(counts - expected) < 5 * np.sqrt(expected))


# --- bad input -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: mst_length(np.zeros(5)), "points"),
        (lambda: mst_length(np.zeros((2, 3, 4))), "points"),
        (lambda: mst_length(np.array([[0.0, np.nan]])), "points"),
        (lambda: unique_points(np.array([[np.inf, 0.0]])), "points"),
        (lambda: batched_mst_lengths([np.zeros((3, 2)), np.zeros(4)]), r"point_sets\[1\]"),
        (lambda: batched_mst_lengths([np.zeros((3, 2)), np.zeros((3, 3))]), "point_sets"),
        (lambda: batched_mst_lengths([np.zeros((3, 2))], max_matrix_bytes=0), "max_matrix_bytes"),
        (lambda: subsample_points(np.random.default_rng(), np.zeros((3, 2)), 0), "max_points"),
        (lambda: subsample_points(np.random.default_rng(), np.zeros((3, 2)), 2.5), "max_points"),
        (lambda: subsample_points(np.random.default_rng(), np.zeros(3), 2), "points"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()
