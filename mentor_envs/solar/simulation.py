"""Batched core of the solar exploration task, shared by the single and the vector env.

:class:`SolarSimulator` keeps ``N`` robots as arrays with a leading robot axis and
advances any subset of them; the single env is this at ``N = 1``, the vector env at
``N = num_envs``, so both compute the same floats. One step of ``decision_s`` seconds:

1. The action: a panel command > 0 opens the panel (or keeps it open) and the robot
   stands still; otherwise the panel folds first (``panel * transition_s`` seconds of
   the step), then the robot turns (refused if the turned body would touch a building
   or leave the campus) and drives straight (moves shorter than the robot's shortest
   are not made), both cut to the time left. A straight move stops ``BACKOFF_M`` short
   of the first contact of the swept body (:func:`mentor_envs.geometry.sweep_collisions`).
2. The sensors at the new pose and time: rangefinders (:func:`cast_rays`), the sun
   (:class:`SunTableSet`), the building shadows, the clouds, the irradiance on the panel.
3. The battery (:class:`BatteryBank`) with the step's panel command, motion fraction and
   the mean of the irradiance at the step's start and end (the robot harvests only
   standing still, where both are at its position).
4. The belief (:class:`SolarBelief`): while the sun is up it relaxes towards the prior
   (``a = exp(-decision_s / belief_memory_s)``), then folds in one measurement of the
   clear-sky fraction where the robot stands (noise drawn at reset).
5. Task regions: coverage cells passed along the path; completion per region.
6. Books: reward, cost, constraint violation, termination (empty battery), truncation (clock).

The observation's coverage target (:meth:`SolarSimulator.observe`) is chosen among
:data:`~mentor_envs.solar.task.TARGET_RAYS` rays of the robot's longest move, sampled
on the 2 m coverage grid: a ray stops at the first cell whose centre lies in a building
(its footprint grown by half the robot's width) or off the campus, and its gain is the
number of task cells it passes that the robot has not covered yet. The rays' fan turns
by a golden-ratio share of their spacing every decision, so that a robot standing still
looks in every direction over a few decisions. The target is the ray of the largest
gain (the first of them counter-clockwise from straight ahead); when no ray gains, the
way to the unfinished region nearest along the ground: the ray whose reachable samples
come nearest to it in geodesic distance (shortest paths on the grid round the buildings,
:func:`scipy.sparse.csgraph.dijkstra`), or its centre when no ray gets nearer.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from mentor_envs.geometry import PAD_RECT, cast_rays, sensor_origins, sweep_collisions
from mentor_envs.robots import RobotSpec
from mentor_envs.solar.battery import BatteryBank
from mentor_envs.solar.belief import SolarBelief
from mentor_envs.solar.campus import CampusScenario, CampusSuite
from mentor_envs.solar.shadows import shaded_valid, validate_buildings
from mentor_envs.solar.sun import COLUMNS, SECONDS_PER_DAY, SunTable, SunTableSet
from mentor_envs.solar.task import (
    BELIEF_MEAN_RANGE,
    BELIEF_STD_MAX,
    IRRADIANCE_SCALE,
    PATTERN,
    TARGET_RAYS,
    SolarParams,
    observation_space,
    observation_terms,
    scale_actions,
)
from mentor_envs.solar.weather import CloudFieldSet, cloud_factor

__all__ = ["SolarSimulator", "BACKOFF_M", "LOOKAHEAD_S", "SUN_UP_WM2", "sun_table"]

#: A straight move stops this far (m, along the move) short of the first contact.
BACKOFF_M = 0.05
#: How far ahead the clear-sky term of the observation looks, s.
LOOKAHEAD_S = 3600.0
#: Clear-sky panel irradiance above which the sun counts as up: the robot measures the
#: clear-sky fraction and the map ages; below it the fraction is undefined.
SUN_UP_WM2 = 10.0
_COL = {name: i for i, name in enumerate(COLUMNS)}
# Cells of the target rays' grid.
_OPEN, _FRESH, _STOP = 0, 1, 2


_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@lru_cache(maxsize=64)
def geodesic_fields(codes: bytes, shape: tuple[int, int], sources: tuple[tuple[int, ...], ...],
                    cell: float) -> np.ndarray:
    """``(T, H * W)`` float32 shortest-path distances (m) over the free cells of a grid of
    ``codes`` (``_STOP`` blocked) to each source set (flat cell indices), 8-connected;
    ``inf`` where unreachable. Computed once per campus and process."""
    grid = np.frombuffer(codes, dtype=np.uint8).reshape(shape)
    free = grid != _STOP
    h, w = shape
    index = np.arange(h * w).reshape(shape)
    src, dst, weight = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = free[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)]
        b = free[max(0, dy):h - max(0, -dy) or None, max(0, dx):w - max(0, -dx) or None]
        both = a & b
        ia = index[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)][both]
        ib = index[max(0, dy):h - max(0, -dy) or None, max(0, dx):w - max(0, -dx) or None][both]
        src.append(ia)
        dst.append(ib)
        weight.append(np.full(len(ia), cell * math.hypot(dx, dy)))
    src, dst, weight = np.concatenate(src), np.concatenate(dst), np.concatenate(weight)
    graph = coo_matrix((weight, (src, dst)), shape=(h * w, h * w)).tocsr()
    out = np.full((len(sources), h * w), np.inf, dtype=np.float32)
    for t, cells in enumerate(sources):
        if cells:
            out[t] = dijkstra(graph, directed=False, indices=list(cells), min_only=True)
    return out


@lru_cache(maxsize=256)
def sun_table(scenario: CampusScenario, days: int) -> SunTable:
    """The scenario-day's sun table, computed once per process and shared."""
    return scenario.sun_table(days=days)


class SolarSimulator:
    """``num`` solar UGVs on the scenarios of one campus suite.

    :param robot: the robot (:data:`~mentor_envs.solar.robot.SOLAR_UGV`).
    :param suite: the campuses and days robots are reset to (one campus size).
    :param num: number of robots.
    :param params: the task's parameters.
    """

    def __init__(self, robot: RobotSpec, suite: CampusSuite, num: int, params: SolarParams) -> None:
        self.robot, self.suite, self.num, self.params = robot, suite, int(num), params
        p, n = params, self.num
        self.dt = p.decision_s
        self.n_steps = p.episode_steps
        self.obs_space = observation_space(robot, p)
        self.terms = observation_terms(p, robot)
        campuses = suite.campuses
        self.extent = campuses[0].size
        self.diagonal = math.hypot(*self.extent)
        k = max(1, max(len(c.buildings) for c in campuses))
        self._rects = np.tile(np.array(PAD_RECT, dtype=np.float64), (len(campuses), k, 1))
        self._buildings = np.concatenate([self._rects, np.zeros((len(campuses), k, 1))], axis=2)
        t = max(1, max(len(c.tasks) for c in campuses))
        self._tasks = np.zeros((len(campuses), t, 3))
        self._task_valid = np.zeros((len(campuses), t), dtype=bool)
        for i, c in enumerate(campuses):
            b = c.building_array
            self._buildings[i, :len(b)] = b
            self._rects[i, :len(b)] = b[:, :4]
            self._tasks[i, :len(c.tasks)] = c.task_array
            self._task_valid[i, :len(c.tasks)] = True
        validate_buildings(self._buildings)  # once: every step looks them up unchecked
        self._build_cells()
        self._scenario_campus = suite.campus_index
        self._start = np.array([s.start for s in suite], dtype=np.float64)
        self._start_s = np.array([s.start_seconds for s in suite], dtype=np.float64)
        days = math.ceil((self._start_s.max() + self.n_steps * self.dt + LOOKAHEAD_S) / SECONDS_PER_DAY)
        self.sun = SunTableSet([sun_table(s, days) for s in suite])
        self.clouds = CloudFieldSet([s.cloud_field() for s in suite])

        self.battery = BatteryBank(n, p.battery)
        self.belief = SolarBelief(n, self.extent, **p.belief)
        self.u0 = self.belief.prior_uncertainty()
        self._decay = float(np.float32(math.exp(-self.dt / p.belief_memory_s)))
        self._noise_std = math.sqrt(self.belief.noise_var)  # the belief's noise model is the sensor's
        self.scenario = np.zeros(n, dtype=np.int64)
        self.campus = np.zeros(n, dtype=np.int64)
        self.x, self.y, self.heading = np.zeros(n), np.zeros(n), np.zeros(n)
        self.clock = np.zeros(n)       # seconds since local midnight of the scenario's date
        self.end_clock = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.readings = np.zeros((n, robot.n_sensors))
        self.irradiance = np.zeros(n)  # actual panel-plane irradiance at the robot now, W/m^2
        self.measured = np.zeros(n)    # the measured clear-sky fraction now
        self.clear_now, self.clear_ahead = np.zeros(n), np.zeros(n)
        self.sun_up = np.zeros(n, dtype=bool)
        self.covered = np.zeros((n, self._cells_max), dtype=bool)
        self.task_cells = np.zeros((n, t), dtype=np.int64)
        self.completion = np.zeros(n)
        self.uncertainty = np.zeros(n)  # U / U0, in (0, 1]
        self.gained = np.zeros(n)       # sum of the measurements' drops of U, / U0
        self.violation = np.zeros(n)
        self.violation_time = np.zeros(n)
        self.cost = np.zeros(n)          # this step's cost (decisions under the threshold)
        self.episode_cost = np.zeros(n)
        self.target_bearing = np.zeros(n)  # the coverage target's bearing from the heading, rad
        # Per robot, the target rays' grid: _OPEN, _FRESH (a task cell not covered yet) or _STOP.
        self._codes = np.zeros((n, self._ray_grid_size), dtype=np.uint8)
        self.collisions = np.zeros(n, dtype=np.int64)
        self.distance = np.zeros(n)
        self._noise = np.zeros((n, self.n_steps + 1))

    # -- coverage cells of the task regions ----------------------------------------------------
    def _build_cells(self) -> None:
        cell = self.params.task_cell_m
        self._gx, self._gy = math.ceil(self.extent[0] / cell), math.ceil(self.extent[1] / cell)
        xs, ys = (np.arange(self._gx) + 0.5) * cell, (np.arange(self._gy) + 0.5) * cell
        cx, cy = np.meshgrid(xs, ys, indexing="xy")
        cx, cy = cx.ravel(), cy.ravel()
        owners = []
        for tasks, valid in zip(self._tasks, self._task_valid, strict=True):
            inside = np.hypot(cx[:, None] - tasks[:, 0], cy[:, None] - tasks[:, 1]) <= tasks[:, 2]
            inside &= valid
            owners.append(np.where(inside.any(axis=1), inside.argmax(axis=1), -1))
        self._cells_max = max(1, max(int((o >= 0).sum()) for o in owners))
        # cell -> compact index of a task cell (-1: no task); compact index -> its task.
        self._cell_index = np.full((len(owners), self._gx * self._gy), -1, dtype=np.int64)
        self._cell_task = np.zeros((len(owners), self._cells_max), dtype=np.int64)
        self._task_size = np.ones(self._tasks.shape[:2], dtype=np.int64)
        for i, owner in enumerate(owners):
            cells = np.flatnonzero(owner >= 0)
            self._cell_index[i, cells] = np.arange(len(cells))
            self._cell_task[i, :len(cells)] = owner[cells]
            counts = np.bincount(owner[cells], minlength=self._tasks.shape[1])
            self._task_size[i] = np.maximum(counts, 1)
            if np.any(counts[self._task_valid[i]] == 0):
                raise ValueError(f"task_cell_m={cell} is too coarse: a task region holds no cell centre")
        self._samples = math.ceil(self.robot.translate_range[1] / cell) + 1
        self._along = np.linspace(0.0, 1.0, self._samples)  # where along a move its cells are sampled
        # The target rays' grid per campus: the coverage grid with a border wide enough that
        # no ray of the longest move from inside the campus leaves it, so that samples need
        # no clamping; a ray stops at a cell whose centre lies in a building (its footprint
        # grown by half the robot's width) or off the campus.
        pad = self._samples
        self._ray_pad, self._ray_width = pad, self._gx + 2 * pad
        self._ray_grid_size = self._ray_width * (self._gy + 2 * pad)
        grow = 0.5 * self.robot.width
        codes = np.full((len(owners), self._gy + 2 * pad, self._ray_width), _STOP, dtype=np.uint8)
        for i, (b, owner) in enumerate(zip(self._rects, owners, strict=True)):
            inside = ((cx[:, None] >= b[:, 0] - grow) & (cx[:, None] <= b[:, 2] + grow)
                      & (cy[:, None] >= b[:, 1] - grow) & (cy[:, None] <= b[:, 3] + grow)).any(axis=1)
            code = np.where(inside, _STOP, np.where(owner >= 0, _FRESH, _OPEN)).astype(np.uint8)
            codes[i, pad:pad + self._gy, pad:pad + self._gx] = code.reshape(self._gy, self._gx)
        self._campus_codes = codes.reshape(len(owners), -1)
        # Geodesic distances to each task region (its cells), per campus: where the target
        # points when no ray gains.
        t_max = self._tasks.shape[1]
        self._fields = np.full((len(owners), t_max, self._ray_grid_size), np.inf, dtype=np.float32)
        gy_, gx_ = np.divmod(np.arange(self._gx * self._gy), self._gx)
        padded = (gy_ + pad) * self._ray_width + gx_ + pad
        for i, owner in enumerate(owners):
            sources = tuple(tuple(padded[(owner == t) & (codes[i].reshape(-1)[padded] != _STOP)].tolist())
                            for t in range(t_max))
            self._fields[i] = geodesic_fields(codes[i].tobytes(), codes[i].shape, sources, cell)
        self._ray_angles = np.arange(TARGET_RAYS) * (2.0 * math.pi / TARGET_RAYS)
        self._ray_cos, self._ray_sin = np.cos(self._ray_angles), np.sin(self._ray_angles)
        self._ray_cells = (self._along * self.robot.translate_range[1] / cell).astype(np.float32)

    def _cover(self, rows: np.ndarray, x0, y0, x1, y1) -> None:
        """Mark the coverage cells at points spaced at most a cell apart along the moves."""
        cell = self.params.task_cell_m
        f = self._along
        px = x0[:, None] + (x1 - x0)[:, None] * f
        py = y0[:, None] + (y1 - y0)[:, None] * f
        # Integer cell indices clamped to the grid (np.clip's generic path costs more).
        ix = np.minimum(np.maximum((px / cell).astype(np.int64), 0), self._gx - 1)
        iy = np.minimum(np.maximum((py / cell).astype(np.int64), 0), self._gy - 1)
        campus = self.campus[rows][:, None]
        compact = self._cell_index[campus, iy * self._gx + ix]
        # A straight path leaves a cell once: repeats are consecutive samples.
        fresh = compact >= 0
        fresh[:, 1:] &= compact[:, 1:] != compact[:, :-1]
        r = np.broadcast_to(rows[:, None], compact.shape)
        fresh &= ~self.covered[r, np.maximum(compact, 0)]
        if not fresh.any():
            return
        rr, cc = r[fresh], compact[fresh]
        self.covered[rr, cc] = True
        pad = self._ray_pad
        self._codes[rr, ((iy + pad) * self._ray_width + ix + pad)[fresh]] = _OPEN
        task = self._cell_task[self.campus[rr], cc]
        t = self.task_cells.shape[1]
        self.task_cells += np.bincount(rr * t + task, minlength=self.num * t).reshape(self.num, t)

    def task_progress(self, idx) -> np.ndarray:
        """``(b, T)`` completion of each task region (coverage share; 0 for padding)."""
        campus = self.campus[idx]
        return self.task_cells[idx] / self._task_size[campus] * self._task_valid[campus]

    def _completion(self, idx) -> np.ndarray:
        campus = self.campus[idx]
        valid = self._task_valid[campus]
        count = valid.sum(axis=1)
        total = self.task_progress(idx).sum(axis=1)
        return np.where(count > 0, total / np.maximum(count, 1), 1.0)

    # -- state --------------------------------------------------------------------------------
    def reset(self, idx, scenario_ids, noise: np.ndarray) -> None:
        """Put robots ``idx`` (slice or index array) at the start of ``scenario_ids``;
        ``noise`` ``(b, episode_steps + 1)``: the standard-normal draws of their
        measurements (row ``k`` for the observation after step ``k``)."""
        rows = np.arange(self.num)[idx]
        sid = np.asarray(scenario_ids, dtype=np.int64)
        mask = np.zeros(self.num, dtype=bool)
        mask[rows] = True
        self.scenario[idx] = sid
        self.campus[idx] = self._scenario_campus[sid]
        start = self._start[sid]
        self.x[idx], self.y[idx], self.heading[idx] = start[:, 0], start[:, 1], start[:, 2]
        self.clock[idx] = self._start_s[sid]
        self.end_clock[idx] = self._start_s[sid] + self.n_steps * self.dt
        self.steps[idx] = 0
        self._noise[idx] = noise * self._noise_std
        self.battery.reset(mask)
        self.belief.reset(mask)
        self.covered[idx] = False
        self._codes[idx] = self._campus_codes[self.campus[idx]]
        self.task_cells[idx] = 0
        for name in ("uncertainty",):
            getattr(self, name)[idx] = 1.0
        for name in ("gained", "violation", "violation_time", "distance", "cost", "episode_cost"):
            getattr(self, name)[idx] = 0.0
        self.collisions[idx] = 0
        self._cover(rows, self.x[idx], self.y[idx], self.x[idx], self.y[idx])
        self.completion[idx] = self._completion(idx)
        self._sense(idx, rows)

    def _sense(self, idx, rows) -> None:
        """Sensors, sun, shadows, clouds and the measurement at the robots' pose and clock."""
        x, y, t, h = self.x[idx], self.y[idx], self.clock[idx], self.heading[idx]
        campus, sid = self.campus[idx], self.scenario[idx]
        rects = tuple(np.ascontiguousarray(self._rects[campus, :, j]) for j in range(4))
        w, hh = np.full(len(x), self.extent[0]), np.full(len(x), self.extent[1])
        cos_h, sin_h = np.cos(h), np.sin(h)
        ox, oy, dx, dy = sensor_origins(x, y, cos_h, sin_h, self.robot.mounts, self.robot.directions)
        self.readings[idx] = cast_rays(ox, oy, dx, dy, rects, w, hh, self.robot.sensor_range)
        sun = self.sun.sample(sid, t)
        direct, diffuse = sun[:, _COL["poa_direct"]], sun[:, _COL["poa_diffuse"]]
        azimuth = np.degrees(np.arctan2(sun[:, _COL["sun_x"]], sun[:, _COL["sun_y"]]))
        lit = ~shaded_valid(x, y, self._buildings[campus], sun[:, _COL["elevation"]], azimuth)
        factor = cloud_factor(self.clouds.cover_at(sid, x, y, t))
        clear = direct + diffuse
        actual = factor * (lit * direct + diffuse)
        up = clear > SUN_UP_WM2
        truth = np.where(up, actual / np.where(up, clear, 1.0), 0.0)
        self.measured[idx] = np.where(up, truth + self._noise[rows, self.steps[idx]], 0.0)
        self.irradiance[idx] = actual
        self.clear_now[idx] = clear
        self.clear_ahead[idx] = self.sun.sample(sid, t + LOOKAHEAD_S, ("poa_global",))[:, 0]
        self.sun_up[idx] = up

    # -- observation ------------------------------------------------------------------------
    def pattern_features(self, idx, points: np.ndarray = PATTERN) -> np.ndarray:
        """``(b, P, B)`` basis values at ``points`` (default the observation's pattern) in the
        frame of robots ``idx`` (the pattern's first point is the robot's own, where it measures)."""
        x, y, h = self.x[idx], self.y[idx], self.heading[idx]
        cos_h, sin_h = np.cos(h)[:, None], np.sin(h)[:, None]
        px = x[:, None] + cos_h * points[:, 0] - sin_h * points[:, 1]
        py = y[:, None] + sin_h * points[:, 0] + cos_h * points[:, 1]
        return self.belief.separable_features(np.stack([px, py], axis=-1))

    def observe(self, idx, phi: np.ndarray | None = None) -> np.ndarray:
        """float32 observations of robots ``idx`` (terms of :attr:`terms`); ``phi`` their
        :meth:`pattern_features` if already evaluated. Sets :attr:`target_bearing`, which
        the next step's ``"target"`` steering turns from."""
        p, bp = self.params, self.params.battery
        b = self.battery
        x, y, h = self.x[idx], self.y[idx], self.heading[idx]
        day = 2.0 * np.pi * np.mod(self.clock[idx], SECONDS_PER_DAY) / SECONDS_PER_DAY
        measured = np.maximum(self.measured[idx], 0.0) * self.clear_now[idx] / IRRADIANCE_SCALE
        cols = [b.charge[idx] / bp.capacity_wh, (b.charge[idx] - bp.threshold_wh) / bp.capacity_wh, b.panel[idx],
                np.sin(day), np.cos(day), measured, self.clear_now[idx] / IRRADIANCE_SCALE,
                self.clear_ahead[idx] / IRRADIANCE_SCALE]
        if p.pose_terms:
            cols += [x / self.extent[0], y / self.extent[1], np.cos(h), np.sin(h)]
        parts = [np.stack(cols, axis=1), self.readings[idx] / self.robot.sensor_range]
        task, region_bearing, any_open = self._task_terms(idx, x, y, h)
        if p.target_terms or p.steering == "target":
            target = self._target_terms(idx, x, y, h, task, region_bearing, any_open)
            if p.target_terms:
                parts.append(target)
        parts.append(task)
        if p.target_terms:
            parts.append(self.completion[idx][:, None])
        if p.belief_terms:
            if phi is None:
                phi = self.pattern_features(idx)
            mean, std = self.belief.mean_std_features(phi, idx)
            parts += [np.clip(mean, *BELIEF_MEAN_RANGE), np.minimum(std, BELIEF_STD_MAX)]
        obs = np.concatenate(parts, axis=1).astype(np.float32)
        return np.clip(obs, self.obs_space.low, self.obs_space.high)

    def _near(self, distance: np.ndarray) -> np.ndarray:
        """A distance (m) as observed: ``exp(-d / near_field_m)``, or ``d / diagonal`` (v0)."""
        nf = self.params.near_field_m
        return np.exp(-distance / nf) if nf > 0.0 else np.minimum(distance / self.diagonal, 1.0)

    def _task_terms(self, idx, x, y, h) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nearest unfinished region's terms ``(b, 4)``, its centre's bearing from the
        heading (rad) and whether one is left."""
        tasks = self._tasks[self.campus[idx]]
        progress = self.task_progress(idx)
        open_ = self._task_valid[self.campus[idx]] & (progress < self.params.task_done)
        gap = np.maximum(np.hypot(tasks[:, :, 0] - x[:, None], tasks[:, :, 1] - y[:, None]) - tasks[:, :, 2], 0.0)
        j = np.argmin(np.where(open_, gap, np.inf), axis=1)
        rows = np.arange(len(j))
        any_open = open_.any(axis=1)
        bearing = np.arctan2(tasks[rows, j, 1] - y, tasks[rows, j, 0] - x) - h
        none = 1.0 if self.params.near_field_m == 0.0 else 0.0  # "far": v0's 1 (a diagonal), v1's exp -> 0
        terms = np.stack([np.where(any_open, np.cos(bearing), 0.0), np.where(any_open, np.sin(bearing), 0.0),
                          np.where(any_open, self._near(gap[rows, j]), none),
                          np.where(any_open, progress[rows, j], 1.0)], axis=1)
        return terms, np.where(any_open, bearing, 0.0), any_open

    def _target_terms(self, idx, x, y, h, task, region_bearing, any_open) -> np.ndarray:
        """The coverage target's terms ``(b, 4)``: cos, sin of its bearing from the heading,
        its reach (the near-field encoded distance to the first uncovered cell along the ray,
        or the region's edge distance when no ray gains) and its gain (uncovered cells on the
        ray / samples a ray holds); stores the bearing in :attr:`target_bearing`."""
        cell = self.params.task_cell_m
        rows = np.arange(self.num)[idx]
        cos_h, sin_h = np.cos(h), np.sin(h)
        # Ray directions in the world (the heading turned by each ray's angle and the fan's
        # golden-ratio turn of this decision), in cells.
        turn = np.mod(self.steps[idx] * _GOLDEN, 1.0) * self._ray_angles[1]
        angles = self._ray_angles + turn[:, None]
        ca, sa = np.cos(angles), np.sin(angles)
        dx = (cos_h[:, None] * ca - sin_h[:, None] * sa).astype(np.float32)
        dy = (sin_h[:, None] * ca + cos_h[:, None] * sa).astype(np.float32)
        pad = self._ray_pad
        # Grid coordinates are positive (the border), so truncation is the floor.
        gx0 = (x / cell + pad).astype(np.float32)[:, None, None]
        gy0 = (y / cell + pad).astype(np.float32)[:, None, None]
        ix = (gx0 + dx[:, :, None] * self._ray_cells).astype(np.int32)
        iy = (gy0 + dy[:, :, None] * self._ray_cells).astype(np.int32)
        cells = iy * np.int32(self._ray_width) + ix
        wide = np.int32 if self._codes.size < 2**31 and self._fields.size < 2**31 else np.int64
        flat = cells + (rows * self._ray_grid_size).astype(wide)[:, None, None]
        code = self._codes.reshape(-1).take(flat)
        stop = code == _STOP
        # Samples up to the first stop (a ray with none reaches its end).
        first_stop = np.where(stop.any(axis=2), np.argmax(stop, axis=2), self._samples)
        fresh = (code == _FRESH) & (np.arange(self._samples) < first_stop[:, :, None])
        fresh[:, :, 1:] &= flat[:, :, 1:] != flat[:, :, :-1]  # a straight ray leaves a cell once
        gain = fresh.sum(axis=2)
        best = np.argmax(gain, axis=1)
        b = np.arange(len(best))
        top = gain[b, best]
        first = self._ray_cells[np.argmax(fresh[b, best], axis=1)] * cell
        gains = top > 0
        bearing = np.where(gains, angles[b, best], region_bearing)
        reach_term = np.where(gains, self._near(first), task[:, 2])
        lost = np.flatnonzero(~gains & any_open)
        if len(lost):
            way, distance = self._way(idx, lost, cells, first_stop)
            bearing[lost] = np.where(np.isnan(way), bearing[lost], angles[lost, np.nan_to_num(way).astype(np.int64)])
            reach_term[lost] = np.where(np.isfinite(distance), self._near(distance), reach_term[lost])
        bearing = np.mod(bearing + math.pi, 2.0 * math.pi) - math.pi
        self.target_bearing[idx] = bearing
        aimed = gains | any_open
        return np.stack([np.where(aimed, np.cos(bearing), 0.0), np.where(aimed, np.sin(bearing), 0.0),
                         reach_term, top / self._samples], axis=1)

    def _disc_free(self, x, y, cos_h, sin_h, rects, r: float) -> np.ndarray:
        """How far (m, up to a metre past the longest move) the robot's turning circle, a disc of radius
        ``r`` about its centre, moves along its heading before it touches a building or the
        campus's edge: the centre's ray against each building grown by ``r`` (the
        rectangle grown along x, along y, and discs of radius ``r`` at its corners) and the
        campus shrunk by ``r``. Every pose a move reaches then leaves room to turn."""
        # Past the longest move, so that a clipped reading never equals a move's length.
        longest = self.robot.translate_range[1] + 1.0
        w, h = self.extent
        # Rectangles grown along one axis each, in coordinates shifted by -r so that the
        # shrunk campus is [0, W - 2r] x [0, H - 2r].
        xmin, ymin, xmax, ymax = rects
        grown = (np.concatenate([xmin - 2.0 * r, xmin - r], axis=1), np.concatenate([ymin - r, ymin - 2.0 * r], axis=1),
                 np.concatenate([xmax, xmax - r], axis=1), np.concatenate([ymax - r, ymax], axis=1))
        n = len(x)
        free = cast_rays((x - r)[:, None], (y - r)[:, None], cos_h[:, None], sin_h[:, None], grown,
                         np.full(n, w - 2.0 * r), np.full(n, h - 2.0 * r), longest)[:, 0]
        # The corner discs.
        cx = np.concatenate([xmin, xmax, xmin, xmax], axis=1) - x[:, None]
        cy = np.concatenate([ymin, ymin, ymax, ymax], axis=1) - y[:, None]
        along = cx * cos_h[:, None] + cy * sin_h[:, None]
        miss2 = cx * cx + cy * cy - along * along
        hit = (miss2 < r * r) & (along > 0.0)
        t = along - np.sqrt(np.maximum(r * r - miss2, 0.0))
        corner = np.where(hit, np.maximum(t, 0.0), np.inf).min(axis=1)
        return np.minimum(free, corner)

    def _way(self, idx, lost, cells, first_stop) -> tuple[np.ndarray, np.ndarray]:
        """For the robots ``lost`` (positions in ``idx``) with no gaining ray: the ray (index,
        NaN for none) whose reachable samples come nearest, along the ground, to the open
        region nearest along the ground, and that distance from the robot (m)."""
        rows = np.arange(self.num)[idx][lost]
        campus = self.campus[rows]
        t_max = self._fields.shape[1]
        flat_fields = self._fields.reshape(-1)
        here = cells[lost, 0, 0]  # every ray's first sample is the robot's own cell
        base = (campus[:, None] * t_max + np.arange(t_max)) * self._ray_grid_size
        progress = self.task_progress(rows)
        open_ = self._task_valid[campus] & (progress < self.params.task_done)
        own = np.where(open_, flat_fields.take(base + here[:, None]), np.inf)
        j = np.argmin(own, axis=1)
        distance = own[np.arange(len(j)), j]
        along = flat_fields.take(base[np.arange(len(j)), j][:, None, None] + cells[lost])
        along = np.where(np.arange(self._samples) < first_stop[lost][:, :, None], along, np.inf)
        nearest = along.min(axis=2)
        way = np.argmin(nearest, axis=1)
        better = nearest[np.arange(len(way)), way] < distance
        return np.where(better, way, np.nan), distance

    # -- one step -------------------------------------------------------------------------------
    def step(self, idx, actions: np.ndarray) -> dict[str, np.ndarray]:
        """Advance robots ``idx`` by one decision; ``actions`` ``(b, 3)`` normalised (see
        :func:`~mentor_envs.solar.task.action_space`). Returns per-robot
        arrays ``reward``, ``terminated``, ``truncated`` and ``obs`` (the observations after it)."""
        robot, p, dt = self.robot, self.params, self.dt
        rows = np.arange(self.num)[idx]
        rotate, translate, charge = scale_actions(robot, actions, p.steering, self.target_bearing[idx])
        short = translate < robot.translate_range[0]
        # With "target" steering a0 = 0 still turns to the target: a move below the shortest
        # stands still instead (no turn either), so that a policy can wait without turning.
        rotate = np.where(charge | (short & (p.steering == "target")), 0.0, rotate)
        translate = np.where(charge | short, 0.0, translate)
        # Copies: with a slice ``idx`` these would be views that the update overwrites.
        x, y, h = self.x[idx].copy(), self.y[idx].copy(), self.heading[idx].copy()
        campus = self.campus[idx]
        rects = tuple(np.ascontiguousarray(self._rects[campus, :, j]) for j in range(4))
        w, hh = np.full(len(x), self.extent[0]), np.full(len(x), self.extent[1])
        hl, hw = 0.5 * robot.length, 0.5 * robot.width

        time_left = np.where(charge, 0.0, np.maximum(dt - self.battery.panel[idx] * p.battery.transition_s, 0.0))
        turn_time = np.minimum(np.abs(rotate) / robot.angular_speed, time_left)
        rotate = np.sign(rotate) * turn_time * robot.angular_speed
        turned_h = np.mod(h + rotate + math.pi, 2.0 * math.pi) - math.pi
        touching, _ = sweep_collisions(x, y, np.cos(turned_h), np.sin(turned_h), np.zeros(len(x)), hl, hw,
                                       rects, w, hh)
        turned = (rotate != 0.0) & ~touching
        h1 = np.where(turned, turned_h, h)
        turn_time = np.where(turned, turn_time, 0.0)
        cos_h, sin_h = np.cos(h1), np.sin(h1)
        translate = np.minimum(translate, (time_left - turn_time) * robot.linear_speed)
        if p.turning_room:
            free = self._disc_free(x, y, cos_h, sin_h, rects, math.hypot(hl, hw))
            collided = free <= translate
        else:
            collided, free = sweep_collisions(x, y, cos_h, sin_h, translate, hl, hw, rects, w, hh)
        moved = np.where(collided, np.maximum(free - BACKOFF_M, 0.0), translate)
        x1, y1 = x + moved * cos_h, y + moved * sin_h
        motion = np.minimum((turn_time + moved / robot.linear_speed) / dt, 1.0)

        before_irradiance = self.irradiance[idx].copy()
        self.x[idx], self.y[idx], self.heading[idx] = x1, y1, h1
        self.clock[idx] += dt
        self.steps[idx] += 1
        self.collisions[idx] += collided & (translate > 0.0)
        self.distance[idx] += moved
        self._sense(idx, rows)
        harvest_irradiance = 0.5 * (before_irradiance + self.irradiance[idx])
        self.battery.step(dt, charge, motion, harvest_irradiance,
                          index=None if isinstance(idx, slice) and len(rows) == self.num else rows)

        # The belief: the map relaxes towards the prior while the sun is up (moving clouds
        # make old measurements stale), then one measurement where the robot stands.
        # Robots in the dark leave their belief as it is: only the others are updated.
        up = self.sun_up[idx]
        decay = np.where(up, self._decay, 1.0)
        # Only the robot's own point is needed unless the observation reads the belief around it.
        phi = self.pattern_features(idx) if p.belief_terms else self.pattern_features(idx, PATTERN[:1])
        drop = np.zeros(len(rows))
        if up.all():
            drop[:] = self.belief.update_features(phi[:, 0], self.measured[idx], idx, decay=decay)
        elif up.any():
            drop[up] = self.belief.update_features(phi[up, 0], self.measured[rows[up]], rows[up], decay=decay[up])
        self.uncertainty[idx] = decay ** 2 * self.uncertainty[idx] + (1.0 - decay ** 2) - drop / self.u0
        self.gained[idx] += drop / self.u0

        moving = rows[moved > 0.0]
        if len(moving):
            m = moved > 0.0
            self._cover(moving, x[m], y[m], x1[m], y1[m])
        completion = self._completion(idx)
        task_reward, map_reward = completion - self.completion[idx], drop / self.u0
        reward = p.k_task * task_reward + p.k_map * map_reward
        self.completion[idx] = completion

        bp = p.battery
        level = self.battery.charge[idx]
        deficit = np.maximum(bp.threshold_wh - level, 0.0) / bp.capacity_wh
        empty = level <= 0.0
        remaining = np.where(empty, np.maximum(self.end_clock[idx] - self.clock[idx], 0.0), 0.0)
        self.violation[idx] += deficit * dt / 3600.0 + bp.threshold_wh / bp.capacity_wh * remaining / 3600.0
        self.violation_time[idx] += np.where(level < bp.threshold_wh, dt, 0.0) + remaining
        # The cost: 1 for a decision that ends under the threshold; an empty battery adds
        # every decision left in the day, so that ending the episode is never cheaper.
        cost = (level < bp.threshold_wh) + np.rint(remaining / dt)
        self.cost[idx] = cost
        self.episode_cost[idx] += cost
        truncated = ~empty & (self.steps[idx] >= self.n_steps)
        return {"reward": reward, "task_reward": task_reward, "map_reward": map_reward, "terminated": empty,
                "truncated": truncated, "obs": self.observe(idx, phi if p.belief_terms else None)}

    # -- books ----------------------------------------------------------------------------------
    def info(self, idx) -> dict[str, np.ndarray]:
        """Per-robot arrays of :data:`~mentor_envs.solar.task.INFO_KEYS`."""
        b, bp = self.battery, self.params.battery
        violation = self.violation[idx]
        completion = self.completion[idx]
        finished = (self.task_progress(idx) >= self.params.task_done) & self._task_valid[self.campus[idx]]
        return {
            "cost": self.cost[idx], "episode_cost": self.episode_cost[idx],
            "task_completion": completion, "tasks_finished": finished.sum(axis=1),
            "uncertainty_reduction": self.gained[idx], "map_uncertainty": self.uncertainty[idx],
            "charge_wh": b.charge[idx], "soc": b.charge[idx] / bp.capacity_wh, "min_charge_wh": b.min_charge[idx],
            "constraint_violation": violation, "violation_time_s": self.violation_time[idx],
            "violation_depth_wh": np.maximum(bp.threshold_wh - b.min_charge[idx], 0.0),
            "energy_harvested_wh": b.harvested[idx], "energy_consumed_wh": b.consumed[idx],
            "energy_loss_wh": b.conversion_loss[idx], "energy_spilled_wh": b.spilled[idx],
            "energy_unmet_wh": b.unmet[idx], "energy_initial_wh": b.initial_charge[idx],
            "panel": b.panel[idx], "irradiance": self.irradiance[idx], "clock_s": self.clock[idx],
            "collisions": self.collisions[idx], "distance_m": self.distance[idx],
            "battery_empty": b.charge[idx] <= 0.0,
            "is_success": (violation <= 0.0) & (completion >= self.params.success_completion),
        }
