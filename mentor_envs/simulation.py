"""Batched navigation dynamics shared by :class:`NavigationEnv` and :class:`NavigationVectorEnv`.

:class:`BatchSimulator` keeps the state of ``N`` robots as arrays with a leading robot
axis and advances any subset of them with the geometry core. The single env is this at
``N = 1``; the vector env at ``N = num_envs``. Both therefore compute the same floats.

A move (rotate by ``a``, then translate by ``s``) takes ``|a| / angular_speed + s /
linear_speed`` seconds of simulated time. It stops at the first event along the way:

1. the body centre enters the goal disc: success (terminated);
2. the swept body touches an obstacle or wall: collision (terminated), the robot stays
   at the contact point;
3. the episode's time runs out (``time_limit``, 50 s): truncated, the robot stays
   where it is at that moment (a turn may be cut short too).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

from mentor_envs.geometry import cast_rays, goal_entry, sensor_origins, sweep_collisions
from mentor_envs.layouts import BUILTIN_SUITES, ScenarioSuite
from mentor_envs.robots import RobotSpec

__all__ = ["BatchSimulator", "sensor_readings", "observation_space", "action_space", "resolve_suite",
           "check_sensor_memory", "TIME_LIMIT", "SUCCESS_BONUS", "COLLISION_PENALTY", "POSE_SIZE",
           "MAX_SENSOR_MEMORY"]

#: Simulated time per episode, s (thesis).
TIME_LIMIT = 50.0
#: Reward added on the step that reaches the goal.
SUCCESS_BONUS = 10.0
#: Reward subtracted on the step that collides.
COLLISION_PENALTY = 10.0
#: Pose entries at the end of the observation: x / W, y / H, cos(heading), sin(heading).
POSE_SIZE = 4
#: The most earlier observations' readings an observation can carry (``sensor_memory``).
MAX_SENSOR_MEMORY = 8
#: The signal 1 / d uses d floored at this fraction of the goal radius, so it is bounded.
SIGNAL_FLOOR_FRACTION = 0.1
# Float slack on the time limit: 250 moves of 0.2 s must end the episode at 50 s.
_TIME_EPS = 1.0e-9


def resolve_suite(scenarios, robot: RobotSpec) -> ScenarioSuite:
    """A suite from a built-in name (:data:`~mentor_envs.layouts.BUILTIN_SUITES`) or a
    :class:`ScenarioSuite`, validated for ``robot``."""
    if isinstance(scenarios, ScenarioSuite):
        scenarios.validate(robot)
        return scenarios
    if isinstance(scenarios, str):
        return ScenarioSuite.builtin(scenarios, robot)
    raise ValueError(f"scenarios must be one of {BUILTIN_SUITES} or a ScenarioSuite, got {scenarios!r}")


def signal_gradient(x, y, heading, goal_x, goal_y) -> np.ndarray:
    """The two signal gradients: the spatial gradient of the signal ``s = 1 / d`` along
    the robot's forward and left axes, divided by ``s^2`` -- i.e. ``(cos b, sin b)`` with
    ``b`` the bearing of the goal relative to the heading. ``(n, 2)``.

    Why this reading of the thesis's "rate of change of the signal": a first version
    gave the one-step change of ``s`` along the direction just moved, which cannot tell
    a goal on the left from one on the right; 18 generations of dual-stage evolution on
    the Swarm-robot then made no progress at all (best f stayed at 0.32-0.38, no
    success). Dividing by ``s^2`` keeps both terms in ``[-1, 1]`` at any distance (the
    distance itself is in the signal term). A robot measures it with two receivers.
    """
    bearing = np.arctan2(goal_y - y, goal_x - x) - heading
    gradient = np.stack([np.cos(bearing), np.sin(bearing)], axis=-1)
    # At the goal centre the bearing is undefined: report no gradient.
    at_goal = (goal_x == x) & (goal_y == y)
    return np.where(np.asarray(at_goal)[..., None], 0.0, gradient)


def sensor_readings(robot: RobotSpec, x, y, cos_h, sin_h, rects, arena_w, arena_h) -> np.ndarray:
    """``(B, n_sensors)`` readings: per sensor, the nearest hit of its beam's rays (one
    :func:`cast_rays` call over all rays of all robots)."""
    ox, oy, dx, dy = sensor_origins(x, y, cos_h, sin_h, robot.ray_mounts, robot.ray_directions)
    rays = cast_rays(ox, oy, dx, dy, rects, arena_w, arena_h, robot.sensor_range)
    if robot.beam_rays == 1:
        return rays
    return rays.reshape(rays.shape[0], robot.n_sensors, robot.beam_rays).min(axis=2)


def signal_floor(robot: RobotSpec) -> float:
    return SIGNAL_FLOOR_FRACTION * robot.goal_radius


def check_sensor_memory(sensor_memory) -> int:
    """``sensor_memory`` as an int, or a ``ValueError`` naming it."""
    if isinstance(sensor_memory, bool) or not isinstance(sensor_memory, (int, np.integer)) or not (
            0 <= sensor_memory <= MAX_SENSOR_MEMORY):
        raise ValueError(f"sensor_memory must be an integer from 0 to {MAX_SENSOR_MEMORY}, got {sensor_memory!r}")
    return int(sensor_memory)


def observation_space(robot: RobotSpec, include_pose: bool, sensor_memory: int = 0) -> spaces.Box:
    """Sensors (now, then ``sensor_memory`` earlier observations' readings), signal, two
    gradients and (optionally) the pose, float32."""
    floor = signal_floor(robot)
    n = robot.n_sensors * (1 + sensor_memory)
    low = [0.0] * n + [0.0, -1.0, -1.0]
    high = [robot.sensor_range] * n + [1.0 / floor, 1.0, 1.0]
    if include_pose:
        low += [0.0, 0.0, -1.0, -1.0]  # x / W, y / H in [0, 1]; cos, sin of the heading
        high += [1.0, 1.0, 1.0, 1.0]
    return spaces.Box(np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32)


def action_space(robot: RobotSpec) -> spaces.Box:
    """Rotate (rad) then translate (m), within the robot's ranges, float32."""
    low = np.array([robot.rotate_range[0], robot.translate_range[0]], dtype=np.float32)
    high = np.array([robot.rotate_range[1], robot.translate_range[1]], dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32)


class BatchSimulator:
    """``num`` robots of one kind on the scenarios of one suite.

    :param robot: the robot.
    :param suite: the scenarios robots are reset to.
    :param num: number of robots.
    :param sensor_noise: standard deviation of Gaussian noise on each sensor reading, m.
    :param include_pose: whether observations end with the pose.
    :param time_limit: simulated seconds per episode.
    :param sensor_memory: how many earlier observations' readings each observation
        repeats after the current ones (the readings as they were observed, noise
        included; right after a reset, the first readings stand in for them, as
        Gymnasium's ``FrameStackObservation`` pads).
    """

    def __init__(self, robot: RobotSpec, suite: ScenarioSuite, num: int, sensor_noise: float = 0.0,
                 include_pose: bool = True, time_limit: float = TIME_LIMIT, sensor_memory: int = 0) -> None:
        self.robot, self.suite, self.num = robot, suite, int(num)
        self.sensor_noise, self.include_pose, self.time_limit = float(sensor_noise), bool(include_pose), float(time_limit)
        self.sensor_memory = check_sensor_memory(sensor_memory)
        self.obs_space = observation_space(robot, include_pose, self.sensor_memory)
        self._floor = signal_floor(robot)
        a = suite.arrays()
        self._suite_rects, self._suite_arena = a["rects"], a["arena"]
        self._suite_layout, self._suite_start, self._suite_goal = a["layout"], a["start"], a["goal"]
        n, k = self.num, a["rects"].shape[1]
        self.scenario = np.zeros(n, dtype=np.int64)
        self.rects = tuple(np.zeros((n, k)) for _ in range(4))  # xmin, ymin, xmax, ymax per robot
        self.arena_w, self.arena_h = np.ones(n), np.ones(n)
        self.x, self.y, self.heading = np.zeros(n), np.zeros(n), np.zeros(n)
        self.goal_x, self.goal_y = np.zeros(n), np.zeros(n)
        self.time = np.zeros(n)
        self.distance = np.ones(n)  # to the goal
        self.signal = np.zeros(n)
        self.gradient = np.zeros((n, 2))
        self.readings = np.zeros((n, robot.n_sensors))  # noise-free
        # sensor_memory: the readings of the last observation (noise included) and of
        # the ones before it, newest first; `_memory_fresh` marks robots reset since.
        self._observed = np.zeros((n, robot.n_sensors))
        self._memory = np.zeros((n, self.sensor_memory, robot.n_sensors))
        self._memory_fresh = np.ones(n, dtype=bool)

    # -- state ---------------------------------------------------------------------------
    def reset(self, idx, scenario_ids) -> None:
        """Put robots ``idx`` (an index array or slice) at the start of ``scenario_ids``."""
        sid = np.asarray(scenario_ids, dtype=np.int64)
        lay = self._suite_layout[sid]
        self.scenario[idx] = sid
        for field, values in zip(self.rects, np.moveaxis(self._suite_rects[lay], 2, 0)):
            field[idx] = values
        self.arena_w[idx], self.arena_h[idx] = self._suite_arena[lay, 0], self._suite_arena[lay, 1]
        start, goal = self._suite_start[sid], self._suite_goal[sid]
        self.x[idx], self.y[idx], self.heading[idx] = start[:, 0], start[:, 1], start[:, 2]
        self.goal_x[idx], self.goal_y[idx] = goal[:, 0], goal[:, 1]
        self.time[idx] = 0.0
        self.distance[idx] = np.hypot(goal[:, 0] - start[:, 0], goal[:, 1] - start[:, 1])
        self.signal[idx] = 1.0 / np.maximum(self.distance[idx], self._floor)
        self.gradient[idx] = signal_gradient(start[:, 0], start[:, 1], start[:, 2], goal[:, 0], goal[:, 1])
        self.readings[idx] = self._read_sensors(idx, np.cos(start[:, 2]), np.sin(start[:, 2]))
        self._memory_fresh[idx] = True

    def _rects(self, idx):
        return tuple(r[idx] for r in self.rects)

    def _read_sensors(self, idx, cos_h, sin_h) -> np.ndarray:
        return self._cast(self.x[idx], self.y[idx], cos_h, sin_h, self._rects(idx),
                          self.arena_w[idx], self.arena_h[idx])

    def _cast(self, x, y, cos_h, sin_h, rects, arena_w, arena_h) -> np.ndarray:
        return sensor_readings(self.robot, x, y, cos_h, sin_h, rects, arena_w, arena_h)

    # -- observation -----------------------------------------------------------------------
    def observe(self, idx, rng: np.random.Generator | Sequence[np.random.Generator]) -> np.ndarray:
        """float32 observations of robots ``idx``; sensor noise is drawn from ``rng``, or
        from one generator per robot of ``idx`` (each draws what a one-robot simulator draws)."""
        readings = self.readings[idx]
        if self.sensor_noise > 0.0:
            if isinstance(rng, np.random.Generator):
                noise = rng.normal(0.0, self.sensor_noise, readings.shape)
            else:
                noise = np.concatenate([g.normal(0.0, self.sensor_noise, (1, readings.shape[1])) for g in rng])
            readings = np.clip(readings + noise, 0.0, self.robot.sensor_range)
        parts = [readings]
        if self.sensor_memory:
            memory = self._memory[idx]
            fresh = self._memory_fresh[idx]
            if fresh.any():  # no earlier observation yet: repeat the first readings
                memory = np.where(fresh[:, None, None], readings[:, None, :], memory)
                self._memory[idx] = memory
                self._memory_fresh[idx] = False
            self._observed[idx] = readings
            parts.append(memory.reshape(len(readings), -1))
        parts += [self.signal[idx, None], self.gradient[idx]]
        if self.include_pose:
            h = self.heading[idx]
            parts += [(self.x[idx] / self.arena_w[idx])[:, None], (self.y[idx] / self.arena_h[idx])[:, None],
                      np.cos(h)[:, None], np.sin(h)[:, None]]
        obs = np.concatenate(parts, axis=1).astype(np.float32)
        return np.clip(obs, self.obs_space.low, self.obs_space.high)

    # -- dynamics --------------------------------------------------------------------------
    def step(self, idx, actions: np.ndarray) -> dict[str, np.ndarray]:
        """Move robots ``idx`` by ``actions`` ``(b, 2)``; returns per-robot arrays
        ``reward, success, collision, truncated, performance``."""
        robot = self.robot
        v, w_speed, limit = robot.linear_speed, robot.angular_speed, self.time_limit
        actions = np.asarray(actions, dtype=np.float64).reshape(-1, 2)
        rotate = np.clip(actions[:, 0], *robot.rotate_range)
        translate = np.clip(actions[:, 1], *robot.translate_range)
        x, y, heading, t = self.x[idx], self.y[idx], self.heading[idx], self.time[idx]
        remaining = np.maximum(limit - t, 0.0)

        # The turn, cut short if the time runs out during it.
        turn_time = np.abs(rotate) / w_speed
        turn_cut = turn_time > remaining
        turn_time = np.where(turn_cut, remaining, turn_time)
        rotate = np.where(turn_cut, np.sign(rotate) * remaining * w_speed, rotate)
        heading = np.mod(heading + rotate + math.pi, 2.0 * math.pi) - math.pi
        cos_h, sin_h = np.cos(heading), np.sin(heading)
        # The straight move, cut short by the time limit, then by goal entry or contact.
        move_time_left = remaining - turn_time
        translate = np.where(translate / v > move_time_left, move_time_left * v, translate)
        rects, aw, ah = self._rects(idx), self.arena_w[idx], self.arena_h[idx]
        collided, free = sweep_collisions(x, y, cos_h, sin_h, translate, 0.5 * robot.length,
                                          0.5 * robot.width, rects, aw, ah)
        goal_x, goal_y = self.goal_x[idx], self.goal_y[idx]
        reached, to_goal = goal_entry(x, y, cos_h, sin_h, translate, goal_x, goal_y, robot.goal_radius)
        success = reached & (to_goal <= free)
        collision = collided & ~success
        moved = np.where(success, to_goal, free)
        x = x + moved * cos_h
        y = y + moved * sin_h
        t = t + turn_time + moved / v
        truncated = ~success & ~collision & (t >= limit - _TIME_EPS)

        distance = np.hypot(goal_x - x, goal_y - y)
        signal = 1.0 / np.maximum(distance, self._floor)
        reward = (self.distance[idx] - distance) / robot.translate_range[1]
        reward = reward + SUCCESS_BONUS * success - COLLISION_PENALTY * collision
        t_total = limit
        performance = np.where(success, 1.0 + np.maximum(t_total - t, 0.0) / t_total, 1.0 / (1.0 + distance))

        self.x[idx], self.y[idx], self.heading[idx], self.time[idx] = x, y, heading, t
        self.distance[idx], self.signal[idx] = distance, signal
        self.gradient[idx] = signal_gradient(x, y, heading, goal_x, goal_y)
        # Readings are cast for every robot moved: an ended episode's last observation too.
        self.readings[idx] = self._cast(x, y, cos_h, sin_h, rects, aw, ah)
        if self.sensor_memory:  # the last observation's readings become the newest memory
            memory = self._memory[idx]
            self._memory[idx] = np.concatenate([self._observed[idx, None, :], memory[:, :-1]], axis=1)
        return {"reward": reward, "success": success, "collision": collision, "truncated": truncated,
                "performance": performance, "distance": distance, "time": t}
