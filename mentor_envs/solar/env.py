"""The energy-autonomy task: a solar UGV explores a campus and keeps its battery up."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from mentor_envs.actions import checked_actions
from mentor_envs.navigation import scenario_option
from mentor_envs.rendering import RendererOwner
from mentor_envs.solar.campus import CampusSuite
from mentor_envs.solar.rendering import SolarRenderer
from mentor_envs.solar.robot import SOLAR_UGV
from mentor_envs.solar.simulation import SolarSimulator
from mentor_envs.solar.task import SolarParams, action_space, resolve_campus_suite

__all__ = ["SolarExplorationEnv", "make_params", "RENDER_FPS"]

RENDER_FPS = 10


def make_params(**kwargs) -> SolarParams:
    """:class:`SolarParams` from the env's keyword arguments (``ValueError`` naming a bad one)."""
    return SolarParams(**kwargs)


def draw_noise(rng: np.random.Generator, steps: int) -> np.ndarray:
    """One episode's standard-normal measurement draws, ``(steps + 1,)``, from ``rng``."""
    return rng.standard_normal(steps + 1)


class SolarExplorationEnv(RendererOwner, gym.Env):
    r"""
    ## Description

    A 0.4 m solar UGV (:data:`~mentor_envs.solar.robot.SOLAR_UGV`) explores a university
    campus (buildings: obstacles that cast shadows; task regions: discs to survey) over a
    whole day and night, keeping its battery above a threshold (thesis section 4.2,
    eq. 4.7). Its panels fold out to charge only while it stands still; the sun (pvlib),
    building shadows and drifting clouds set what they harvest. The robot measures the
    clear-sky fraction where it stands and keeps a Gaussian-process belief over the
    campus's solar map; reducing that belief's uncertainty is its second objective.
    Models and defaults: ``docs/solar.md``.

    ## Action Space

    ``Box(-1, 1, (3,))`` float32, normalised (values outside are clipped):

    | Num | Action    | Maps to | Unit | |
    |-----|-----------|---------|------|-|
    | 0   | rotate    | ``a0 * pi`` | rad | turn in place first (refused if the turned body would touch a building or the edge) |
    | 1   | translate | ``(a1 + 1) / 2 * 50`` | m | then drive straight; below 0.5 m (``a1 < -0.98``) no move is made |
    | 2   | panel     | ``a2 > 0`` | - | > 0: open the panel (or keep it open) and stand still; <= 0: fold it, then move |

    A step lasts ``decision_s`` (120 s) of simulated time whatever is done. A move with
    the panel (partly) open folds it first: ``panel * transition_s`` seconds (30 s from
    fully open) of the step pass, with the actuator's draw, before the robot moves; the
    turn (pi/2 rad/s) and the drive (0.5 m/s) are cut to the time left. A drive stops
    0.05 m short of a building or the campus's edge (``info["collisions"]`` counts it).
    The panel harvests only during the part of a step in which it is fully open and the
    robot stands still.

    ## Observation Space

    ``Box(42,)`` float32, always inside its bounds (terms are clipped):

    | Index  | Observation | Range | Unit / scale |
    |--------|-------------|-------|--------------|
    | 0      | state of charge, charge / capacity | [0, 1] | - |
    | 1      | margin over the threshold, (charge - threshold) / capacity | [-0.2, 0.8] | - |
    | 2      | panel position (0 folded, 1 open) | [0, 1] | - |
    | 3, 4   | time of day, sin and cos of 2 pi clock / 24 h (local time) | [-1, 1] | - |
    | 5      | irradiance measured on the panel plane at the robot now | [0, 1.5] | 1000 W/m^2 |
    | 6, 7   | clear-sky irradiance on the open panel now and in one hour | [0, 1.5] | 1000 W/m^2 |
    | 8, 9   | x / W, y / H (campus W x H) | [0, 1] | - |
    | 10, 11 | cos, sin of the heading (0 = east, counter-clockwise) | [-1, 1] | - |
    | 12-19  | rangefinders, reading / 12 m, counter-clockwise from straight ahead every 45 deg | [0, 1] | - |
    | 20, 21 | nearest unfinished task region: cos, sin of its centre's bearing from the heading (0, 0 if none) | [-1, 1] | - |
    | 22     | its distance from the robot to its edge / campus diagonal (0 inside, 1 if none) | [0, 1] | - |
    | 23     | its completion (1 if none) | [0, 1] | - |
    | 24-32  | belief mean of the clear-sky fraction at the robot and 30 m, 75 m ahead, left, behind, right | [-0.5, 1.5] | - |
    | 33-41  | belief standard deviation at the same points | [0, 2] | - |

    The measurement is the clear-sky fraction ``f = I / I_clear`` plus Gaussian noise
    (``noise_std`` 0.05) while the sun is up (clear-sky panel irradiance > 10 W/m^2);
    term 5 is ``max(f, 0) * I_clear``. Bounds of term 1 follow the battery's threshold.

    ## Rewards

    ``K_T * (change of the task completion) + K_M * (drop of the map uncertainty by this
    step's measurement) / U0`` with ``K_T = k_task = 1``, ``K_M = k_map = 1`` and ``U0`` the
    prior's uncertainty. Task completion is the mean over the campus's task regions of
    their coverage: the share of a region's 2 m cells whose centres lie in the disc that
    the robot's centre has passed through. The map uncertainty ``U`` is the belief's
    mean predictive variance over the campus; while the sun is up the belief relaxes
    towards its prior (a stationary process with time constant ``belief_memory_s``,
    1 h: clouds move and change), so ``U`` creeps back to ``U0`` and measuring again
    later is rewarded again.

    ## Starting State

    The pose, day, start time and weather of the scenario picked at reset (from the
    suite with ``np_random``, or ``options={"scenario": i}``); charge 60 Wh, panel folded,
    the belief at its prior.

    ## Episode End

    * Termination: the battery is empty (charge 0).
    * Truncation: ``episode_hours`` (24 h, ``episode_steps`` = 720 steps) have passed on
      the env's own clock.

    ## Info

    Every step (and at reset) ``info`` holds :data:`~mentor_envs.solar.task.INFO_KEYS`:
    ``task_completion`` (mean coverage in [0, 1]), ``tasks_finished`` (regions at 90 %
    coverage), ``uncertainty_reduction`` (sum of the measurements' drops of U / U0, what
    the map reward adds up to), ``map_uncertainty`` (U / U0 now, in (0, 1]), ``charge_wh``, ``soc``,
    ``min_charge_wh``, ``constraint_violation`` (the deficit under the threshold
    integrated over time, ``sum max(0, threshold - charge) / capacity * dt`` in hours,
    an empty battery counting as charge 0 until the episode's end: 0 exactly when the
    constraint held), ``violation_time_s`` (time under the threshold),
    ``violation_depth_wh`` (threshold - minimum charge, if positive), the energy books
    ``energy_harvested_wh = energy_consumed_wh + energy_loss_wh + energy_spilled_wh +
    charge_wh - energy_initial_wh`` (and ``energy_unmet_wh``), ``panel``, ``irradiance``
    (W/m^2), ``clock_s`` (seconds since local midnight of the scenario's date),
    ``collisions``, ``distance_m``, ``battery_empty`` and ``is_success``: the constraint
    held so far (violation 0) and task completion >= ``success_completion`` (0.5).

    ## Arguments

    ```python
    gymnasium.make("mentor/SolarExploration-v0", scenarios="train", decision_s=120.0,
                   episode_hours=24.0, k_task=1.0, k_map=1.0, success_completion=0.5,
                   task_cell_m=2.0, task_done=0.9, belief_memory_s=3600.0, battery=None,
                   belief=None, render_mode=None)
    ```

    ``scenarios``: ``"train"``, ``"unseen"`` or a :class:`CampusSuite` (campuses of one
    size); ``battery``: a :class:`~mentor_envs.solar.battery.BatteryParams` or a dict of
    its fields; ``belief``: keyword arguments of :class:`~mentor_envs.solar.belief.SolarBelief`;
    the others as in :class:`~mentor_envs.solar.task.SolarParams`. ``render_mode``:
    ``"rgb_array"`` (a 720 x 600 x 3 frame) or ``"human"`` (pygame window).

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}
    #: What a trained policy is reported on (:mod:`mentor_envs.catalog`): every scenario-day
    #: of these suites, and these final-info values.
    report_suites = ("train", "unseen")
    report_info_keys = ("is_success", "task_completion", "uncertainty_reduction", "constraint_violation",
                        "min_charge_wh")

    def __init__(self, scenarios: CampusSuite | str = "train", decision_s: float = 120.0,
                 episode_hours: float = 24.0, k_task: float = 1.0, k_map: float = 1.0,
                 success_completion: float = 0.5, task_cell_m: float = 2.0, task_done: float = 0.9,
                 belief_memory_s: float = 3600.0, battery=None, belief: dict | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.params = make_params(decision_s=decision_s, episode_hours=episode_hours, k_task=k_task, k_map=k_map,
                                  success_completion=success_completion, task_cell_m=task_cell_m,
                                  task_done=task_done, belief_memory_s=belief_memory_s,
                                  **({} if battery is None else {"battery": battery}), belief=belief or {})
        self.robot = SOLAR_UGV
        self.scenarios = resolve_campus_suite(scenarios)
        self.render_mode = render_mode
        self._sim = SolarSimulator(self.robot, self.scenarios, 1, self.params)
        self.action_space = action_space(self.robot)
        self.observation_space = self._sim.obs_space
        self._all = slice(None)
        self._path: list[tuple[float, float]] = []
        self._renderer = None

    @property
    def episode_steps(self) -> int:
        """Steps of a whole episode (the env's own clock truncates after them)."""
        return self._sim.n_steps

    @property
    def scenario_index(self) -> int:
        return int(self._sim.scenario[0])

    @property
    def pose(self) -> tuple[float, float, float]:
        s = self._sim
        return float(s.x[0]), float(s.y[0]), float(s.heading[0])

    def _info(self) -> dict[str, Any]:
        return {k: v[0].item() for k, v in self._sim.info(self._all).items()}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        if options.get("scenario") is not None:
            scenario = int(scenario_option(options["scenario"], len(self.scenarios)))
        else:
            scenario = int(self.np_random.integers(len(self.scenarios)))
        noise = draw_noise(self.np_random, self._sim.n_steps)
        self._sim.reset(self._all, np.array([scenario]), noise[None, :])
        self._path = [self.pose[:2]]
        obs = self._sim.observe(self._all)[0]
        if self.render_mode == "human":
            self.render()
        return obs, {"scenario": scenario, **self._info()}

    def step(self, action):
        out = self._sim.step(self._all, checked_actions(self.action_space, action)[None])
        obs = out["obs"][0]
        self._path.append(self.pose[:2])
        if self.render_mode == "human":
            self.render()
        return (obs, float(out["reward"][0]), bool(out["terminated"][0]), bool(out["truncated"][0]), self._info())

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._renderer_for(SolarRenderer).draw(self._sim, 0, self._path)

    def close(self) -> None:
        self._close_renderer()

