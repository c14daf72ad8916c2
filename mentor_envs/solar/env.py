"""The energy-autonomy task: a solar UGV explores a campus and keeps its battery up."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mentor_envs.actions import checked_actions
from mentor_envs.navigation import scenario_option
from mentor_envs.rendering import RendererOwner
from mentor_envs.solar.campus import CampusSuite
from mentor_envs.solar.rendering import SolarRenderer
from mentor_envs.solar.robot import SOLAR_UGV
from mentor_envs.solar.simulation import SolarSimulator
from mentor_envs.solar.task import V0_OPTIONS, SolarParams, action_space, resolve_campus_suite

__all__ = ["SolarExplorationEnv", "SolarExplorationV0Env", "SolarExplorationMOEnv", "make_params", "RENDER_FPS",
           "V1_SUITES", "V0_SUITES", "REWARD_COMPONENTS"]

RENDER_FPS = 10
#: The suite names v1 accepts (built-in suites of the same names).
V1_SUITES = {"train": "train", "validation": "validation", "unseen": "unseen"}
#: The suite names v0 accepts: its train suite is the built-in ``"train-v0"``.
V0_SUITES = {"train": "train-v0", "unseen": "unseen"}
#: The MO variant's reward components, in order (their weighted sum with ``(k_task, k_map)``
#: is the scalar reward).
REWARD_COMPONENTS = ("task_progress", "uncertainty_reduction")


def make_params(**kwargs) -> SolarParams:
    """:class:`SolarParams` from the env's keyword arguments (``ValueError`` naming a bad one);
    ``battery=None`` and ``belief=None`` take the defaults."""
    if kwargs.get("battery", 0) is None:
        kwargs.pop("battery")
    if "belief" in kwargs and kwargs["belief"] is None:
        kwargs["belief"] = {}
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
    ``mentor/SolarExploration-v1`` is this class with its defaults; ``-v0`` is
    :class:`SolarExplorationV0Env`. Models and defaults: ``docs/solar.md``.

    ## Action Space

    ``Box(-1, 1, (3,))`` float32, normalised (values outside are clipped; NaN, infinite
    or misshapen actions raise ``ValueError``):

    | Num | Action    | Maps to | Unit | |
    |-----|-----------|---------|------|-|
    | 0   | rotate    | ``target bearing + a0 * pi/2`` | rad | turn in place first (1) |
    | 1   | translate | ``(a1 + 1) / 2 * 50`` | m | then drive straight (2) |
    | 2   | panel     | ``a2 > 0`` | - | > 0: open the panel (or keep it open) and stand still; <= 0: fold it, then move |

    (1) ``steering="absolute"`` (v0): ``a0 * pi`` from the heading; a turn is refused if the
    turned body would touch a building or the edge (with ``turning_room``, v1's default,
    drives keep the turning circle clear, so no turn is refused). (2) Below 0.5 m (``a1 < -0.98``) no
    move is made, and with ``"target"`` steering no turn either: the robot stands still.
    The target bearing is the coverage target's of the last observation (terms 16, 17), so
    ``a0 = 0`` heads for it. A step lasts ``decision_s`` (120 s) of simulated time
    whatever is done. A move with the panel (partly) open folds it first:
    ``panel * transition_s`` seconds (30 s from fully open) of the step pass, with the
    actuator's draw, before the robot moves; the turn (pi/2 rad/s) and the drive
    (0.5 m/s) are cut to the time left. A drive stops 0.05 m short of a building or the
    campus's edge (``info["collisions"]`` counts it). The panel harvests only during the
    part of a step in which it is fully open and the robot stands still.

    ## Observation Space

    ``Box(25,)`` float32 with the defaults, always inside its bounds (terms are clipped;
    ``mentor_envs.solar.task.observation_terms(params)`` lists them for any settings):

    | Index  | Observation | Range | Unit / scale |
    |--------|-------------|-------|--------------|
    | 0      | state of charge, charge / capacity | [0, 1] | - |
    | 1      | margin over the threshold, (charge - threshold) / capacity | [-0.2, 0.8] | - |
    | 2      | panel position (0 folded, 1 open) | [0, 1] | - |
    | 3, 4   | time of day, sin and cos of 2 pi clock / 24 h (local time) | [-1, 1] | - |
    | 5      | irradiance measured on the panel plane at the robot now | [0, 1.5] | 1000 W/m^2 |
    | 6, 7   | clear-sky irradiance on the open panel now and in one hour | [0, 1.5] | 1000 W/m^2 |
    | 8-15   | rangefinders, reading / 12 m, counter-clockwise from straight ahead every 45 deg | [0, 1] | - |
    | 16, 17 | coverage target: cos, sin of its bearing from the heading (0, 0 if nothing is left) | [-1, 1] | - |
    | 18     | its reach, ``exp(-d / 20 m)``, d the distance to its first uncovered cell | [0, 1] | - |
    | 19     | its gain: uncovered task cells on its ray / 26 | [0, 1] | - |
    | 20, 21 | nearest unfinished task region: cos, sin of its centre's bearing (0, 0 if none) | [-1, 1] | - |
    | 22     | its edge distance, ``exp(-d / 20 m)`` (1 inside, 0 if none) | [0, 1] | - |
    | 23     | its completion (1 if none) | [0, 1] | - |
    | 24     | task completion so far | [0, 1] | - |

    ``pose_terms=True`` adds the campus position and the heading (4 entries after term 7),
    ``belief_terms=True`` the belief's mean and standard deviation at 9 points around the
    robot (18 entries at the end); ``docs/solar.md`` lists every layout.

    The coverage target is the best of 12 rays of 50 m (every 30 deg from straight ahead)
    through the 2 m coverage cells: the ray that passes the most task cells not yet
    covered before it meets a building or the campus's edge; with no such cell within
    reach, the nearest unfinished region's centre (its gain 0, its reach the region's).
    The measurement is the clear-sky fraction ``f = I / I_clear`` plus Gaussian noise
    (``noise_std`` 0.05) while the sun is up (clear-sky panel irradiance > 10 W/m^2);
    term 5 is ``max(f, 0) * I_clear``. Bounds of term 1 follow the battery's threshold.

    ## Rewards

    ``K_T * (change of the task completion) + K_M * (drop of the map uncertainty by this
    step's measurement) / U0`` with ``K_T = k_task = 1``, ``K_M = k_map = 0.05`` and ``U0``
    the prior's uncertainty: a day's task term is at most 1, its map term 2.5-5.4 times
    ``k_map``, so task completion is the primary term. The battery is not in the reward:
    it is the cost. Task completion is the mean over the campus's task regions of their
    coverage: the share of a region's 2 m cells whose centres lie in the disc that the
    robot's centre has passed through. The map uncertainty ``U`` is the belief's mean
    predictive variance over the campus; while the sun is up the belief relaxes towards
    its prior (a stationary process with time constant ``belief_memory_s``, 1 h: clouds
    move and change), so ``U`` creeps back to ``U0`` and measuring again later is
    rewarded again. :class:`SolarExplorationMOEnv` returns the two terms unweighted.

    ## Cost

    ``info["cost"]`` (Safety-Gymnasium's convention): 1 for a decision that ends with the
    charge under the threshold, 0 otherwise; when the battery empties, the decisions left
    in the day are added at that step. ``info["episode_cost"]`` is its sum so far, the
    episode's at its end: 0 exactly when the battery constraint held.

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
    ``cost`` and ``episode_cost`` (above), ``task_completion`` (mean coverage in [0, 1]),
    ``tasks_finished`` (regions at 90 % coverage), ``uncertainty_reduction`` (sum of the
    measurements' drops of U / U0, what the map reward adds up to), ``map_uncertainty``
    (U / U0 now, in (0, 1]), ``charge_wh``, ``soc``, ``min_charge_wh``,
    ``constraint_violation`` (the deficit under the threshold integrated over time,
    ``sum max(0, threshold - charge) / capacity * dt`` in hours, an empty battery counting
    as charge 0 until the episode's end: 0 exactly when the constraint held),
    ``violation_time_s`` (time under the threshold), ``violation_depth_wh`` (threshold -
    minimum charge, if positive), the energy books ``energy_harvested_wh =
    energy_consumed_wh + energy_loss_wh + energy_spilled_wh + charge_wh -
    energy_initial_wh`` (and ``energy_unmet_wh``), ``panel``, ``irradiance`` (W/m^2),
    ``clock_s`` (seconds since local midnight of the scenario's date), ``collisions``,
    ``distance_m``, ``battery_empty`` and ``is_success``: the constraint held so far
    (violation 0) and task completion >= ``success_completion`` (0.5).

    ## Arguments

    ```python
    gymnasium.make("mentor/SolarExploration-v1", scenarios="train", decision_s=120.0,
                   episode_hours=24.0, k_task=1.0, k_map=0.05, success_completion=0.5,
                   task_cell_m=2.0, task_done=0.9, belief_memory_s=3600.0, battery=None,
                   belief=None, steering="target", target_terms=True, pose_terms=False,
                   belief_terms=False, near_field_m=20.0, turning_room=True, render_mode=None)
    ```

    ``scenarios``: ``"train"``, ``"validation"``, ``"unseen"`` or a :class:`CampusSuite`
    (campuses of one size); ``battery``: a :class:`~mentor_envs.solar.battery.BatteryParams`
    or a dict of its fields; ``belief``: keyword arguments of
    :class:`~mentor_envs.solar.belief.SolarBelief`; the others as in
    :class:`~mentor_envs.solar.task.SolarParams`. ``render_mode``: ``"rgb_array"`` (a
    720 x 600 x 3 frame) or ``"human"`` (pygame window).

    ## Version History

    * v1: the coverage target in the observation and as the steering's reference, drives
      that keep room to turn,
      near-field distances, no pose or belief terms by default, ``k_map`` 0.05, the cost
      in ``info``, a wider train suite and a validation suite.
    * v0: initial version (:class:`SolarExplorationV0Env`).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": RENDER_FPS}
    #: What a trained policy is reported on (:mod:`mentor_envs.catalog`): every scenario-day
    #: of these suites, and these final-info values.
    report_suites = ("train", "validation", "unseen")
    #: What ``mentor plot`` draws of a policy trained here (mentor_envs.catalog.policy_figures).
    policy_figures = "mentor_envs.solar.figures"
    report_info_keys = ("is_success", "task_completion", "uncertainty_reduction", "constraint_violation",
                        "min_charge_wh", "episode_cost")
    #: The suite names ``scenarios`` accepts, and the built-in suite each stands for.
    suite_names = V1_SUITES
    #: The env id this class is registered as (the version a saved model names).
    env_id = "mentor/SolarExploration-v1"

    def __init__(self, scenarios: CampusSuite | str = "train", decision_s: float = 120.0,
                 episode_hours: float = 24.0, k_task: float = 1.0, k_map: float = 0.05,
                 success_completion: float = 0.5, task_cell_m: float = 2.0, task_done: float = 0.9,
                 belief_memory_s: float = 3600.0, battery=None, belief: dict | None = None,
                 steering: str = "target", target_terms: bool = True, pose_terms: bool = False,
                 belief_terms: bool = False, near_field_m: float = 20.0, turning_room: bool = True,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.params = make_params(decision_s=decision_s, episode_hours=episode_hours, k_task=k_task, k_map=k_map,
                                  success_completion=success_completion, task_cell_m=task_cell_m,
                                  task_done=task_done, belief_memory_s=belief_memory_s, battery=battery,
                                  belief=belief, steering=steering, target_terms=target_terms,
                                  pose_terms=pose_terms, belief_terms=belief_terms, near_field_m=near_field_m,
                                  turning_room=turning_room)
        self.robot = SOLAR_UGV
        self.scenarios = resolve_campus_suite(scenarios, self.suite_names)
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
        return (obs, self._reward(out), bool(out["terminated"][0]), bool(out["truncated"][0]), self._info())

    def _reward(self, out):
        """The step's reward from the simulator's step: the scalar one."""
        return float(out["reward"][0])

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self._renderer_for(SolarRenderer).draw(self._sim, 0, self._path)

    def close(self) -> None:
        self._close_renderer()



class SolarExplorationV0Env(SolarExplorationEnv):
    """``mentor/SolarExploration-v0``: :class:`SolarExplorationEnv` with v0's settings
    (:data:`~mentor_envs.solar.task.V0_OPTIONS`: absolute steering, the pose, task and
    belief terms, 42 entries, ``k_map`` 1) and v0's train suite; the dynamics are v1's.
    Kept registered so that v0 models and results replay unchanged; new work uses v1."""

    report_suites = ("train", "unseen")
    report_info_keys = ("is_success", "task_completion", "uncertainty_reduction", "constraint_violation",
                        "min_charge_wh")
    suite_names = V0_SUITES
    env_id = "mentor/SolarExploration-v0"

    def __init__(self, scenarios: CampusSuite | str = "train", **kwargs) -> None:
        super().__init__(scenarios, **{**V0_OPTIONS, **kwargs})


class SolarExplorationMOEnv(SolarExplorationEnv):
    """``mentor/SolarExplorationMO-v1``: v1 with MO-Gymnasium's vector reward.

    ``step`` returns a float32 ``(2,)`` reward, :data:`REWARD_COMPONENTS`: the task
    completion's change and the map uncertainty's drop / U0, unweighted; their sum
    weighted by ``(k_task, k_map)`` is v1's scalar reward. ``reward_space`` and
    ``reward_dim`` follow MO-Gymnasium, so its wrappers (``LinearReward``,
    ``MORecordEpisodeStatistics``, ...) and MORL libraries run on it.
    """

    env_id = "mentor/SolarExplorationMO-v1"
    reward_dim = len(REWARD_COMPONENTS)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # The task term gains at most the whole completion in a step; the map term at
        # most the prior's uncertainty (U / U0 <= 1); both can be negative only by rounding.
        self.reward_space = spaces.Box(low=np.array([-1.0, -1.0], dtype=np.float32),
                                       high=np.array([1.0, 1.0], dtype=np.float32), dtype=np.float32)

    @property
    def reward_weights(self) -> np.ndarray:
        """``(k_task, k_map)``: the weights that make the scalar v1 reward from the vector one."""
        return np.array([self.params.k_task, self.params.k_map], dtype=np.float32)

    def _reward(self, out) -> np.ndarray:
        return np.array([out["task_reward"][0], out["map_reward"][0]], dtype=np.float32)
