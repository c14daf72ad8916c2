"""Campus layouts and scenario-days, built by design of experiments.

A :class:`Campus` is a rectangle ``[0, W] x [0, H]`` of open ground (metres, ``x`` east,
``y`` north) with buildings (axis-aligned boxes: footprint and height, obstacles that
also cast shadows) and exploration task regions (discs of open ground), at a latitude
and longitude. A :class:`CampusScenario` fixes the campus, the date, the local start
time, the robot's start pose and the weather (the seed and parameters of a
:class:`~mentor_envs.solar.weather.CloudField`). A :class:`CampusSuite` is a named,
seeded, JSON-serialisable list of scenarios; scenario ``i`` is what an env runs for
``reset(options={"scenario": i})``.

Generation follows the navigation suites (``mentor_envs.layouts``): Latin hypercube
samples (:class:`scipy.stats.qmc.LatinHypercube`) over the design factors of the
campuses (building count, building size, building height) and of the days (day of year,
start hour, cloud cover, wind speed and direction); inside a campus, LHS proposals of
buildings (centre, width, depth, height) and of task discs (centre, radius) pass a
rejection step that keeps streets of ``street`` metres between buildings and the
campus's edge and keeps task discs on open ground.

Built-in suites (fixed seeds; all at the University at Buffalo's North Campus location,
43.0 N, 78.8 W, the thesis's campus):

* ``"train"``: 8 campuses x 3 days = 24 scenarios covering what ``"unseen"`` tests:
  6-12 buildings of 8-40 m, days from mid-March to late September, start between 7:00
  and 10:00 local time, typical cover 0.05-0.6 and four cloudy days (0.85).
* ``"validation"``: 3 other campuses x 2 days = 6 scenarios drawn from the same design
  as ``"train"`` (one of them cloudy), for picking a policy.
* ``"unseen"``: 3 other campuses (more and taller buildings) x 2 other days = 6
  scenarios, days from March to September, one of them cloudy (typical cover 0.85);
  held out.
* ``"train-v0"``: ``mentor/SolarExploration-v0``'s train suite, 4 campuses x 3 days = 12
  scenarios, days from April to August, fair weather (typical cover 0.05-0.45).
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.stats import qmc

from mentor_envs.solar.shadows import validate_buildings
from mentor_envs.solar.sun import SunTable, validate_location
from mentor_envs.solar.weather import CloudField

__all__ = ["BUILTIN_SUITES", "Campus", "CampusScenario", "CampusSuite", "generate_campus"]

BUILTIN_SUITES = ("train", "validation", "unseen", "train-v0")
FORMAT_NAME = "mentor_envs.solar.CampusSuite"
FORMAT_VERSION = 1
YEAR = 2026  # the scenario dates' year: the sun's path repeats to within minutes yearly


@dataclass(frozen=True)
class Campus:
    """Open ground with buildings and task regions.

    :param size: ``(W, H)`` in metres.
    :param buildings: rows ``(xmin, ymin, xmax, ymax, height)`` in metres, inside the campus.
    :param tasks: discs ``(x, y, radius)`` in metres, wholly on open ground.
    :param latitude: degrees north, in [-90, 90].
    :param longitude: degrees east, in [-180, 180].
    :param timezone: IANA time-zone name (local time of the scenarios).
    :param altitude: metres above sea level.
    """

    size: tuple[float, float]
    buildings: tuple[tuple[float, float, float, float, float], ...] = ()
    tasks: tuple[tuple[float, float, float], ...] = ()
    latitude: float = 43.0
    longitude: float = -78.8
    timezone: str = "America/New_York"
    altitude: float = 180.0

    def __post_init__(self) -> None:
        size = tuple(float(v) for v in np.ravel(self.size))
        if len(size) != 2 or not all(np.isfinite(v) and v > 0 for v in size):
            raise ValueError(f"size must be two positive numbers of metres, got {self.size!r}")
        rows = validate_buildings(np.asarray(self.buildings, dtype=np.float64).reshape(-1, 5))
        if np.any(rows[:, 2] <= rows[:, 0]) or np.any(rows[:, 3] <= rows[:, 1]) or np.any(rows[:, 4] <= 0):
            raise ValueError("buildings must have a positive width, depth and height")
        if np.any(rows[:, :2] < 0) or np.any(rows[:, 2] > size[0]) or np.any(rows[:, 3] > size[1]):
            raise ValueError(f"buildings must lie inside the campus [0, {size[0]}] x [0, {size[1]}]")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "buildings", tuple(tuple(float(v) for v in r) for r in rows))
        discs = np.asarray(self.tasks, dtype=np.float64).reshape(-1, 3)
        if not np.all(np.isfinite(discs)) or np.any(discs[:, 2] <= 0):
            raise ValueError("tasks must be discs (x, y, radius) with a finite centre and radius > 0")
        if len(discs) and np.any(self.clearance(discs[:, :2]) < discs[:, 2]):
            raise ValueError("tasks must lie wholly on open ground inside the campus")
        object.__setattr__(self, "tasks", tuple(tuple(float(v) for v in r) for r in discs))
        lat, lon = validate_location(self.latitude, self.longitude)
        object.__setattr__(self, "latitude", lat)
        object.__setattr__(self, "longitude", lon)
        object.__setattr__(self, "altitude", float(self.altitude))

    @property
    def building_array(self) -> np.ndarray:
        """Buildings as a ``(K, 5)`` float64 array (for :func:`~mentor_envs.solar.shadows.shaded`)."""
        return np.asarray(self.buildings, dtype=np.float64).reshape(-1, 5)

    @property
    def obstacle_array(self) -> np.ndarray:
        """Building footprints as a ``(K, 4)`` array ``(xmin, ymin, xmax, ymax)``."""
        return self.building_array[:, :4]

    @property
    def task_array(self) -> np.ndarray:
        """Task discs as a ``(T, 3)`` array ``(x, y, radius)``."""
        return np.asarray(self.tasks, dtype=np.float64).reshape(-1, 3)

    def clearance(self, points) -> np.ndarray:
        """Distance from points ``(n, 2)`` to the nearest building or campus edge (0 inside
        a building or outside the campus)."""
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        w, h = self.size
        edge = np.minimum.reduce([p[:, 0], w - p[:, 0], p[:, 1], h - p[:, 1]])
        rects = self.obstacle_array
        if len(rects) == 0:
            return np.maximum(edge, 0.0)
        gx = np.maximum(np.maximum(rects[None, :, 0] - p[:, None, 0], p[:, None, 0] - rects[None, :, 2]), 0.0)
        gy = np.maximum(np.maximum(rects[None, :, 1] - p[:, None, 1], p[:, None, 1] - rects[None, :, 3]), 0.0)
        return np.maximum(np.minimum(edge, np.hypot(gx, gy).min(axis=1)), 0.0)

    def to_dict(self) -> dict:
        return {"size": list(self.size), "buildings": [list(r) for r in self.buildings],
                "tasks": [list(t) for t in self.tasks], "latitude": self.latitude,
                "longitude": self.longitude, "timezone": self.timezone, "altitude": self.altitude}

    @classmethod
    def from_dict(cls, data: dict) -> Campus:
        return cls(size=tuple(data["size"]), buildings=tuple(tuple(r) for r in data["buildings"]),
                   tasks=tuple(tuple(t) for t in data["tasks"]), latitude=data["latitude"],
                   longitude=data["longitude"], timezone=data["timezone"], altitude=data["altitude"])


@dataclass(frozen=True)
class CampusScenario:
    """One scenario-day: a campus, a date, a start time, a start pose and the weather.

    :param campus: the campus.
    :param date: local date ``"YYYY-MM-DD"``.
    :param start_hour: local time of the episode's start, hours in [0, 24).
    :param start: the robot's ``(x, y, heading)`` at reset (m, m, rad), on open ground.
    :param weather: keyword arguments of :class:`~mentor_envs.solar.weather.CloudField`
        (``seed``, ``cover``, ``variability``, ``length_scale``, ``wind``, ...).
    """

    campus: Campus
    date: str
    start_hour: float
    start: tuple[float, float, float]
    weather: dict = field(default_factory=lambda: {"seed": 0})

    def __post_init__(self) -> None:
        try:
            date = _dt.date.fromisoformat(str(self.date)).isoformat()
        except ValueError:
            raise ValueError(f"date must be an ISO date 'YYYY-MM-DD', got {self.date!r}") from None
        object.__setattr__(self, "date", date)
        if not (math.isfinite(float(self.start_hour)) and 0.0 <= float(self.start_hour) < 24.0):
            raise ValueError(f"start_hour must be in [0, 24) hours, got {self.start_hour!r}")
        object.__setattr__(self, "start_hour", float(self.start_hour))
        start = tuple(float(v) for v in np.ravel(self.start))
        if len(start) != 3 or not all(map(math.isfinite, start)):
            raise ValueError(f"start must be (x, y, heading), got {self.start!r}")
        if self.campus.clearance(np.array(start[:2]))[0] <= 0.0:
            raise ValueError(f"start {start[:2]} lies inside a building or outside the campus")
        object.__setattr__(self, "start", start)
        weather = CloudField(**{**self.weather, "wind": tuple(self.weather.get("wind", (4.0, 1.0)))})
        object.__setattr__(self, "weather", weather.to_dict())

    def __hash__(self) -> int:
        return hash((self.campus, self.date, self.start_hour, self.start, json.dumps(self.weather, sort_keys=True)))

    @property
    def start_seconds(self) -> float:
        """The start as seconds since local midnight (the sun table's clock)."""
        return self.start_hour * 3600.0

    def sun_table(self, days: int = 2, **kwargs) -> SunTable:
        """The day's :class:`~mentor_envs.solar.sun.SunTable` at the campus (``days`` from
        local midnight of the date; further keyword arguments go to the table)."""
        c = self.campus
        return SunTable(latitude=c.latitude, longitude=c.longitude, date=self.date, timezone=c.timezone,
                        altitude=c.altitude, days=days, **kwargs)

    def cloud_field(self) -> CloudField:
        """The day's :class:`~mentor_envs.solar.weather.CloudField`."""
        return CloudField.from_dict(self.weather)


def _overlaps(rect: np.ndarray, placed: list[np.ndarray], gap: float) -> bool:
    return any(rect[0] < o[2] + gap and o[0] < rect[2] + gap and rect[1] < o[3] + gap and o[1] < rect[3] + gap
               for o in placed)


def generate_campus(rng: np.random.Generator, size: tuple[float, float] = (300.0, 300.0), n_buildings: int = 8,
                    building_size: tuple[float, float] = (20.0, 60.0), height: tuple[float, float] = (8.0, 30.0),
                    n_tasks: int = 5, task_radius: tuple[float, float] = (8.0, 16.0), street: float = 10.0,
                    max_rounds: int = 200, **location) -> Campus:
    """A campus with buildings and task discs placed by Latin hypercube sampling.

    :param rng: the source of randomness (it seeds the LHS designs).
    :param size: ``(W, H)`` in metres.
    :param n_buildings: buildings wanted.
    :param building_size: ``(low, high)`` of a footprint's width and depth, metres.
    :param height: ``(low, high)`` of a building's height, metres.
    :param n_tasks: task discs wanted.
    :param task_radius: ``(low, high)`` of a task disc's radius, metres.
    :param street: free ground kept between buildings and between a building and the edge, m.
    :param max_rounds: LHS designs drawn before giving up.
    :param location: ``latitude``, ``longitude``, ``timezone``, ``altitude`` of :class:`Campus`.
    :raises ValueError: naming ``n_buildings`` or ``n_tasks`` when they do not fit.
    """
    w, h = map(float, size)
    lo, hi = map(float, building_size)
    if not 0 < lo <= hi:
        raise ValueError(f"building_size must be (low, high) with 0 < low <= high, got {building_size!r}")
    hlo, hhi = map(float, height)
    if not 0 < hlo <= hhi:
        raise ValueError(f"height must be (low, high) with 0 < low <= high, got {height!r}")
    rlo, rhi = map(float, task_radius)
    if not 0 < rlo <= rhi:
        raise ValueError(f"task_radius must be (low, high) with 0 < low <= high, got {task_radius!r}")
    if int(n_buildings) < 0 or int(n_tasks) < 0:
        raise ValueError(f"n_buildings and n_tasks must be >= 0, got {n_buildings!r}, {n_tasks!r}")
    if not street >= 0:
        raise ValueError(f"street must be >= 0 metres, got {street!r}")
    if hi > min(w, h) - 2 * street:
        raise ValueError(f"building_size {building_size!r} does not fit a campus of {w} x {h} with street {street}")
    sampler = qmc.LatinHypercube(d=5, rng=rng)
    placed: list[np.ndarray] = []
    for attempt in range(max_rounds if n_buildings else 0):
        if attempt % 20 == 0:
            placed = []
        for u in sampler.random(int(n_buildings) - len(placed)):
            bw, bd = lo + u[2] * (hi - lo), lo + u[3] * (hi - lo)
            x0 = street + u[0] * (w - 2 * street - bw)
            y0 = street + u[1] * (h - 2 * street - bd)
            rect = np.array([x0, y0, x0 + bw, y0 + bd, hlo + u[4] * (hhi - hlo)])
            if not _overlaps(rect, placed, street):
                placed.append(rect)
        if len(placed) == int(n_buildings):
            break
    if len(placed) < int(n_buildings):
        raise ValueError(f"n_buildings: only {len(placed)} of {n_buildings} buildings of size {building_size!r} "
                         f"fit with streets of {street} m")
    campus = Campus(size=(w, h), buildings=tuple(tuple(r) for r in placed), **location)
    tasks: list[np.ndarray] = []
    task_sampler = qmc.LatinHypercube(d=3, rng=rng)
    for _ in range(max_rounds if n_tasks else 0):
        for u in task_sampler.random(int(n_tasks) - len(tasks)):
            r = rlo + u[2] * (rhi - rlo)
            centre = np.array([r + u[0] * (w - 2 * r), r + u[1] * (h - 2 * r)])
            apart = all(np.hypot(*(centre - t[:2])) > r + t[2] + street for t in tasks)
            if apart and campus.clearance(centre)[0] > r + 0.5 * street:
                tasks.append(np.array([*centre, r]))
        if len(tasks) == int(n_tasks):
            break
    if len(tasks) < int(n_tasks):
        raise ValueError(f"n_tasks: only {len(tasks)} of {n_tasks} task discs fit on the open ground")
    return Campus(size=(w, h), buildings=campus.buildings, tasks=tuple(tuple(t) for t in tasks), **location)


def _start_pose(rng: np.random.Generator, campus: Campus, clearance: float = 3.0) -> tuple[float, float, float]:
    w, h = campus.size
    for _ in range(200):
        points = rng.uniform((0.0, 0.0), (w, h), size=(64, 2))
        ok = np.flatnonzero(campus.clearance(points) > clearance)
        if len(ok):
            x, y = points[ok[0]]
            return float(x), float(y), float(rng.uniform(-math.pi, math.pi))
    raise ValueError("campus: no open ground for a start pose")


#: Design factors of the built-in suites: per campus (buildings (low, high), footprint
#: scale (low, high) on ``building_size``, height (low, high) metres) and per day (day of
#: year, start hour, typical cloud cover, wind speed m/s), each a (low, high) range that a
#: Latin hypercube spreads its samples over.
_SUITE_DESIGNS = {
    # Wide enough to hold the held-out days: denser and taller campuses, the equinox to
    # late September, and cloudy days, where policies trained on fair summer days broke
    # the battery constraint.
    "train": {"seed": 20_261_101, "campuses": 8, "days": 3, "buildings": (6, 12), "scale": (0.6, 1.0),
              "height": (8.0, 40.0), "day_of_year": (74, 268), "start_hour": (7.0, 10.0),
              "cover": (0.05, 0.6), "wind": (1.0, 8.0), "cloudy": (2, 9, 16, 22)},
    "validation": {"seed": 20_261_102, "campuses": 3, "days": 2, "buildings": (6, 12), "scale": (0.6, 1.0),
                   "height": (8.0, 40.0), "day_of_year": (74, 268), "start_hour": (7.0, 10.0),
                   "cover": (0.05, 0.6), "wind": (1.0, 8.0), "cloudy": (3,)},
    "train-v0": {"seed": 20_260_401, "campuses": 4, "days": 3, "buildings": (6, 10), "scale": (0.7, 1.0),
              "height": (8.0, 30.0), "day_of_year": (91, 243), "start_hour": (7.0, 10.0),
              "cover": (0.05, 0.45), "wind": (1.0, 8.0), "cloudy": ()},
    # Other campuses (denser, taller), other days (early spring to early autumn) and one
    # cloudy day, for held-out figures.
    "unseen": {"seed": 20_260_915, "campuses": 3, "days": 2, "buildings": (9, 12), "scale": (0.6, 0.9),
               "height": (10.0, 40.0), "day_of_year": (70, 265), "start_hour": (7.0, 10.0),
               "cover": (0.05, 0.45), "wind": (1.0, 8.0), "cloudy": (5,)},
}
_CLOUDY_COVER = 0.85


class CampusSuite:
    """A named, seeded, serialisable list of :class:`CampusScenario`.

    :param name: the suite's name (``"train"``, ``"unseen"`` or your own).
    :param scenarios: the scenarios in order.
    :param seed: the seed it was generated from, if any (kept for the record).
    """

    def __init__(self, name: str, scenarios: Sequence[CampusScenario], seed: int | None = None) -> None:
        if not isinstance(name, str) or not name:
            raise ValueError(f"name must be a non-empty string, got {name!r}")
        scenarios = tuple(scenarios)
        if not scenarios or not all(isinstance(s, CampusScenario) for s in scenarios):
            raise ValueError("scenarios must hold at least one CampusScenario, and only those")
        self.name, self.scenarios, self.seed = name, scenarios, seed
        campuses: dict[Campus, int] = {}
        for s in scenarios:
            campuses.setdefault(s.campus, len(campuses))
        self.campuses: tuple[Campus, ...] = tuple(campuses)
        self.campus_index = np.array([campuses[s.campus] for s in scenarios], dtype=np.int64)

    def __len__(self) -> int:
        return len(self.scenarios)

    def __getitem__(self, index: int) -> CampusScenario:
        return self.scenarios[index]

    def __iter__(self) -> Iterator[CampusScenario]:
        return iter(self.scenarios)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, CampusSuite) and (self.name, self.scenarios) == (other.name, other.scenarios)

    def __repr__(self) -> str:
        return f"CampusSuite(name={self.name!r}, scenarios={len(self)}, campuses={len(self.campuses)}, seed={self.seed})"

    # -- files ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "format": FORMAT_NAME, "version": FORMAT_VERSION, "name": self.name, "seed": self.seed,
            "campuses": [c.to_dict() for c in self.campuses],
            "scenarios": [{"campus": int(ci), "date": s.date, "start_hour": s.start_hour, "start": list(s.start),
                           "weather": s.weather} for ci, s in zip(self.campus_index, self.scenarios)],
        }

    @classmethod
    def from_dict(cls, data: dict) -> CampusSuite:
        if data.get("format") != FORMAT_NAME:
            raise ValueError(f"data is not a {FORMAT_NAME} (format={data.get('format')!r})")
        if data.get("version") != FORMAT_VERSION:
            raise ValueError(f"data has version {data.get('version')!r}, this code reads {FORMAT_VERSION}")
        campuses = [Campus.from_dict(d) for d in data["campuses"]]
        scenarios = [CampusScenario(campuses[d["campus"]], d["date"], d["start_hour"], tuple(d["start"]),
                                    dict(d["weather"])) for d in data["scenarios"]]
        return cls(data["name"], scenarios, seed=data.get("seed"))

    def save(self, path: str | os.PathLike) -> None:
        """Write the suite as JSON (to a temporary file, then renamed; floats round-trip)."""
        path = os.fspath(path)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(self.to_dict(), f, indent=1)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise

    @classmethod
    def load(cls, path: str | os.PathLike) -> CampusSuite:
        """Read a suite written by :meth:`save`."""
        with open(path, encoding="utf-8") as f:
            return cls.from_dict(json.load(f))

    # -- construction --------------------------------------------------------------------
    @classmethod
    def generate(cls, n_campuses: int, days_per_campus: int, seed: int, name: str = "custom",
                 buildings: tuple[int, int] = (6, 10), scale: tuple[float, float] = (0.7, 1.0),
                 height: tuple[float, float] = (8.0, 30.0), day_of_year: tuple[int, int] = (91, 243),
                 start_hour: tuple[float, float] = (7.0, 10.0), cover: tuple[float, float] = (0.05, 0.45),
                 wind: tuple[float, float] = (1.0, 8.0), cloudy: Sequence[int] = (),
                 campus_kwargs: dict | None = None) -> CampusSuite:
        """Generate a suite by design of experiments (see the module docstring).

        :param n_campuses: number of campuses (>= 1).
        :param days_per_campus: scenario-days per campus (>= 1).
        :param seed: seed of the generator (the same seed gives the same suite).
        :param name: the suite's name.
        :param buildings: ``(low, high)`` building count per campus.
        :param scale: ``(low, high)`` factor on :func:`generate_campus`'s ``building_size``.
        :param height: ``(low, high)`` building height, metres.
        :param day_of_year: ``(low, high)`` day of the year (1-365) of the dates.
        :param start_hour: ``(low, high)`` local start time, hours.
        :param cover: ``(low, high)`` typical cloud cover of a day, in [0, 1].
        :param wind: ``(low, high)`` wind speed at cloud level, m/s (direction uniform).
        :param cloudy: indices of scenarios made cloudy (typical cover 0.85).
        :param campus_kwargs: further keyword arguments of :func:`generate_campus`.
        """
        n_campuses, days = int(n_campuses), int(days_per_campus)
        if n_campuses < 1 or days < 1:
            raise ValueError(f"n_campuses and days_per_campus must be >= 1, got {n_campuses!r}, {days_per_campus!r}")
        for label, (lo, hi), bounds in (("buildings", buildings, (0, 1000)), ("scale", scale, (1e-9, 10.0)),
                                        ("height", height, (1e-9, 1000.0)), ("day_of_year", day_of_year, (1, 365)),
                                        ("start_hour", start_hour, (0.0, 23.999)), ("cover", cover, (0.0, 1.0)),
                                        ("wind", wind, (0.0, 100.0))):
            if not bounds[0] <= lo <= hi <= bounds[1]:
                raise ValueError(f"{label} must be (low, high) with {bounds[0]} <= low <= high <= {bounds[1]}, "
                                 f"got {(lo, hi)!r}")
        total = n_campuses * days
        if any(not 0 <= int(i) < total for i in cloudy):
            raise ValueError(f"cloudy must hold scenario indices in [0, {total}), got {tuple(cloudy)!r}")
        rng = np.random.default_rng(seed)
        kwargs = dict(campus_kwargs or {})
        base_size = kwargs.pop("building_size", (20.0, 60.0))
        campus_design = qmc.LatinHypercube(d=2, rng=rng).random(n_campuses)
        day_design = qmc.LatinHypercube(d=5, rng=rng).random(total)
        scenarios: list[CampusScenario] = []
        for i, u in enumerate(campus_design):
            n_build = round(float(buildings[0] + u[0] * (buildings[1] - buildings[0])))
            factor = scale[0] + u[1] * (scale[1] - scale[0])
            campus = generate_campus(rng, n_buildings=n_build, height=height,
                                     building_size=(factor * base_size[0], factor * base_size[1]), **kwargs)
            for j in range(days):
                k = i * days + j
                v = day_design[k]
                doy = round(float(day_of_year[0] + v[0] * (day_of_year[1] - day_of_year[0])))
                date = (_dt.date(YEAR, 1, 1) + _dt.timedelta(days=doy - 1)).isoformat()
                hour = start_hour[0] + v[1] * (start_hour[1] - start_hour[0])
                day_cover = _CLOUDY_COVER if k in set(map(int, cloudy)) else cover[0] + v[2] * (cover[1] - cover[0])
                speed, direction = wind[0] + v[3] * (wind[1] - wind[0]), 2.0 * math.pi * v[4]
                weather = {"seed": int(rng.integers(2**31)), "cover": float(day_cover),
                           "wind": (speed * math.sin(direction), speed * math.cos(direction))}
                scenarios.append(CampusScenario(campus, date, hour, _start_pose(rng, campus), weather))
        return cls(name, scenarios, seed=seed)

    @classmethod
    def builtin(cls, name: str) -> CampusSuite:
        """The built-in suite ``name`` (one of :data:`BUILTIN_SUITES`; fixed seeds)."""
        if name not in BUILTIN_SUITES:
            raise ValueError(f"suite name must be one of {BUILTIN_SUITES} or a CampusSuite, got {name!r}")
        return _builtin(name)


@lru_cache(maxsize=len(BUILTIN_SUITES))
def _builtin(name: str) -> CampusSuite:
    d = _SUITE_DESIGNS[name]
    return CampusSuite.generate(d["campuses"], d["days"], d["seed"], name=name, buildings=d["buildings"],
                                scale=d["scale"], height=d["height"], day_of_year=d["day_of_year"],
                                start_hour=d["start_hour"], cover=d["cover"], wind=d["wind"], cloudy=d["cloudy"])
