"""Batched forward pass == a reference per-genome evaluation in topological order."""

import math

import numpy as np
import pytest
import torch

from mentor_trainer.evaluation.network import BatchedNetwork, compile_population, complexity, forward_flops, minimal_flops
from mentor_trainer.method.genome import ACTIVATIONS, NodeKind
from mentor_trainer.method.variation import mutate
from mentor_trainer.presets import make_config
from tests.trainer.method.test_genome_variation import LAYOUT, make_population

REFERENCE = {
    "linear": lambda z: z,
    "sigmoid": lambda z: 1 / (1 + math.exp(-z)),
    "tanh": math.tanh,
    "relu": lambda z: max(0.0, z),
    "sin": math.sin,
    "gauss": lambda z: math.exp(-z * z),
    "abs": abs,
    "step": lambda z: float(z > 0),
}


def reference_forward(genome, obs):
    values = {i: float(obs[i]) for i in LAYOUT.input_ids}
    values[LAYOUT.bias_id] = 1.0
    for node_id in genome.topological_order():
        node = genome.nodes[node_id]
        if node.kind in (NodeKind.INPUT, NodeKind.BIAS):
            continue
        z = sum(values[c.in_node] * c.weight for c in genome.connections.values() if c.enabled and c.out_node == node_id)
        values[node_id] = REFERENCE[ACTIVATIONS[node.activation]](z)
    return np.array([values[o] for o in LAYOUT.output_ids])


def evolved_population(seed=0):
    genomes, registry, rng = make_population(12, seed=seed)
    config = make_config(add_node_prob=0.6, add_edge_prob=0.8, remove_edge_prob=0.1,
                         activation_mutation_prob=0.3, activation_options=ACTIVATIONS)
    for _ in range(8):
        for g in genomes:
            mutate(rng, g, registry, config)
    return genomes


def test_batched_forward_matches_reference_evaluation():
    genomes = evolved_population()
    assert len({g.depth() for g in genomes}) > 1  # networks of different depths in one batch
    net = compile_population(genomes, LAYOUT, dtype=torch.float64)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(len(genomes), LAYOUT.n_inputs))
    out = net.forward(obs).numpy()
    expected = np.stack([reference_forward(g, o) for g, o in zip(genomes, obs)])
    np.testing.assert_allclose(out, expected, atol=1e-12)


def test_select_repeats_rows_for_several_episodes():
    genomes = evolved_population(1)
    net = compile_population(genomes, LAYOUT, dtype=torch.float64)
    rows = np.array([3, 3, 0, 7])
    obs = np.random.default_rng(1).normal(size=(4, LAYOUT.n_inputs))
    out = net.select(rows).forward(obs).numpy()
    for k, r in enumerate(rows):
        np.testing.assert_allclose(out[k], reference_forward(genomes[r], obs[k]), atol=1e-12)


def test_a_selection_keeps_its_rows_outputs_bit_for_bit_with_fewer_updates_and_activations():
    genomes = evolved_population(2)
    net = compile_population(genomes, LAYOUT)
    depths = [max(g.depth(), 1) for g in genomes]
    shallow = [i for i, d in enumerate(depths) if d < max(depths)]
    assert shallow  # some rows need fewer updates than the deepest one
    obs = np.random.default_rng(2).normal(size=(len(shallow), LAYOUT.n_inputs)).astype(np.float32)
    chosen = net.select(np.array(shallow))
    assert chosen.depth == max(depths[i] for i in shallow) < net.depth
    used = {a for a, m in chosen.activation_masks}
    assert all(bool(m[np.array(shallow)].any()) == (a in used) for a, m in net.activation_masks)
    # The whole population's updates and activations, on the same rows, as before selecting.
    full = BatchedNetwork(chosen.weights, [(a, m[np.array(shallow)]) for a, m in net.activation_masks], net.depth,
                          LAYOUT)
    assert torch.equal(chosen.forward(obs), full.forward(obs))


def test_capacity_overflow_is_reported():
    genomes = evolved_population()
    with pytest.raises(ValueError, match="max_nodes"):
        compile_population(genomes, LAYOUT, max_nodes=LAYOUT.first_hidden_id + 2)


def test_bad_observation_shape():
    genomes, _, _ = make_population(2)
    net = compile_population(genomes, LAYOUT)
    with pytest.raises(ValueError, match="observations"):
        net.forward(np.zeros((2, 3)))


def test_complexity_ratio():
    genomes, _, _ = make_population(1, hidden=False)
    linear = 0
    assert forward_flops(genomes[0]) == minimal_flops(LAYOUT, linear)
    assert complexity(genomes[0], LAYOUT, linear) == 1.0
    prescribed, _, _ = make_population(1)
    # 82 edges (9*6 + 6*4 + 4 bias->output) * 2 flops + 6 tanh * 12 flops, over 36 edges * 2 flops
    assert complexity(prescribed[0], LAYOUT, linear) == pytest.approx((82 * 2 + 6 * 12) / 72)


def test_a_network_gives_the_same_float32_output_at_every_row_of_a_batch():
    # Why it matters: a run must not depend on how its episodes are split between worker
    # processes (test_training.py::test_navigation_episodes_split_over_worker_processes_give_the_same_run
    # runs the same training on 1 and 2 workers).
    genomes = evolved_population(2)
    net = compile_population(genomes, LAYOUT)  # float32, as in training
    assert max(len(g.nodes) for g in genomes) > 20  # beyond the slots where bmm was exact anyway
    assert any(ACTIVATIONS[n.activation] == "sigmoid" for g in genomes for n in g.nodes.values())
    obs = np.random.default_rng(2).normal(size=(len(genomes), LAYOUT.n_inputs)).astype(np.float32)
    together = net.forward(obs).numpy()
    for p in range(len(genomes)):
        alone = net.select([p]).forward(obs[p : p + 1]).numpy()[0]
        copies = net.select(np.full(37, p)).forward(np.repeat(obs[p : p + 1], 37, axis=0)).numpy()
        np.testing.assert_array_equal(together[p], alone)
        np.testing.assert_array_equal(copies, np.broadcast_to(alone, copies.shape))


def test_activations_round_alike_whatever_the_tensor_length():
    # torch.sigmoid's SIMD and scalar paths differ by an ulp on some inputs: the compiled
    # networks use a sigmoid through tanh, which does not.
    from mentor_trainer.evaluation.network import _TORCH_ACTIVATIONS

    x = torch.randn(2000, generator=torch.Generator().manual_seed(0)) * 4
    for activation, function in _TORCH_ACTIVATIONS.items():
        whole = function(x)
        for width in (1, 3, 7, 13):
            parts = torch.cat([function(x[i : i + width]) for i in range(0, len(x), width)])
            assert torch.equal(parts, whole), ACTIVATIONS[activation]
    reference = torch.sigmoid(x.double())
    sigmoid = _TORCH_ACTIVATIONS[ACTIVATIONS.index("sigmoid")]
    assert torch.allclose(sigmoid(x).double(), reference, atol=1e-6)


def test_forward_takes_numpy_or_torch_observations_alike():
    genomes = evolved_population(3)
    net = compile_population(genomes, LAYOUT)
    obs = np.random.default_rng(3).normal(size=(len(genomes), LAYOUT.n_inputs))
    from_numpy = net.forward(obs).numpy()
    from_torch = net.forward(torch.as_tensor(obs)).numpy()
    from_float32 = net.forward(obs.astype(np.float32)).numpy()
    np.testing.assert_array_equal(from_numpy, from_torch)
    np.testing.assert_array_equal(from_numpy, from_float32)  # cast to the weights' dtype first
    assert from_numpy.dtype == np.float32
