"""Battery and panel bookkeeping: energy in = energy out + stored, over a day."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mentor_envs.solar.battery import BatteryBank, BatteryParams
from mentor_envs.solar.sun import SunTable
from mentor_envs.solar.weather import CloudField


def test_the_books_balance_over_a_simulated_day():
    sun = SunTable(date="2026-05-15", days=2)
    clouds = CloudField(seed=2, cover=0.3, variability=0.3)
    n, dt = 6, 60.0
    bank = BatteryBank(n)
    bank.reset(charge_wh=np.array([60.0, 95.0, 5.0, 60.0, 100.0, 30.0]))
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 300, (2, n))
    for step in range(int(24 * 3600 / dt)):
        t = 8 * 3600.0 + step * dt
        poa = sun.poa_clear(t + 0.5 * dt)
        irradiance = clouds.factor_at(x, y, t) * poa.sum(axis=-1)
        motion = np.array([0.0, 0.0, 1.0, rng.uniform(), 0.0, rng.choice([0.0, 0.5])])
        command = np.array([True, True, False, rng.uniform() < 0.5, True, rng.uniform() < 0.7])
        bank.step(dt, command, motion, irradiance)
    flows = bank.harvested + bank.consumed + bank.spilled + np.abs(bank.charge - bank.initial_charge)
    assert np.all(np.abs(bank.balance_error()) <= 1e-9 * flows)
    assert bank.spilled[4] > 0.0 and bank.harvested[0] > 100.0      # a full pack spills; a day harvests
    assert bank.unmet[2] > 0.0 and bank.charge[2] == 0.0            # a driving robot runs dry
    assert bank.harvested[2] == 0.0 and bank.min_charge[2] == 0.0
    np.testing.assert_allclose(bank.conversion_loss, 0.05 * bank.harvested, rtol=1e-12)
    assert np.all((bank.charge >= 0.0) & (bank.charge <= 100.0))


@pytest.mark.parametrize("motion", [0.0, 1.0])
def test_with_the_panel_always_closed_the_charge_falls_to_empty_after_capacity_over_drain(motion):
    params = BatteryParams(initial_charge_wh=100.0)
    drain_w = params.idle_w + params.sensing_w + params.driving_w * motion
    bank = BatteryBank(2, params)
    dt, charges = 60.0, [100.0]
    while bank.charge[0] > 0.0:
        bank.step(dt, False, motion, 900.0)
        charges.append(bank.charge[0])
    assert np.all(np.diff(charges) < 0.0)
    hours = (len(charges) - 1) * dt / 3600.0
    assert hours == pytest.approx(math.ceil(params.capacity_wh / drain_w * 60.0) / 60.0)
    assert bank.empty.all() and bank.harvested[0] == 0.0


def test_opening_takes_time_and_charging_needs_open_panels_and_standing_still():
    params = BatteryParams(transition_s=30.0, actuator_w=0.0, idle_w=0.0, sensing_w=0.0, driving_w=0.0)
    bank = BatteryBank(3, params)
    irradiance = 1000.0
    out = bank.step(10.0, True, np.array([0.0, 0.5, 0.0]), irradiance)
    np.testing.assert_allclose(bank.panel, 1.0 / 3.0)
    assert not bank.is_open.any() and np.all(out == 0.0)
    bank.step(60.0, np.array([True, True, False]), np.array([0.0, 0.5, 0.0]), irradiance)
    # Robot 0: open after 20 more seconds, then 40 s of charging; robot 1 moves: none;
    # robot 2 was told to close: it folds back and never charges.
    expected = 0.2 * 0.18 * 1000.0 * 40.0 / 3600.0
    np.testing.assert_allclose(bank.harvested, [expected, 0.0, 0.0], rtol=1e-12)
    np.testing.assert_array_equal(bank.is_open, [True, True, False])
    assert bank.is_closed[2]
    bank.step(60.0, False, 0.0, irradiance)
    assert bank.harvested[0] == pytest.approx(expected) and bank.is_closed.all()


def test_drain_terms_and_state_views():
    params = BatteryParams(initial_charge_wh=50.0, transition_s=0.0)
    bank = BatteryBank(2, params)
    bank.step(3600.0, False, np.array([0.0, 1.0]), 0.0, sensing=np.array([False, True]))
    np.testing.assert_allclose(bank.consumed, [2.5, 13.5])
    np.testing.assert_allclose(bank.soc, [0.475, 0.365])
    np.testing.assert_allclose(bank.margin, [27.5, 16.5])
    bank.reset(mask=np.array([False, True]))
    np.testing.assert_allclose(bank.charge, [47.5, 50.0])
    np.testing.assert_allclose(bank.consumed, [2.5, 0.0])
    assert params.panel_peak_w == pytest.approx(36.0)


@pytest.mark.parametrize("kwargs, word", [
    ({"capacity_wh": -1.0}, "capacity_wh"), ({"capacity_wh": 0.0}, "capacity_wh"),
    ({"threshold_wh": 120.0}, "threshold_wh"), ({"initial_charge_wh": 101.0}, "initial_charge_wh"),
    ({"panel_area_m2": -0.1}, "panel_area_m2"), ({"panel_efficiency": 0.0}, "panel_efficiency"),
    ({"charge_efficiency": 1.5}, "charge_efficiency"), ({"driving_w": -1.0}, "driving_w"),
    ({"idle_w": float("inf")}, "idle_w"), ({"transition_s": -3.0}, "transition_s"),
])
def test_bad_parameters_name_themselves(kwargs, word):
    with pytest.raises(ValueError, match=word):
        BatteryParams(**kwargs)


def test_bad_step_arguments_are_refused():
    bank = BatteryBank(2)
    with pytest.raises(ValueError, match="dt"):
        bank.step(0.0, True, 0.0, 100.0)
    with pytest.raises(ValueError, match="motion"):
        bank.step(1.0, True, 1.5, 100.0)
    with pytest.raises(ValueError, match="irradiance"):
        bank.step(1.0, True, 0.0, -1.0)
    with pytest.raises(ValueError, match="charge_wh"):
        bank.reset(charge_wh=200.0)
    with pytest.raises(ValueError, match="n must"):
        BatteryBank(0)
