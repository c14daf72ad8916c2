"""A hand-written reference controller for the energy task (``mentor/SolarExploration-v1``,
and v0's layout): the yardstick every learner on it must beat.

:class:`SolarReferenceController` has SB3's ``predict`` (one observation or a batch), so
:func:`mentor_trainer.evaluation.assessment.assess`, :func:`~mentor_trainer.evaluation.assessment.evaluate_seeded`
and :mod:`baselines.compare` run it like any trained policy. It reads only the
observation (the terms of :func:`mentor_envs.solar.task.observation_terms` for the env's
settings) and keeps no state between calls: its charging hysteresis is carried by the
panel term (an open panel means "charging"), so a batch may shrink or reorder between calls.

The rule, in order of priority, per robot:

1. **Night** (clear-sky irradiance on the panel below :attr:`useful_irradiance`): stand
   still with the panel folded; only the always-on draw is paid.
2. **Charging** (the sun is up and the charge margin over the threshold is low): stop
   and open the panel; if the spot is shaded (measured irradiance under
   :data:`SHADE_FRACTION` of the clear-sky one) and a pattern point of the belief is
   believed sunnier by :data:`RELOCATE_GAIN`, first drive to that point (an open panel
   moves only where it no longer covers the standing draw). "Low" is a
   hysteresis on the margin: a folded panel starts charging under :data:`LOW_MARGIN`,
   an open one keeps charging until :data:`HIGH_MARGIN`. In the evening (the clear-sky
   irradiance an hour ahead below :data:`EVENING_CLEAR` and falling) both become
   :data:`FULL_MARGIN`: the pack is topped up for the night.
3. **Exploring** (otherwise). With the coverage target in the observation (v1), greedy
   coverage: drive the longest move along the target's ray (the ray through the most
   uncovered task cells), or, when no ray gains, towards the nearest unfinished region's
   edge. Without it (v0's layout), drive towards the nearest unfinished task region and,
   near and inside it, cross it on chords whose offset from its centre's bearing changes
   every decision (a golden-ratio sequence of the decision index read from the clock),
   so that the crossings cover the disc. Either way the proximity sensors steer round
   buildings; with every region finished, stand and charge.

Relocating out of a shadow needs the belief terms (``belief_terms=True``, v0's layout);
without them the controller charges where it stands.

Thresholds follow the env's defaults (:class:`~mentor_envs.solar.battery.BatteryParams`,
:data:`~mentor_envs.solar.robot.SOLAR_UGV`); ``docs/solar.md`` ("Reference controller")
gives the reasons beside each constant here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mentor_envs.solar.battery import BatteryParams
from mentor_envs.solar.robot import SOLAR_UGV
from mentor_envs.solar.task import IRRADIANCE_SCALE, PATTERN, STEER_RANGE, SolarParams, observation_terms, term_slices

__all__ = ["SolarReferenceController", "LOW_MARGIN", "HIGH_MARGIN", "FULL_MARGIN", "EVENING_CLEAR",
           "SHADE_FRACTION", "RELOCATE_GAIN", "USEFUL_SAFETY", "NEAR_TASK_M", "CHORD_M", "CHORD_OFFSET",
           "CLEAR_AHEAD_M"]

#: Start charging below this margin (charge - threshold) / capacity: 30 Wh over a 20 Wh
#: threshold on the default pack, more than eight hours of the always-on draw (3.5 W), so
#: a cloudy spell or a shaded street between the decision and the panel still leaves the
#: threshold unbroken. The four levels were chosen on the train and validation suites
#: of v1 (the most scenario-days with the constraint held), never on unseen.
LOW_MARGIN = 0.30
#: Keep charging (panel open) until this margin: 80 Wh on the default pack. Well above
#: :data:`LOW_MARGIN`, so the robot does not flap between charging and driving every
#: decision, and below full, where the charge controller spills the surplus.
HIGH_MARGIN = 0.60
#: The evening target: a night at the always-on draw with no useful sun lasts up to
#: 14 h in spring at 43 N (49 Wh); topping up to 100 Wh before dusk keeps 20 Wh of
#: reserve with margin to spare, and the last hours of weak sun add little exploration.
FULL_MARGIN = 0.80
#: The evening: the clear-sky irradiance on the open panel an hour ahead is below this
#: (x 1000 W/m^2) and lower than now. At 43 N it falls under 600 W/m^2 about five hours
#: before sunset in spring and summer: a cloudy afternoon's weaker sun needs that long to
#: fill the pack from the daytime hysteresis band, and in early spring, with a weaker sun
#: and a longer night, the whole afternoon is evening.
EVENING_CLEAR = 0.60
#: A spot is shaded when the measured irradiance is below this share of the clear-sky
#: one: a building's shadow leaves the diffuse part only (typically 10-30 %), while
#: fair-weather clouds leave more than half (the linear cloud-cover rule keeps at least 35 %).
SHADE_FRACTION = 0.5
#: Move to a pattern point only if its pessimistic belief (mean - std) beats the measured
#: clear-sky fraction here by this much: an unmeasured point (prior 0.75 - 0.25) beats a
#: shadow's diffuse share but not a uniformly cloudy sky.
RELOCATE_GAIN = 0.2
#: The irradiance is useful when the panel's stored output exceeds this many times the
#: always-on draw (idle + sensing): below it, opening the panel does not cover the standing robot.
USEFUL_SAFETY = 1.2
#: Within this distance (m) of a task region's edge the robot starts crossing it on chords.
NEAR_TASK_M = 10.0
#: How far past a region's edge a crossing aims (m): a chord of a 8-16 m disc, and then out.
CHORD_M = 25.0
#: The largest offset (rad) of a crossing from the centre's bearing: 60 degrees keeps
#: every chord inside the disc for a robot at its edge, and spreads the chords over it.
CHORD_OFFSET = math.radians(60.0)
#: A direction is clear when its rangefinder sees nothing nearer than this (m); a blocked
#: move turns to the clear sensor direction nearest the wanted one.
CLEAR_AHEAD_M = 6.0

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


class SolarReferenceController:
    """The rule of this module as a policy with SB3's ``predict``.

    :param battery: the env's battery (its capacity and loads set the useful-irradiance
        level); default :class:`BatteryParams`'s defaults, the env's.
    :param extent: the campus's ``(W, H)`` in metres (the built-in suites' 300 m x 300 m).
    :param decision_s: the env's decision interval, s (only to count decisions from the clock).
    :param params: the env's :class:`~mentor_envs.solar.task.SolarParams` (its observation
        layout and steering); default v1's. :meth:`for_env` reads them from an env.
    """

    #: No trained weights, so no network: :func:`baselines.policy_size.policy_size`
    #: counts network FLOPs only and reports ``(0, 0)`` for it; the rule's own work (a few
    #: dozen comparisons, differences and angle functions per action) is not counted.
    parameters = 0
    flops = 0
    #: Steps the controller trained for (none), as an SB3 model's ``num_timesteps``.
    num_timesteps = 0

    def policy_size(self) -> tuple[int, int]:
        """``(parameters, FLOPs)`` of :func:`baselines.policy_size.policy_size`: ``(0, 0)``."""
        return self.parameters, self.flops

    def __init__(self, battery: BatteryParams | None = None, extent: tuple[float, float] = (300.0, 300.0),
                 decision_s: float = 120.0, params: SolarParams | None = None) -> None:
        if params is not None and not isinstance(params, SolarParams):
            raise ValueError(f"params must be a SolarParams, got {params!r}")
        self.params = params if params is not None else SolarParams()
        self.terms = term_slices(observation_terms(self.params, SOLAR_UGV))
        self.obs_size = max(t.stop for t in self.terms.values())
        self.battery = battery or self.params.battery
        if not isinstance(self.battery, BatteryParams):
            raise ValueError(f"battery must be a BatteryParams, got {battery!r}")
        w, h = (float(v) for v in extent)
        if not (w > 0 and h > 0 and math.isfinite(w) and math.isfinite(h)):
            raise ValueError(f"extent must be (W, H) in metres, both > 0, got {extent!r}")
        if not (decision_s > 0 and math.isfinite(decision_s)):
            raise ValueError(f"decision_s must be > 0 seconds, got {decision_s!r}")
        self.extent, self.decision_s = (w, h), float(decision_s)
        self.diagonal = math.hypot(w, h)
        b = self.battery
        stored_per_wm2 = b.panel_area_m2 * b.panel_efficiency * b.charge_efficiency
        draw = b.idle_w + b.sensing_w
        #: Irradiance (x 1000 W/m^2) at which the open panel covers the standing robot's draw.
        self.useful_irradiance = (USEFUL_SAFETY * draw / stored_per_wm2 / IRRADIANCE_SCALE
                                  if stored_per_wm2 > 0 else math.inf)

    @classmethod
    def for_env(cls, env: Any) -> SolarReferenceController:
        """The controller for a solar env instance (its battery, campus size, decision
        interval and observation layout)."""
        sim = getattr(getattr(env, "unwrapped", env), "_sim", None)
        if sim is None:
            raise ValueError(f"env must be a solar exploration env, got {env!r}")
        return cls(battery=sim.params.battery, extent=sim.extent, decision_s=sim.dt, params=sim.params)

    # -- SB3's policy interface -------------------------------------------------------------
    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """``(actions, state)``: ``(3,)`` for one observation, ``(n, 3)`` for a batch; the state is passed through."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs[None, :] if single else obs
        if batch.ndim != 2 or batch.shape[1] != self.obs_size:
            raise ValueError(f"observation must be one solar observation of {self.obs_size} values "
                             f"or a batch of them, got shape {obs.shape} (the controller's layout is "
                             f"{tuple(self.terms)}; SolarReferenceController.for_env(env) reads an env's)")
        actions = self.act(batch).astype(np.float32)
        return (actions[0] if single else actions), state

    # -- the rule ------------------------------------------------------------------------------
    def act(self, obs: np.ndarray) -> np.ndarray:
        """``(n, 3)`` normalised actions for ``(n, obs)`` observations."""
        n = len(obs)
        margin, panel = obs[:, self.terms["margin"]][:, 0], obs[:, self.terms["panel"]][:, 0]
        measured = obs[:, self.terms["irradiance"]][:, 0]
        clear_now, clear_ahead = obs[:, self.terms["clear_sky"]].T

        sun_up = clear_now >= self.useful_irradiance
        evening = (clear_ahead < EVENING_CLEAR) & (clear_ahead < clear_now)
        start_level = np.where(evening, FULL_MARGIN, LOW_MARGIN)
        keep_level = np.where(evening, FULL_MARGIN, HIGH_MARGIN)
        low = np.where(panel > 0.0, margin < keep_level, margin < start_level)

        explore_heading, explore_distance, tasks_left = self._task_move(obs)
        charge = sun_up & (low | ~tasks_left)
        fraction = measured / np.maximum(clear_now, 1e-9)
        shaded = fraction < SHADE_FRACTION
        # An open panel that still covers the draw stays: moving would fold it, and the
        # folded panel would forget the hysteresis's "charging".
        stuck = (panel <= 0.0) | (measured < self.useful_irradiance)
        if "belief_mean" in self.terms:
            spot_heading, spot_distance, spot_score = self._sunniest_point(obs)
            relocate = charge & shaded & stuck & (spot_score > fraction + RELOCATE_GAIN)
        else:
            spot_heading = spot_distance = np.zeros(n)
            relocate = np.zeros(n, dtype=bool)

        heading = np.where(relocate, spot_heading, explore_heading)
        distance = np.where(relocate, spot_distance, explore_distance)
        heading, distance = self._avoid(obs, heading, distance)

        actions = np.zeros((n, 3))
        if self.params.steering == "target":
            # The rotation is taken from the target's bearing: turn by the difference.
            cos_t, sin_t = obs[:, self.terms["target"]][:, 0], obs[:, self.terms["target"]][:, 1]
            off = np.mod(heading - np.arctan2(sin_t, cos_t) + math.pi, 2.0 * math.pi) - math.pi
            actions[:, 0] = np.clip(off / STEER_RANGE, -1.0, 1.0)
        else:
            actions[:, 0] = np.clip(heading / math.pi, -1.0, 1.0)
        actions[:, 1] = np.clip(2.0 * distance / SOLAR_UGV.translate_range[1] - 1.0, -1.0, 1.0)
        actions[:, 2] = -1.0
        still = ~sun_up | (charge & ~relocate)
        actions[still, 0] = 0.0
        actions[still, 1] = -1.0
        actions[charge & ~relocate, 2] = 1.0
        return actions

    def _task_move(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Turn (rad), distance (m) of the exploring move, and whether a region is left."""
        if "target" in self.terms:
            return self._coverage_move(obs)
        cos_b, sin_b, gap, _completion = obs[:, self.terms["task"]].T
        tasks_left = (gap < 1.0) | (np.abs(cos_b) + np.abs(sin_b) > 0.0)
        bearing = np.arctan2(sin_b, cos_b)
        gap_m = self._distance(gap)
        near = gap_m < NEAR_TASK_M
        sin_t, cos_t = obs[:, self.terms["time_of_day"]].T
        step = np.round(np.mod(np.arctan2(sin_t, cos_t), 2.0 * math.pi) / (2.0 * math.pi) * 86400.0 / self.decision_s)
        # A low-discrepancy (golden-ratio) sequence over the decisions spreads the chords evenly.
        offset = CHORD_OFFSET * (2.0 * np.mod(step * _GOLDEN, 1.0) - 1.0)
        heading = np.where(near, bearing + offset, bearing)
        distance = np.where(near, gap_m + CHORD_M, gap_m + 1.0)
        heading = np.mod(heading + math.pi, 2.0 * math.pi) - math.pi
        return heading, np.minimum(distance, SOLAR_UGV.translate_range[1]), tasks_left

    def _distance(self, near: np.ndarray) -> np.ndarray:
        """Metres from a distance term (``exp(-d / near_field_m)``, or ``d / diagonal``)."""
        nf = self.params.near_field_m
        if nf > 0.0:
            return -nf * np.log(np.maximum(near, 1e-12))
        return near * self.diagonal

    def _coverage_move(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Greedy coverage: the longest move along the target's ray; with no ray gaining, to
        just inside the nearest unfinished region's edge."""
        cos_t, sin_t, reach, gain = obs[:, self.terms["target"]].T
        cos_b, sin_b = obs[:, self.terms["task"]][:, 0], obs[:, self.terms["task"]][:, 1]
        tasks_left = (gain > 0.0) | (np.abs(cos_b) + np.abs(sin_b) > 0.0)
        heading = np.arctan2(sin_t, cos_t)
        distance = np.where(gain > 0.0, SOLAR_UGV.translate_range[1], self._distance(reach) + 2.0)
        return heading, np.minimum(distance, SOLAR_UGV.translate_range[1]), tasks_left

    def _sunniest_point(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Turn (rad), distance (m) and pessimistic belief (mean - std) of the best pattern
        point other than the robot's own."""
        score = obs[:, self.terms["belief_mean"]][:, 1:] - obs[:, self.terms["belief_std"]][:, 1:]
        best = np.argmax(score, axis=1)
        points = PATTERN[1:][best]
        return np.arctan2(points[:, 1], points[:, 0]), np.hypot(points[:, 0], points[:, 1]), score[np.arange(len(obs)), best]

    def _avoid(self, obs: np.ndarray, heading: np.ndarray, distance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Steer a move whose direction is blocked nearer than its length to the clear
        sensor direction nearest the wanted one (the simulator stops a blocked move anyway)."""
        readings = obs[:, self.terms["sensors"]] * SOLAR_UGV.sensor_range
        directions = np.asarray(SOLAR_UGV.directions)
        diff = np.abs(np.mod(directions[None, :] - heading[:, None] + math.pi, 2.0 * math.pi) - math.pi)
        nearest = np.argmin(diff, axis=1)
        rows = np.arange(len(obs))
        ahead = readings[rows, nearest]
        blocked = (ahead < SOLAR_UGV.sensor_range) & (ahead < np.minimum(distance, CLEAR_AHEAD_M))
        if not blocked.any():
            return heading, distance
        clear = readings >= CLEAR_AHEAD_M
        # Prefer the clear direction nearest the wanted one; with none clear, the freest one.
        cost = np.where(clear, diff, math.inf)
        pick = np.where(clear.any(axis=1), np.argmin(cost, axis=1), np.argmax(readings, axis=1))
        new_heading = np.mod(directions[pick] + math.pi, 2.0 * math.pi) - math.pi
        new_distance = np.minimum(distance, np.maximum(readings[rows, pick] - 1.0, SOLAR_UGV.translate_range[0]))
        new_distance = np.where(readings[rows, pick] >= SOLAR_UGV.sensor_range, np.minimum(distance, CLEAR_AHEAD_M * 2),
                                new_distance)
        return np.where(blocked, new_heading, heading), np.where(blocked, new_distance, distance)
