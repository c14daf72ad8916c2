"""The robots' batteries and fold-out solar panels, batched, with exact energy books.

Per robot the state is the stored energy ``charge`` (Wh, in ``[0, capacity]``) and the
panel's position ``panel`` in [0, 1] (0 folded, 1 fully open). A step of ``dt`` seconds:

1. The panel moves towards the command (open or close) at ``1 / transition_s`` per
   second; it is *open* only at position 1.
2. Charging: the panel delivers ``area * efficiency * irradiance`` watts (``irradiance``
   the plane-of-array irradiance on the open panel, W/m^2) during the part of the step
   in which it is fully open *and* the robot stands still (``motion == 0``); the charge
   controller passes ``charge_efficiency`` of it into the battery, the rest is the
   conversion loss.
3. Drain: ``idle_w`` always (computer, electronics), ``sensing_w`` while sensing,
   ``driving_w * motion`` for the motion fraction ``motion`` in [0, 1] (e.g.
   ``max(|v| / v_max, |omega| / omega_max)``), and ``actuator_w`` while the panel moves.
4. The net energy is added; above ``capacity`` the surplus is spilled (the controller
   stops charging a full pack), below 0 the part of the demand that could not be
   supplied is recorded as unmet and the charge is 0 (the robot is out of energy).

The books, per robot, are exact to float rounding at every step::

    harvested = consumed + conversion_loss + spilled + (charge - initial_charge)

with ``harvested`` the panel's electrical output, ``consumed`` the drain actually
supplied (demand minus ``unmet``). :class:`BatteryParams` holds the hardware; its
defaults are a 0.4 m solar UGV's (see each field).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["BatteryBank", "BatteryParams"]

SECONDS_PER_HOUR = 3600.0


@dataclass(frozen=True)
class BatteryParams:
    """The battery, panel and loads of a small solar UGV.

    :param capacity_wh: usable pack energy, Wh (> 0). Default 100 Wh: a 4-cell Li-ion
        pack of about 7 Ah at 14.4 V, the largest under IATA's lighter rules for lithium
        batteries (100 Wh), between a TurtleBot3 Waffle's ~20 Wh and Sojourner's 150 Wh.
    :param threshold_wh: the charge the robot must keep, Wh (in ``[0, capacity_wh]``).
        Default 20 Wh: a 20 % reserve, the usual floor that spares a Li-ion pack deep
        discharges.
    :param initial_charge_wh: the charge at reset, Wh (in ``[0, capacity_wh]``); default
        60 Wh, enough for a night at idle but not for a night of driving.
    :param panel_area_m2: the open panels' cell area, m^2 (>= 0). Default 0.2 m^2: two
        fold-out wings of about 0.4 m x 0.25 m on a 0.4 m body (Sojourner carried
        0.22 m^2 of cells).
    :param panel_efficiency: cell efficiency in (0, 1]. Default 0.18: commercial
        monocrystalline silicon modules are rated 17-22 %, flexible ones at the lower end.
    :param charge_efficiency: share of the panel's output stored, in (0, 1]. Default
        0.95: an MPPT charge controller's conversion efficiency.
    :param driving_w: extra draw at full motion, W (>= 0). Default 10 W: a TurtleBot3
        Waffle averages about 10 W.
    :param sensing_w: proximity sensors and the irradiance sensor, W (>= 0). Default 1 W.
    :param idle_w: the always-on draw (computer, radio, controller), W (>= 0). Default
        2.5 W: a single-board computer at idle.
    :param actuator_w: the panel motors while the panel moves, W (>= 0). Default 3 W.
    :param transition_s: time to fold the panel fully out or in, s (>= 0; 0: instant).
        Default 30 s.
    """

    capacity_wh: float = 100.0
    threshold_wh: float = 20.0
    initial_charge_wh: float = 60.0
    panel_area_m2: float = 0.2
    panel_efficiency: float = 0.18
    charge_efficiency: float = 0.95
    driving_w: float = 10.0
    sensing_w: float = 1.0
    idle_w: float = 2.5
    actuator_w: float = 3.0
    transition_s: float = 30.0

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not np.isfinite(float(value)):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not self.capacity_wh > 0.0:
            raise ValueError(f"capacity_wh must be > 0 Wh, got {self.capacity_wh!r}")
        if not 0.0 <= self.threshold_wh <= self.capacity_wh:
            raise ValueError(f"threshold_wh must be in [0, capacity_wh={self.capacity_wh}] Wh, got {self.threshold_wh!r}")
        if not 0.0 <= self.initial_charge_wh <= self.capacity_wh:
            raise ValueError(f"initial_charge_wh must be in [0, capacity_wh={self.capacity_wh}] Wh, "
                             f"got {self.initial_charge_wh!r}")
        for name in ("panel_area_m2", "driving_w", "sensing_w", "idle_w", "actuator_w", "transition_s"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        for name in ("panel_efficiency", "charge_efficiency"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in (0, 1], got {getattr(self, name)!r}")

    @property
    def panel_peak_w(self) -> float:
        """Electrical output of the open panel at 1000 W/m^2 (standard test conditions), W."""
        return self.panel_area_m2 * self.panel_efficiency * 1000.0


_BOOKS = ("harvested", "consumed", "conversion_loss", "spilled", "unmet")


class BatteryBank:
    """``n`` batteries and panels stepped together (float64 arrays of shape ``(n,)``).

    :param n: number of robots.
    :param params: the hardware (:class:`BatteryParams`), shared by all robots.

    Attributes: ``charge`` (Wh), ``panel`` (position in [0, 1]), ``min_charge`` (lowest
    charge since reset, Wh), and the books ``harvested``, ``consumed``,
    ``conversion_loss``, ``spilled``, ``unmet`` (Wh since reset).
    """

    def __init__(self, n: int, params: BatteryParams | None = None) -> None:
        if int(n) != n or int(n) < 1:
            raise ValueError(f"n must be a positive whole number of robots, got {n!r}")
        self.n = int(n)
        self.params = BatteryParams() if params is None else params
        if not isinstance(self.params, BatteryParams):
            raise TypeError(f"params must be a BatteryParams, got {type(params).__name__}")
        self.reset()

    def reset(self, mask=None, charge_wh=None) -> None:
        """Reset all robots (or those where ``mask`` is True): charge to ``charge_wh``
        (default the params' ``initial_charge_wh``), panels folded, books zeroed."""
        p = self.params
        if mask is None:
            self.charge = np.empty(self.n)
            self.panel = np.zeros(self.n)
            self.initial_charge = np.empty(self.n)
            self.min_charge = np.empty(self.n)
            for name in _BOOKS:
                setattr(self, name, np.zeros(self.n))
            mask = np.ones(self.n, dtype=bool)
        mask = np.asarray(mask, dtype=bool)
        start = np.broadcast_to(np.asarray(p.initial_charge_wh if charge_wh is None else charge_wh,
                                           dtype=np.float64), (self.n,))
        if np.any(start[mask] < 0.0) or np.any(start[mask] > p.capacity_wh):
            raise ValueError(f"charge_wh must be in [0, capacity_wh={p.capacity_wh}] Wh")
        self.charge[mask] = start[mask]
        self.initial_charge[mask] = start[mask]
        self.min_charge[mask] = start[mask]
        self.panel[mask] = 0.0
        for name in _BOOKS:
            getattr(self, name)[mask] = 0.0

    # -- state -----------------------------------------------------------------------------
    @property
    def is_open(self) -> np.ndarray:
        """Panels fully open (only then they charge)."""
        return self.panel >= 1.0

    @property
    def is_closed(self) -> np.ndarray:
        """Panels fully folded."""
        return self.panel <= 0.0

    @property
    def soc(self) -> np.ndarray:
        """State of charge, ``charge / capacity`` in [0, 1]."""
        return self.charge / self.params.capacity_wh

    @property
    def margin(self) -> np.ndarray:
        """Charge above the threshold, Wh (negative below it)."""
        return self.charge - self.params.threshold_wh

    @property
    def empty(self) -> np.ndarray:
        """Robots out of energy (charge 0)."""
        return self.charge <= 0.0

    def balance_error(self) -> np.ndarray:
        """``harvested - consumed - conversion_loss - spilled - (charge - initial)``, Wh:
        zero up to float rounding (the books' identity)."""
        return (self.harvested - self.consumed - self.conversion_loss - self.spilled
                - (self.charge - self.initial_charge))

    # -- one step ----------------------------------------------------------------------------
    def step(self, dt: float, open_command, motion, irradiance, sensing=True, index=None) -> np.ndarray:
        """Advance every robot (or the robots ``index``) by ``dt`` seconds.

        :param dt: step length, s (> 0).
        :param open_command: ``(n,)`` booleans: True drives the panel open, False closed.
        :param motion: ``(n,)`` motion fraction in [0, 1] during the step (0: standing still).
        :param irradiance: ``(n,)`` irradiance on the open panel during the step, W/m^2
            (>= 0; clouds and shadows already applied).
        :param sensing: whether the sensors draw ``sensing_w`` (bool or ``(n,)``).
        :param index: ``None`` (all robots) or a slice / integer array of the robots to
            step; the other arguments then hold one entry per robot of ``index`` and the
            other robots are left as they are.
        :returns: the energy stored in the step, Wh (``(n,)``, or one entry per robot of
            ``index``; negative when discharging).
        """
        p = self.params
        dt = float(dt)
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        if index is not None:
            return self._step_subset(dt, open_command, motion, irradiance, sensing, index)
        command = np.broadcast_to(np.asarray(open_command, dtype=bool), (self.n,))
        motion = np.broadcast_to(np.asarray(motion, dtype=np.float64), (self.n,))
        irradiance = np.broadcast_to(np.asarray(irradiance, dtype=np.float64), (self.n,))
        if np.any(motion < 0.0) or np.any(motion > 1.0):
            raise ValueError("motion must be in [0, 1]")
        if np.any(irradiance < 0.0) or not np.all(np.isfinite(irradiance)):
            raise ValueError("irradiance must be finite and >= 0 W/m^2")
        target = command.astype(np.float64)
        # Panel travel: seconds spent moving and seconds spent fully open in this step.
        if p.transition_s > 0.0:
            travel = np.abs(target - self.panel) * p.transition_s
            moving = np.minimum(travel, dt)
            new_panel = self.panel + np.sign(target - self.panel) * moving / p.transition_s
            new_panel = np.where(moving >= travel, target, new_panel)
        else:
            moving = np.zeros(self.n)
            new_panel = target
        open_s = np.where(command, dt - moving, 0.0)
        still = motion <= 0.0
        harvested = np.where(still, p.panel_area_m2 * p.panel_efficiency * irradiance * open_s, 0.0) / SECONDS_PER_HOUR
        stored_in = harvested * p.charge_efficiency
        loss = harvested - stored_in
        sense = np.broadcast_to(np.asarray(sensing, dtype=bool), (self.n,))
        demand_w = p.idle_w + np.where(sense, p.sensing_w, 0.0) + p.driving_w * motion
        demand = (demand_w * dt + p.actuator_w * moving) / SECONDS_PER_HOUR
        before = self.charge
        level = before + stored_in - demand
        spilled = np.maximum(level - p.capacity_wh, 0.0)
        unmet = np.maximum(-level, 0.0)
        after = np.clip(level, 0.0, p.capacity_wh)
        self.charge = after
        self.panel = new_panel
        self.harvested = self.harvested + harvested
        self.consumed = self.consumed + (demand - unmet)
        self.conversion_loss = self.conversion_loss + loss
        self.spilled = self.spilled + spilled
        self.unmet = self.unmet + unmet
        self.min_charge = np.minimum(self.min_charge, after)
        return after - before

    def _step_subset(self, dt, open_command, motion, irradiance, sensing, index) -> np.ndarray:
        # The same step on a bank of the selected robots, written back into this one.
        sub = BatteryBank.__new__(BatteryBank)
        sub.params = self.params
        names = ("charge", "panel", "initial_charge", "min_charge") + _BOOKS
        for name in names:
            setattr(sub, name, getattr(self, name)[index])
        sub.n = len(sub.charge)
        stored = sub.step(dt, open_command, motion, irradiance, sensing)
        for name in names:
            values = getattr(self, name).copy()
            values[index] = getattr(sub, name)
            setattr(self, name, values)
        return stored
