"""Robot path planning among rectangular obstacles (thesis chapter 4, ``docs/method.md``)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from mentor_envs.actions import checked_actions
from mentor_envs.layouts import ScenarioSuite
from mentor_envs.rendering import NavigationRenderer, RendererOwner
from mentor_envs.robots import RobotSpec, get_robot, with_action_ranges
from mentor_envs.simulation import TIME_LIMIT, BatchSimulator, action_space, check_sensor_memory, observation_space, resolve_suite

__all__ = ["NavigationEnv", "check_sensor_noise", "scenario_option"]

RENDER_FPS = 10


def check_sensor_noise(sensor_noise) -> float:
    value = float(sensor_noise)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"sensor_noise must be a finite standard deviation >= 0 (m), got {sensor_noise!r}")
    return value


def check_time_limit(time_limit) -> float:
    value = float(time_limit)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    return value


def scenario_option(value, n_scenarios: int, shape: tuple[int, ...] = ()) -> np.ndarray:
    """Validate ``options["scenario"]``: integer indices into the suite, of ``shape``."""
    arr = np.asarray(value)
    if arr.shape != shape or not np.issubdtype(arr.dtype, np.integer):
        wanted = "an integer" if not shape else f"an integer array of shape {shape}"
        raise ValueError(f"options['scenario'] must be {wanted}, got {value!r}")
    if np.any(arr < 0) or np.any(arr >= n_scenarios):
        raise ValueError(f"options['scenario'] must index the suite's {n_scenarios} scenarios, got {value!r}")
    return arr.astype(np.int64)


class NavigationEnv(RendererOwner, gym.Env):
    r"""
    ## Description

    A rectangular robot moves among axis-aligned rectangular obstacles in a walled arena,
    from a start pose to a goal it cannot see: it senses the obstacles with proximity
    sensors and the goal only through a signal whose strength is ``1 / distance``. Each
    action is one move, rotate in place then translate straight, as in the thesis. Two
    robots are registered: ``mentor/UGVNavigation-v0`` (UGV, 8 sensors, 12 m arena) and
    ``mentor/SwarmNavigation-v0`` (Swarm-robot, 3 sensors, 5 m arena); see
    :mod:`mentor_envs.robots` for their bodies, ranges and speeds.

    ## Action Space

    ``Box(2,)`` float32, values outside it are clipped (an action of another shape, a NaN or an
    infinity is a ``ValueError`` naming the space):

    | Num | Action    | Min (UGV / Swarm) | Max (UGV / Swarm) | Unit |
    |-----|-----------|-------------------|-------------------|------|
    | 0   | rotate    | -pi               | pi                | rad  |
    | 1   | translate | 0.1 / 0.01        | 2.0 / 0.08        | m    |

    A move takes ``|rotate| / angular_speed + translate / linear_speed`` simulated
    seconds (UGV: pi/2 rad/s and 0.5 m/s; Swarm-robot: pi rad/s and 0.1 m/s).

    ## Observation Space

    ``Box(n,)`` float32 with ``n = n_sensors + 3 (+ 4 with the pose)``: 15 for the UGV
    and 10 for the Swarm-robot, or 11 and 6 (the thesis's network inputs) with
    ``include_pose=False``. ``sensor_memory=k`` inserts the readings of the ``k`` previous
    observations after the current ones (``k * n_sensors`` more entries, newest first,
    noise as it was observed; after a reset the first readings fill them, as
    Gymnasium's ``FrameStackObservation`` pads), so the table's ``S`` becomes
    ``(1 + k) * n_sensors``; :attr:`sensor_entries` is that count. ``d`` is the distance
    from the body centre to the goal and ``d_f = goal_radius / 10`` (0.1 m UGV, 0.04 m
    Swarm-robot).

    | Num           | Observation                                            | Min          | Max          | Unit  |
    |---------------|--------------------------------------------------------|--------------|--------------|-------|
    | 0 .. S-1      | sensor distances, in sensor order (then remembered ones) | 0            | sensor range | m     |
    | S             | signal strength ``1 / max(d, d_f)``                    | 0            | 1 / d_f      | 1/m   |
    | S+1, S+2      | signal gradients ``(cos b, sin b)`` (below)              | -1           | 1            | -     |
    | S+3, S+4      | pose: ``x / W``, ``y / H`` (arena size ``W x H``)      | 0            | 1            |       |
    | S+5, S+6      | pose: ``cos(heading)``, ``sin(heading)``               | -1           | 1            |       |

    The signal gradients are the gradient of the signal along the robot's forward and left
    axes divided by the signal squared: ``(cos b, sin b)`` with ``b`` the goal's bearing
    from the heading.

    Sensor order: UGV front-left, front-right, left-front, left-rear, rear-right,
    rear-left, right-rear, right-front (counter-clockwise from the front); Swarm-robot
    left (+45 deg), centre, right (-45 deg). A sensor reads the range when it sees
    nothing, and 0 when its mount is inside an obstacle or outside the arena.

    ## Rewards

    Dense, for RL agents: ``(d_before - d_after) / max_translate`` every step (progress
    toward the goal, at most 1 per move), ``+10`` on the step that reaches the goal,
    ``-10`` on the step that collides. Neuroevolution uses the thesis performance
    ``f_i`` from ``info`` instead.

    ## Starting State

    The robot starts at the pose of the scenario picked at reset: ``reset(seed=...)``
    draws one from the suite with the env's ``np_random``; ``reset(options={"scenario":
    i})`` runs scenario ``i``.

    ## Episode End

    A move stops at the first of these events:

    1. Termination (success): the body centre comes within ``goal_radius`` of the goal
       (1 m UGV; 0.4 m Swarm-robot, the 1 m scaled by the arena ratio 5/12), checked along
       the move.
    2. Termination (collision): the swept body touches an obstacle or a wall (the robot
       stops at the contact point).
    3. Truncation: ``time_limit`` (50 s) of simulated time is used.

    ``info["is_success"]`` is on every step; at the episode's end ``info`` also holds
    ``performance`` (``f_i = b (1 + T_rem / T_tot) + (1 - b) / (1 + S_f)``, the thesis's
    performance measure, ``docs/method.md``),
    ``final_distance`` (m), ``time_used`` (s) and ``collision`` (bool). ``reset`` gives
    ``info["scenario"]``.

    ## Arguments

    ```python
    gymnasium.make("mentor/UGVNavigation-v0", scenarios="train", sensor_noise=0.0,
                   include_pose=True, time_limit=50.0, render_mode=None)
    ```

    * ``robot``: ``"ugv"``, ``"swarm_robot"`` or a :class:`RobotSpec` (set by the id).
    * ``scenarios``: ``"train"`` (80 UGV scenarios on 8 layouts / 20 Swarm-robot
      scenarios on 10), ``"validation"`` (new layouts of the training designs: 80 / 40,
      for model selection), ``"unseen"`` (10 on a new, denser layout, the thesis's test),
      ``"unseen-large"`` (50 on 5 more new layouts of that design) or a
      :class:`ScenarioSuite`.
    * ``sensor_noise``: standard deviation (m) of Gaussian noise on each reading, 0 = off.
    * ``include_pose``: append the pose (4 values) to the observation.
    * ``time_limit``: simulated seconds per episode.
    * ``rotate_range``, ``translate_range``: ``(low, high)`` of the two actions instead of
      the robot's (the thesis's); e.g. ``(-pi/2, pi/2)`` and ``(0.1, 1.0)`` for the UGV.
      The suites do not change. The registered ``max_episode_steps`` backstop assumes the
      robot's minimum translation: with a smaller one, pass ``max_episode_steps``.
    * ``sensor_memory``: how many earlier observations' readings each observation
      repeats (0-8, default 0: the thesis's inputs). A reactive controller cannot tell
      an obstacle corner that has just left its beams from open floor; with memory it
      could (what it did for MENTOR: docs/results.md).
    * ``render_mode``: ``"rgb_array"`` or ``"human"`` (pygame).

    ## Version History

    * v0: initial version. Changed before any release (so the id was kept): the signal
      gradients became the goal bearing; the built-in ``train`` suite became 8 / 10
      varied layouts; ``unseen-large`` was added; both robots' sensors became beams
      (UGV 5 rays, Swarm-robot 3 rays over 30 degrees); the ``validation`` suite was
      added (no existing suite changed); ``sensor_memory`` was added (off by default,
      so no observation changed); the UGV's sensor pairs were fanned out 15 degrees
      either side of their edges' normals (its readings changed; suites, body and moves
      did not). See ``docs/navigation.md``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}
    #: What a trained policy is reported on (:mod:`mentor_envs.catalog`): every scenario of
    #: these suites, and these final-info values.
    report_suites = ("train", "unseen", "unseen-large")
    report_info_keys = ("is_success", "performance", "collision")
    #: What ``mentor plot`` draws of a policy trained here (mentor_envs.catalog.policy_figures).
    policy_figures = "mentor_envs.navigation_figures"
    #: What ``mentor train`` optimises when no objectives are given, per schedule: the
    #: thesis's performance F, and on the dual schedule the experience gain G beside it.
    training_objectives = {"single": ("performance",), "dual": ("performance", "experience")}

    def __init__(
        self,
        robot: RobotSpec | str = "ugv",
        scenarios: ScenarioSuite | str = "train",
        sensor_noise: float = 0.0,
        include_pose: bool = True,
        time_limit: float = TIME_LIMIT,
        rotate_range: tuple[float, float] | None = None,
        translate_range: tuple[float, float] | None = None,
        sensor_memory: int = 0,
        render_mode: str | None = None,
    ) -> None:
        self.robot = with_action_ranges(get_robot(robot), rotate_range, translate_range)
        self.scenarios = resolve_suite(scenarios, self.robot)
        self.sensor_noise = check_sensor_noise(sensor_noise)
        self.include_pose = bool(include_pose)
        self.time_limit = check_time_limit(time_limit)
        self.sensor_memory = check_sensor_memory(sensor_memory)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.action_space = action_space(self.robot)
        self.observation_space = observation_space(self.robot, self.include_pose, self.sensor_memory)
        self._sim = BatchSimulator(self.robot, self.scenarios, 1, self.sensor_noise,
                                   self.include_pose, self.time_limit, self.sensor_memory)
        self._all = slice(None)
        self._path: list[tuple[float, float]] = []
        self._renderer: NavigationRenderer | None = None

    @property
    def sensor_entries(self) -> int:
        """How many leading observation entries are sensor distances (the current
        readings, then ``sensor_memory`` earlier ones)."""
        return self.robot.n_sensors * (1 + self.sensor_memory)

    @property
    def scenario_index(self) -> int:
        """Index of the scenario being run."""
        return int(self._sim.scenario[0])

    @property
    def pose(self) -> tuple[float, float, float]:
        """The robot's ``(x, y, heading)`` now."""
        s = self._sim
        return float(s.x[0]), float(s.y[0]), float(s.heading[0])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        if options.get("scenario") is not None:
            scenario = int(scenario_option(options["scenario"], len(self.scenarios)))
        else:
            scenario = int(self.np_random.integers(len(self.scenarios)))
        self._sim.reset(self._all, np.array([scenario]))
        self._path = [self.pose[:2]]
        obs = self._sim.observe(self._all, self.np_random)[0]
        if self.render_mode == "human":
            self.render()
        return obs, {"scenario": scenario, "is_success": False}

    def step(self, action):
        out = self._sim.step(self._all, checked_actions(self.action_space, action)[None])
        obs = self._sim.observe(self._all, self.np_random)[0]
        success, collision = bool(out["success"][0]), bool(out["collision"][0])
        truncated = bool(out["truncated"][0])
        info: dict[str, Any] = {"is_success": success}
        if success or collision or truncated:
            info.update(performance=float(out["performance"][0]), final_distance=float(out["distance"][0]),
                        time_used=float(out["time"][0]), collision=collision)
        self._path.append(self.pose[:2])
        if self.render_mode == "human":
            self.render()
        return obs, float(out["reward"][0]), success or collision, truncated, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        scenario = self.scenarios[self.scenario_index]
        return self._renderer_for(NavigationRenderer).draw(scenario.layout, self.robot, self.pose, self._sim.readings[0],
                                         scenario.start, scenario.goal, self._path)

    def close(self) -> None:
        self._close_renderer()

