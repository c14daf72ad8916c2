"""The throughput benchmark's raw reference: the policies' recorded episodes, replayed,
and its account of the evaluation's time."""

import numpy as np
import pytest

from benchmarks import throughput
from mentor_trainer import MENTOR


@pytest.mark.parametrize("env_id, native, kwargs", [
    ("LunarLander-v3", False, {}),
    ("mentor/UGVNavigation-v0", True, {"preset": "tuned"}),
])
def test_replayed_actions_reproduce_the_recorded_episodes(env_id, native, kwargs):
    import mentor_envs  # noqa: F401  (registers mentor/... ids)

    model = MENTOR(env_id, population_size=6, n_workers=2, seed=0, **kwargs)
    try:
        model.learn(n_generations=1)
        shards = throughput.record_episodes(model)
    finally:
        model.close()
    assert len(shards) == 2 and sum(len(s.seeds) for s in shards) == 6 * model.config.episodes_per_genome
    for shard in shards:
        steps, seconds, returns = throughput._replay_once(env_id, model.env_kwargs, native, shard)
        assert steps == sum(len(a) for a in shard.actions) and seconds > 0
        np.testing.assert_array_equal(returns, shard.returns)


def test_the_account_adds_up_to_the_processes_time():
    run = throughput.MentorRun(steps=1000, seconds=2.0, processes=2.0,
                               split={"env": 2.5, "forward": 0.5, "bookkeeping": 0.2, "idle": 0.6, "wall": 1.9},
                               steps_per_generation=500, sub_envs=4, shards=[], env_kwargs={})
    account = run.account(raw_policy_rate=1000.0)
    assert account["env at raw speed"] == pytest.approx(2.0)  # 1000 steps at 500 steps/s a process
    assert sum(account.values()) == pytest.approx(run.processes * run.seconds)
    assert account["env at raw speed"] / (run.processes * run.seconds) == pytest.approx(run.rate / 1000.0)


def test_the_vector_raw_row_does_not_count_autoreset_steps():
    import gymnasium as gym

    import mentor_envs  # noqa: F401  (registers mentor/... ids)

    env = gym.make_vec("mentor/UGVNavigation-v0", num_envs=16, vectorization_mode="vector_entry_point")
    env.action_space.seed(0)
    env.reset(seed=0)
    ended = np.zeros(16, dtype=bool)
    try:
        for _ in range(200):  # random moves collide within a few steps
            before = ended
            stepped, ended = throughput.vector_step(env, ended)
            assert stepped == 16 - int(before.sum())
            if before.any():
                break
        assert before.any() and stepped < 16
    finally:
        env.close()
