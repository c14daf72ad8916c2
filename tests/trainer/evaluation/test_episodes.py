"""The single-env loop: its lockstep groups change no episode."""

import gymnasium as gym
import numpy as np
import pytest

from mentor_trainer import MENTOR
from mentor_trainer.evaluation.episodes import EnvShard
from mentor_trainer.evaluation.network import compile_population


@pytest.fixture(scope="module")
def lander_population():
    # Evolved for two generations, so that the episodes end at different steps.
    model = MENTOR("LunarLander-v3", seed=3, population_size=8, episodes_per_genome=1, top_extra_episodes=1,
                   n_workers=0)
    model.learn(n_generations=2)
    network = compile_population(list(model.population), model.layout)
    model.close()
    return network


def _run(network, lockstep):
    shard = EnvShard(lambda: gym.make("LunarLander-v3"), lockstep=lockstep)
    genome_index = np.repeat(np.arange(network.batch_size), 3)
    seeds = np.arange(100, 100 + len(genome_index))
    try:
        return shard.run(network, genome_index, seeds, None, info_keys=(), record_transitions=True)
    finally:
        shard.close()


@pytest.mark.parametrize("lockstep", [1, 5, 1000])
def test_lockstep_groups_give_the_same_episodes_as_one_batch(lander_population, lockstep):
    whole = _run(lander_population, len(lander_population.weights) * 3)
    grouped = _run(lander_population, lockstep)
    assert len(set(whole.lengths.tolist())) > 1  # episodes of different lengths
    np.testing.assert_array_equal(grouped.returns, whole.returns)
    np.testing.assert_array_equal(grouped.lengths, whole.lengths)
    for a, b in zip(grouped.transitions, whole.transitions, strict=True):
        np.testing.assert_array_equal(a, b)
    assert [len(t) for t in grouped.transitions] == grouped.lengths.tolist()


@pytest.mark.parametrize("lockstep", [0, -3, 2.5, True])
def test_a_lockstep_that_is_not_a_positive_integer_is_refused(lockstep):
    with pytest.raises(ValueError, match="lockstep must be a positive integer"):
        EnvShard(lambda: gym.make("CartPole-v1"), lockstep=lockstep)
