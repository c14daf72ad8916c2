"""The single navigation env: API checks, episode logic, observation, noise, rendering."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mentor_envs
from mentor_envs import UGV, Layout, Scenario, ScenarioSuite
from mentor_envs.reference import PymunkWorld

IDS = list(mentor_envs.ENV_IDS)


def _suite(layout, start, goal, name="hand"):
    return ScenarioSuite(name, [Scenario(layout, start, goal)])


#: The one checker warning allowed, from Gymnasium's and SB3's checkers alike: the robots'
#: actions are in their own units (radians, metres), not scaled to [-1, 1], on purpose.
UNNORMALISED_ACTIONS = r".*(we recommend using|We recommend you to use) a symmetric and normalized"


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("include_pose", [True, False])
def test_gymnasium_and_sb3_check_env(env_id, include_pose):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    # Every other checker warning (an observation outside its space, a wrong dtype, ...) fails.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=UNNORMALISED_ACTIONS, category=UserWarning)
        check_env(gym.make(env_id, include_pose=include_pose).unwrapped, skip_render_check=True)
        sb3_check_env(gym.make(env_id, include_pose=include_pose).unwrapped, warn=True)


def test_the_checker_fails_an_observation_outside_its_space():
    # What the filter above lets fail: a reading beyond the sensor range after a step,
    # which Gymnasium's checker reports as a warning only.
    class Beyond(mentor_envs.NavigationEnv):
        def step(self, action):
            obs, *rest = super().step(action)
            obs = obs.copy()
            obs[0] = 2 * self.observation_space.high[0]
            return obs, *rest

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=UNNORMALISED_ACTIONS, category=UserWarning)
        with pytest.raises(UserWarning, match="not within the observation space"):
            check_env(Beyond(robot="ugv"), skip_render_check=True)


@pytest.mark.parametrize("env_id,full,thesis", [(IDS[0], 15, 11), (IDS[1], 10, 6)])
def test_spec_spaces_and_attributes(env_id, full, thesis):
    env = gym.make(env_id)
    robot = mentor_envs.ENV_IDS[env_id]
    assert env.spec.max_episode_steps >= math.ceil(50.0 / robot.min_move_time)
    assert env.spec.vector_entry_point is not None
    assert env.observation_space.shape == (full,)
    assert gym.make(env_id, include_pose=False).observation_space.shape == (thesis,)
    assert env.unwrapped.robot is robot and env.unwrapped.robot.n_sensors == thesis - 3
    assert len(env.unwrapped.scenarios) == (80 if robot is UGV else 20)
    np.testing.assert_allclose(env.action_space.low, [-math.pi, robot.translate_range[0]], rtol=1e-6)
    np.testing.assert_allclose(env.action_space.high, [math.pi, robot.translate_range[1]], rtol=1e-6)
    assert len(gym.make(env_id, scenarios="unseen").unwrapped.scenarios) == 10


@pytest.mark.parametrize("env_id", IDS)
def test_observation_terms(env_id):
    env = gym.make(env_id).unwrapped
    robot = env.robot
    obs, info = env.reset(seed=4)
    scenario = env.scenarios[info["scenario"]]
    x, y, heading = scenario.start
    n = robot.n_sensors
    ref = PymunkWorld(scenario.layout.obstacle_array, scenario.layout.arena_size, robot).sensor_readings(x, y, heading)
    np.testing.assert_allclose(obs[:n], ref, rtol=1e-6, atol=1e-6)
    d = math.dist(scenario.start[:2], scenario.goal)
    assert obs[n] == pytest.approx(1.0 / d, rel=1e-6)
    bearing = math.atan2(scenario.goal[1] - y, scenario.goal[0] - x) - heading
    np.testing.assert_allclose(obs[n + 1:n + 3], [math.cos(bearing), math.sin(bearing)], atol=1e-6)
    w, h = scenario.layout.arena_size
    np.testing.assert_allclose(obs[n + 3:], [x / w, y / h, math.cos(heading), math.sin(heading)], rtol=1e-6, atol=1e-7)
    # After a turn the gradients rotate with the robot: a goal dead ahead reads (1, 0).
    obs2, *_ = env.step(np.array([bearing, robot.translate_range[0]], dtype=np.float32))
    if not (obs2[n + 1] == 0.0 and obs2[n + 2] == 0.0):
        px, py, ph = env.pose
        after = math.atan2(scenario.goal[1] - py, scenario.goal[0] - px) - ph
        np.testing.assert_allclose(obs2[n + 1:n + 3], [math.cos(after), math.sin(after)], atol=1e-5)
        assert obs2[n + 1] > 0.9  # still roughly ahead after one short straight move


def test_success_episode_and_thesis_performance():
    # Straight at the goal 6 m ahead: 2 m, 2 m, then the 1 m goal disc is entered after 1 m.
    env = gym.make("mentor/UGVNavigation-v0", scenarios=_suite(Layout((10.0, 10.0)), (2.0, 5.0, 0.0), (8.0, 5.0)))
    obs, info = env.reset(seed=0)
    rewards = []
    for expect_end in (False, False, True):
        obs, reward, terminated, truncated, info = env.step(np.array([0.0, 2.0]))
        rewards.append(reward)
        assert terminated is expect_end and truncated is False
        assert info["is_success"] is expect_end
        if not expect_end:
            assert set(info) == {"is_success"}
    assert info["collision"] is False
    assert info["time_used"] == pytest.approx(5.0 / 0.5)
    assert info["final_distance"] == pytest.approx(1.0)
    assert info["performance"] == pytest.approx(1.0 + (50.0 - 10.0) / 50.0)
    assert rewards == pytest.approx([1.0, 1.0, 0.5 + 10.0])


def test_collision_episode_stops_at_contact():
    layout = Layout((10.0, 10.0), ((5.0, 4.0, 6.0, 6.0),))
    env = gym.make("mentor/UGVNavigation-v0", scenarios=_suite(layout, (2.0, 5.0, 0.0), (8.0, 8.0)))
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.array([0.0, 2.0]))
    assert not terminated
    # Progress toward the goal per longest move: from 6.71 m to 5 m away.
    assert reward == pytest.approx((math.hypot(6.0, 3.0) - 5.0) / 2.0)
    _, reward, terminated, truncated, info = env.step(np.array([0.0, 2.0]))
    assert terminated and not truncated and info["collision"] and not info["is_success"]
    assert env.unwrapped.pose[0] == pytest.approx(5.0 - 0.2)  # front of the body on the box
    # The progress up to the contact, then the collision's -10.
    assert reward == pytest.approx((5.0 - math.hypot(3.2, 3.0)) / 2.0 - 10.0)
    assert info["time_used"] == pytest.approx(2.8 / 0.5)
    d = math.hypot(8.0 - 4.8, 8.0 - 5.0)
    assert info["final_distance"] == pytest.approx(d)
    assert info["performance"] == pytest.approx(1.0 / (1.0 + d))


def test_time_limit_truncates_at_50_simulated_seconds():
    # Shortest moves (0.2 s each) in a big empty arena: exactly 250 moves fill 50 s.
    env = gym.make("mentor/UGVNavigation-v0", scenarios=_suite(Layout((40.0, 40.0)), (2.0, 20.0, 0.0), (39.0, 39.0)))
    env.reset(seed=0)
    for step in range(1, 300):  # noqa: B007  (the count is read after the loop)
        *_, terminated, truncated, info = env.step(np.array([0.0, 0.1]))
        if terminated or truncated:
            break
    assert step == 250 and truncated and not terminated
    assert info["time_used"] == pytest.approx(50.0)
    assert not info["collision"] and not info["is_success"]
    # A turn that outlasts the time left is cut short, and ends the episode at 50 s.
    env.reset(seed=0)
    for step in range(1, 100):  # noqa: B007
        *_, terminated, truncated, info = env.step(np.array([math.pi, 0.1]))  # 2.2 s per move
        if terminated or truncated:
            break
    assert step == 23 and truncated and info["time_used"] == pytest.approx(50.0)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout(env_id):
    def rollout(seed):
        env = gym.make(env_id, sensor_noise=0.01)
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(40):
            obs, r, te, tr, _ = env.step(env.action_space.sample())
            trace.append(np.append(obs, [r, te, tr]))
            if te or tr:
                obs, _ = env.reset()
                trace.append(obs)
        return np.concatenate(trace)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_round_trip_mid_episode(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=1)
    env.step(np.array([0.1, 0.5 * env.unwrapped.robot.translate_range[0] + 0.01], dtype=np.float32))
    env.render()  # a live pygame renderer must not stop pickling
    clone = pickle.loads(pickle.dumps(env))
    action = np.array([-0.2, env.unwrapped.robot.translate_range[0]], dtype=np.float32)
    for _ in range(3):
        a = env.step(action)
        b = clone.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4]


def test_sensor_noise_option():
    robot = UGV
    quiet = gym.make("mentor/UGVNavigation-v0").unwrapped
    noisy = gym.make("mentor/UGVNavigation-v0", sensor_noise=0.05).unwrapped
    n = robot.n_sensors
    clean, _ = quiet.reset(seed=0, options={"scenario": 3})
    samples = np.array([noisy.reset(seed=s, options={"scenario": 3})[0] for s in range(400)])
    free = (clean[:n] > 0.2) & (clean[:n] < robot.sensor_range - 0.2)  # away from the clipping
    assert free.any()
    deviation = samples[:, :n][:, free] - clean[:n][free]
    assert abs(deviation.std() - 0.05) < 0.005 and abs(deviation.mean()) < 0.005
    assert samples[:, :n].min() >= 0 and samples[:, :n].max() <= robot.sensor_range
    np.testing.assert_array_equal(samples[:, n:], np.broadcast_to(clean[n:], samples[:, n:].shape))


@pytest.mark.parametrize("env_id", IDS)
def test_render_rgb_array_headless(env_id, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=2)
    before = env.render()
    for _ in range(5):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] >= 400
    colours = {tuple(c) for c in frame.reshape(-1, 3)[::7]}
    from mentor_envs import rendering

    for colour in (rendering.OBSTACLE, rendering.ROBOT, rendering.BACKGROUND):
        assert colour in colours
    assert not np.array_equal(before, frame)  # the robot and its path moved
    env.close()


def test_render_human_headless(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    env = gym.make("mentor/SwarmNavigation-v0", render_mode="human")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.unwrapped._renderer.window is not None
    env.close()


def test_narrower_action_ranges_clip_moves_and_keep_the_suites():
    kwargs = dict(rotate_range=(-math.pi / 2, math.pi / 2), translate_range=[0.1, 1.0])
    narrow = gym.make("mentor/UGVNavigation-v0", **kwargs)
    wide = gym.make("mentor/UGVNavigation-v0")
    np.testing.assert_allclose(narrow.action_space.low, [-math.pi / 2, 0.1], rtol=1e-6)
    np.testing.assert_allclose(narrow.action_space.high, [math.pi / 2, 1.0], rtol=1e-6)
    assert [s.start for s in narrow.unwrapped.scenarios] == [s.start for s in wide.unwrapped.scenarios]
    # A move asking for a full turn and 2 m is cut to the narrow ranges: the same as
    # asking for exactly a quarter turn and 1 m in the thesis's ranges.
    obs_n, _ = narrow.reset(options={"scenario": 5})
    obs_w, _ = wide.reset(options={"scenario": 5})
    np.testing.assert_array_equal(obs_n, obs_w)
    step_n = narrow.step(np.array([math.pi, 2.0], dtype=np.float32))
    step_w = wide.step(np.array([math.pi / 2, 1.0], dtype=np.float32))
    np.testing.assert_allclose(step_n[0], step_w[0], rtol=1e-6)
    assert step_n[4]["is_success"] == step_w[4]["is_success"]
    # ... and not what the unclipped move does in the thesis's ranges.
    wide.reset(options={"scenario": 5})
    unclipped = wide.step(np.array([math.pi, 2.0], dtype=np.float32))
    assert not np.allclose(unclipped[0], step_n[0])
    venv = gym.make_vec("mentor/UGVNavigation-v0", num_envs=2, **kwargs)
    np.testing.assert_allclose(venv.single_action_space.high, [math.pi / 2, 1.0], rtol=1e-6)
    for env in (narrow, wide, venv):
        env.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(translate_range=(1.0, 0.5)), "translate_range"),
        (dict(translate_range=(0.0, 0.5)), "translate_range"),
        (dict(rotate_range=1.0), "rotate_range"),
        (dict(rotate_range=(-1.0, float("nan"))), "rotate_range"),
    ],
)
def test_bad_action_ranges_are_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("mentor/SwarmNavigation-v0", **kwargs)


@pytest.mark.parametrize("env_id", IDS)
def test_sensor_memory_repeats_the_last_observations_readings(env_id):
    n = mentor_envs.ENV_IDS[env_id].n_sensors
    plain = gym.make(env_id, include_pose=False)
    env = gym.make(env_id, include_pose=False, sensor_memory=2, sensor_noise=0.02)
    check_env(gym.make(env_id, sensor_memory=1).unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (plain.observation_space.shape[0] + 2 * n,)
    assert env.unwrapped.sensor_entries == 3 * n
    np.testing.assert_array_equal(env.observation_space.high[: 3 * n], np.tile(plain.observation_space.high[:n], 3))
    obs, _ = env.reset(seed=4, options={"scenario": 2})
    # No earlier observation yet: the first readings (noise and all) stand in for both.
    np.testing.assert_array_equal(obs[n:2 * n], obs[:n])
    np.testing.assert_array_equal(obs[2 * n:3 * n], obs[:n])
    history = [obs[:n]]
    for _ in range(4):
        obs, *_, info = env.step(np.array([0.4, env.action_space.low[1]], dtype=np.float32))
        np.testing.assert_array_equal(obs[n:2 * n], history[-1])  # the last observation's readings
        np.testing.assert_array_equal(obs[2 * n:3 * n], history[-2] if len(history) > 1 else history[-1])
        history.append(obs[:n])
    assert len({tuple(h) for h in history}) > 2  # the readings changed along the way
    # The rest of the observation is the env's without memory (no noise on it).
    plain.reset(options={"scenario": 2})
    for _ in range(4):
        ref, *_ = plain.step(np.array([0.4, plain.action_space.low[1]], dtype=np.float32))
    np.testing.assert_allclose(obs[3 * n:], ref[n:])
    # A reset forgets the episode before it.
    obs, _ = env.reset(options={"scenario": 5})
    np.testing.assert_array_equal(obs[n:2 * n], obs[:n])


@pytest.mark.parametrize("value", [-1, 9, 1.5, True, "1"])
def test_bad_sensor_memory_is_a_clear_error(value):
    with pytest.raises(ValueError, match="sensor_memory"):
        gym.make("mentor/UGVNavigation-v0", sensor_memory=value)
    with pytest.raises(ValueError, match="sensor_memory"):
        gym.make_vec("mentor/UGVNavigation-v0", num_envs=2, sensor_memory=value)


class _Fixed:
    """A hand-made policy: the same move every step."""

    def __init__(self, rotate: float, translate: float) -> None:
        self.action = np.array([rotate, translate], dtype=np.float32)

    def predict(self, obs, deterministic=True):
        return np.tile(self.action, (len(obs), 1)), None


def test_assess_counts_success_collision_and_time_out_from_the_final_info():
    from mentor_trainer.evaluation.assessment import assess

    empty, big = Layout((10.0, 10.0)), Layout((40.0, 40.0))
    suite = ScenarioSuite("hand", [
        Scenario(empty, (2.0, 5.0, 0.0), (8.0, 5.0)),      # the goal straight ahead
        Scenario(empty, (2.0, 5.0, math.pi), (8.0, 5.0)),  # facing the wall 2 m away
        Scenario(big, (2.0, 20.0, 0.0), (39.0, 39.0)),     # 50 s of full moves end 25 m on, far from walls and goal
    ])
    report = assess(_Fixed(0.0, 2.0), "mentor/UGVNavigation-v0", {}, 0, [suite])["hand"]
    assert report["episodes"] == 3
    assert report["outcomes"] == {"success": 1, "collision": 1, "time_out": 1}
    assert report["outcome_shares"] == {"success": pytest.approx(1 / 3, abs=1e-3),
                                        "collision": pytest.approx(1 / 3, abs=1e-3),
                                        "time_out": pytest.approx(1 / 3, abs=1e-3)}
    assert report["mean_is_success"] == pytest.approx(1 / 3, abs=1e-3)

    # Straight into the wall: every episode collides.
    wall = ScenarioSuite("wall", [Scenario(empty, (2.0, 5.0, math.pi), (8.0, 5.0)),
                                  Scenario(empty, (5.0, 8.0, 0.5 * math.pi), (5.0, 2.0))])
    report = assess(_Fixed(0.0, 2.0), "mentor/UGVNavigation-v0", {}, 0, [wall])["wall"]
    assert report["outcomes"] == {"success": 0, "collision": 2, "time_out": 0}
    assert report["outcome_shares"] == {"success": 0.0, "collision": 1.0, "time_out": 0.0}


def test_outcome_counts_needs_the_final_infos_it_reads():
    from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds, outcome_counts

    result = evaluate_seeded(_Fixed(0.0, 2.0), "mentor/UGVNavigation-v0", fresh_seeds(2), info_keys=("is_success",))
    with pytest.raises(ValueError, match="collision"):
        outcome_counts(result)


BAD_ACTIONS = [
    ([0.0, float("nan")], "finite.*got nan at index 1"),
    ([float("-inf"), 0.5], "finite.*got -inf at index 0"),
    ([0.0, 0.5, 0.0], r"shape \(2,\).*got shape \(3,\)"),
    ([[0.0, 0.5]], r"shape \(2,\).*got shape \(1, 2\)"),
    ("left", r"shape \(2,\).*got 'left'"),
]


@pytest.mark.parametrize("action, match", BAD_ACTIONS)
def test_a_bad_action_is_a_value_error_naming_the_action_space_and_changes_nothing(action, match):
    env, twin = gym.make("mentor/UGVNavigation-v0"), gym.make("mentor/UGVNavigation-v0")
    env.reset(seed=3)
    twin.reset(seed=3)
    with pytest.raises(ValueError, match=match) as error:
        env.step(np.array(action) if not isinstance(action, str) else action)
    assert str(env.action_space) in str(error.value)
    # The refused action moved nothing: the next valid step is the twin's.
    good = [0.2, 0.5]
    np.testing.assert_array_equal(env.step(good)[0], twin.step(np.array(good, dtype=np.float32))[0])


def test_finite_actions_outside_the_space_are_still_clipped():
    env, clipped = gym.make("mentor/UGVNavigation-v0"), gym.make("mentor/UGVNavigation-v0")
    env.reset(seed=4)
    clipped.reset(seed=4)
    high = env.action_space.high
    np.testing.assert_array_equal(env.step(high * 3.0)[0], clipped.step(high)[0])
