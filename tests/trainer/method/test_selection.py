"""Tests for mentor_trainer.method.selection (objectives maximised; pymoo minimises: -F)."""

from math import comb

import numpy as np
import pytest
from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from mentor_trainer.method.selection import (
    crowding_distance,
    elite_indices,
    multi_objective_scores,
    non_dominated_ranks,
    rank_proportionate_select,
    tournament_select,
)

INF = np.inf

# Two objectives. Row 5 repeats row 1: equal rows share a front.
F2 = np.array([[4, 1], [3, 3], [1, 4], [2, 2], [1, 1], [3, 3], [0, 0]], dtype=float)
F2_RANKS = [0, 0, 0, 1, 2, 0, 3]
# Front 0 = rows 0, 1, 2, 5. Objective 0 sorted (stable): 2, 1, 5, 0 over a range of 3;
# objective 1 sorted: 0, 1, 5, 2. Row 1: 2/3 + 2/3; row 5: 1/3 + 1/3.
F2_CROWDING = [INF, 4 / 3, INF, INF, INF, 2 / 3, INF]

# Three objectives: rows 0-3 are mutually non-dominated, 4 is dominated by 3, 5 by 4.
F3 = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0], [0.4, 0.4, 0], [0, 0, 0]], dtype=float
)
F3_RANKS = [0, 0, 0, 0, 1, 2]
# Row 3 is interior in all three objectives: 1 + 1 + 1; row 2 is a boundary of objective 2.
F3_CROWDING = [INF, INF, INF, 3.0, INF, INF]


def pymoo_ranks(F: np.ndarray) -> np.ndarray:
    return NonDominatedSorting().do(-F, return_rank=True)[1]


def random_objectives(seed: int, n: int, k: int, integer: bool) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if integer:  # few distinct values: many duplicate rows and ties
        return rng.integers(0, 5, size=(n, k)).astype(float)
    return rng.normal(size=(n, k))


RANDOM_CASES = [(seed, n, k, integer) for seed, (n, k, integer) in enumerate(
    [(60, 2, True), (60, 3, True), (200, 2, False), (150, 3, False), (80, 4, True), (40, 1, True)]
)]


# --- non-dominated ranks -------------------------------------------------------------


def test_ranks_two_objectives_by_hand():
    np.testing.assert_array_equal(non_dominated_ranks(F2), F2_RANKS)


def test_ranks_three_objectives_by_hand():
    np.testing.assert_array_equal(non_dominated_ranks(F3), F3_RANKS)
    # A point better in everything becomes the only first front, pushing the rest down.
    F = np.vstack([F3, [2, 2, 2]])
    np.testing.assert_array_equal(non_dominated_ranks(F), [1, 1, 1, 1, 2, 3, 0])


def test_ranks_are_maximised_not_minimised():
    np.testing.assert_array_equal(non_dominated_ranks(np.array([[1.0, 1.0], [2.0, 2.0]])), [1, 0])


def test_equal_rows_share_rank_zero():
    np.testing.assert_array_equal(non_dominated_ranks(np.ones((4, 3))), [0, 0, 0, 0])


def test_single_objective_ranks_are_distinct_values_descending():
    f = np.array([3.0, 1.0, 3.0, 2.0])
    np.testing.assert_array_equal(non_dominated_ranks(f[:, None]), [0, 2, 0, 1])


def test_empty_population():
    assert non_dominated_ranks(np.zeros((0, 2))).shape == (0,)
    assert multi_objective_scores(np.zeros((0, 2))).shape == (0,)


@pytest.mark.parametrize("seed,n,k,integer", RANDOM_CASES)
def test_ranks_match_pymoo(seed, n, k, integer):
    F = random_objectives(seed, n, k, integer)
    np.testing.assert_array_equal(non_dominated_ranks(F), pymoo_ranks(F))


def test_ranks_definition_on_random_matrix():
    F = random_objectives(7, 120, 2, integer=True)
    ranks = non_dominated_ranks(F)
    dominates = (F[:, None] >= F[None]).all(-1) & (F[:, None] > F[None]).any(-1)
    for j in range(len(F)):
        dominators = ranks[dominates[:, j]]
        assert np.all(dominators < ranks[j])  # only better fronts dominate j
        if ranks[j] > 0:
            assert ranks[j] - 1 in dominators  # and the front just above does


# --- crowding distance ---------------------------------------------------------------


def test_crowding_by_hand():
    np.testing.assert_allclose(crowding_distance(F2, non_dominated_ranks(F2)), F2_CROWDING)
    np.testing.assert_allclose(crowding_distance(F3, non_dominated_ranks(F3)), F3_CROWDING)


def test_constant_objective_contributes_zero():
    F = np.array([[0, 5], [1, 5], [3, 5], [6, 5]], dtype=float)
    np.testing.assert_allclose(crowding_distance(F, np.zeros(4, dtype=int)), [INF, 0.5, 5 / 6, INF])
    np.testing.assert_array_equal(crowding_distance(np.ones((3, 2)), np.zeros(3, dtype=int)), 0.0)


def test_small_fronts_are_all_infinite():
    F = np.array([[0.0, 1.0], [1.0, 0.0], [5.0, 5.0]])
    np.testing.assert_array_equal(crowding_distance(F, np.array([0, 0, 1])), [INF, INF, INF])


@pytest.mark.parametrize("seed,n,k,integer", RANDOM_CASES)
def test_crowding_matches_pymoo(seed, n, k, integer):
    F = random_objectives(seed, n, k, integer)
    ranks = non_dominated_ranks(F)
    ours = crowding_distance(F, ranks)
    for rank in np.unique(ranks):
        front = np.flatnonzero(ranks == rank)
        if front.size <= 2:
            assert np.all(np.isinf(ours[front]))
            continue
        # Crowding ignores the objectives' sense; pymoo gets F itself so that its stable
        # sort puts tied values in the same order, and it averages where we sum.
        expected = calc_crowding_distance(F[front]) * k
        np.testing.assert_allclose(ours[front], expected, rtol=1e-12)


# --- scores --------------------------------------------------------------------------


def test_scores_by_hand():
    # Order: rank 0 rows 0 and 2 (inf, by index), 1 (4/3), 5 (2/3); then rows 3, 4, 6.
    np.testing.assert_array_equal(multi_objective_scores(F2), [6, 4, 5, 2, 1, 3, 0])


@pytest.mark.parametrize("seed,n,k,integer", RANDOM_CASES)
def test_scores_order_by_rank_then_crowding(seed, n, k, integer):
    F = random_objectives(seed, n, k, integer)
    scores = multi_objective_scores(F)
    np.testing.assert_array_equal(np.sort(scores), np.arange(n))
    ranks = non_dominated_ranks(F)
    crowding = crowding_distance(F, ranks)
    better = (ranks[:, None] < ranks[None]) | (
        (ranks[:, None] == ranks[None]) & (crowding[:, None] > crowding[None])
    )
    assert np.all((scores[:, None] > scores[None])[better])


def test_single_objective_scores_follow_the_objective_ties_by_index():
    f = np.random.default_rng(3).integers(0, 6, size=50).astype(float)
    scores = multi_objective_scores(f[:, None])
    expected_order = sorted(range(50), key=lambda i: (-f[i], i))
    np.testing.assert_array_equal(np.argsort(-scores), expected_order)


# --- tournament ----------------------------------------------------------------------


def test_tournament_of_the_whole_population_returns_the_best():
    rng = np.random.default_rng(0)
    scores = rng.normal(size=30)
    for size in (30, 100):
        winners = tournament_select(rng, scores, 50, tournament_size=size)
        np.testing.assert_array_equal(winners, np.argmax(scores))
    tied = np.array([1.0, 5.0, 2.0, 5.0])
    np.testing.assert_array_equal(tournament_select(rng, tied, 5, tournament_size=4), 1)


def test_tournament_within_candidates():
    rng = np.random.default_rng(1)
    scores = np.arange(10.0)
    candidates = np.array([2, 7, 4])
    winners = tournament_select(rng, scores, 200, tournament_size=2, candidates=candidates)
    assert set(winners) <= {4, 7}  # 2 can never win a tournament of two distinct
    np.testing.assert_array_equal(tournament_select(rng, scores, 5, 3, candidates), 7)


def test_tournament_selection_pressure_matches_theory():
    # Best of 3 distinct out of 10: the genome of rank i (0 = worst) wins with
    # probability C(i, 2) / C(10, 3).
    n, draws = 10, 20_000
    scores = np.random.default_rng(5).permutation(n).astype(float)
    winners = tournament_select(np.random.default_rng(6), scores, draws, tournament_size=3)
    counts = np.bincount(winners, minlength=n)
    p = np.array([comb(int(s), 2) for s in scores]) / comb(n, 3)
    sigma = np.sqrt(draws * p * (1 - p))
    assert np.all(np.abs(counts - draws * p) <= 5 * sigma + 1e-9)
    assert np.all(np.diff(counts[np.argsort(scores)][2:]) > 0)  # better -> chosen more


def test_tournament_of_one_is_uniform():
    winners = tournament_select(np.random.default_rng(2), np.arange(4.0), 8000, tournament_size=1)
    counts = np.bincount(winners, minlength=4)
    assert np.all(np.abs(counts - 2000) < 5 * np.sqrt(8000 * 0.25 * 0.75))


def test_tournament_is_deterministic_given_the_seed():
    scores = np.random.default_rng(0).normal(size=40)
    a = tournament_select(np.random.default_rng(42), scores, 25)
    b = tournament_select(np.random.default_rng(42), scores, 25)
    c = tournament_select(np.random.default_rng(43), scores, 25)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.dtype == np.int64 and a.shape == (25,)
    assert tournament_select(np.random.default_rng(0), scores, 0).shape == (0,)


# --- rank-proportionate --------------------------------------------------------------


def test_rank_proportionate_probabilities_are_linear_in_rank():
    n, draws = 8, 40_000
    scores = np.random.default_rng(8).permutation(n).astype(float) * 3.7 - 2.0
    chosen = rank_proportionate_select(np.random.default_rng(9), scores, draws)
    counts = np.bincount(chosen, minlength=n)
    ranks = np.argsort(np.argsort(scores)) + 1  # 1 = worst .. n = best
    p = ranks / ranks.sum()
    assert np.all(np.abs(counts - draws * p) <= 5 * np.sqrt(draws * p * (1 - p)))


def test_rank_proportionate_ties_share_weight_and_candidates_restrict():
    chosen = rank_proportionate_select(np.random.default_rng(0), np.array([1.0, 1.0, 2.0]), 30_000)
    counts = np.bincount(chosen, minlength=3)
    p = np.array([1.5, 1.5, 3.0]) / 6.0
    assert np.all(np.abs(counts - 30_000 * p) <= 5 * np.sqrt(30_000 * p * (1 - p)))
    sub = rank_proportionate_select(np.random.default_rng(0), np.arange(10.0), 100, np.array([3, 8]))
    assert set(sub) <= {3, 8}


def test_rank_proportionate_is_deterministic_given_the_seed():
    scores = np.arange(20.0)
    a = rank_proportionate_select(np.random.default_rng(1), scores, 30)
    b = rank_proportionate_select(np.random.default_rng(1), scores, 30)
    np.testing.assert_array_equal(a, b)
    assert a.dtype == np.int64


# --- elites --------------------------------------------------------------------------


def test_elites_best_first_ties_by_index():
    np.testing.assert_array_equal(elite_indices(np.array([3.0, 5.0, 5.0, 1.0]), 3), [1, 2, 0])
    assert elite_indices(np.array([1.0]), 0).shape == (0,)


# --- bad input -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: non_dominated_ranks(np.zeros(3)), "objectives"),
        (lambda: non_dominated_ranks(np.zeros((3, 0))), "objectives"),
        (lambda: non_dominated_ranks(np.array([[0.0, np.nan]])), "objectives"),
        (lambda: crowding_distance(F2, np.zeros(3, dtype=int)), "ranks"),
        (lambda: crowding_distance(F2, np.zeros(7)), "ranks"),
        (lambda: multi_objective_scores(np.array([[np.inf]])), "objectives"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros((2, 2)), 1), "scores"),
        (lambda: tournament_select(np.random.default_rng(), np.array([np.nan]), 1), "scores"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(0), 1), "scores"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), -1), "n_select"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1.5), "n_select"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1, 0), "tournament_size"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1, 2, np.array([3])), "candidates"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1, 2, np.array([0.0])), "candidates"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1, 2, np.array([1, 1])), "candidates"),
        (lambda: tournament_select(np.random.default_rng(), np.zeros(3), 1, 2, np.array([], int)), "candidates"),
        (lambda: rank_proportionate_select(np.random.default_rng(), np.zeros(3), -2), "n_select"),
        (lambda: rank_proportionate_select(np.random.default_rng(), np.zeros(3), 1, np.array([-1])), "candidates"),
        (lambda: elite_indices(np.zeros(3), 4), "n_elite"),
        (lambda: elite_indices(np.zeros(3), -1), "n_elite"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_one_objective_ranks_by_sorting_equal_the_dominance_matrix():
    from mentor_trainer.method.selection import _ranks_by_domination

    rng = np.random.default_rng(5)
    values = rng.integers(-3, 4, size=200).astype(np.float64)
    values[:5] = [0.0, -0.0, 0.0, -0.0, 1.0]  # signed zeros are one value
    violation = np.where(rng.random(200) < 0.4, rng.integers(0, 3, size=200).astype(np.float64), 0.0)
    for v in (None, violation):
        expected = _ranks_by_domination(values[:, None], v)
        np.testing.assert_array_equal(non_dominated_ranks(values[:, None], v), expected)
    assert non_dominated_ranks(values[:, None])[0] == non_dominated_ranks(values[:, None])[1]


@pytest.mark.parametrize("seed", range(4))
def test_two_objective_ranks_by_the_sweep_equal_the_dominance_matrix(seed):
    from mentor_trainer.method.selection import _ranks_by_domination

    rng = np.random.default_rng(seed)
    n = 300
    # Few distinct values: ties in one objective, in both (duplicates), and signed zeros.
    values = rng.integers(-4, 5, size=(n, 2)).astype(np.float64)
    values[:4] = [[0.0, 1.0], [-0.0, 1.0], [0.0, -0.0], [-0.0, 0.0]]
    continuous = rng.normal(size=(n, 2))
    violation = np.where(rng.random(n) < 0.4, rng.integers(0, 3, size=n).astype(np.float64), 0.0)
    for F in (values, continuous):
        for v in (None, violation, np.zeros(n)):
            np.testing.assert_array_equal(non_dominated_ranks(F, v), _ranks_by_domination(F, v))
    assert non_dominated_ranks(values)[0] == non_dominated_ranks(values)[1]


def test_two_objective_ranks_agree_with_pymoo():
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    F = np.random.default_rng(7).normal(size=(500, 2))
    fronts = NonDominatedSorting().do(-F)  # pymoo minimises
    expected = np.empty(len(F), dtype=np.int64)
    for rank, front in enumerate(fronts):
        expected[front] = rank
    np.testing.assert_array_equal(non_dominated_ranks(F), expected)


def test_tournaments_of_a_large_pool_draw_distinct_candidates_at_linear_cost():
    from mentor_trainer.method.selection import DENSE_TOURNAMENT_DRAWS, _distinct_draws

    m = 5000
    assert m * m > DENSE_TOURNAMENT_DRAWS  # the large-pool path
    drawn = _distinct_draws(np.random.default_rng(1), 20, 4000, 5)
    assert drawn.shape == (4000, 5) and all(len(set(row)) == 5 for row in drawn.tolist())
    scores = -np.arange(m, dtype=np.float64)  # index 0 is the best
    winners = tournament_select(np.random.default_rng(2), scores, m, 3)
    assert np.array_equal(winners, tournament_select(np.random.default_rng(2), scores, m, 3))
    # The best of 3 distinct uniform draws from m sits at about m / 4 in best-first order.
    assert abs(winners.mean() / m - 0.25) < 0.02
