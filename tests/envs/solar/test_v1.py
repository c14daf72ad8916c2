"""What ``mentor/SolarExploration-v1`` adds to the energy task: the coverage target (its
rays stop at buildings, its fallback finds the way round them), steering relative to it,
the cost in Safety-Gymnasium's convention, the MO-Gymnasium variant, and the versions
side by side."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the envs)
from mentor_envs.solar.campus import Campus, CampusScenario, CampusSuite
from mentor_envs.solar.env import REWARD_COMPONENTS, SolarExplorationEnv, SolarExplorationV0Env
from mentor_envs.solar.task import STEER_RANGE, SolarParams, observation_terms, term_slices

V1 = "mentor/SolarExploration-v1"
MO = "mentor/SolarExplorationMO-v1"
V0 = "mentor/SolarExploration-v0"
TERMS = term_slices(observation_terms())


def _suite(buildings=(), tasks=((150.0, 100.0, 10.0),), start=(100.0, 100.0, 0.0)) -> CampusSuite:
    campus = Campus(size=(300.0, 300.0), buildings=buildings, tasks=tasks)
    return CampusSuite("hand", [CampusScenario(campus, "2026-06-21", 9.0, start, {"seed": 1, "cover": 0.1})])


def _target(obs):
    cos_t, sin_t, reach, gain = obs[TERMS["target"]]
    return math.atan2(sin_t, cos_t), reach, gain


def test_the_documented_layout_and_the_optional_terms():
    env = SolarExplorationEnv()
    assert env.observation_space.shape == (25,)
    assert [name for name, _ in observation_terms()] == ["soc", "margin", "panel", "time_of_day", "irradiance",
                                                         "clear_sky", "sensors", "target", "task", "progress"]
    with_belief = SolarExplorationEnv(belief_terms=True, pose_terms=True)
    assert with_belief.observation_space.shape == (25 + 4 + 18,)
    obs, _ = env.reset(seed=0)
    obs_b, _ = with_belief.reset(seed=0)
    # The shared terms are the same numbers whichever optional terms are observed.
    full = term_slices(observation_terms(with_belief.params))
    for name in ("soc", "margin", "clear_sky", "sensors", "target", "task", "progress"):
        np.testing.assert_array_equal(obs[TERMS[name]], obs_b[full[name]])
    assert SolarExplorationV0Env().observation_space.shape == (42,)


def test_the_target_points_along_uncovered_cells_and_a_zero_action_drives_there():
    env = SolarExplorationEnv(scenarios=_suite())
    obs, _ = env.reset(seed=0, options={"scenario": 0})
    bearing, reach, gain = _target(obs)
    # The disc's near edge is 40 m straight ahead: the rays of the fan near straight ahead cross it.
    assert abs(bearing) < math.radians(31.0) and gain > 0.0
    assert reach == pytest.approx(math.exp(-40.0 / 20.0), abs=0.05)
    obs, _, _, _, info = env.step(np.array([0.0, 1.0, -1.0], dtype=np.float32))
    x, y, heading = env.pose
    assert heading == pytest.approx(bearing) and info["task_completion"] > 0.0
    assert math.hypot(x - 100.0, y - 100.0) == pytest.approx(50.0)


def test_a_building_stops_the_rays_and_the_fallback_leads_round_it():
    # A wall between the robot and the region: no ray reaches the region's cells, the
    # nearest region is straight ahead behind it, and the way round leaves at an angle.
    wall = ((115.0, 60.0, 125.0, 140.0, 10.0),)
    env = SolarExplorationEnv(scenarios=_suite(buildings=wall))
    obs, _ = env.reset(seed=0, options={"scenario": 0})
    bearing, _, gain = _target(obs)
    assert gain == 0.0
    assert math.radians(20.0) < abs(bearing) < math.radians(120.0)
    completion = 0.0
    for _ in range(12):
        obs, _, _, _, info = env.step(np.array([0.0, 1.0, -1.0], dtype=np.float32))
        completion = info["task_completion"]
    assert completion > 0.5, "following the target with zero actions did not reach the region round the wall"


def test_steering_offsets_the_target_bearing_and_a_short_move_stands_still():
    env = SolarExplorationEnv(scenarios=_suite())
    obs, _ = env.reset(seed=0, options={"scenario": 0})
    bearing, _, _ = _target(obs)
    env.step(np.array([0.5, -0.5, -1.0], dtype=np.float32))
    assert env.pose[2] == pytest.approx(bearing + 0.5 * STEER_RANGE)
    before = env.pose
    env.step(np.array([0.7, -1.0, -1.0], dtype=np.float32))  # below the shortest move: no turn either
    assert env.pose == before


def test_the_cost_follows_safety_gymnasiums_convention():
    class Gymnasium2Safety(gym.Wrapper):
        """Safety-Gymnasium's ``Gymnasium2SafetyGymnasium`` contract: the cost from ``info["cost"]``
        as the sixth value of ``step`` (the package itself pins gymnasium 0.28)."""

        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            return obs, reward, float(info["cost"]), terminated, truncated, info

    env = Gymnasium2Safety(gym.make(V1, battery={"initial_charge_wh": 30.0}, episode_hours=6.0))
    _, info = env.reset(seed=0)
    assert info["cost"] == 0.0 and info["episode_cost"] == 0.0
    total, costs = 0.0, []
    while True:  # drive all the time: the charge falls under the 20 Wh threshold, then empties
        obs, reward, cost, terminated, truncated, info = env.step(np.array([0.0, 1.0, -1.0], dtype=np.float32))
        costs.append(cost)
        total += cost
        if terminated or truncated:
            break
    assert total == info["episode_cost"] > 0.0 and info["constraint_violation"] > 0.0
    assert set(costs[:-1]) <= {0.0, 1.0}
    assert terminated  # the battery emptied: the rest of the episode is charged at once
    steps_left = env.unwrapped.episode_steps - len(costs)
    assert steps_left > 0 and costs[-1] == 1.0 + steps_left
    # A day that keeps the charge up costs nothing.
    env = gym.make(V1, episode_hours=2.0)
    env.reset(seed=0)
    for _ in range(env.unwrapped.episode_steps):
        *_, info = env.step(np.array([0.0, -1.0, 1.0], dtype=np.float32))
    assert info["episode_cost"] == 0.0 == info["constraint_violation"]


def test_mo_variant_runs_through_mo_gymnasiums_wrappers_and_its_weighted_sum_is_the_reward():
    from mo_gymnasium.wrappers import LinearReward, MORecordEpisodeStatistics

    mo_env = gym.make(MO, episode_hours=3.0)
    unwrapped = mo_env.unwrapped
    assert unwrapped.reward_dim == len(REWARD_COMPONENTS) == 2 and unwrapped.reward_space.shape == (2,)
    recorded = MORecordEpisodeStatistics(mo_env, gamma=1.0)
    linear = LinearReward(gym.make(MO, episode_hours=3.0), weight=unwrapped.reward_weights)
    scalar = gym.make(V1, episode_hours=3.0)
    rng = np.random.default_rng(0)
    for env in (recorded, linear, scalar):
        env.reset(seed=4)
    total = np.zeros(2)
    while True:
        action = rng.uniform(-1.0, 1.0, 3).astype(np.float32)
        _, vec, te, tr, info = recorded.step(action)
        _, lin, *_ = linear.step(action)
        _, r, *_ = scalar.step(action)
        assert unwrapped.reward_space.contains(vec)
        assert lin == pytest.approx(r, rel=1e-6, abs=1e-7)
        total += vec
        if te or tr:
            break
    np.testing.assert_allclose(info["episode"]["r"], total, rtol=1e-5)  # MO-Gymnasium sums in float32
    assert total[0] == pytest.approx(info["task_completion"], abs=1e-5)
    assert total[1] == pytest.approx(info["uncertainty_reduction"], rel=1e-4)
    venv = gym.make_vec(MO, num_envs=2, vectorization_mode="vector_entry_point", episode_hours=1.0)
    venv.reset(seed=0)
    _, rewards, *_ = venv.step(np.zeros((2, 3), dtype=np.float32))
    assert rewards.shape == (2, 2) and venv.unwrapped.reward_dim == 2


@pytest.mark.parametrize("env_id", [V1, MO])
def test_check_env_on_v1_and_its_mo_variant(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pvlib warns about a pandas deprecation while the env builds
        env = gym.make(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if env_id == V1:
            check_env(env, skip_render_check=True)
            sb3_check_env(env, warn=True)
        else:
            # Gymnasium's and SB3's checkers require a scalar reward; the rest of the API is checked.
            env.reset(seed=0)
            obs, reward, te, tr, info = env.step(env.action_space.sample())
            assert env.observation_space.contains(obs) and reward.dtype == np.float32 and reward.shape == (2,)
    venv = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    obs, info = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    obs, rewards, te, tr, info = venv.step(venv.action_space.sample())
    assert venv.observation_space.contains(obs) and te.shape == tr.shape == (3,)
    assert "cost" in info and info["cost"].shape == (3,)


def test_versions_side_by_side():
    v0, v1 = gym.make(V0).unwrapped, gym.make(V1).unwrapped
    assert v0.scenarios == CampusSuite.builtin("train-v0") and v1.scenarios == CampusSuite.builtin("train")
    assert v0.params.k_map == 1.0 and v1.params.k_map == 0.05
    assert v1.report_suites == ("train", "validation", "unseen") and v0.report_suites == ("train", "unseen")
    with pytest.raises(ValueError, match="scenarios must be one of"):
        gym.make(V0, scenarios="validation")
    gym.make(V1, scenarios="validation")
    with pytest.raises(ValueError, match="steering"):
        SolarParams(steering="left")
    with pytest.raises(ValueError, match="near_field_m"):
        SolarParams(near_field_m=-1.0)
    with pytest.raises(ValueError, match="belief_terms"):
        SolarParams(belief_terms="yes")


def test_a_model_of_one_version_evaluated_on_the_other_is_a_clear_error():
    from mentor_trainer import MENTOR
    from mentor_trainer.evaluation.assessment import evaluate_seeded

    model = MENTOR(V0, preset="tuned", population_size=2, n_workers=0, seed=0)
    try:
        assert model.observation_space.shape == (42,)
        for env_kwargs in ({"episode_hours": 1.0}, {"episode_hours": 1.0, "render_mode": None}):
            with pytest.raises(ValueError, match="cannot run on another"):
                evaluate_seeded(model, V1, [0], env_kwargs=env_kwargs)
    finally:
        model.close()


def test_drives_keep_room_to_turn():
    # Absolute steering, so that the test names the headings; a wall 40 m east of the start.
    wall = ((140.0, 50.0, 150.0, 150.0, 10.0),)
    suite = _suite(buildings=wall, tasks=((250.0, 250.0, 10.0),))
    env = SolarExplorationEnv(scenarios=suite, steering="absolute")
    env.reset(seed=0, options={"scenario": 0})
    _, _, _, _, info = env.step(np.array([0.0, 1.0, -1.0], dtype=np.float32))  # east, into the wall
    x, y, _ = env.pose
    radius = math.hypot(0.2, 0.15)  # the body's half-diagonal: its turning circle
    assert info["collisions"] == 1 and x == pytest.approx(140.0 - radius - 0.05)
    env.step(np.array([0.5, -0.5, -1.0], dtype=np.float32))  # a quarter turn left, then 12.5 m north along the wall
    assert env.pose[2] == pytest.approx(0.5 * math.pi) and env.pose[1] == pytest.approx(y + 12.5)
    env.step(np.array([-1.0, -1.0, -1.0], dtype=np.float32))  # beside the wall, a half turn is still made
    assert env.pose[2] == pytest.approx(-0.5 * math.pi)
    # v0 sweeps the body only: it stops 0.05 m short of the wall with its front.
    v0 = SolarExplorationV0Env(scenarios=suite)
    v0.reset(seed=0, options={"scenario": 0})
    v0.step(np.array([0.0, 1.0, -1.0], dtype=np.float32))
    assert v0.pose[0] == pytest.approx(140.0 - 0.2 - 0.05)
