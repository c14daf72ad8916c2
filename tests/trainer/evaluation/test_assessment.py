"""The assessment's replay: on the native vector env where there is one, the same episodes as
single envs; the one check of which envs have one; bad env keywords are errors, not fallbacks."""

from __future__ import annotations

import multiprocessing as mp

import gymnasium as gym
import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the envs)
from mentor_envs.catalog import has_native_vector_env, report_info_keys
from mentor_trainer import assessment
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds
from mentor_trainer.evaluation.episodes import VectorEnvRunner
from mentor_trainer.evaluation.process_pool import ShardedRunner
from mentor_trainer.evaluation.runners import make_runner

SWARM, UGV, SOLAR = "mentor/SwarmNavigation-v0", "mentor/UGVNavigation-v0", "mentor/SolarExploration-v0"


class Reactive:
    """A deterministic policy whose actions follow the observations, so that episodes differ."""

    def __init__(self, space: gym.spaces.Box) -> None:
        self.low, self.high = space.low.astype(np.float64), space.high.astype(np.float64)

    def predict(self, obs, deterministic=True):
        obs = np.asarray(obs, dtype=np.float64)
        phase = np.cumsum(obs, axis=1)[:, -len(self.low):] * 3.0
        actions = self.low + (self.high - self.low) * 0.5 * (1.0 + np.sin(phase))
        return actions.astype(np.float32), None


def _vector_and_single(monkeypatch, env_id, seeds, **kwargs):
    """``evaluate_seeded`` through the native vector env, then through single envs."""
    made = []
    real = assessment.make_native_vector_env
    monkeypatch.setattr(assessment, "make_native_vector_env", lambda *a, **k: made.append(a) or real(*a, **k))
    policy = Reactive(gym.make(env_id, **kwargs.get("env_kwargs", {})).action_space)
    vector = evaluate_seeded(policy, env_id, seeds, **kwargs)
    assert len(made) == 1
    monkeypatch.setattr(assessment, "has_native_vector_env", lambda env: False)
    single = evaluate_seeded(policy, env_id, seeds, **kwargs)
    assert len(made) == 1  # the single envs' replay
    return vector, single


def _assert_same(vector, single):
    np.testing.assert_array_equal(vector.seeds, single.seeds)
    np.testing.assert_array_equal(vector.returns, single.returns)
    np.testing.assert_array_equal(vector.lengths, single.lengths)
    assert vector.info.keys() == single.info.keys()
    for key in vector.info:
        np.testing.assert_array_equal(vector.info[key], single.info[key], err_msg=key)


def test_which_envs_run_as_a_native_vector_env_without_autoreset():
    for env_id in (SWARM, UGV, SOLAR):
        assert has_native_vector_env(env_id) and has_native_vector_env(gym.spec(env_id))
    assert gym.spec("CartPole-v1").vector_entry_point is not None
    assert not has_native_vector_env("CartPole-v1")  # a vector env, but it always autoresets
    assert not has_native_vector_env("Pendulum-v1")  # no vector entry point
    assert not has_native_vector_env("mentor/NoSuchEnv-v0") and not has_native_vector_env(None)


@pytest.mark.parametrize("kwargs", [
    {"env_kwargs": {"sensor_noise": 0.05}},  # scenarios and noise drawn from each episode's seed
    {"env_kwargs": {"scenarios": "unseen"}, "scenarios": [3, 0, 9, 3, 5, 1, 8, 2]},
])
def test_navigation_replay_on_the_vector_env_equals_single_envs(monkeypatch, kwargs):
    seeds = np.array([11, 4, 2_000_000_005, 11, 7, 0, 90, 3])  # not consecutive, one repeated
    info_keys = report_info_keys(UGV) + ("final_distance", "time_used")
    vector, single = _vector_and_single(monkeypatch, UGV, seeds, info_keys=info_keys, **kwargs)
    _assert_same(vector, single)
    assert len(set(vector.lengths.tolist())) > 2 and np.isfinite(vector.info["performance"]).all()


@pytest.mark.parametrize("scenarios", [None, [1, 0, 2, 1]])
def test_solar_replay_on_the_vector_env_equals_single_envs(monkeypatch, scenarios):
    env_kwargs = {"episode_hours": 2.0, "battery": {"initial_charge_wh": 3.0}}  # some batteries run out
    info_keys = report_info_keys(SOLAR) + ("charge_wh", "distance_m", "battery_empty")
    vector, single = _vector_and_single(monkeypatch, SOLAR, fresh_seeds(4)[::-1], env_kwargs=env_kwargs,
                                        scenarios=scenarios, info_keys=info_keys)
    _assert_same(vector, single)
    assert np.isfinite(vector.info["task_completion"]).all()


def test_cartpole_replays_on_single_envs(monkeypatch):
    monkeypatch.setattr(assessment, "make_native_vector_env", lambda *a, **k: pytest.fail("CartPole has no DISABLED"))

    class Lean:
        def predict(self, obs, deterministic=True):
            return (np.asarray(obs)[:, 2] > 0).astype(np.int64), None

    result = evaluate_seeded(Lean(), "CartPole-v1", fresh_seeds(3))
    assert (result.lengths > 10).all() and (result.returns == result.lengths).all()
    again = evaluate_seeded(Lean(), "CartPole-v1", fresh_seeds(3))
    np.testing.assert_array_equal(result.returns, again.returns)


def test_env_keywords_of_gymnasium_make_replay_on_single_envs(monkeypatch):
    monkeypatch.setattr(assessment, "make_native_vector_env", lambda *a, **k: pytest.fail("single envs expected"))
    policy = Reactive(gym.make(SWARM).action_space)
    result = evaluate_seeded(policy, SWARM, fresh_seeds(2), env_kwargs={"max_episode_steps": 3})
    assert (result.lengths <= 3).all()


BAD = {"no_such_keyword": 1}


def test_a_bad_env_keyword_is_an_error_of_the_in_process_runner():
    # The vector env's own error: no fallback to single envs.
    with pytest.raises(TypeError, match="NavigationVectorEnv.*no_such_keyword"):
        make_runner(SWARM, BAD, n_workers=1)
    with pytest.raises(TypeError, match="SolarExplorationVectorEnv.*no_such_keyword"):
        make_runner(SOLAR, BAD, n_workers=0)
    with pytest.raises(TypeError, match="time_limit|float"):  # a TypeError of a bad value, not of the API
        make_runner(SWARM, {"time_limit": None}, n_workers=1)
    runner = make_runner(SWARM, {"include_pose": False}, n_workers=1)
    assert isinstance(runner, VectorEnvRunner)
    runner.close()


def test_a_bad_env_keyword_is_an_error_before_the_process_pool_starts():
    before = len(mp.active_children())
    with pytest.raises(TypeError, match="NavigationVectorEnv.*no_such_keyword"):
        make_runner(SWARM, BAD, n_workers=2)
    assert len(mp.active_children()) == before
    runner = make_runner("CartPole-v1", {}, n_workers=2)  # single envs in the workers
    assert isinstance(runner, ShardedRunner) and runner.n_workers == 2
    runner.close()


def test_a_bad_env_keyword_is_an_error_of_the_assessment():
    policy = Reactive(gym.make(SWARM).action_space)
    with pytest.raises(TypeError, match="NavigationVectorEnv.*no_such_keyword"):
        evaluate_seeded(policy, SWARM, fresh_seeds(2), env_kwargs=BAD)
    with pytest.raises(TypeError, match="no_such_keyword"):
        assessment.assess(policy, SWARM, BAD, 0, ["unseen"])
