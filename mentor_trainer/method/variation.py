"""Crossover and per-gene mutation (docs/method.md, "Variation"): functions taking a Generator.

Invariant kept by every operator: the graph of *all* connection genes (enabled or
disabled) is acyclic and no edge ends in an input or the bias node. Because of it,
crossover (whose child has the edge set of the better parent) and re-enabling a gene
can never create a cycle.
"""

from __future__ import annotations

import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.method.genome import (
    ACTIVATION_IDS,
    ConnectionGene,
    Genome,
    InnovationRegistry,
    NodeGene,
    NodeKind,
)

_ADD_EDGE_ATTEMPTS = 20


def crossover(
    rng: np.random.Generator,
    better: Genome,
    other: Genome,
    key: int,
    disable_inherit_prob: float = 0.75,
) -> Genome:
    """NEAT crossover aligned by innovation number.

    Matching genes are inherited from either parent at random; disjoint and excess
    genes come from ``better`` (the fitter parent); a gene disabled in either parent is
    disabled in the child with probability ``disable_inherit_prob`` (NEAT's 0.75 rule),
    enabled otherwise. The child's node set is the better parent's.
    """
    child = Genome(key=key)
    node_ids = sorted(better.nodes)
    pick_other_node = rng.random(len(node_ids)) < 0.5
    for node_id, from_other in zip(node_ids, pick_other_node, strict=True):
        source = other.nodes.get(node_id) if from_other else None
        gene = source if source is not None else better.nodes[node_id]
        child.nodes[node_id] = NodeGene(gene.id, gene.kind, gene.activation)

    innovations = sorted(better.connections)
    draws = rng.random((len(innovations), 2))
    for innovation, (pick, disable_draw) in zip(innovations, draws, strict=True):
        mine = better.connections[innovation]
        theirs = other.connections.get(innovation)
        gene = theirs if (theirs is not None and pick < 0.5) else mine
        disabled_in_a_parent = (not mine.enabled) or (theirs is not None and not theirs.enabled)
        enabled = not (disabled_in_a_parent and disable_draw < disable_inherit_prob)
        child.connections[innovation] = ConnectionGene(innovation, mine.in_node, mine.out_node, gene.weight, enabled)
    return child


def mutate(rng: np.random.Generator, genome: Genome, registry: InnovationRegistry, config: MENTORConfig) -> None:
    """Mutate ``genome`` in place: weights and activations per gene, then structure."""
    _mutate_weights(rng, genome, config)
    _mutate_activations(rng, genome, config)
    per_gene = config.structural_mutation == "per_gene"

    def count(probability: float, n_genes: int) -> int:
        if per_gene:
            return int(rng.binomial(n_genes, probability)) if n_genes > 0 else 0
        return int(rng.random() < probability)

    hidden = [n for n in genome.nodes.values() if n.kind == NodeKind.HIDDEN]
    for _ in range(count(config.remove_node_prob, len(hidden))):
        remove_node(rng, genome)
    for _ in range(count(config.remove_edge_prob, len(genome.connections))):
        remove_edge(rng, genome)
    for _ in range(count(config.add_node_prob, genome.num_enabled_connections)):
        add_node(rng, genome, registry, ACTIVATION_IDS[config.hidden_activation])
    for _ in range(count(config.add_edge_prob, len(genome.nodes))):
        add_edge(rng, genome, registry, config.weight_init_std)


def _mutate_weights(rng: np.random.Generator, genome: Genome, config: MENTORConfig) -> None:
    genes = list(genome.connections.values())
    if not genes:
        return
    n = len(genes)
    mutate_mask = rng.random(n) < config.weight_mutation_prob
    replace_mask = rng.random(n) < config.weight_replace_prob
    perturbation = rng.normal(0.0, config.weight_mutation_power, n)
    fresh = rng.normal(0.0, config.weight_init_std, n)
    limit = config.weight_limit
    for i in np.flatnonzero(mutate_mask):
        gene = genes[i]
        weight = fresh[i] if replace_mask[i] else gene.weight + perturbation[i]
        gene.weight = float(min(limit, max(-limit, weight)))


def _mutate_activations(rng: np.random.Generator, genome: Genome, config: MENTORConfig) -> None:
    if config.activation_mutation_prob == 0:
        return
    hidden = [n for n in genome.nodes.values() if n.kind == NodeKind.HIDDEN]
    if not hidden:
        return
    options = [ACTIVATION_IDS[a] for a in config.activation_options]
    draws = rng.random(len(hidden))
    choices = rng.integers(len(options), size=len(hidden))
    for node, draw, choice in zip(hidden, draws, choices, strict=True):
        if draw < config.activation_mutation_prob:
            node.activation = options[int(choice)]


def add_node(rng: np.random.Generator, genome: Genome, registry: InnovationRegistry, activation: int) -> bool:
    """Split a random enabled edge ``a -> b`` into ``a -> new`` (weight 1) and
    ``new -> b`` (the old weight), disabling the old edge. Returns whether it happened."""
    enabled = [c for c in genome.connections.values() if c.enabled]
    if not enabled:
        return False
    old = enabled[int(rng.integers(len(enabled)))]
    new_id = registry.split_node(old.innovation, genome.nodes)
    old.enabled = False
    genome.nodes[new_id] = NodeGene(new_id, NodeKind.HIDDEN, activation)
    first = registry.edge_innovation(old.in_node, new_id)
    second = registry.edge_innovation(new_id, old.out_node)
    genome.connections[first] = ConnectionGene(first, old.in_node, new_id, 1.0, True)
    genome.connections[second] = ConnectionGene(second, new_id, old.out_node, old.weight, True)
    return True


def add_edge(rng: np.random.Generator, genome: Genome, registry: InnovationRegistry, weight_std: float) -> bool:
    """Add an edge between two unconnected nodes that keeps the graph acyclic.

    Sources are inputs, the bias and hidden nodes; targets are hidden and output nodes.
    An existing but disabled edge that is drawn is re-enabled instead. Gives up after
    a few random tries (a dense network may have no free pair). Returns whether it
    changed the genome.
    """
    sources = sorted(n.id for n in genome.nodes.values() if n.kind != NodeKind.OUTPUT)
    targets = sorted(n.id for n in genome.nodes.values() if n.kind in (NodeKind.HIDDEN, NodeKind.OUTPUT))
    if not sources or not targets:
        return False
    by_pair = {(c.in_node, c.out_node): c for c in genome.connections.values()}
    for _ in range(_ADD_EDGE_ATTEMPTS):
        a = sources[int(rng.integers(len(sources)))]
        b = targets[int(rng.integers(len(targets)))]
        existing = by_pair.get((a, b))
        if existing is not None:
            if not existing.enabled:
                existing.enabled = True
                return True
            continue
        if genome.creates_cycle(a, b):
            continue
        innovation = registry.edge_innovation(a, b)
        genome.connections[innovation] = ConnectionGene(innovation, a, b, float(rng.normal(0.0, weight_std)), True)
        return True
    return False


def remove_edge(rng: np.random.Generator, genome: Genome) -> bool:
    """Delete a random connection gene. Returns whether it happened."""
    if not genome.connections:
        return False
    innovations = sorted(genome.connections)
    del genome.connections[innovations[int(rng.integers(len(innovations)))]]
    return True


def remove_node(rng: np.random.Generator, genome: Genome) -> bool:
    """Delete a random hidden node together with all its connections."""
    hidden = sorted(n.id for n in genome.nodes.values() if n.kind == NodeKind.HIDDEN)
    if not hidden:
        return False
    victim = hidden[int(rng.integers(len(hidden)))]
    del genome.nodes[victim]
    for innovation in [i for i, c in genome.connections.items() if victim in (c.in_node, c.out_node)]:
        del genome.connections[innovation]
    return True
