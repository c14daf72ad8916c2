"""Deb's constrained domination in the selection functions, checked by hand and against pymoo.

pymoo minimises, so its objective matrices are ``-F``; a violation is ``max(0, G)`` of an
inequality constraint ``G <= 0``.
"""

import numpy as np
import pytest
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.util.dominator import Dominator

from mentor_trainer.method.selection import elite_indices, multi_objective_scores, non_dominated_ranks, ranking
from mentor_trainer.run.validation import pick_champion

# Rows 0-2 feasible (row 2 dominated by row 1), rows 3-5 infeasible. Row 3 has the best
# objectives of all but violates by 0.5; rows 4 and 5 violate equally, and row 4 dominates
# row 5 on the objectives.
F = np.array([[3, 1], [1, 3], [0.5, 2], [9, 9], [2, 2], [1, 1]], dtype=float)
V = np.array([0, 0, 0, 0.5, 0.8, 0.8])


def test_constrained_ranks_by_hand():
    # Front 0: rows 0, 1; then row 2 (dominated by 1); then row 3 (smallest violation);
    # then row 4; then row 5 (equal violation, dominated by 4 on the objectives).
    np.testing.assert_array_equal(non_dominated_ranks(F, V), [0, 0, 1, 2, 3, 4])
    # Without the constraint row 3 dominates everything.
    np.testing.assert_array_equal(non_dominated_ranks(F), [1, 1, 2, 0, 1, 2])


def test_constrained_scores_put_feasible_first_then_by_violation():
    scores = multi_objective_scores(F, V)
    order = list(np.argsort(-scores, kind="stable"))
    assert set(order[:2]) == {0, 1} and order[2] == 2
    assert order[3:] == [3, 4, 5]  # 5 after 4: equal violation, and 4 dominates 5
    # The elites are the feasible genomes, however good an infeasible one's objectives.
    assert set(elite_indices(scores, 3)) == {0, 1, 2}


def test_one_objective_with_a_constraint():
    f = np.array([[5.0], [1.0], [3.0], [10.0]])
    v = np.array([0.0, 0.0, 0.2, 0.1])
    order = list(np.argsort(-multi_objective_scores(f, v)))
    assert order == [0, 1, 3, 2]


@pytest.mark.parametrize("violation", [None, np.zeros(6)])
def test_no_violation_is_the_unconstrained_order(violation):
    np.testing.assert_array_equal(multi_objective_scores(F, violation), multi_objective_scores(F))
    np.testing.assert_array_equal(non_dominated_ranks(F, violation), non_dominated_ranks(F))


def _pymoo_constrained_ranks(F: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Fronts by peeling under pymoo's pairwise constrained relation."""
    n = len(F)
    dominates = np.zeros((n, n), dtype=bool)
    for i in range(n):
        for j in range(n):
            dominates[i, j] = Dominator.get_relation(-F[i], -F[j], v[i], v[j]) == 1
    ranks = np.full(n, -1)
    rank, remaining = 0, np.ones(n, dtype=bool)
    while remaining.any():
        front = remaining & ~dominates[remaining].any(axis=0)
        ranks[front] = rank
        remaining &= ~front
        rank += 1
    return ranks


def _random_case(seed: int, n: int, k: int, integer: bool):
    rng = np.random.default_rng(seed)
    F = rng.integers(0, 4, size=(n, k)).astype(float) if integer else rng.normal(size=(n, k))
    infeasible = rng.random(n) < 0.4
    # Integer cases repeat violations (ties); continuous ones give distinct violations.
    amount = rng.integers(1, 4, size=n) / 4 if integer else rng.random(n) + 0.01
    return F, np.where(infeasible, amount, 0.0)


@pytest.mark.parametrize("seed,n,k,integer", [(0, 30, 2, True), (1, 40, 3, True), (2, 50, 2, False), (3, 35, 3, False)])
def test_constrained_ranks_equal_pymoos_relation(seed, n, k, integer):
    F, v = _random_case(seed, n, k, integer)
    np.testing.assert_array_equal(non_dominated_ranks(F, v), _pymoo_constrained_ranks(F, v))


@pytest.mark.parametrize("seed,n", [(10, 40), (11, 60), (12, 25)])
def test_the_best_m_equal_pymoos_constrained_rank_and_crowding_survivors(seed, n):
    F, v = _random_case(seed, n, 2, integer=False)
    scores = multi_objective_scores(F, v)
    best_first = np.argsort(-scores, kind="stable")
    pop = Population.new("F", -F, "G", v[:, None])
    problem = Problem(n_var=1, n_obj=2, n_ieq_constr=1)
    feasible = np.flatnonzero(v == 0)
    fronts = non_dominated_ranks(F[feasible])
    # Survivor counts where pymoo breaks no tie at random: whole fronts of the feasible
    # genomes, then every count into the infeasible ones (distinct violations).
    counts = [int(np.sum(fronts <= r)) for r in np.unique(fronts)] + list(range(feasible.size + 1, n + 1))
    for m in counts:
        survivors = RankAndCrowding().do(problem, pop, n_survive=m, random_state=np.random.default_rng(0))
        chosen = {int(np.flatnonzero((pop.get("F") == s.F).all(axis=1))[0]) for s in survivors}
        assert chosen == set(best_first[:m].tolist()), m


@pytest.mark.parametrize("bad", [np.array([0.0, -1.0, 0, 0, 0, 0]), np.array([0.0, np.nan, 0, 0, 0, 0]), np.zeros(5)])
def test_a_bad_violation_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="violation"):
        multi_objective_scores(F, bad)
    with pytest.raises(ValueError, match="violation"):
        non_dominated_ranks(F, bad)


def test_one_ranking_rule_for_selection_the_best_genome_and_the_pick():
    # Rows 0 and 1 violate equally: the objective orders them (1 first), not the index.
    F1 = np.array([[1.0], [2.0], [5.0], [0.5]])
    V1 = np.array([0.5, 0.5, 0.0, 0.0])
    np.testing.assert_array_equal(ranking(F1, V1), [2, 3, 1, 0])
    np.testing.assert_array_equal(np.argsort(-multi_objective_scores(F1, V1), kind="stable"), ranking(F1, V1))
    assert pick_champion(F1[:, 0], V1) == 2
    assert pick_champion(F1[:, 0], np.array([0.5, 0.4, 0.5, 0.6])) == 1  # none feasible: the least violating
    # Equal values go to the lower index, everywhere.
    assert pick_champion([1.0, 3.0, 3.0, 2.0]) == 1
    np.testing.assert_array_equal(ranking(np.array([[3.0], [1.0], [3.0]])), [0, 2, 1])
    np.testing.assert_array_equal(ranking(F, V), np.argsort(-multi_objective_scores(F, V), kind="stable"))
