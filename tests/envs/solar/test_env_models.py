"""The fast paths the env takes through the models equal the models' own equations."""

from __future__ import annotations

import numpy as np
import pytest

from mentor_envs.solar.battery import BatteryBank
from mentor_envs.solar.belief import SolarBelief


def test_separable_features_equal_the_direct_features():
    belief = SolarBelief(2, (300.0, 240.0), basis_per_side=8, dtype=np.float64)
    points = np.random.default_rng(0).uniform(-50.0, 350.0, (3, 7, 2))
    np.testing.assert_allclose(belief.separable_features(points), belief.features(points), rtol=1e-12, atol=0.0)
    far = np.array([[5000.0, 5000.0]])
    assert np.all(belief.separable_features(far) == 0.0)  # tails cut to exact zeros
    with pytest.raises(ValueError, match="points"):
        belief.separable_features(np.zeros((3, 3)))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_indexed_updates_and_reads_equal_the_full_batch_ones(dtype):
    rng = np.random.default_rng(1)
    full = SolarBelief(6, (300.0, 300.0), dtype=dtype)
    part = SolarBelief(6, (300.0, 300.0), dtype=dtype)
    index = np.array([1, 4, 5])
    mask = np.zeros(6, dtype=bool)
    mask[index] = True
    tol = dict(rtol=1e-10, atol=1e-12) if dtype == np.float64 else dict(rtol=2e-4, atol=2e-6)
    for _ in range(5):
        positions = rng.uniform(0.0, 300.0, (6, 2))
        values = rng.uniform(0.3, 1.0, 6)
        full.predict(1e-3)
        expected = full.update(positions, values, mask=mask)
        part.predict_at(np.full(3, 1e-3), index)
        drop = part.update_features(part.features(positions[index]), values[index], index)
        np.testing.assert_allclose(drop, expected[index], **tol)
    np.testing.assert_allclose(part.cov[index], full.cov[index], **tol)
    np.testing.assert_allclose(part.mean[index], full.mean[index], **tol)
    untouched = np.setdiff1d(np.arange(6), index)
    np.testing.assert_array_equal(part.cov[untouched], SolarBelief(6, (300.0, 300.0), dtype=dtype).cov[untouched])
    points = rng.uniform(0.0, 300.0, (3, 4, 2))
    mean, std = part.mean_std_features(part.features(points), index)
    ref_points = np.zeros((6, 4, 2))
    ref_points[index] = points
    ref_mean, ref_std = full.mean_std(ref_points)
    np.testing.assert_allclose(mean, ref_mean[index], **tol)
    np.testing.assert_allclose(std, ref_std[index], **tol)
    with pytest.raises(ValueError, match="q"):
        part.predict_at(-1.0, index)


def test_a_battery_step_on_some_robots_equals_the_step_of_those_robots_alone():
    rng = np.random.default_rng(2)
    bank, alone = BatteryBank(5), BatteryBank(2)
    index = np.array([0, 3])
    for _ in range(50):
        command = rng.random(5) < 0.5
        motion = np.where(rng.random(5) < 0.5, 0.0, rng.random(5))
        irradiance = rng.uniform(0.0, 900.0, 5)
        frozen = bank.charge[[1, 2, 4]].copy()
        stored = bank.step(120.0, command[index], motion[index], irradiance[index], index=index)
        expected = alone.step(120.0, command[index], motion[index], irradiance[index])
        np.testing.assert_array_equal(stored, expected)
        np.testing.assert_array_equal(bank.charge[[1, 2, 4]], frozen)
    for name in ("charge", "panel", "min_charge", "harvested", "consumed", "conversion_loss", "spilled", "unmet"):
        np.testing.assert_array_equal(getattr(bank, name)[index], getattr(alone, name))
    assert np.all(bank.harvested[[1, 2, 4]] == 0.0)


def test_ageing_in_the_update_pass_equals_relax_then_update_and_relaxes_to_the_prior():
    rng = np.random.default_rng(3)
    fused = SolarBelief(4, (300.0, 300.0), dtype=np.float64)
    split = SolarBelief(4, (300.0, 300.0), dtype=np.float64)
    decay = np.array([0.9, 1.0, 0.5, 0.97])
    mask = np.array([True, True, False, True])
    for _ in range(6):
        positions, values = rng.uniform(0.0, 300.0, (4, 2)), rng.uniform(0.3, 1.0, 4)
        phi = fused.features(positions)
        drop = fused.update_features(phi, values, mask=mask, decay=decay)
        split.relax(decay)
        np.testing.assert_allclose(drop, split.update(positions, values, mask=mask), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(fused.cov, split.cov, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(fused.mean, split.mean, rtol=1e-9, atol=1e-15)
    u0 = fused.prior_uncertainty()
    before = fused.uncertainty()
    fused.relax(0.8)
    np.testing.assert_allclose(fused.uncertainty(), 0.64 * before + 0.36 * u0, rtol=1e-9)
    for _ in range(200):
        fused.relax(0.8)
    np.testing.assert_allclose(fused.cov, np.broadcast_to(fused.prior_covariance(), fused.cov.shape), atol=1e-12)
    with pytest.raises(ValueError, match="decay"):
        fused.relax(1.5)


@pytest.mark.parametrize("pattern", ["long runs", "scattered", "unsorted"])
def test_indexed_paths_over_several_blocks_equal_the_slice_path_exactly(pattern):
    rng = np.random.default_rng(4)
    n = 150
    a, b = SolarBelief(n, (300.0, 300.0)), SolarBelief(n, (300.0, 300.0))
    if pattern == "long runs":  # a few robots out: the rest are updated in place
        index = np.sort(rng.choice(n, 140, replace=False))
    elif pattern == "scattered":  # every other robot: gathered in blocks
        index = np.arange(1, n, 2)
    else:
        index = rng.permutation(n)[:120]
    for _ in range(3):
        positions, values = rng.uniform(0.0, 300.0, (n, 2)), rng.uniform(0.3, 1.0, n)
        decay = np.where(rng.random(n) < 0.5, 0.95, 1.0)
        mask = rng.random(n) < 0.8
        phi = a.separable_features(positions)
        whole = a.update_features(phi, values, slice(None), mask=mask & np.isin(np.arange(n), index),
                                  decay=np.where(np.isin(np.arange(n), index), decay, 1.0))
        part = b.update_features(phi[index], values[index], index, mask=mask[index], decay=decay[index])
        np.testing.assert_array_equal(part, whole[index])
    np.testing.assert_array_equal(a.cov, b.cov)
    np.testing.assert_array_equal(a.mean, b.mean)
    points = rng.uniform(0.0, 300.0, (n, 9, 2))
    phi = a.separable_features(points)
    mean, std = a.mean_std_features(phi)
    part_mean, part_std = b.mean_std_features(phi[index], index)
    np.testing.assert_array_equal(part_mean, mean[index])
    np.testing.assert_array_equal(part_std, std[index])
