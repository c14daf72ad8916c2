"""The batched navigation env: make_vec, agreement with single envs, autoreset modes."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mentor_envs
from mentor_envs import NavigationVectorEnv

IDS = list(mentor_envs.ENV_IDS)
DISABLED = AutoresetMode.DISABLED
END_KEYS = ("performance", "final_distance", "time_used", "collision")


def _actions(rng, space, n, robot):
    # Short, gentle moves so that episodes last a while, plus some long ones that collide.
    lo, hi = robot.translate_range
    rotate = rng.uniform(-0.6, 0.6, n)
    translate = np.where(rng.random(n) < 0.8, rng.uniform(lo, lo + 0.3 * (hi - lo), n), hi)
    return np.stack([rotate, translate], axis=1).astype(np.float32)


@pytest.mark.parametrize("env_id", IDS)
def test_make_vec_builds_the_native_vector_env(env_id):
    venv = gym.make_vec(env_id, num_envs=5, autoreset_mode=DISABLED, scenarios="unseen",
                        sensor_noise=0.01, include_pose=False)
    assert isinstance(venv.unwrapped, NavigationVectorEnv)
    assert venv.metadata["autoreset_mode"] == DISABLED
    assert venv.robot is mentor_envs.ENV_IDS[env_id] and len(venv.scenarios) == 10
    assert venv.single_observation_space.shape == (venv.robot.n_sensors + 3,)
    assert venv.observation_space.shape == (5, venv.robot.n_sensors + 3)
    assert venv.max_episode_steps == gym.spec(env_id).max_episode_steps
    obs, info = venv.reset(seed=0)
    assert obs.shape == (5, venv.robot.n_sensors + 3) and venv.observation_space.contains(obs)


@pytest.mark.parametrize("env_id, kwargs", [(i, {}) for i in IDS] + [(IDS[0], {"sensor_memory": 2})])
def test_vector_env_agrees_step_by_step_with_single_envs(env_id, kwargs):
    n = 8
    robot = mentor_envs.ENV_IDS[env_id]
    scenario = np.arange(n) * 2 + 1
    venv = gym.make_vec(env_id, num_envs=n, autoreset_mode=DISABLED, **kwargs)
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    obs, _ = venv.reset(seed=0, options={"scenario": scenario})
    single_obs = [e.reset(options={"scenario": int(s)})[0] for e, s in zip(singles, scenario)]
    np.testing.assert_array_equal(obs, np.stack(single_obs))
    done = np.zeros(n, dtype=bool)
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(60):
        actions = _actions(rng, venv.action_space, n, robot)
        obs, rewards, terminated, truncated, info = venv.step(actions)
        for i, env in enumerate(singles):
            if done[i]:
                continue
            o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and terminated[i] == te and truncated[i] == tr
            assert info["_is_success"][i] and info["is_success"][i] == inf["is_success"]
            if te or tr:
                ended += 1
                done[i] = True
                for key in END_KEYS:
                    assert info["_" + key][i] and info[key][i] == inf[key]
            else:
                assert not any(info["_" + key][i] for key in END_KEYS)
        if done.all():
            break
    assert ended >= 2  # the comparison covered episode ends


def test_disabled_mode_freezes_finished_envs_and_simulates_only_active_ones():
    venv = gym.make_vec("mentor/UGVNavigation-v0", num_envs=4, autoreset_mode=DISABLED)
    obs, _ = venv.reset(seed=0, options={"scenario": np.array([0, 1, 2, 3])})
    sim = venv.unwrapped._sim
    batch_sizes = []
    real_step = sim.step
    sim.step = lambda idx, actions: batch_sizes.append(len(actions)) or real_step(idx, actions)
    # Sub-env 0 drives 2 m moves until it hits something; the others barely move.
    crash = np.array([[0.0, 2.0]] + [[0.0, 0.1]] * 3, dtype=np.float32)
    for _ in range(40):
        obs, rewards, terminated, truncated, info = venv.step(crash)
        if terminated[0] or truncated[0]:
            break
    # Scenario 0 has an obstacle within the first 2 m move: it ends by collision, not truncation.
    assert terminated[0] and not truncated[0] and info["collision"][0] and not info["is_success"][0]
    assert -11.0 <= rewards[0] <= -9.0  # the collision's -10 and at most one longest move's progress
    frozen_obs, frozen_flags = obs[0].copy(), (terminated[0], truncated[0])
    frozen_state = (sim.x[0], sim.y[0], sim.heading[0], sim.time[0])
    batch_sizes.clear()
    for _ in range(3):
        obs, rewards, terminated, truncated, info = venv.step(np.array([[1.0, 2.0]] * 4, dtype=np.float32))
        np.testing.assert_array_equal(obs[0], frozen_obs)
        assert rewards[0] == 0.0 and (terminated[0], truncated[0]) == frozen_flags
        assert not info["_is_success"][0] and not info["_performance"][0]
        assert (sim.x[0], sim.y[0], sim.heading[0], sim.time[0]) == frozen_state
    assert batch_sizes and max(batch_sizes) <= 3  # the frozen robot was not simulated
    # Reset only sub-env 0, to scenario 5: the others keep their state.
    before = obs.copy()
    obs, info = venv.reset(options={"scenario": np.full(4, 5), "reset_mask": np.array([True, False, False, False])})
    single = gym.make("mentor/UGVNavigation-v0").reset(options={"scenario": 5})[0]
    np.testing.assert_array_equal(obs[0], single)
    np.testing.assert_array_equal(obs[1:], before[1:])
    assert info["_scenario"].tolist() == [True, False, False, False] and info["scenario"][0] == 5
    obs, rewards, terminated, truncated, _ = venv.step(np.array([[0.0, 0.1]] * 4, dtype=np.float32))
    assert not terminated[0] and not truncated[0] and rewards[0] != 0.0


def test_next_step_autoreset():
    venv = gym.make_vec("mentor/UGVNavigation-v0", num_envs=3)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    venv.reset(seed=0, options={"scenario": np.array([0, 1, 2])})
    action = np.array([[0.0, 2.0]] * 3, dtype=np.float32)
    for _ in range(40):
        _, _, terminated, truncated, _ = venv.step(action)
        if (terminated | truncated).any():
            break
    ended = terminated | truncated
    assert ended.any()
    obs, rewards, terminated, truncated, info = venv.step(action)
    assert not (terminated[ended] | truncated[ended]).any() and (rewards[ended] == 0.0).all()
    assert info["_scenario"].tolist() == ended.tolist()
    for i in np.flatnonzero(ended):
        fresh = gym.make("mentor/UGVNavigation-v0").reset(options={"scenario": int(info["scenario"][i])})[0]
        np.testing.assert_array_equal(obs[i], fresh)


def test_vector_reset_options_are_validated():
    venv = gym.make_vec("mentor/SwarmNavigation-v0", num_envs=3, autoreset_mode=DISABLED)
    with pytest.raises(ValueError, match="scenario"):
        venv.reset(options={"scenario": np.array([0, 1])})
    with pytest.raises(ValueError, match="scenario"):
        venv.reset(options={"scenario": np.array([0, 1, 20])})
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.array([1, 0, 1])})
    with pytest.raises(ValueError, match="autoreset_mode"):
        gym.make_vec("mentor/SwarmNavigation-v0", num_envs=2, autoreset_mode=AutoresetMode.SAME_STEP)
    with pytest.raises(ValueError, match="sensor_noise"):
        gym.make_vec("mentor/SwarmNavigation-v0", num_envs=2, sensor_noise=float("nan"))


def test_vector_env_seeding_and_pickle():
    def run(venv):
        venv.action_space.seed(1)
        obs, _ = venv.reset(seed=9)
        out = [obs]
        for _ in range(10):
            out.append(venv.step(venv.action_space.sample())[0])
        return np.stack(out)

    a = run(gym.make_vec("mentor/SwarmNavigation-v0", num_envs=6, sensor_noise=0.01))
    b = run(gym.make_vec("mentor/SwarmNavigation-v0", num_envs=6, sensor_noise=0.01))
    np.testing.assert_array_equal(a, b)
    venv = gym.make_vec("mentor/SwarmNavigation-v0", num_envs=6, render_mode="rgb_array")
    venv.reset(seed=2)
    frames = venv.render()
    assert len(frames) == 1 and frames[0].shape[2] == 3
    clone = pickle.loads(pickle.dumps(venv))
    action = venv.action_space.sample()
    np.testing.assert_array_equal(venv.step(action)[0], clone.step(action)[0])


@pytest.mark.parametrize("actions, match", [
    (np.array([[0.0, 0.5], [np.nan, 0.5], [0.0, 0.5]]), r"finite.*got nan at index \(1, 0\)"),
    (np.array([[0.0, 0.5], [0.0, 0.5], [0.0, np.inf]]), r"finite.*got inf at index \(2, 1\)"),
    (np.zeros((2, 2)), r"shape \(3, 2\).*got shape \(2, 2\)"),
    (np.zeros(2), r"shape \(3, 2\).*got shape \(2,\)"),
    (np.zeros(6), r"shape \(3, 2\).*got shape \(6,\)"),
])
def test_bad_vector_actions_are_value_errors_naming_the_action_space(actions, match):
    venv = gym.make_vec("mentor/SwarmNavigation-v0", num_envs=3, autoreset_mode=DISABLED)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=match) as error:
        venv.step(actions)
    assert str(venv.single_action_space) in str(error.value)
    venv.step(np.tile(np.array([0.1, 0.05], dtype=np.float32), (3, 1)))  # the env goes on


@pytest.mark.parametrize("mode", [DISABLED, AutoresetMode.NEXT_STEP])
def test_a_list_of_seeds_gives_each_sub_env_the_single_env_of_its_seed(mode):
    # Drawn scenarios and sensor noise: sub-env i draws what a single env seeded with
    # seeds[i] draws, whatever the other seeds are (and, autoresetting, what that env's
    # next reset draws).
    seeds = [7, 2, 7, 40]
    kwargs = {"sensor_noise": 0.02, "scenarios": "unseen"}
    venv = gym.make_vec("mentor/SwarmNavigation-v0", num_envs=4, autoreset_mode=mode, **kwargs)
    singles = [gym.make("mentor/SwarmNavigation-v0", **kwargs) for _ in seeds]
    obs, info = venv.reset(seed=seeds)
    for i, (env, s) in enumerate(zip(singles, seeds)):
        o, inf = env.reset(seed=s)
        np.testing.assert_array_equal(obs[i], o)
        assert info["scenario"][i] == inf["scenario"]
    action = np.array([0.4, 0.08], dtype=np.float32)  # long moves: episodes end, then start again
    ended = np.zeros(4, dtype=bool)
    restarted = 0
    for _ in range(40):
        obs, rewards, terminated, truncated, info = venv.step(np.tile(action, (4, 1)))
        for i, env in enumerate(singles):
            if ended[i]:
                if mode == DISABLED:
                    assert rewards[i] == 0.0
                    continue
                o, _ = env.reset()  # the autoreset step
                np.testing.assert_array_equal(obs[i], o)
                assert info["_scenario"][i] and info["scenario"][i] == env.unwrapped.scenario_index
                ended[i] = False
                restarted += 1
                continue
            o, r, te, tr, _ = env.step(action)
            np.testing.assert_array_equal(obs[i], o)
            assert rewards[i] == r and terminated[i] == te and truncated[i] == tr
            ended[i] = te or tr
    assert restarted >= 2 if mode == AutoresetMode.NEXT_STEP else ended.all()


def test_seeds_must_be_an_int_or_one_per_sub_env():
    venv = gym.make_vec("mentor/SwarmNavigation-v0", num_envs=3, autoreset_mode=DISABLED)
    with pytest.raises(ValueError, match="list of 3 ints"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="list of 3 ints"):
        venv.reset(seed=[1, 2, 0.5])
