"""The finite-basis GP belief against dense Gaussian conditioning."""

from __future__ import annotations

import numpy as np
import pytest

from mentor_envs.solar.belief import SolarBelief

EXTENT = (100.0, 80.0)


def _belief(n=1, **kwargs) -> SolarBelief:
    return SolarBelief(n, EXTENT, basis_per_side=5, grid_per_side=8, dtype=np.float64, **kwargs)


def test_rank_one_updates_equal_the_dense_gp_posterior():
    belief = _belief()
    rng = np.random.default_rng(0)
    xs = rng.uniform((0, 0), EXTENT, size=(6, 2))
    ys = rng.uniform(0.3, 1.0, size=6)
    for x, y in zip(xs, ys):
        belief.update(x[None], np.array([y]))
    # The same GP, dense: kernel k(p, p') = phi(p)' S0 phi(p') on a small grid of points.
    grid = np.stack(np.meshgrid(np.linspace(0, 100, 6), np.linspace(0, 80, 5)), axis=-1).reshape(-1, 2)
    s0 = belief.prior_covariance()
    phi_g, phi_x = belief.features(grid), belief.features(xs)
    k_gx, k_xx, k_gg = phi_g @ s0 @ phi_x.T, phi_x @ s0 @ phi_x.T, phi_g @ s0 @ phi_g.T
    gain = np.linalg.solve(k_xx + belief.noise_var * np.eye(len(xs)), k_gx.T).T
    dense_mean = belief.prior_mean + gain @ (ys - belief.prior_mean)
    dense_cov = k_gg - gain @ k_gx.T
    mean, std = belief.mean_std(grid)
    np.testing.assert_allclose(mean[0], dense_mean, atol=1e-8)
    np.testing.assert_allclose(std[0], np.sqrt(np.maximum(np.diag(dense_cov), 0.0)), atol=1e-8)
    # U is the grid-averaged predictive variance of f over the belief's own grid.
    phi_u = belief.grid_basis
    u_dense = np.trace(phi_u @ belief.cov[0] @ phi_u.T) / len(phi_u)
    assert belief.uncertainty()[0] == pytest.approx(u_dense, rel=1e-10)


def test_u_falls_with_every_measurement_by_the_returned_drop_and_grows_with_process_noise():
    belief = _belief(n=3)
    assert belief.uncertainty() == pytest.approx([0.0625] * 3)
    assert belief.prior_uncertainty() == pytest.approx(0.0625)
    rng = np.random.default_rng(1)
    before = belief.uncertainty()
    for _ in range(10):
        drop = belief.update(rng.uniform((0, 0), EXTENT, size=(3, 2)), rng.uniform(0.4, 1.0, 3))
        after = belief.uncertainty()
        assert np.all(after < before) and np.all(drop > 0)
        np.testing.assert_allclose(before - after, drop, rtol=1e-8)
        before = after
    belief.predict(1e-3)
    grown = belief.uncertainty()
    assert np.all(grown > before)
    np.testing.assert_allclose(grown - before, 1e-3 * np.trace(belief.gram), rtol=1e-8)


def test_robots_are_independent_and_masked_robots_do_not_change():
    rng = np.random.default_rng(2)
    batch = _belief(n=4)
    singles = [_belief(n=1) for _ in range(4)]
    for _ in range(5):
        p = rng.uniform((0, 0), EXTENT, size=(4, 2))
        y = rng.uniform(0.3, 1.0, 4)
        mask = rng.uniform(size=4) < 0.7
        batch.update(p, y, mask=mask)
        for i, single in enumerate(singles):
            if mask[i]:
                single.update(p[i:i + 1], y[i:i + 1])
    for i, single in enumerate(singles):
        np.testing.assert_allclose(batch.mean[i], single.mean[0], atol=1e-12)
        np.testing.assert_allclose(batch.cov[i], single.cov[0], atol=1e-12)
    batch.reset(mask=np.array([True, False, False, False]))
    assert batch.uncertainty()[0] == pytest.approx(batch.prior_uncertainty())


def test_measuring_in_one_place_teaches_about_its_neighbourhood():
    belief = SolarBelief(1, (300.0, 300.0))
    for _ in range(5):
        belief.update(np.array([[150.0, 150.0]]), np.array([0.4]))
    mean, std = belief.mean_std(np.array([[150.0, 150.0], [160.0, 150.0], [290.0, 10.0]]))
    assert mean[0, 0] == pytest.approx(0.4, abs=0.02) and mean[0, 1] < 0.55
    assert mean[0, 2] == pytest.approx(0.75, abs=0.02)
    assert std[0, 0] < 0.05 < std[0, 2]
    assert belief.mean.dtype == np.float32


def test_mean_std_shapes():
    belief = _belief(n=2)
    mean, std = belief.mean_std(np.zeros((2, 7, 2)))
    assert mean.shape == std.shape == (2, 7)
    mean, std = belief.grid_mean_std()
    assert mean.shape == (2, 64)


@pytest.mark.parametrize("kwargs, word", [
    ({"n": 0}, "n must"), ({"extent": (0.0, 10.0)}, "extent"), ({"basis_per_side": 0}, "basis_per_side"),
    ({"prior_std": 0.0}, "prior_std"), ({"noise_std": -1.0}, "noise_std"), ({"length_scale": 0.0}, "length_scale"),
    ({"dtype": np.int32}, "dtype"), ({"grid_per_side": 2.5}, "grid_per_side"),
])
def test_bad_parameters_name_themselves(kwargs, word):
    args = {"n": 1, "extent": EXTENT, **kwargs}
    with pytest.raises(ValueError, match=word):
        SolarBelief(**args)


def test_bad_measurements_are_refused():
    belief = _belief(n=2)
    with pytest.raises(ValueError, match="positions"):
        belief.update(np.zeros((3, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="values"):
        belief.update(np.zeros((2, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="q must"):
        belief.predict(-1.0)
