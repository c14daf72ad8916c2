"""The sun table against pvlib called directly, and its lookups."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pvlib
import pytest

from mentor_envs.solar.sun import COLUMNS, SunTable, SunTableSet

LAT, LON, TZ, ALT = 43.0, -78.8, "America/New_York", 180.0


@pytest.fixture(scope="module")
def table() -> SunTable:
    return SunTable(LAT, LON, date="2026-06-21", timezone=TZ, altitude=ALT, days=2)


def _pvlib_at(seconds, tilt=0.0, azimuth=180.0):
    times = pd.Timestamp("2026-06-21").tz_localize(TZ) + pd.to_timedelta(np.asarray(seconds, float), unit="s")
    times = pd.DatetimeIndex(times)
    sp = pvlib.solarposition.get_solarposition(times, LAT, LON, altitude=ALT)
    cs = pvlib.location.Location(LAT, LON, tz=TZ, altitude=ALT).get_clearsky(times, solar_position=sp)
    poa = pvlib.irradiance.get_total_irradiance(tilt, azimuth, sp["apparent_zenith"], sp["azimuth"],
                                                cs["dni"], cs["ghi"], cs["dhi"], albedo=0.2)
    return sp, cs, poa


def test_table_rows_equal_pvlib_called_directly(table):
    seconds = np.array([6.0, 9.0, 12.0, 15.5, 19.0, 30.0]) * 3600.0
    sp, cs, poa = _pvlib_at(seconds)
    np.testing.assert_allclose(table.elevation(seconds), sp["apparent_elevation"], atol=1e-9)
    np.testing.assert_allclose(table.azimuth(seconds), sp["azimuth"], atol=1e-9)
    for name in ("ghi", "dni", "dhi"):
        np.testing.assert_allclose(table.column(name, seconds), cs[name], atol=1e-9)
    np.testing.assert_allclose(table.column("poa_global", seconds), poa["poa_global"], atol=1e-9)
    np.testing.assert_allclose(table.poa_clear(seconds).sum(axis=-1), poa["poa_global"], atol=1e-9)


def test_lookups_between_rows_are_close_to_pvlib(table):
    rng = np.random.default_rng(0)
    seconds = rng.uniform(5 * 3600, 20 * 3600, size=25)
    sp, cs, _ = _pvlib_at(seconds)
    np.testing.assert_allclose(table.elevation(seconds), sp["apparent_elevation"], atol=0.1)
    np.testing.assert_allclose(table.azimuth(seconds), sp["azimuth"], atol=0.05)
    np.testing.assert_allclose(table.column("ghi", seconds), cs["ghi"], atol=1.0)


def test_a_tilted_panel_matches_pvlib():
    tilted = SunTable(LAT, LON, date="2026-06-21", timezone=TZ, altitude=ALT, panel_tilt=30.0, panel_azimuth=180.0)
    seconds = np.array([8.0, 13.0, 17.0]) * 3600.0
    _, _, poa = _pvlib_at(seconds, tilt=30.0)
    np.testing.assert_allclose(tilted.column("poa_global", seconds), poa["poa_global"], atol=1e-9)
    np.testing.assert_allclose(tilted.column("poa_direct", seconds), poa["poa_direct"], atol=1e-9)


def test_sample_is_batched_and_dark_at_night(table):
    t = np.array([[0.0, 3600.0], [12 * 3600.0, 13 * 3600.0]])
    values = table.sample(t)
    assert values.shape == (2, 2, len(COLUMNS))
    assert np.all(values[0, :, COLUMNS.index("ghi"):] == 0.0)
    assert np.all(values[1, :, COLUMNS.index("ghi")] > 500.0)
    direction = values[..., 1:4]
    np.testing.assert_allclose(np.linalg.norm(direction[1], axis=-1), 1.0, atol=1e-3)


def test_a_summer_day_carries_more_energy_than_a_winter_day():
    summer = SunTable(date="2026-06-21").daily_energy("ghi")
    winter = SunTable(date="2026-12-21").daily_energy("ghi")
    assert 6000.0 < summer < 9000.0 and winter < 0.4 * summer


@pytest.mark.parametrize("kwargs, word", [
    ({"latitude": 91.0}, "latitude"), ({"latitude": -90.5}, "latitude"),
    ({"longitude": 181.0}, "longitude"), ({"longitude": float("nan")}, "longitude"),
    ({"date": "2026-13-01"}, "date"), ({"timezone": "Mars/Olympus"}, "timezone"),
    ({"panel_tilt": 95.0}, "panel_tilt"), ({"days": 0}, "days"), ({"resolution_s": 0.0}, "resolution_s"),
])
def test_bad_parameters_name_themselves(kwargs, word):
    with pytest.raises(ValueError, match=word):
        SunTable(**kwargs)


def test_times_outside_the_table_are_refused(table):
    with pytest.raises(ValueError, match="t must be"):
        table.sample(np.array([-1.0]))
    with pytest.raises(ValueError, match="t must be"):
        table.sample(np.array([2 * 86_400.0 + 1.0]))


def test_a_set_of_tables_looks_each_robot_up_in_its_own_day(table):
    winter = SunTable(date="2026-12-21", days=2)
    tables = SunTableSet([table, winter])
    index = np.array([0, 1, 1, 0])
    t = np.array([12.0, 12.0, 9.5, 30.25]) * 3600.0
    expected = np.stack([(table, winter)[i].sample(ti) for i, ti in zip(index, t)])
    np.testing.assert_array_equal(tables.sample(index, t), expected)
    noon = tables.sample(index, 12 * 3600.0, ("ghi",))[:, 0]
    days = (table, winter)
    np.testing.assert_array_equal(noon, [days[i].column("ghi", 12 * 3600.0) for i in index])
    with pytest.raises(ValueError, match="index"):
        tables.sample(np.array([2]), 0.0)
    with pytest.raises(ValueError, match="days"):
        SunTableSet([table, SunTable(days=1)])


def test_columns_asked_for_are_those_of_the_whole_lookup(table):
    tables = SunTableSet([table, SunTable(date="2026-12-21", days=2)])
    rng = np.random.default_rng(3)
    t = rng.uniform(0.0, 2 * 86_400.0, (5, 3))
    index = rng.integers(0, 2, (5, 3))
    columns = ("poa_global", "elevation", "sun_x")
    picked = [COLUMNS.index(c) for c in columns]
    part = table.sample(t, columns)
    assert part.shape == (5, 3, 3)
    np.testing.assert_array_equal(part, table.sample(t)[..., picked])
    part = tables.sample(index, t, columns)
    assert part.shape == (5, 3, 3)
    np.testing.assert_array_equal(part, tables.sample(index, t)[..., picked])
    np.testing.assert_array_equal(tables.sample(index[0], 3600.0, ("ghi",)),
                                  tables.sample(index[0], 3600.0)[..., [COLUMNS.index("ghi")]])
