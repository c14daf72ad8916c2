"""Genes, genomes and the innovation registry (docs/method.md, "Genome"; thesis section 2.2).

A genome is a direct encoding of a feed-forward network: node genes (kind and
activation function) and connection genes (``in -> out``, weight, enabled flag,
innovation number). Node ids follow one fixed layout for every genome of a run:

``0 .. n_inputs-1`` inputs, ``n_inputs`` the bias node, the next ``n_outputs`` ids the
outputs, then hidden nodes. Because the layout is shared and hidden ids come from the
run's :class:`InnovationRegistry`, genes of different genomes align by id and
innovation number, which is what crossover and the compatibility distance need.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np

#: Activation (transfer) functions by id. The order is part of the file format.
ACTIVATIONS: tuple[str, ...] = ("linear", "sigmoid", "tanh", "relu", "sin", "gauss", "abs", "step")
ACTIVATION_IDS: dict[str, int] = {name: i for i, name in enumerate(ACTIVATIONS)}

#: Estimated floating-point operations of one activation evaluation (for the
#: complexity measure, thesis section 4.1.1.5). Rough, conventional counts: exp costs ~10 flops.
ACTIVATION_FLOPS: dict[str, int] = {
    "linear": 0,
    "sigmoid": 12,
    "tanh": 12,
    "relu": 1,
    "sin": 10,
    "gauss": 12,
    "abs": 1,
    "step": 1,
}


class NodeKind(IntEnum):
    """The role of a node gene. Inputs and the bias node have no incoming edges."""

    INPUT = 0
    BIAS = 1
    HIDDEN = 2
    OUTPUT = 3


@dataclass(slots=True)
class NodeGene:
    """A node: its id, its kind and its activation function id (see :data:`ACTIVATIONS`)."""

    id: int
    kind: NodeKind
    activation: int


@dataclass(slots=True)
class ConnectionGene:
    """A directed edge ``in_node -> out_node``; ``innovation`` aligns it across genomes."""

    innovation: int
    in_node: int
    out_node: int
    weight: float
    enabled: bool = True


@dataclass
class Genome:
    """A feed-forward network's genes.

    :param key: a run-unique id (used to track genomes through history).
    :param nodes: node genes by node id.
    :param connections: connection genes by innovation number.
    """

    key: int
    nodes: dict[int, NodeGene] = field(default_factory=dict)
    connections: dict[int, ConnectionGene] = field(default_factory=dict)

    def copy(self, key: int | None = None) -> Genome:
        """A deep copy (genes are copied), optionally under a new key."""
        return Genome(
            key=self.key if key is None else key,
            nodes={i: NodeGene(n.id, n.kind, n.activation) for i, n in self.nodes.items()},
            connections={
                i: ConnectionGene(c.innovation, c.in_node, c.out_node, c.weight, c.enabled)
                for i, c in self.connections.items()
            },
        )

    @property
    def num_hidden(self) -> int:
        return sum(1 for n in self.nodes.values() if n.kind == NodeKind.HIDDEN)

    @property
    def num_enabled_connections(self) -> int:
        return sum(1 for c in self.connections.values() if c.enabled)

    def edge_set(self) -> set[tuple[int, int]]:
        """All ``(in, out)`` pairs present (enabled or not)."""
        return {(c.in_node, c.out_node) for c in self.connections.values()}

    def topological_order(self) -> list[int]:
        """Node ids in an order where every enabled edge goes forward (Kahn's algorithm).

        Ties are broken by node id, so the order is deterministic.
        :raises ValueError: if the enabled edges contain a cycle.
        """
        indegree = {i: 0 for i in self.nodes}
        successors: dict[int, list[int]] = {i: [] for i in self.nodes}
        for c in self.connections.values():
            if c.enabled:
                indegree[c.out_node] += 1
                successors[c.in_node].append(c.out_node)
        ready = sorted(i for i, d in indegree.items() if d == 0)
        order: list[int] = []
        import heapq

        heapq.heapify(ready)
        while ready:
            node = heapq.heappop(ready)
            order.append(node)
            for nxt in successors[node]:
                indegree[nxt] -= 1
                if indegree[nxt] == 0:
                    heapq.heappush(ready, nxt)
        if len(order) != len(self.nodes):
            raise ValueError(f"genome {self.key} has a cycle among its enabled connections")
        return order

    def depth(self) -> int:
        """Length (in edges) of the longest enabled path; 0 for a network without edges."""
        level = {i: 0 for i in self.nodes}
        incoming: dict[int, list[int]] = {i: [] for i in self.nodes}
        for c in self.connections.values():
            if c.enabled:
                incoming[c.out_node].append(c.in_node)
        for node in self.topological_order():
            if incoming[node]:
                level[node] = 1 + max(level[j] for j in incoming[node])
        return max(level.values(), default=0)

    def creates_cycle(self, in_node: int, out_node: int) -> bool:
        """Whether adding the edge ``in_node -> out_node`` would close a cycle.

        All existing connections count, enabled or not, so that re-enabling a gene
        later (crossover) can never create a cycle either.
        """
        if in_node == out_node:
            return True
        successors: dict[int, list[int]] = {}
        for c in self.connections.values():
            successors.setdefault(c.in_node, []).append(c.out_node)
        stack, seen = [out_node], {out_node}
        while stack:
            node = stack.pop()
            if node == in_node:
                return True
            for nxt in successors.get(node, ()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        return False

    # --- plain-data form (for files; no pickle) ---------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """The genome as arrays (sorted by id / innovation), used by the file format."""
        nodes = sorted(self.nodes.values(), key=lambda n: n.id)
        conns = sorted(self.connections.values(), key=lambda c: c.innovation)
        return {
            "node_id": np.array([n.id for n in nodes], dtype=np.int64),
            "node_kind": np.array([int(n.kind) for n in nodes], dtype=np.int64),
            "node_activation": np.array([n.activation for n in nodes], dtype=np.int64),
            "conn_innovation": np.array([c.innovation for c in conns], dtype=np.int64),
            "conn_in": np.array([c.in_node for c in conns], dtype=np.int64),
            "conn_out": np.array([c.out_node for c in conns], dtype=np.int64),
            "conn_weight": np.array([c.weight for c in conns], dtype=np.float64),
            "conn_enabled": np.array([c.enabled for c in conns], dtype=bool),
        }

    @classmethod
    def from_arrays(cls, key: int, arrays: dict[str, np.ndarray]) -> Genome:
        genome = cls(key=int(key))
        for i, k, a in zip(arrays["node_id"], arrays["node_kind"], arrays["node_activation"], strict=True):
            if not 0 <= int(a) < len(ACTIVATIONS):
                raise ValueError(f"genome {key}: activation id {int(a)} is not one of 0..{len(ACTIVATIONS) - 1}")
            genome.nodes[int(i)] = NodeGene(int(i), NodeKind(int(k)), int(a))
        for inn, a, b, w, e in zip(
            arrays["conn_innovation"],
            arrays["conn_in"],
            arrays["conn_out"],
            arrays["conn_weight"],
            arrays["conn_enabled"],
            strict=True,
        ):
            if int(a) not in genome.nodes or int(b) not in genome.nodes:
                raise ValueError(f"genome {key}: connection {int(inn)} refers to a missing node")
            genome.connections[int(inn)] = ConnectionGene(int(inn), int(a), int(b), float(w), bool(e))
        return genome


class InnovationRegistry:
    """Hands out innovation numbers and hidden-node ids for one run.

    The same structural change always gets the same number, in every genome and in
    every generation: the edge ``a -> b`` always has the same innovation number, and
    the k-th split of the edge with innovation ``i`` inside one genome always creates
    the same hidden node id. This is stronger than NEAT's per-generation list and keeps
    genes alignable across the whole run. The registry is run state (it lives in the
    trainer and in checkpoints), never in a config.
    """

    def __init__(self, first_hidden_id: int) -> None:
        self.next_node_id = int(first_hidden_id)
        self.next_innovation = 0
        self._edges: dict[tuple[int, int], int] = {}
        self._splits: dict[int, list[int]] = {}

    def edge_innovation(self, in_node: int, out_node: int) -> int:
        """The innovation number of the edge ``in_node -> out_node`` (new if never seen)."""
        key = (int(in_node), int(out_node))
        innovation = self._edges.get(key)
        if innovation is None:
            innovation = self.next_innovation
            self._edges[key] = innovation
            self.next_innovation += 1
        return innovation

    def reserve_node(self) -> int:
        """A fresh hidden-node id (used for the prescribed initial hidden layer)."""
        node = self.next_node_id
        self.next_node_id += 1
        return node

    def split_node(self, edge_innovation: int, existing_nodes: dict[int, Any] | set[int]) -> int:
        """The hidden-node id for splitting edge ``edge_innovation`` in a genome.

        Returns the first node id ever created for this split that the genome does not
        already hold, creating a new one when all are taken.
        """
        candidates = self._splits.setdefault(int(edge_innovation), [])
        for node in candidates:
            if node not in existing_nodes:
                return node
        node = self.reserve_node()
        candidates.append(node)
        return node

    def state_dict(self) -> dict[str, Any]:
        return {
            "next_node_id": self.next_node_id,
            "next_innovation": self.next_innovation,
            "edges": [[a, b, i] for (a, b), i in sorted(self._edges.items(), key=lambda kv: kv[1])],
            "splits": [[i, nodes] for i, nodes in sorted(self._splits.items())],
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, Any]) -> InnovationRegistry:
        registry = cls(int(state["next_node_id"]))
        registry.next_innovation = int(state["next_innovation"])
        registry._edges = {(int(a), int(b)): int(i) for a, b, i in state["edges"]}
        registry._splits = {int(i): [int(n) for n in nodes] for i, nodes in state["splits"]}
        return registry


@dataclass(frozen=True)
class GenomeLayout:
    """The fixed node-id layout shared by all genomes of a run."""

    n_inputs: int
    n_outputs: int

    @property
    def bias_id(self) -> int:
        return self.n_inputs

    @property
    def output_ids(self) -> range:
        return range(self.n_inputs + 1, self.n_inputs + 1 + self.n_outputs)

    @property
    def input_ids(self) -> range:
        return range(self.n_inputs)

    @property
    def first_hidden_id(self) -> int:
        return self.n_inputs + 1 + self.n_outputs

    def prescribed_hidden_size(self, alpha: float = 1.0) -> int:
        """Thesis eq. 2.3: ``round(alpha * sqrt(N_i * N_o))`` hidden neurons (at least 1)."""
        return max(1, int(round(alpha * np.sqrt(self.n_inputs * self.n_outputs))))


def initial_genome(
    key: int,
    layout: GenomeLayout,
    registry: InnovationRegistry,
    hidden_ids: list[int],
    rng: np.random.Generator,
    *,
    hidden_activation: int,
    output_activation: int,
    weight_init_std: float,
) -> Genome:
    """A genome of the initial population (thesis section 2.4; docs/method.md, "Initial population").

    With ``hidden_ids`` non-empty: one hidden layer, fully connected input+bias ->
    hidden -> output (the prescribed topology). With ``hidden_ids`` empty: NEAT's
    minimal start, inputs and bias wired straight to the outputs. Weights are drawn
    from ``N(0, weight_init_std^2)``.
    """
    genome = Genome(key=key)
    for i in layout.input_ids:
        genome.nodes[i] = NodeGene(i, NodeKind.INPUT, ACTIVATION_IDS["linear"])
    genome.nodes[layout.bias_id] = NodeGene(layout.bias_id, NodeKind.BIAS, ACTIVATION_IDS["linear"])
    for o in layout.output_ids:
        genome.nodes[o] = NodeGene(o, NodeKind.OUTPUT, output_activation)
    for h in hidden_ids:
        genome.nodes[h] = NodeGene(h, NodeKind.HIDDEN, hidden_activation)
    sources = [*layout.input_ids, layout.bias_id]
    if hidden_ids:
        edges = [(s, h) for h in hidden_ids for s in sources] + [(h, o) for o in layout.output_ids for h in hidden_ids]
        # The outputs also get a bias edge, so an output's offset is learnable directly.
        edges += [(layout.bias_id, o) for o in layout.output_ids]
    else:
        edges = [(s, o) for o in layout.output_ids for s in sources]
    weights = rng.normal(0.0, weight_init_std, size=len(edges))
    for (a, b), w in zip(edges, weights, strict=True):
        innovation = registry.edge_innovation(a, b)
        genome.connections[innovation] = ConnectionGene(innovation, a, b, float(w), True)
    return genome
