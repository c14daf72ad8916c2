"""The solar exploration task's parameters, action and observation spaces, and suites.

Shared by :class:`~mentor_envs.solar.env.SolarExplorationEnv`, its vector env and the
batched core :class:`~mentor_envs.solar.simulation.SolarSimulator`; ``docs/solar.md``
gives the reasons for the defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np
from gymnasium import spaces

from mentor_envs.robots import RobotSpec
from mentor_envs.solar.battery import BatteryParams
from mentor_envs.solar.campus import BUILTIN_SUITES, CampusSuite

__all__ = ["SolarParams", "OBSERVATION_TERMS", "V0_OPTIONS", "PATTERN", "observation_terms", "observation_space",
           "action_space", "resolve_campus_suite", "observation_size", "INFO_KEYS", "IRRADIANCE_SCALE",
           "scale_actions", "STEERINGS", "STEER_RANGE", "TARGET_RAYS", "term_slices"]

#: Irradiances in the observation are divided by this, W/m^2 (standard test conditions).
IRRADIANCE_SCALE = 1000.0
#: The observation's irradiance terms are clipped to ``[0, IRRADIANCE_MAX]`` (x 1000 W/m^2).
IRRADIANCE_MAX = 1.5
#: The belief's mean in the observation is clipped to this range (clear-sky fraction).
BELIEF_MEAN_RANGE = (-0.5, 1.5)
#: The belief's standard deviation in the observation is clipped to ``[0, BELIEF_STD_MAX]``.
BELIEF_STD_MAX = 2.0
#: Where the belief is read, in the robot's frame (m; +x forward, +y left): the robot's
#: own point, then rings of four at 30 m and 75 m (about one and two RBF spacings on a
#: 300 m campus with 8 functions a side) ahead, left, behind and right.
PATTERN = np.array([(0.0, 0.0), (30.0, 0.0), (0.0, 30.0), (-30.0, 0.0), (0.0, -30.0),
                    (75.0, 0.0), (0.0, 75.0), (-75.0, 0.0), (0.0, -75.0)])
PATTERN.setflags(write=False)

#: What each observation term holds: (name, entries). :func:`observation_terms` picks
#: and orders them for a :class:`SolarParams`; the sensors' count is the robot's.
_TERM_SIZES = {
    "soc": 1,                   # state of charge, charge / capacity, [0, 1]
    "margin": 1,                # (charge - threshold) / capacity, [-threshold/capacity, 1 - threshold/capacity]
    "panel": 1,                 # panel position, 0 folded .. 1 open
    "time_of_day": 2,           # sin, cos of 2 pi * local clock / 24 h
    "irradiance": 1,            # measured irradiance on the (open) panel now, / 1000 W/m^2
    "clear_sky": 2,             # clear-sky irradiance on the open panel now and in an hour, / 1000 W/m^2
    "pose": 4,                  # x / W, y / H, cos(heading), sin(heading)
    "sensors": 8,               # rangefinder readings / sensor range, [0, 1]
    "target": 4,                # coverage target: cos, sin of its bearing from the heading, its reach, its gain
    "task": 4,                  # nearest unfinished task: cos, sin of its bearing, its edge distance, its completion
    "progress": 1,              # task completion so far (mean coverage of the regions), [0, 1]
    "belief_mean": len(PATTERN),  # the belief's mean at PATTERN (clear-sky fraction)
    "belief_std": len(PATTERN),   # the belief's standard deviation there
}

#: ``mentor/SolarExploration-v0``'s observation terms in order: (name, entries).
OBSERVATION_TERMS = tuple((name, _TERM_SIZES[name]) for name in (
    "soc", "margin", "panel", "time_of_day", "irradiance", "clear_sky", "pose", "sensors", "task",
    "belief_mean", "belief_std"))

#: The settings that make the env ``mentor/SolarExploration-v0`` (its observation, its
#: absolute steering and its reward weights); v1's are :class:`SolarParams`'s defaults.
V0_OPTIONS = {"k_map": 1.0, "steering": "absolute", "target_terms": False, "pose_terms": True,
              "belief_terms": True, "near_field_m": 0.0, "turning_room": False}

#: Steering modes: ``"target"`` turns relative to the coverage target's bearing, ``"absolute"``
#: relative to the heading.
STEERINGS = ("target", "absolute")
#: In ``"target"`` steering, ``a0 = +-1`` turns this far (rad) off the target's bearing.
STEER_RANGE = 0.5 * math.pi
#: Directions (evenly spaced from straight ahead) of the rays the coverage target is chosen among.
TARGET_RAYS = 12

#: ``info`` keys on every step (and their meaning in docs/solar.md).
INFO_KEYS = ("cost", "episode_cost", "task_completion", "tasks_finished", "uncertainty_reduction", "map_uncertainty", "charge_wh",
             "soc", "min_charge_wh", "constraint_violation", "violation_time_s", "violation_depth_wh",
             "energy_harvested_wh", "energy_consumed_wh", "energy_loss_wh", "energy_spilled_wh",
             "energy_unmet_wh", "energy_initial_wh", "panel", "irradiance", "clock_s", "collisions",
             "distance_m", "battery_empty", "is_success")


def _positive(name: str, value, allow_zero: bool = False) -> float:
    v = float(value)
    if not (math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)):
        raise ValueError(f"{name} must be a finite number {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


@dataclass(frozen=True)
class SolarParams:
    """The task's parameters (the env's keyword arguments of the same names).

    :param decision_s: simulated seconds per step (> 0; default 120: a day is 720 steps).
    :param episode_hours: simulated hours per episode (> 0; default 24, one day-night cycle).
    :param k_task: weight ``K_T`` of the task progress in the reward (>= 0; default 1).
    :param k_map: weight ``K_M`` of the uncertainty reduction in the reward (>= 0; default
        0.05, so that the map term, 2.5-5.4 a day at weight 1, stays below the task term's
        at most 1: task completion is the primary term; v0: 1).
    :param success_completion: task completion that, with the battery constraint held all
        episode, makes ``is_success`` (in [0, 1]; default 0.5).
    :param task_cell_m: side of the coverage cells of the task regions, m (> 0; default 2).
    :param task_done: a task region counts as finished at this coverage (in (0, 1]; default 0.9).
    :param belief_memory_s: how long a measurement stays fresh: while the sun is up the
        belief relaxes to the prior by ``a = exp(-decision_s / belief_memory_s)`` a step
        (> 0; default 3600 s, the clouds' evolution time).
    :param battery: a :class:`BatteryParams` or a dict of its fields.
    :param belief: keyword arguments of :class:`~mentor_envs.solar.belief.SolarBelief`
        (``basis_per_side``, ``length_scale``, ``prior_mean``, ``prior_std``, ``noise_std``,
        ``grid_per_side``); ``noise_std`` is also the measurement noise's standard deviation.
    :param steering: ``"target"`` (default): the rotation is ``target bearing + a0 *
        STEER_RANGE``; ``"absolute"`` (v0): ``a0 * pi`` from the heading.
    :param target_terms: observe the coverage target and the task completion so far
        (default True; v0: False).
    :param pose_terms: observe the campus position and the heading (default False; v0: True).
    :param belief_terms: observe the belief's mean and standard deviation around the robot
        (default False; v0: True). The belief is kept and measured either way (the map
        reward and ``uncertainty_reduction``); only reading it for the observation costs.
    :param turning_room: straight moves keep the robot's turning circle (its body's
        half-diagonal, 0.25 m) clear of buildings and the campus's edge, so that every pose
        it reaches can turn to any heading (default True; v0: False, where only the body is
        swept and a robot driven along a wall could be left unable to turn).
    :param near_field_m: distances in the target and task terms are observed as
        ``exp(-d / near_field_m)`` (1 at the target, 0.29 at 25 m; default 20 m);
        0 (v0): ``d / campus diagonal``.
    """

    decision_s: float = 120.0
    episode_hours: float = 24.0
    k_task: float = 1.0
    k_map: float = 0.05
    success_completion: float = 0.5
    task_cell_m: float = 2.0
    task_done: float = 0.9
    belief_memory_s: float = 3600.0
    battery: BatteryParams = field(default_factory=BatteryParams)
    belief: dict = field(default_factory=dict)
    steering: str = "target"
    target_terms: bool = True
    pose_terms: bool = False
    belief_terms: bool = False
    near_field_m: float = 20.0
    turning_room: bool = True

    def __post_init__(self) -> None:
        for name in ("decision_s", "episode_hours", "task_cell_m", "belief_memory_s"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("k_task", "k_map"):
            object.__setattr__(self, name, _positive(name, getattr(self, name), allow_zero=True))
        if not 0.0 <= float(self.success_completion) <= 1.0:
            raise ValueError(f"success_completion must be in [0, 1], got {self.success_completion!r}")
        if not 0.0 < float(self.task_done) <= 1.0:
            raise ValueError(f"task_done must be in (0, 1], got {self.task_done!r}")
        object.__setattr__(self, "success_completion", float(self.success_completion))
        object.__setattr__(self, "task_done", float(self.task_done))
        battery = self.battery
        if isinstance(battery, dict):
            unknown = set(battery) - {f.name for f in fields(BatteryParams)}
            if unknown:
                raise ValueError(f"battery has unknown fields {sorted(unknown)}; allowed: "
                                 f"{[f.name for f in fields(BatteryParams)]}")
            battery = BatteryParams(**battery)
        if not isinstance(battery, BatteryParams):
            raise ValueError(f"battery must be a BatteryParams or a dict of its fields, got {self.battery!r}")
        object.__setattr__(self, "battery", battery)
        allowed = {"basis_per_side", "length_scale", "prior_mean", "prior_std", "noise_std", "grid_per_side"}
        if not isinstance(self.belief, dict) or set(self.belief) - allowed:
            raise ValueError(f"belief must be a dict with keys among {sorted(allowed)}, got {self.belief!r}")
        object.__setattr__(self, "belief", dict(self.belief))
        if self.steering not in STEERINGS:
            raise ValueError(f"steering must be one of {STEERINGS}, got {self.steering!r}")
        for name in ("target_terms", "pose_terms", "belief_terms", "turning_room"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
            object.__setattr__(self, name, bool(getattr(self, name)))
        object.__setattr__(self, "near_field_m", _positive("near_field_m", self.near_field_m, allow_zero=True))

    @property
    def episode_steps(self) -> int:
        """Steps per episode: ``ceil(episode_hours * 3600 / decision_s)`` (720 by default)."""
        return math.ceil(self.episode_hours * 3600.0 / self.decision_s - 1e-9)


def resolve_campus_suite(scenarios, names: dict[str, str] | None = None) -> CampusSuite:
    """A :class:`CampusSuite` from a built-in name or a suite; its campuses must share one
    size (the belief's basis is laid out over it). ``names`` maps the names an env accepts
    to built-in suites (v0's ``"train"`` is ``"train-v0"``); default every built-in name."""
    if isinstance(scenarios, str):
        table = names if names is not None else {n: n for n in BUILTIN_SUITES}
        if scenarios not in table:
            raise ValueError(f"scenarios must be one of {tuple(table)} or a CampusSuite, got {scenarios!r}")
        suite = CampusSuite.builtin(table[scenarios])
    elif isinstance(scenarios, CampusSuite):
        suite = scenarios
    else:
        raise ValueError(f"scenarios must be one of {BUILTIN_SUITES if names is None else tuple(names)} "
                         f"or a CampusSuite, got {scenarios!r}")
    if len({c.size for c in suite.campuses}) != 1:
        raise ValueError(f"scenarios must hold campuses of one size, got {sorted({c.size for c in suite.campuses})}")
    return suite


def observation_terms(params: SolarParams | None = None, robot: RobotSpec | None = None) -> tuple[tuple[str, int], ...]:
    """The observation's terms in order, ``(name, entries)``, for ``params`` (default: v1's)
    and ``robot`` (its sensor count; default the solar UGV's 8)."""
    p = params if params is not None else SolarParams()
    names = ["soc", "margin", "panel", "time_of_day", "irradiance", "clear_sky"]
    names += ["pose"] * p.pose_terms + ["sensors"] + ["target"] * p.target_terms + ["task"]
    names += ["progress"] * p.target_terms + ["belief_mean", "belief_std"] * p.belief_terms
    n_sensors = robot.n_sensors if robot is not None else _TERM_SIZES["sensors"]
    return tuple((name, n_sensors if name == "sensors" else _TERM_SIZES[name]) for name in names)


def term_slices(terms: tuple[tuple[str, int], ...]) -> dict[str, slice]:
    """Each term's slice of the flat observation."""
    out, start = {}, 0
    for name, n in terms:
        out[name] = slice(start, start + n)
        start += n
    return out


def observation_size(robot: RobotSpec, params: SolarParams | None = None) -> int:
    return sum(n for _, n in observation_terms(params, robot))


def observation_space(robot: RobotSpec, params: SolarParams) -> spaces.Box:
    """The flat observation (float32), bounds term by term as in :func:`observation_terms`."""
    battery = params.battery
    thr = battery.threshold_wh / battery.capacity_wh
    p = len(PATTERN)
    bounds = {"soc": ([0.0], [1.0]), "margin": ([-thr], [1.0 - thr]), "panel": ([0.0], [1.0]),
              "time_of_day": ([-1.0] * 2, [1.0] * 2), "irradiance": ([0.0], [IRRADIANCE_MAX]),
              "clear_sky": ([0.0] * 2, [IRRADIANCE_MAX] * 2), "pose": ([0.0, 0.0, -1.0, -1.0], [1.0] * 4),
              "sensors": ([0.0] * robot.n_sensors, [1.0] * robot.n_sensors),
              "target": ([-1.0, -1.0, 0.0, 0.0], [1.0] * 4), "task": ([-1.0, -1.0, 0.0, 0.0], [1.0] * 4),
              "progress": ([0.0], [1.0]), "belief_mean": ([BELIEF_MEAN_RANGE[0]] * p, [BELIEF_MEAN_RANGE[1]] * p),
              "belief_std": ([0.0] * p, [BELIEF_STD_MAX] * p)}
    low = [v for name, _ in observation_terms(params, robot) for v in bounds[name][0]]
    high = [v for name, _ in observation_terms(params, robot) for v in bounds[name][1]]
    return spaces.Box(np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32)


def action_space(robot: RobotSpec) -> spaces.Box:
    """``Box([-1, 1]^3)`` float32: the rotation (``"target"`` steering: ``target bearing +
    a0 * STEER_RANGE``; ``"absolute"``: ``a0 * pi`` rad, the robot's rotate range scaled),
    translate ``(a1 + 1) / 2`` of the robot's longest move (below its shortest: none), and
    the panel command (``a2 > 0``: open the panel and stand still; ``<= 0``: fold it and
    move). Normalised, as Gymnasium's checker and SB3 recommend."""
    return spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)


def scale_actions(robot: RobotSpec, actions: np.ndarray, steering: str = "absolute",
                  target_bearing: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rotate rad, translate m, open)`` from ``(b, 3)`` normalised actions (clipped);
    ``"target"`` steering turns from ``target_bearing`` ``(b,)`` (rad from the heading),
    wrapped to ``[-pi, pi)``."""
    a = np.clip(np.asarray(actions, dtype=np.float64).reshape(-1, 3), -1.0, 1.0)
    if steering == "target":
        rotate = np.mod(target_bearing + a[:, 0] * STEER_RANGE + math.pi, 2.0 * math.pi) - math.pi
    else:
        low, high = robot.rotate_range
        rotate = low + (a[:, 0] + 1.0) * 0.5 * (high - low)
    translate = (a[:, 1] + 1.0) * 0.5 * robot.translate_range[1]
    return rotate, translate, a[:, 2] > 0.0
