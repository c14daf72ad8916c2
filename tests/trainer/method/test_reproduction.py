"""Reproduction: the next population from this one, and the episodes that score it."""

import numpy as np
import pytest

from mentor_trainer.evaluation.episodes import EpisodeResults
from mentor_trainer.evaluation.scoring import Evaluator, episode_plan
from mentor_trainer.method.genome import GenomeLayout, InnovationRegistry
from mentor_trainer.method.objectives import EpisodeReturn
from mentor_trainer.method.reproduction import Breeding, GenomeKeys, initial_population, reproduce, seed_stage2
from mentor_trainer.presets import make_config
from mentor_trainer.run.generation import GenerationSetup, evaluate_population

LAYOUT = GenomeLayout(3, 2)
NO_MUTATION = dict(weight_mutation_prob=0.0, activation_mutation_prob=0.0, add_node_prob=0.0, add_edge_prob=0.0,
                   remove_node_prob=0.0, remove_edge_prob=0.0)


def genes(genome):
    return ({i: (n.kind, n.activation) for i, n in genome.nodes.items()},
            {i: (c.in_node, c.out_node, c.weight, c.enabled) for i, c in genome.connections.items()})


def parents(seed=0, size=12, **config):
    """A population whose genomes all differ in their weights, scored 0..size-1 in a shuffled order."""
    cfg = make_config(population_size=size, **config)
    breeding = Breeding(cfg, np.random.default_rng(seed), InnovationRegistry(LAYOUT.first_hidden_id), GenomeKeys())
    population = initial_population(breeding, LAYOUT)
    for i, genome in enumerate(population):
        for k, gene in enumerate(genome.connections.values()):
            gene.weight = 0.01 * (100 * i + k)  # genome i's own weights
    scores = np.random.default_rng(seed + 1).permutation(size).astype(np.float64)
    return breeding, population, scores


def parent_of(child, population):
    """The parents whose every connection gene the child carries with the same weight."""
    return [p for p in population
            if all(k in child.connections and child.connections[k].weight == c.weight for k, c in p.connections.items())]


def test_elites_pass_unchanged_and_the_population_size_holds():
    breeding, population, scores = parents(elite_fraction=0.25)
    before = [genes(g) for g in population]
    niche_of = np.array([0, 1] * 6)
    children = reproduce(breeding, population, scores, niche_of)
    assert len(children) == 12
    best_three = np.argsort(-scores)[:3]
    for child, i in zip(children[:3], best_three, strict=True):
        assert child is not population[i] and child.key == population[i].key
        assert genes(child) == before[i]
    # The others are new genomes under new keys; the parents themselves are untouched.
    assert {c.key for c in children[3:]}.isdisjoint(g.key for g in population)
    assert len({c.key for c in children}) == 12
    assert [genes(g) for g in population] == before


def test_without_crossover_or_mutation_every_child_equals_one_parent():
    breeding, population, scores = parents(crossover_prob=0.0, **NO_MUTATION)
    children = reproduce(breeding, population, scores, np.zeros(12, dtype=np.int64))
    for child in children[breeding.config.n_elite:]:
        assert [genes(p) for p in population].count(genes(child)) == 1


def test_without_crossover_children_are_mutated_copies_of_one_parent():
    # Only node additions: a child keeps every gene of its parent (the split edge
    # disabled) and gains one hidden node.
    breeding, population, scores = parents(crossover_prob=0.0, **{**NO_MUTATION, "add_node_prob": 1.0})
    children = reproduce(breeding, population, scores, np.zeros(12, dtype=np.int64))
    for child in children[breeding.config.n_elite:]:
        (parent,) = parent_of(child, population)
        assert len(child.nodes) == len(parent.nodes) + 1
        assert len(child.connections) == len(parent.connections) + 2


def test_with_crossover_children_mix_their_parents_genes():
    # The check above fails for crossover children: they carry genes of two parents.
    breeding, population, scores = parents(crossover_prob=1.0, interniche_mating_prob=0.0, **NO_MUTATION)
    children = reproduce(breeding, population, scores, np.zeros(12, dtype=np.int64))
    assert sum(not parent_of(child, population) for child in children[breeding.config.n_elite:]) >= 5


def test_stage2_seeds_pass_unchanged_and_the_rest_are_their_children():
    breeding, population, scores = parents(stage2_seed_fraction=0.25, crossover_prob=0.0, **NO_MUTATION)
    performance = np.arange(12, dtype=np.float64)
    children = seed_stage2(breeding, population, scores, performance)
    assert len(children) == 12
    seeds = list(np.argsort(-scores)[:3])
    assert [c.key for c in children[:3]] == [population[i].key for i in seeds]
    for child in children[3:]:
        (parent,) = parent_of(child, population)
        assert population.index(parent) in seeds


class RecordingRunner:
    """Episodes of genome i return i: the top genomes are the last ones."""

    def __init__(self):
        self.calls = []

    def run(self, network, genome_index, seeds, scenarios, *, info_keys=(), record_transitions=False):
        self.calls.append((genome_index, seeds, scenarios))
        return EpisodeResults(genome_index.astype(np.float64), np.ones(len(genome_index), dtype=np.int64),
                              {k: np.zeros(len(genome_index)) for k in info_keys})


def test_the_top_genomes_extra_episodes_go_to_scenarios_the_common_episodes_did_not_use():
    cfg = make_config(population_size=10, episodes_per_genome=6, top_fraction=0.3, top_extra_episodes=5)
    breeding, population, _ = parents(size=10)
    runner = RecordingRunner()
    evaluator = Evaluator(LAYOUT, cfg.max_nodes, runner)
    setup = GenerationSetup(cfg, [EpisodeReturn()], evaluator, scenario_count=12)
    record = evaluate_population(setup, evaluator.compile(population), 10, np.random.default_rng(4))
    (common_rows, _, common), (extra_rows, _, extra) = runner.calls
    assert sorted(set(common_rows)) == list(range(10)) and sorted(set(extra_rows)) == [7, 8, 9]
    common_set, extra_set = set(common[:6]), set(extra[:5])
    assert len(common_set) == 6 and len(extra_set) == 5 and not common_set & extra_set
    # Every genome's episodes are the same ones.
    assert (common.reshape(10, 6) == common[:6]).all() and (extra.reshape(3, 5) == extra[:5]).all()
    assert record.episodes_per_genome.tolist() == [6] * 7 + [11] * 3
    assert record.phase.tolist() == [0] * 60 + [1] * 15


def test_once_the_suite_is_used_up_the_extra_episodes_repeat_scenarios():
    rng = np.random.default_rng(0)
    seeds, scenarios = episode_plan(rng, 5, 8, exclude=np.array([0, 1, 2, 3, 4]))
    assert len(seeds) == 5 and sorted(scenarios[:3]) == [5, 6, 7]  # the unused ones first
    assert set(scenarios[3:]) <= set(range(8))
    assert episode_plan(rng, 4, 0)[1] is None  # no suite, no scenarios


@pytest.mark.parametrize("size", [2, 7])
def test_the_population_size_holds_for_any_niche_split(size):
    breeding, population, scores = parents(size=size)
    niche_of = np.arange(size) % 3
    assert len(reproduce(breeding, population, scores, niche_of, selection="rank_proportionate")) == size
