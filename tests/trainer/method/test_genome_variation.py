"""Genome engine: registry, initial topology, crossover, mutations, acyclicity."""

import numpy as np
import pytest

from mentor_trainer.method.genome import (
    ACTIVATION_IDS,
    Genome,
    GenomeLayout,
    InnovationRegistry,
    NodeKind,
    initial_genome,
)
from mentor_trainer.method.variation import add_edge, add_node, crossover, mutate, remove_edge, remove_node
from mentor_trainer.presets import make_config

LAYOUT = GenomeLayout(n_inputs=8, n_outputs=4)


def make_population(n=10, seed=0, hidden=True):
    rng = np.random.default_rng(seed)
    registry = InnovationRegistry(LAYOUT.first_hidden_id)
    hidden_ids = [registry.reserve_node() for _ in range(LAYOUT.prescribed_hidden_size())] if hidden else []
    genomes = [
        initial_genome(
            k,
            LAYOUT,
            registry,
            hidden_ids,
            rng,
            hidden_activation=ACTIVATION_IDS["tanh"],
            output_activation=ACTIVATION_IDS["linear"],
            weight_init_std=1.0,
        )
        for k in range(n)
    ]
    return genomes, registry, rng


def assert_acyclic_and_feedforward(genome: Genome):
    genome.topological_order()  # raises on a cycle among enabled edges
    for c in genome.connections.values():
        assert genome.nodes[c.out_node].kind not in (NodeKind.INPUT, NodeKind.BIAS)
        assert c.in_node in genome.nodes and c.out_node in genome.nodes
    # all edges (enabled or not) acyclic: re-enabling can never make a cycle
    everything = genome.copy()
    for c in everything.connections.values():
        c.enabled = True
    everything.topological_order()


def test_prescribed_topology_size_and_edges():
    genomes, registry, _ = make_population(3)
    g = genomes[0]
    n_hidden = round(np.sqrt(8 * 4))  # 6
    assert g.num_hidden == n_hidden
    # (8 inputs + bias) -> hidden, hidden -> outputs, bias -> outputs
    assert len(g.connections) == 9 * n_hidden + n_hidden * 4 + 4
    assert g.depth() == 2
    # the same structure gets the same innovation numbers in every genome
    assert all(set(x.connections) == set(g.connections) for x in genomes)
    assert registry.edge_innovation(0, LAYOUT.first_hidden_id) in g.connections


def test_minimal_topology_wires_inputs_to_outputs():
    genomes, _, _ = make_population(2, hidden=False)
    g = genomes[0]
    assert g.num_hidden == 0 and len(g.connections) == 9 * 4 and g.depth() == 1


def test_registry_same_change_same_number():
    registry = InnovationRegistry(first_hidden_id=20)
    a = registry.edge_innovation(1, 5)
    assert registry.edge_innovation(1, 5) == a
    assert registry.edge_innovation(5, 1) != a
    n1 = registry.split_node(a, set())
    assert registry.split_node(a, set()) == n1  # another genome splitting the same edge
    n2 = registry.split_node(a, {n1})  # a genome that already holds n1 gets a new node
    assert n2 != n1
    restored = InnovationRegistry.from_state_dict(registry.state_dict())
    assert restored.state_dict() == registry.state_dict()


def test_add_node_splits_edge_like_neat():
    genomes, registry, rng = make_population(1)
    g = genomes[0]
    before = {i: (c.in_node, c.out_node, c.weight) for i, c in g.connections.items() if c.enabled}
    assert add_node(rng, g, registry, ACTIVATION_IDS["tanh"])
    disabled = [i for i, c in g.connections.items() if not c.enabled]
    assert len(disabled) == 1
    a, b, w = before[disabled[0]]
    new = [n for n in g.nodes if n >= registry.next_node_id - 1 and g.nodes[n].kind == NodeKind.HIDDEN][-1]
    first = g.connections[registry.edge_innovation(a, new)]
    second = g.connections[registry.edge_innovation(new, b)]
    assert first.weight == 1.0 and second.weight == w
    assert_acyclic_and_feedforward(g)


def test_structural_mutations_keep_networks_feedforward():
    genomes, registry, rng = make_population(20, seed=3)
    config = make_config(add_node_prob=0.5, add_edge_prob=0.9, remove_node_prob=0.2, remove_edge_prob=0.2)
    for _ in range(30):
        for g in genomes:
            mutate(rng, g, registry, config)
            assert_acyclic_and_feedforward(g)
    assert max(g.num_hidden for g in genomes) > 6  # structure did grow


def test_add_edge_refuses_cycles():
    genomes, registry, rng = make_population(1)
    g = genomes[0]
    h, out = LAYOUT.first_hidden_id, LAYOUT.output_ids[0]
    assert g.creates_cycle(out, h)  # h -> out exists, so out -> h closes a cycle
    assert not g.creates_cycle(0, out)  # input -> output: no path back
    assert g.creates_cycle(h, h)
    for _ in range(300):
        add_edge(rng, g, registry, 1.0)
        add_node(rng, g, registry, 2) if rng.random() < 0.1 else None
    assert_acyclic_and_feedforward(g)
    assert len(g.connections) > 78


def test_remove_node_and_edge():
    genomes, _, rng = make_population(1)
    g = genomes[0]
    n_edges = len(g.connections)
    assert remove_edge(rng, g)
    assert len(g.connections) == n_edges - 1
    assert remove_node(rng, g)
    assert g.num_hidden == 5
    assert all(c.in_node in g.nodes and c.out_node in g.nodes for c in g.connections.values())


def test_crossover_alignment_and_disable_rule():
    genomes, registry, rng = make_population(2, seed=1)
    better, other = genomes
    add_node(rng, better, registry, ACTIVATION_IDS["tanh"])  # better gets a disabled gene + 2 new genes
    child = crossover(np.random.default_rng(0), better, other, key=99)
    assert set(child.connections) == set(better.connections)  # disjoint/excess from the better parent
    assert set(child.nodes) == set(better.nodes)
    for i, c in child.connections.items():
        if i in other.connections:
            assert c.weight in (better.connections[i].weight, other.connections[i].weight)
        else:
            assert c.weight == better.connections[i].weight
    # the 0.75 rule: a gene disabled in a parent stays disabled ~75% of the time
    disabled = next(i for i, c in better.connections.items() if not c.enabled)
    rng2 = np.random.default_rng(123)
    kept = np.mean([not crossover(rng2, better, other, 0).connections[disabled].enabled for _ in range(2000)])
    assert 0.72 < kept < 0.78


def test_mutation_is_deterministic_for_a_seed():
    def run(seed):
        genomes, registry, _ = make_population(5, seed=0)
        rng = np.random.default_rng(seed)
        config = make_config(add_node_prob=0.3, add_edge_prob=0.3)
        for g in genomes:
            mutate(rng, g, registry, config)
        return [g.to_arrays() for g in genomes]

    a, b, c = run(7), run(7), run(8)
    assert all(np.array_equal(x[k], y[k]) for x, y in zip(a, b) for k in x)
    assert not all(np.array_equal(x["conn_weight"], y["conn_weight"]) for x, y in zip(a, c))


def test_per_gene_structural_scope_adds_more_nodes():
    genomes, registry, rng = make_population(10)
    per_gene = make_config(structural_mutation="per_gene", add_node_prob=0.05, add_edge_prob=0, remove_node_prob=0,
                           remove_edge_prob=0)
    for g in genomes:
        mutate(rng, g, registry, per_gene)
    # 78 enabled edges * 0.05 = ~3.9 splits per genome on average
    assert 2 < np.mean([g.num_hidden - 6 for g in genomes]) < 6


def test_genome_arrays_round_trip():
    genomes, registry, rng = make_population(1)
    add_node(rng, genomes[0], registry, ACTIVATION_IDS["relu"])
    again = Genome.from_arrays(genomes[0].key, genomes[0].to_arrays())
    assert again.to_arrays().keys() == genomes[0].to_arrays().keys()
    for k, v in genomes[0].to_arrays().items():
        assert np.array_equal(v, again.to_arrays()[k])
    bad = genomes[0].to_arrays()
    bad["node_activation"][0] = 99
    with pytest.raises(ValueError, match="activation"):
        Genome.from_arrays(0, bad)
