"""Compile genomes to padded torch tensors and evaluate them in one batched call.

A population of P genomes becomes a weight tensor ``W [P, M, M]`` (``W[p, j, i]`` is the
weight of the enabled edge ``i -> j`` of genome p) and per-node activation ids. Slots
are the same for every genome: inputs ``0..n_in-1``, bias ``n_in``, outputs next, hidden
nodes after them in id order. A feed-forward DAG of depth D is evaluated exactly by D
synchronous updates ``h <- act(W h) + clamp`` (docs/architecture.md): after k updates every node
whose longest incoming path has k edges holds its final value.

Inputs and the bias node have linear activation and no incoming edges, so ``act(W h)``
is 0 there and adding the clamped values (observation, 1) keeps them fixed without a
``where``. Activations are applied per activation id present in the population (a few
elementwise ops on ``[B, M]``), never per node in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from mentor_trainer.method.genome import ACTIVATION_FLOPS, ACTIVATION_IDS, ACTIVATIONS, Genome, GenomeLayout, NodeKind


def _sigmoid(z: torch.Tensor) -> torch.Tensor:
    # The same function as torch.sigmoid, written through tanh: torch.sigmoid's SIMD and
    # scalar kernels round differently (by a float32 ulp for some inputs in the tail of a
    # tensor), so a network's output depended on where its row fell in the batch,
    # and an episode on which other episodes ran beside it. tanh rounds alike on both paths.
    return 0.5 * torch.tanh(0.5 * z) + 0.5


#: Compiled networks have a multiple of this many slots (the spare ones stay 0). Why: with
#: rows of any other length, torch.bmm's kernel sums in an order that depends on where a
#: row lies in memory (copies of one network gave different float32 results), so a
#: network's output depended on its row in the batch, and a run on how its episodes were
#: split between worker processes. With 64-byte rows every row is summed alike
#: (tests/trainer/evaluation/test_network.py). The padding costs less than a product-and-sum that would
#: also be exact.
SLOT_ALIGNMENT = 16

_NUMPY_DTYPES = {torch.float32: np.float32, torch.float64: np.float64}

_TORCH_ACTIVATIONS = {
    ACTIVATION_IDS["sigmoid"]: _sigmoid,
    ACTIVATION_IDS["tanh"]: torch.tanh,
    ACTIVATION_IDS["relu"]: torch.relu,
    ACTIVATION_IDS["sin"]: torch.sin,
    ACTIVATION_IDS["gauss"]: lambda z: torch.exp(-z * z),
    ACTIVATION_IDS["abs"]: torch.abs,
    ACTIVATION_IDS["step"]: lambda z: (z > 0).to(z.dtype),
}


@dataclass
class BatchedNetwork:
    """Networks ready for a batched forward pass, one row per network.

    :param weights: ``[B, M, M]`` incoming weights per slot.
    :param activation_masks: ``(activation id, bool mask [B, M])`` for every
        non-linear activation present.
    :param depth: number of synchronous updates (the deepest network's depth).
    :param depths: every row's own depth ``[B]`` (``None``: all ``depth``).
    """

    weights: torch.Tensor
    activation_masks: list[tuple[int, torch.Tensor]]
    depth: int
    layout: GenomeLayout
    depths: np.ndarray | None = None

    @property
    def batch_size(self) -> int:
        return self.weights.shape[0]

    def select(self, rows: np.ndarray | torch.Tensor) -> BatchedNetwork:
        """The networks of ``rows`` (repeats allowed): one row per env that runs them.

        The selection keeps only the updates and activations its rows need: the deepest
        selected row's depth (more updates leave a network at its fixed point, bit for
        bit) and the activations some selected row uses (an unused one changes nothing).
        A batch that shrinks as episodes end, down to the few longest ones, so costs less
        per step, with the same outputs."""
        rows = np.asarray(rows)
        index = torch.as_tensor(rows, dtype=torch.long).to(self.weights.device)
        masks = [(a, m.index_select(0, index)) for a, m in self.activation_masks]
        depths = None if self.depths is None else self.depths[rows]
        return BatchedNetwork(
            weights=self.weights.index_select(0, index),
            activation_masks=[(a, m) for a, m in masks if bool(m.any())],
            depth=self.depth if depths is None or len(depths) == 0 else max(int(depths.max()), 1),
            layout=self.layout,
            depths=depths,
        )

    # inference_mode, not no_grad: nothing differentiates a population's outputs, and it
    # skips the version counters and view tracking, a large share of a small batch's call.
    @torch.inference_mode()
    def forward(self, observations: torch.Tensor | np.ndarray) -> torch.Tensor:
        """Outputs ``[B, n_outputs]`` (on the CPU) for observations ``[B, n_inputs]`` (row b -> net b)."""
        if isinstance(observations, torch.Tensor):
            observations = observations.detach().cpu().numpy()
        obs = np.asarray(observations)
        b, m = self.weights.shape[0], self.weights.shape[1]
        n_in = self.layout.n_inputs
        if obs.ndim != 2 or obs.shape != (b, n_in):
            raise ValueError(f"observations must have shape ({b}, {n_in}), got {tuple(obs.shape)}")
        # The clamped values (observations, bias 1, zeros elsewhere) are written in numpy:
        # two indexed writes into a torch tensor cost a large share of a small batch's
        # forward pass, and the tail of a generation runs small batches.
        clamp_np = np.zeros((b, m), dtype=_NUMPY_DTYPES[self.weights.dtype])
        clamp_np[:, :n_in] = obs
        clamp_np[:, n_in] = 1.0
        clamp = torch.from_numpy(clamp_np).to(self.weights.device)
        h = clamp
        weights_t = self.weights.transpose(1, 2)  # h @ W^T as a batched row-vector product
        for _ in range(self.depth):
            z = torch.bmm(h.view(b, 1, m), weights_t).view(b, m)
            activated = z
            for activation, mask in self.activation_masks:
                activated = torch.where(mask, _TORCH_ACTIVATIONS[activation](z), activated)
            h = activated + clamp
        out = self.layout.output_ids
        return h[:, out.start : out.stop].cpu()


def hidden_slots(genome: Genome, layout: GenomeLayout) -> dict[int, int]:
    """Slot of every node of ``genome`` (non-hidden nodes keep their id as slot)."""
    slots = {n.id: n.id for n in genome.nodes.values() if n.kind != NodeKind.HIDDEN}
    hidden = sorted(n.id for n in genome.nodes.values() if n.kind == NodeKind.HIDDEN)
    for rank, node_id in enumerate(hidden):
        slots[node_id] = layout.first_hidden_id + rank
    return slots


def compile_population(
    genomes: list[Genome], layout: GenomeLayout, *, max_nodes: int = 512, dtype: torch.dtype = torch.float32,
    device: str | torch.device = "cpu",
) -> BatchedNetwork:
    """Compile genomes into one :class:`BatchedNetwork` (row p = genome p), its tensors on
    ``device`` (the forward pass runs there; its outputs come back to the CPU).

    :raises ValueError: if a genome has more than ``max_nodes`` nodes (capacity is
        reported, never silently truncated) or a cycle.
    """
    if not genomes:
        raise ValueError("genomes must not be empty")
    sizes = [len(g.nodes) for g in genomes]
    n_slots = max(max(sizes), layout.first_hidden_id)
    if n_slots > max_nodes:
        worst = int(np.argmax(sizes))
        raise ValueError(
            f"genome {genomes[worst].key} has {sizes[worst]} nodes, more than max_nodes={max_nodes}; "
            "raise max_nodes or lower the node-addition probability"
        )
    n_slots = -(-n_slots // SLOT_ALIGNMENT) * SLOT_ALIGNMENT
    rows, dst, src, values = [], [], [], []
    activations = np.zeros((len(genomes), n_slots), dtype=np.int64)
    depths = np.ones(len(genomes), dtype=np.int64)
    for p, genome in enumerate(genomes):
        slots = hidden_slots(genome, layout)
        for node in genome.nodes.values():
            activations[p, slots[node.id]] = node.activation
        for c in genome.connections.values():
            if c.enabled:
                rows.append(p)
                dst.append(slots[c.out_node])
                src.append(slots[c.in_node])
                values.append(c.weight)
        depths[p] = max(genome.depth(), 1)
    weights = np.zeros((len(genomes), n_slots, n_slots), dtype=np.float64)
    np.add.at(weights, (np.array(rows, dtype=np.int64), np.array(dst, dtype=np.int64), np.array(src, dtype=np.int64)), values)
    masks = []
    for activation in np.unique(activations):
        if ACTIVATIONS[int(activation)] == "linear":
            continue
        masks.append((int(activation), torch.as_tensor(activations == activation, device=device)))
    return BatchedNetwork(
        weights=torch.as_tensor(weights, dtype=dtype, device=device), activation_masks=masks, depth=int(depths.max()),
        layout=layout, depths=depths,
    )


def forward_flops(genome: Genome) -> int:
    """Estimated floating-point operations of one forward pass (thesis section 4.1.1.5):
    a multiply and an add per enabled edge, plus the cost of each node's activation
    (hidden and output nodes)."""
    edges = sum(1 for c in genome.connections.values() if c.enabled)
    activations = sum(
        ACTIVATION_FLOPS[ACTIVATIONS[n.activation]]
        for n in genome.nodes.values()
        if n.kind in (NodeKind.HIDDEN, NodeKind.OUTPUT)
    )
    return 2 * edges + activations


def minimal_flops(layout: GenomeLayout, output_activation: int) -> int:
    """FLOPs of the minimal network: inputs and bias wired straight to the outputs."""
    return 2 * (layout.n_inputs + 1) * layout.n_outputs + layout.n_outputs * ACTIVATION_FLOPS[ACTIVATIONS[output_activation]]


def complexity(genome: Genome, layout: GenomeLayout, output_activation: int) -> float:
    """The complexity measure (thesis section 4.1.1.5): :func:`forward_flops` over :func:`minimal_flops`."""
    return forward_flops(genome) / minimal_flops(layout, output_activation)
