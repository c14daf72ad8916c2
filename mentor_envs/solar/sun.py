"""The sun over a campus for one scenario-day: a table computed once with pvlib.

The sun is the same everywhere on a campus a few hundred metres across, so its position
and the clear-sky irradiance depend on time only. :class:`SunTable` evaluates them with
pvlib once, on a regular grid of times (1 minute by default) from local midnight of the
scenario's date, and afterwards answers at any time by linear interpolation, batched over
robots (one array of times in, one array per quantity out). Building the table is the
only pvlib call; a lookup is a few numpy operations.

What is computed (pvlib, the field's reference library for solar position and irradiance):

* solar position: :func:`pvlib.solarposition.get_solarposition` (NREL SPA, numpy
  implementation) at the campus's latitude, longitude and altitude;
* clear-sky irradiance: Ineichen-Perez model through
  :meth:`pvlib.location.Location.get_clearsky` (global horizontal GHI, direct normal DNI,
  diffuse horizontal DHI, in W/m^2, with pvlib's monthly Linke turbidity climatology);
* irradiance on the open panel (plane of array, POA):
  :func:`pvlib.irradiance.get_total_irradiance` (isotropic sky) for a panel of
  ``panel_tilt`` degrees facing ``panel_azimuth``, split into its direct (beam) part,
  which a building's shadow removes, and its diffuse part (sky and ground), which it does
  not.

Conventions: times are seconds elapsed since local midnight of ``date`` (in the campus's
time zone), so ``t = 12 * 3600`` is local noon on a day without a clock change; the
azimuth is in degrees clockwise from north (90 = east); the sun's unit vector is given in
campus coordinates ``x`` east, ``y`` north, ``z`` up.
"""

from __future__ import annotations

import datetime as _dt

import numpy as np
import pandas as pd
import pvlib

__all__ = ["COLUMNS", "SunTable", "SunTableSet", "validate_location"]

#: The table's columns, in order (units: degrees, W/m^2, unit vector components).
COLUMNS = (
    "elevation",      # apparent solar elevation (refraction-corrected), degrees
    "sun_x",          # sun direction unit vector, east component
    "sun_y",          # north component
    "sun_z",          # up component
    "ghi",            # clear-sky global horizontal irradiance, W/m^2
    "dni",            # clear-sky direct normal irradiance, W/m^2
    "dhi",            # clear-sky diffuse horizontal irradiance, W/m^2
    "poa_global",     # clear-sky irradiance on the open panel, W/m^2
    "poa_direct",     # its direct (beam) part, W/m^2
    "poa_diffuse",    # its diffuse part (sky + ground reflected), W/m^2
)
_INDEX = {name: i for i, name in enumerate(COLUMNS)}
SECONDS_PER_DAY = 86_400.0


def validate_location(latitude: float, longitude: float) -> tuple[float, float]:
    """``(latitude, longitude)`` as floats, or ``ValueError`` naming the one out of range
    (latitude in [-90, 90] degrees north, longitude in [-180, 180] degrees east)."""
    lat, lon = float(latitude), float(longitude)
    if not (np.isfinite(lat) and -90.0 <= lat <= 90.0):
        raise ValueError(f"latitude must be in [-90, 90] degrees, got {latitude!r}")
    if not (np.isfinite(lon) and -180.0 <= lon <= 180.0):
        raise ValueError(f"longitude must be in [-180, 180] degrees, got {longitude!r}")
    return lat, lon


class SunTable:
    """Sun position and clear-sky irradiance over one scenario-day, looked up fast.

    :param latitude: degrees north, in [-90, 90] (default the University at Buffalo's
        North Campus, the thesis's campus).
    :param longitude: degrees east, in [-180, 180] (west is negative).
    :param date: the scenario's local date, ``"YYYY-MM-DD"`` or a :class:`datetime.date`.
    :param timezone: IANA time-zone name of the campus (sets what local midnight is).
    :param altitude: metres above sea level (pressure for the solar position and the
        clear-sky model); Buffalo is about 180 m.
    :param panel_tilt: tilt of the open panel from horizontal, degrees in [0, 90]. The
        default 0 (panels folded out flat) makes the panel's irradiance independent of
        the robot's heading, so one table serves every robot.
    :param panel_azimuth: the direction the tilted panel faces, degrees clockwise from
        north (irrelevant at tilt 0).
    :param albedo: ground reflectance for the panel's ground-reflected part (0.2: grass
        and concrete, pvlib's default).
    :param resolution_s: table spacing in seconds (default 60).
    :param days: how many days from local midnight the table covers (an episode that
        starts in the morning and runs a full day-night cycle needs 2).
    """

    def __init__(self, latitude: float = 43.0, longitude: float = -78.8,
                 date: str | _dt.date = "2026-06-21", timezone: str = "America/New_York",
                 altitude: float = 180.0, panel_tilt: float = 0.0, panel_azimuth: float = 180.0,
                 albedo: float = 0.2, resolution_s: float = 60.0, days: int = 1) -> None:
        self.latitude, self.longitude = validate_location(latitude, longitude)
        if not 0.0 <= float(panel_tilt) <= 90.0:
            raise ValueError(f"panel_tilt must be in [0, 90] degrees, got {panel_tilt!r}")
        if not 0.0 <= float(albedo) <= 1.0:
            raise ValueError(f"albedo must be in [0, 1], got {albedo!r}")
        if not (np.isfinite(float(resolution_s)) and 1.0 <= float(resolution_s) <= 3600.0):
            raise ValueError(f"resolution_s must be in [1, 3600] seconds, got {resolution_s!r}")
        if int(days) != days or int(days) < 1:
            raise ValueError(f"days must be a positive whole number, got {days!r}")
        if not np.isfinite(float(altitude)):
            raise ValueError(f"altitude must be a finite number of metres, got {altitude!r}")
        try:
            self.date = _dt.date.fromisoformat(str(date))
        except ValueError:
            raise ValueError(f"date must be an ISO date 'YYYY-MM-DD', got {date!r}") from None
        try:
            self.midnight = pd.Timestamp(self.date.isoformat()).tz_localize(timezone)
        except Exception as error:  # pytz / zoneinfo raise their own types
            raise ValueError(f"timezone must be an IANA time-zone name, got {timezone!r}") from error
        self.timezone = timezone
        self.altitude = float(altitude)
        self.panel_tilt, self.panel_azimuth = float(panel_tilt), float(panel_azimuth) % 360.0
        self.albedo = float(albedo)
        self.resolution_s = float(resolution_s)
        self.days = int(days)
        self.duration_s = self.days * SECONDS_PER_DAY
        n = int(np.ceil(self.duration_s / self.resolution_s)) + 1
        #: Seconds since local midnight of each row.
        self.seconds = np.arange(n, dtype=np.float64) * self.resolution_s
        #: The table, one row per time of :attr:`seconds`, one column per :data:`COLUMNS`.
        self.values = self._compute(self.times(self.seconds))
        self.values.setflags(write=False)

    # -- pvlib, once -----------------------------------------------------------------------
    def times(self, seconds) -> pd.DatetimeIndex:
        """The time-zone aware timestamps of ``seconds`` since local midnight."""
        return pd.DatetimeIndex(self.midnight + pd.to_timedelta(np.asarray(seconds, dtype=np.float64), unit="s"))

    def _compute(self, times: pd.DatetimeIndex) -> np.ndarray:
        solpos = pvlib.solarposition.get_solarposition(times, self.latitude, self.longitude,
                                                       altitude=self.altitude)
        location = pvlib.location.Location(self.latitude, self.longitude, tz=self.timezone,
                                           altitude=self.altitude)
        clear = location.get_clearsky(times, model="ineichen", solar_position=solpos)
        poa = pvlib.irradiance.get_total_irradiance(
            self.panel_tilt, self.panel_azimuth, solpos["apparent_zenith"], solpos["azimuth"],
            clear["dni"], clear["ghi"], clear["dhi"], albedo=self.albedo, model="isotropic")
        elevation = solpos["apparent_elevation"].to_numpy(np.float64)
        el, az = np.radians(elevation), np.radians(solpos["azimuth"].to_numpy(np.float64))
        table = np.empty((len(times), len(COLUMNS)), dtype=np.float64)
        table[:, _INDEX["elevation"]] = elevation
        table[:, _INDEX["sun_x"]] = np.cos(el) * np.sin(az)
        table[:, _INDEX["sun_y"]] = np.cos(el) * np.cos(az)
        table[:, _INDEX["sun_z"]] = np.sin(el)
        for name in ("ghi", "dni", "dhi"):
            table[:, _INDEX[name]] = clear[name].to_numpy(np.float64)
        for name in ("poa_global", "poa_direct", "poa_diffuse"):
            table[:, _INDEX[name]] = np.nan_to_num(poa[name].to_numpy(np.float64))
        # Below the horizon pvlib may leave tiny non-zero diffuse values; nothing reaches
        # the panel then, and a zero keeps "dark" exact for the battery's bookkeeping.
        table[elevation <= 0.0, _INDEX["ghi"]:] = 0.0
        return table

    # -- lookups ---------------------------------------------------------------------------
    def _weights(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=np.float64)
        if t.size and not (np.all(t >= 0.0) and np.all(t <= self.duration_s)):
            raise ValueError(f"t must be seconds in [0, {self.duration_s:g}] since local midnight "
                             f"of {self.date.isoformat()}, got values in [{t.min():g}, {t.max():g}]")
        pos = t / self.resolution_s
        i0 = np.minimum(pos.astype(np.int64), len(self.seconds) - 2)
        return i0, i0 + 1, (pos - i0)[..., None]

    def sample(self, t, columns: tuple[str, ...] | None = None) -> np.ndarray:
        """The table linearly interpolated at times ``t`` (any shape, seconds since local
        midnight): an array of shape ``t.shape + (len(columns),)`` (default all
        :data:`COLUMNS`, in order)."""
        i0, i1, w = self._weights(t)
        if columns is None:
            return self.values[i0] * (1.0 - w) + self.values[i1] * w
        # The rows and columns asked for, gathered at once (not a copy of the table's columns).
        cols = np.array([_INDEX[c] for c in columns])
        return self.values[i0[..., None], cols] * (1.0 - w) + self.values[i1[..., None], cols] * w

    def column(self, name: str, t) -> np.ndarray:
        """One column of :data:`COLUMNS` interpolated at ``t`` (same shape as ``t``)."""
        if name not in _INDEX:
            raise ValueError(f"name must be one of {COLUMNS}, got {name!r}")
        i0, i1, w = self._weights(t)
        col = self.values[:, _INDEX[name]]
        return col[i0] * (1.0 - w[..., 0]) + col[i1] * w[..., 0]

    def elevation(self, t) -> np.ndarray:
        """Apparent solar elevation in degrees at ``t``."""
        return self.column("elevation", t)

    def azimuth(self, t) -> np.ndarray:
        """Solar azimuth in degrees clockwise from north, in [0, 360), at ``t`` (from the
        interpolated direction vector, so it is right across north)."""
        xy = self.sample(t, ("sun_x", "sun_y"))
        return np.degrees(np.arctan2(xy[..., 0], xy[..., 1])) % 360.0

    def poa_clear(self, t) -> np.ndarray:
        """Clear-sky irradiance on the open panel at ``t``, W/m^2, ``(direct, diffuse)``
        along the last axis."""
        return self.sample(t, ("poa_direct", "poa_diffuse"))

    def daily_energy(self, column: str = "poa_global") -> float:
        """The day's clear-sky energy of an irradiance column over the table, Wh/m^2
        (trapezoid rule)."""
        if column not in COLUMNS[4:]:
            raise ValueError(f"column must be an irradiance column {COLUMNS[4:]}, got {column!r}")
        return float(np.trapezoid(self.values[:, _INDEX[column]], self.seconds) / 3600.0)

    def __repr__(self) -> str:
        return (f"SunTable(latitude={self.latitude}, longitude={self.longitude}, date={self.date.isoformat()!r}, "
                f"timezone={self.timezone!r}, days={self.days}, resolution_s={self.resolution_s:g})")


class SunTableSet:
    """Several scenario-days' tables stacked, for robots on different days in one batch.

    :param tables: :class:`SunTable` objects of the same ``resolution_s`` and ``days``.

    ``sample(index, t)`` looks robot ``i`` up in table ``index[i]`` at time ``t[i]``; it
    equals ``tables[index[i]].sample(t[i])``.
    """

    def __init__(self, tables) -> None:
        self.tables = tuple(tables)
        if not self.tables or not all(isinstance(t, SunTable) for t in self.tables):
            raise ValueError("tables must hold at least one SunTable, and only those")
        first = self.tables[0]
        if any(t.resolution_s != first.resolution_s or t.days != first.days for t in self.tables):
            raise ValueError("tables must share resolution_s and days")
        self.resolution_s, self.duration_s = first.resolution_s, first.duration_s
        #: ``(S, rows, len(COLUMNS))``: the tables, stacked.
        self.values = np.stack([t.values for t in self.tables])
        self.values.setflags(write=False)

    def __len__(self) -> int:
        return len(self.tables)

    def sample(self, index, t, columns: tuple[str, ...] | None = None) -> np.ndarray:
        """Table ``index`` interpolated at ``t`` (broadcast together): shape
        ``broadcast + (len(columns),)``."""
        index = np.asarray(index, dtype=np.int64)
        if index.size and (index.min() < 0 or index.max() >= len(self.tables)):
            raise ValueError(f"index must be in [0, {len(self.tables)}), got values in [{index.min()}, {index.max()}]")
        i0, i1, w = self.tables[0]._weights(t)
        index, i0, i1 = np.broadcast_arrays(index, i0, i1)
        if columns is None:
            return self.values[index, i0] * (1.0 - w) + self.values[index, i1] * w
        cols = np.array([_INDEX[c] for c in columns])  # gathered with the rows, as in SunTable.sample
        index = index[..., None]
        return self.values[index, i0[..., None], cols] * (1.0 - w) + self.values[index, i1[..., None], cols] * w
