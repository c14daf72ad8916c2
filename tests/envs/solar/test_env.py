"""The solar exploration env: checkers, vector agreement, battery, books, errors, rendering."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import mentor_envs  # noqa: F401  (registers the env)
from mentor_envs.solar.env import SolarExplorationEnv, SolarExplorationV0Env
from mentor_envs.solar.rendering import BACKGROUND, FRAME_SHAPE
from mentor_envs.solar.task import INFO_KEYS, OBSERVATION_TERMS
from mentor_envs.solar.vector_env import SolarExplorationVectorEnv

ENV_ID = "mentor/SolarExploration-v0"
#: Both versions, for the tests of what they share (the API, seeding, the vector env's agreement).
VERSIONS = pytest.mark.parametrize("env_id", ["mentor/SolarExploration-v1", "mentor/SolarExploration-v0",
                                              "mentor/SolarExplorationMO-v1"])
DISABLED = AutoresetMode.DISABLED
CHARGE, FOLD = 1.0, -1.0


def _random_actions(rng, n):
    rotate = rng.uniform(-0.3, 0.3, n)
    translate = np.where(rng.random(n) < 0.2, -1.0, rng.uniform(-1.0, 1.0, n))
    panel = rng.uniform(-1.0, 1.0, n)
    return np.stack([rotate, translate, panel], axis=1).astype(np.float32)


def _move(rotate_rad: float, metres: float) -> np.ndarray:
    return np.array([rotate_rad / math.pi, metres / 25.0 - 1.0, FOLD], dtype=np.float32)


def _hand_policy(obs):
    """Charge standing still while the charge is low and the sun is up, rest at night
    unless nearly full; otherwise drive towards the nearest unfinished task region (and
    across it)."""
    soc, clear_now = obs[0], obs[6]
    if (soc < 0.6 and clear_now > 0.05) or (clear_now <= 0.05 and soc < 0.9):
        return np.array([0.0, -1.0, CHARGE], dtype=np.float32)
    cos_b, sin_b, gap = obs[20], obs[21], obs[22]
    bearing = math.atan2(sin_b, cos_b)
    distance = gap * math.hypot(300.0, 300.0)
    return _move(bearing, min(max(distance + 10.0, 5.0), 30.0))


@pytest.mark.parametrize("env_id", ["mentor/SolarExploration-v1", "mentor/SolarExploration-v0"])
def test_gymnasium_and_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pvlib warns about a pandas deprecation; Gymnasium that v0 is old
        env = gym.make(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)


def test_registration_spaces_and_documented_layout():
    env = gym.make(ENV_ID)
    assert isinstance(env.unwrapped, SolarExplorationEnv)
    assert env.observation_space.shape == (sum(n for _, n in OBSERVATION_TERMS),) == (42,)
    assert env.action_space.shape == (3,) and env.unwrapped.episode_steps == 720
    venv = gym.make_vec(ENV_ID, num_envs=3)
    assert isinstance(venv.unwrapped, SolarExplorationVectorEnv)
    assert venv.observation_space.shape == (3, 42) and venv.action_space.shape == (3, 3)
    obs, info = venv.reset(seed=1)
    assert venv.observation_space.contains(obs) and set(INFO_KEYS) <= set(info)


@VERSIONS
def test_observations_stay_inside_the_space_and_info_is_complete(env_id):
    env = gym.make(env_id, episode_hours=6.0)
    obs, info = env.reset(seed=3)
    assert set(INFO_KEYS) <= set(info)
    rng = np.random.default_rng(3)
    for _ in range(env.unwrapped.episode_steps):
        obs, reward, terminated, truncated, info = env.step(_random_actions(rng, 1)[0])
        assert env.observation_space.contains(obs) and np.all(np.isfinite(reward))
        assert set(INFO_KEYS) <= set(info) and info["constraint_violation"] >= 0.0
        if terminated or truncated:
            break
    assert truncated and not terminated and env.unwrapped._sim.steps[0] == 180


@VERSIONS
def test_seeded_reset_repeats_and_other_seeds_differ(env_id):
    def run(seed):
        env = gym.make(env_id, episode_hours=2.0)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        out = [obs]
        for _ in range(20):
            out.append(env.step(_random_actions(rng, 1)[0])[0])
        return np.stack(out)

    np.testing.assert_array_equal(run(5), run(5))
    assert not np.array_equal(run(5), run(6))


def _compare_vector_with_singles(kwargs, scenario, steps=120, env_id=ENV_ID):
    n = len(scenario)
    venv = gym.make_vec(env_id, num_envs=n, autoreset_mode=DISABLED, **kwargs)
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    obs, info = venv.reset(seed=10, options={"scenario": scenario})
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=10 + i, options={"scenario": int(scenario[i])})
        np.testing.assert_array_equal(obs[i], o)
        assert all(info[k][i] == inf[k] for k in INFO_KEYS)
    rng = np.random.default_rng(1)
    done = np.zeros(n, dtype=bool)
    for _ in range(steps):
        actions = _random_actions(rng, n)
        obs, rewards, terminated, truncated, info = venv.step(actions)
        for i, env in enumerate(singles):
            if done[i]:
                assert not info["_charge_wh"][i] and np.all(rewards[i] == 0.0)
                continue
            o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_array_equal(obs[i], o)
            assert np.all(rewards[i] == r) and terminated[i] == te and truncated[i] == tr
            assert all(info[k][i] == inf[k] for k in INFO_KEYS)
            done[i] = te or tr
        if done.all():
            break
    return done


@VERSIONS
@pytest.mark.parametrize("kwargs", [{"episode_hours": 3.0}, {"battery": {"initial_charge_wh": 1.5}}])
def test_vector_env_agrees_step_by_step_with_single_envs(kwargs, env_id):
    done = _compare_vector_with_singles(kwargs, np.array([0, 3, 6, 9, 11]), env_id=env_id)
    assert done.sum() >= 3  # the comparison covered episode ends (truncation, empty battery)


def test_vector_env_agrees_with_single_envs_across_sunset():
    from mentor_envs.solar.campus import CampusScenario, CampusSuite

    base = _one_building_suite()[0]
    days = [CampusScenario(base.campus, base.date, hour, base.start, base.weather) for hour in (12.0, 19.5)]
    suite = CampusSuite("dusk", days)
    done = _compare_vector_with_singles({"scenarios": suite, "episode_hours": 2.0}, np.array([0, 1, 1, 0]), 60)
    assert done.all()
    sim = SolarExplorationEnv(scenarios=suite)._sim
    assert sim.sun.sample(1, 21.5 * 3600.0)[0] < 0.0 < sim.sun.sample(0, 14.0 * 3600.0)[0]  # dark and day


def test_next_step_autoreset_starts_a_fresh_episode():
    venv = gym.make_vec(ENV_ID, num_envs=2, episode_hours=0.5)
    venv.reset(seed=0)
    action = np.stack([_move(0.0, 10.0)] * 2)
    for _ in range(15):
        _, _, terminated, truncated, _ = venv.step(action)
    assert truncated.all() and not terminated.any()
    obs, rewards, terminated, truncated, info = venv.step(action)
    assert info["_scenario"].all() and (rewards == 0.0).all() and not (terminated | truncated).any()
    assert (info["charge_wh"] == 60.0).all() and venv.observation_space.contains(obs)


def test_with_the_panels_always_closed_the_battery_empties_and_the_episode_ends():
    env = gym.make(ENV_ID)
    env.reset(seed=0, options={"scenario": 2})
    steps, terminated, truncated = 0, False, False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(np.array([0.0, -1.0, FOLD], dtype=np.float32))
        steps += 1
    assert terminated and not truncated and steps < env.unwrapped.episode_steps
    assert info["battery_empty"] and info["charge_wh"] == 0.0 and info["energy_harvested_wh"] == 0.0
    # Empty before the day's end: the rest of the day counts as a full deficit.
    assert info["constraint_violation"] > 0.2 * (24.0 - steps * 120.0 / 3600.0)
    assert info["violation_time_s"] > 0.0 and info["violation_depth_wh"] == 20.0 and not info["is_success"]


def test_a_charge_when_low_policy_survives_a_spring_day_and_the_books_balance():
    env = gym.make(ENV_ID)
    suite = env.unwrapped.scenarios
    spring = min(range(len(suite)), key=lambda i: suite[i].date)  # the train suite's April day
    assert suite[spring].date.startswith("2026-04")
    obs, info = env.reset(seed=0, options={"scenario": spring})
    lowest, progress = info["charge_wh"], []
    while True:
        obs, reward, terminated, truncated, info = env.step(_hand_policy(obs))
        lowest = min(lowest, info["charge_wh"])
        books = (info["energy_consumed_wh"] + info["energy_loss_wh"] + info["energy_spilled_wh"]
                 + info["charge_wh"] - info["energy_initial_wh"])
        assert abs(info["energy_harvested_wh"] - books) <= 1e-9 * (1.0 + info["energy_harvested_wh"])
        progress.append(info["task_completion"])
        if terminated or truncated:
            break
    assert truncated and not terminated and lowest > 0.0 and info["min_charge_wh"] == lowest
    assert info["energy_harvested_wh"] > 20.0 and info["task_completion"] > 0.0
    assert np.all(np.diff(progress) >= 0.0) and info["uncertainty_reduction"] > 0.0


def test_reward_adds_up_to_the_objectives():
    env = gym.make(ENV_ID, episode_hours=4.0, k_task=2.0, k_map=0.5)
    obs, info = env.reset(seed=2, options={"scenario": 0})
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(_hand_policy(obs))
        total += reward
        if terminated or truncated:
            break
    expected = 2.0 * info["task_completion"] + 0.5 * info["uncertainty_reduction"]
    assert total == pytest.approx(expected, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    ({"scenarios": "nowhere"}, "scenarios must be one of"), ({"scenarios": 3}, "scenarios"),
    ({"decision_s": -1.0}, "decision_s"), ({"episode_hours": 0.0}, "episode_hours"),
    ({"k_task": -1.0}, "k_task"), ({"success_completion": 1.5}, "success_completion"),
    ({"task_done": 0.0}, "task_done"), ({"battery": {"capacity_wh": -5.0}}, "capacity_wh"),
    ({"battery": {"threshold_wh": 150.0}}, "threshold_wh"), ({"battery": {"volts": 12}}, "battery"),
    ({"belief": {"prior_std": 0.0}}, "prior_std"), ({"belief": {"colour": 1}}, "belief"),
    ({"render_mode": "ascii"}, "render_mode"),
])
def test_bad_parameters_raise_value_errors_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SolarExplorationEnv(**kwargs)
    if "render_mode" not in kwargs:
        with pytest.raises(ValueError, match=name):
            SolarExplorationVectorEnv(num_envs=2, **kwargs)


def test_bad_reset_options_raise_value_errors():
    with pytest.raises(ValueError, match="scenario"):
        gym.make(ENV_ID).reset(options={"scenario": 99})
    venv = SolarExplorationVectorEnv(num_envs=2)
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.array([1, 0])})
    with pytest.raises(ValueError, match="num_envs"):
        SolarExplorationVectorEnv(num_envs=0)


@pytest.mark.parametrize("hour", [0, 300])
def test_rgb_array_frames_have_the_documented_shape_and_content(hour):
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0, options={"scenario": 0})
    for _ in range(hour):
        env.step(_move(0.5, 20.0))
    frame = env.render()
    assert frame.shape == FRAME_SHAPE and frame.dtype == np.uint8
    assert np.mean(np.any(frame != np.array(BACKGROUND, dtype=np.uint8), axis=2)) > 0.5
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 20


def test_human_mode_and_vector_frames():
    env = gym.make(ENV_ID, render_mode="human")
    env.reset(seed=0)
    env.step(_move(0.0, 5.0))
    assert env.render() is None
    env.close()
    venv = gym.make_vec(ENV_ID, num_envs=3, render_mode="rgb_array", render_envs=(0, 2))
    venv.reset(seed=0)
    venv.step(np.zeros((3, 3), dtype=np.float32))
    frames = venv.render()
    assert len(frames) == 2 and all(f.shape == FRAME_SHAPE for f in frames)


def _one_building_suite(size=(100.0, 100.0)):
    from mentor_envs.solar.campus import Campus, CampusScenario, CampusSuite

    campus = Campus(size=size, buildings=((40.0, 40.0, 60.0, 60.0, 10.0),), tasks=((20.0, 80.0, 6.0),))
    scenario = CampusScenario(campus, "2026-05-01", 9.0, (30.0, 50.0, 0.0), {"seed": 1, "cover": 0.2})
    return CampusSuite("hand", [scenario])


def test_a_drive_stops_short_of_a_building_and_the_robot_can_turn_away():
    env = SolarExplorationV0Env(scenarios=_one_building_suite())  # absolute steering
    env.reset(seed=0, options={"scenario": 0})
    _, _, _, _, info = env.step(_move(0.0, 30.0))          # east, into the building's west wall
    x, y, heading = env.pose
    assert info["collisions"] == 1 and x == pytest.approx(40.0 - 0.2 - 0.05) and y == 50.0
    _, _, _, _, info = env.step(_move(0.5 * math.pi, 20.0))  # north, along the wall
    x2, y2, heading2 = env.pose
    assert info["collisions"] == 1 and heading2 == pytest.approx(0.5 * math.pi)
    assert x2 == pytest.approx(x) and y2 == pytest.approx(70.0)
    assert info["distance_m"] == pytest.approx(9.75 + 20.0)


def test_suites_of_mixed_campus_sizes_are_refused_and_envs_pickle():
    import pickle

    from mentor_envs.solar.campus import CampusSuite

    mixed = CampusSuite("mixed", list(_one_building_suite()) + list(_one_building_suite((120.0, 100.0))))
    with pytest.raises(ValueError, match="one size"):
        SolarExplorationEnv(scenarios=mixed)
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(_move(0.0, 5.0))
    env.render()
    clone = pickle.loads(pickle.dumps(env.unwrapped))
    action = _move(0.3, 10.0)
    np.testing.assert_array_equal(clone.step(action)[0], env.unwrapped.step(action)[0])


@pytest.mark.parametrize("action, match", [
    ([0.0, float("nan"), 1.0], "finite.*got nan at index 1"),
    ([0.0, 0.0, float("inf")], "finite.*got inf at index 2"),
    ([0.0, 0.0], r"shape \(3,\).*got shape \(2,\)"),
    ([[0.0, 0.0, 1.0]], r"shape \(3,\).*got shape \(1, 3\)"),
])
def test_a_bad_action_is_a_value_error_naming_the_action_space(action, match):
    env = gym.make(ENV_ID, episode_hours=2.0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match) as error:
        env.step(np.array(action))
    assert "Box(-1.0, 1.0, (3,), float32)" in str(error.value)
    env.step(np.array([0.0, -1.0, 1.0], dtype=np.float32))  # the env goes on


@pytest.mark.parametrize("actions, match", [
    (np.array([[0.0, 0.0, 1.0], [0.0, np.nan, 1.0]]), r"finite.*got nan at index \(1, 1\)"),
    (np.array([[-np.inf, 0.0, 1.0], [0.0, 0.0, 1.0]]), r"finite.*got -inf at index \(0, 0\)"),
    (np.zeros((3, 3)), r"shape \(2, 3\).*got shape \(3, 3\)"),
    (np.zeros(3), r"shape \(2, 3\).*got shape \(3,\)"),
])
def test_bad_vector_actions_are_value_errors_naming_the_action_space(actions, match):
    venv = gym.make_vec(ENV_ID, num_envs=2, autoreset_mode=DISABLED, episode_hours=2.0)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=match) as error:
        venv.step(actions)
    assert "Box(-1.0, 1.0, (3,), float32)" in str(error.value)


def test_finite_actions_outside_the_space_are_still_clipped():
    env, clipped = gym.make(ENV_ID, episode_hours=2.0), gym.make(ENV_ID, episode_hours=2.0)
    env.reset(seed=1)
    clipped.reset(seed=1)
    np.testing.assert_array_equal(env.step(np.array([0.9, 5.0, -3.0]))[0], clipped.step(np.array([0.9, 1.0, -1.0]))[0])
