"""Niching: compatibility distance, niche assignment, the adaptive threshold and the
offspring quotas, on small genomes whose expected numbers are worked out by hand."""

import numpy as np
import pytest

from mentor_trainer.method.genome import ConnectionGene, Genome
from mentor_trainer.method.niching import (
    NicheState,
    assign_niches,
    compatibility_distance,
    niche_sizes,
    offspring_quotas,
    update_niche_state,
)


def genome(key, weights):
    """A genome whose connection genes are ``innovation -> weight`` (edges ``0 -> innovation + 1``)."""
    return Genome(key, {}, {i: ConnectionGene(i, 0, i + 1, w) for i, w in weights.items()})


def one_gene(key, weight):
    """A genome of one connection gene (innovation 0): its distance to another such genome
    is ``weight_coefficient * |weight difference|``."""
    return genome(key, {0: weight})


# a has innovations 1 2 3 5, b has 1 2 4 6 7: matching 1 2; b's 6 and 7 lie beyond a's largest
# (5), so E = 2; 3, 4 and 5 are disjoint, D = 3; N = 5 (b's gene count);
# W = (|0.5 - 0.0| + |-1.0 - -0.5|) / 2 = 0.5.
A = genome(0, {1: 0.5, 2: -1.0, 3: 2.0, 5: 1.0})
B = genome(1, {1: 0.0, 2: -0.5, 4: 1.5, 6: 0.3, 7: 0.2})


@pytest.mark.parametrize(
    ("excess", "disjoint", "weight", "expected"),
    [
        (1.0, 0.0, 0.0, 2 / 5),  # c1 * E / N
        (0.0, 1.0, 0.0, 3 / 5),  # c2 * D / N
        (0.0, 0.0, 1.0, 0.5),  # c3 * W
        (1.0, 1.0, 0.5, 2 / 5 + 3 / 5 + 0.25),  # the defaults
        (1.0, 2.0, 0.4, 0.4 + 1.2 + 0.2),
    ],
)
def test_compatibility_distance_by_hand(excess, disjoint, weight, expected):
    kwargs = dict(excess_coefficient=excess, disjoint_coefficient=disjoint, weight_coefficient=weight)
    assert compatibility_distance(A, B, **kwargs) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert compatibility_distance(B, A, **kwargs) == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_compatibility_distance_defaults_and_edge_cases():
    assert compatibility_distance(A, B) == pytest.approx(1.25, rel=1e-12)
    assert compatibility_distance(A, A.copy(key=9)) == 0.0
    assert compatibility_distance(genome(0, {}), genome(1, {})) == 0.0
    # No matching genes: W counts 0; every gene of the shorter is disjoint, the other's
    # beyond its largest excess: here {0, 1} vs {2, 3, 4}, so E = 3, D = 2, N = 3.
    apart = compatibility_distance(genome(0, {0: 5.0, 1: 5.0}), genome(1, {2: 0.0, 3: 0.0, 4: 0.0}),
                                   excess_coefficient=1.0, disjoint_coefficient=10.0, weight_coefficient=1.0)
    assert apart == pytest.approx(3 / 3 + 10.0 * 2 / 3, rel=1e-12)
    # An empty genome against one of two genes: both genes excess, N = 2.
    assert compatibility_distance(genome(0, {}), genome(1, {0: 1.0, 1: 1.0})) == pytest.approx(1.0)


def test_assignment_joins_the_closest_niche_within_the_threshold_else_founds_one():
    # Distance 0.5 * |weight difference|; threshold 1.0, so weights within 2.0 of a
    # representative join it.
    state = NicheState(threshold=1.0, representatives={3: one_gene(100, 0.0), 4: one_gene(101, 1.2)}, next_niche_id=5)
    genomes = [one_gene(0, 0.4), one_gene(1, 1.0), one_gene(2, 3.5), one_gene(3, 3.7), one_gene(4, 10.0)]
    niche_of = assign_niches(genomes, state, {})
    # 0.4: d 0.2 to niche 3, 0.4 to niche 4 -> 3. 1.0: d 0.5 vs 0.1 -> 4. 3.5: d 1.15 to
    # niche 4 -> founds 5, and is its representative for the rest. 3.7: d 0.1 to 5 -> 5.
    # 10.0: founds 6.
    assert niche_of.tolist() == [3, 4, 5, 5, 6]
    assert set(state.representatives) == {3, 4} and state.next_niche_id == 5  # updates nothing
    assert niche_sizes(niche_of) == {3: 1, 4: 1, 5: 2, 6: 1}

    scores = np.array([1.0, 2.0, 3.0, 4.0, 0.0])
    new = update_niche_state(state, genomes, niche_of, scores, target_niches=4)
    # Each niche's best member (by score) represents it; all 4 niches live: threshold kept.
    assert {i: g.connections[0].weight for i, g in new.representatives.items()} == {3: 0.4, 4: 1.0, 5: 3.7, 6: 10.0}
    assert new.representatives[5] is not genomes[3] and new.representatives[5].key == 3
    assert new.next_niche_id == 7 and new.threshold == 1.0


@pytest.mark.parametrize(
    ("target", "expected"),
    [(3, 2.0 * 0.9), (2, 2.0), (1, 2.0 * 1.1), (0, 2.0)],  # 2 niches: too few, on target, too many, fixed
)
def test_the_threshold_moves_ten_percent_toward_the_target(target, expected):
    genomes = [one_gene(0, 0.0), one_gene(1, 0.1), one_gene(2, 9.0)]
    state = NicheState(threshold=2.0, representatives={})
    new = update_niche_state(state, genomes, np.array([0, 0, 1]), np.array([1.0, 2.0, 3.0]), target)
    assert new.threshold == pytest.approx(expected, rel=1e-15)
    assert set(new.representatives) == {0, 1} and new.representatives[0].key == 1


def test_over_generations_the_threshold_shrinks_until_the_target_count_of_niches():
    genomes = [one_gene(i, float(i)) for i in range(10)]  # weights 0 .. 9, distances 0.5 * |i - j|
    scores = np.arange(10.0)
    state = NicheState(threshold=10.0, representatives={})
    counts, thresholds = [], []
    for _ in range(20):
        niche_of = assign_niches(genomes, state, {})
        before = state.threshold
        state = update_niche_state(state, genomes, niche_of, scores, target_niches=3)
        counts.append(len(niche_sizes(niche_of)))
        thresholds.append(state.threshold)
        assert state.threshold == pytest.approx(before * 0.9 if counts[-1] < 3 else before, rel=1e-15)
    # Every distance is at most 4.5, so one niche while the threshold 10 * 0.9^k exceeds
    # 4.5: k = 0 .. 7. At k = 8 (4.30) weight 0 founds a niche that 1-4 join (nearer 0 than
    # the representative 9); its best, 4, represents it, and over k = 9, 10 it takes in 6,
    # then 7. At k = 11 (3.14) weight 0 is 3.5 from 7 and founds a third niche: on target,
    # so the threshold holds from then on.
    assert counts == [1] * 8 + [2] * 3 + [3] * 9
    assert thresholds[-1] == pytest.approx(10.0 * 0.9**11, rel=1e-12)


def test_offspring_quotas_by_hand():
    # Scores 10 50 20 30 40 60 rank 0 4 1 2 3 5, normalised (/ 5) 0 .8 .2 .4 .6 1; niche
    # means 0.4, 0.4, 1.0; shares + 0.001: .401 .401 1.001 of 1.803; of 10 children:
    # 2.224, 2.224, 5.552 -> 2 2 5 and the one left to the largest remainder (niche 2).
    niche_of = np.array([0, 0, 1, 1, 1, 2])
    scores = np.array([10.0, 50.0, 20.0, 30.0, 40.0, 60.0])
    assert offspring_quotas(niche_of, scores, 10) == {0: 2, 1: 2, 2: 6}
    # Only ranks count: any increasing transform of the scores gives the same quotas.
    assert offspring_quotas(niche_of, 1e6 * scores - 3.0, 10) == {0: 2, 1: 2, 2: 6}
    assert offspring_quotas(niche_of, scores, 0) == {0: 0, 1: 0, 2: 0}


def test_a_niche_gets_its_share_by_mean_not_by_size():
    # The best genome alone (normalised 1) against four (0, .25, .5, .75: mean .375):
    # shares 1.001 and 0.376 of 1.377; of 10: 7.269 and 2.731 -> 7 and 3.
    assert offspring_quotas(np.array([0, 1, 1, 1, 1]), np.array([5.0, 1.0, 2.0, 3.0, 4.0]), 10) == {0: 7, 1: 3}


def test_quota_ties_go_to_the_lower_niche_id_and_the_worst_niche_keeps_a_floor():
    # Normalised 0, 1, 1/3, 2/3: both niches' means 0.5, 2.5 children each -> 2 + 2, the one
    # left to niche 0.
    assert offspring_quotas(np.array([0, 0, 1, 1]), np.array([1.0, 4.0, 2.0, 3.0]), 5) == {0: 3, 1: 2}
    # A niche of only the worst genome: share 0.001 of 1.002, 0.998 of 1000 children, which
    # the largest remainder rounds up to 1.
    assert offspring_quotas(np.array([7, 9]), np.array([0.0, 1.0]), 1000) == {7: 1, 9: 999}


def test_quotas_always_sum_to_the_offspring_count():
    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(1, 40))
        niche_of = rng.integers(0, 6, size=n)
        n_offspring = int(rng.integers(0, 200))
        quotas = offspring_quotas(niche_of, rng.normal(size=n), n_offspring)
        assert sum(quotas.values()) == n_offspring and all(q >= 0 for q in quotas.values())
        assert sorted(quotas) == sorted(set(niche_of.tolist()))
    with pytest.raises(ValueError, match="n_offspring"):
        offspring_quotas(np.array([0, 1]), np.array([0.0, 1.0]), -1)
