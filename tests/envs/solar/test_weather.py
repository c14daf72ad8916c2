"""The drifting cloud field and the clear-sky to actual irradiance rule."""

from __future__ import annotations

import numpy as np
import pytest

from mentor_envs.solar.weather import (
    CloudField,
    CloudFieldSet,
    cloud_factor,
    panel_irradiance,
)


def test_the_linear_cloud_cover_rule():
    np.testing.assert_allclose(cloud_factor(np.array([0.0, 0.5, 1.0])), [1.0, 0.675, 0.35])
    # In shadow only the diffuse part gets through; clouds scale both.
    np.testing.assert_allclose(panel_irradiance(600.0, 100.0, 0.0, [True, False]), [700.0, 100.0])
    np.testing.assert_allclose(panel_irradiance(600.0, 100.0, 1.0, True), 0.35 * 700.0)


def test_cover_is_in_range_seeded_and_batched():
    field = CloudField(seed=3, cover=0.5, variability=0.6)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 300, (2, 1000))
    t = rng.uniform(0, 86_400, 1000)
    cc = field.cover_at(x, y, t)
    assert cc.shape == (1000,) and cc.min() >= 0.0 and cc.max() <= 1.0
    assert (cc == 0.0).any() and (cc == 1.0).any() and ((cc > 0) & (cc < 1)).any()
    np.testing.assert_array_equal(cc, CloudField(seed=3, cover=0.5, variability=0.6).cover_at(x, y, t))
    assert not np.array_equal(cc, CloudField(seed=4, cover=0.5, variability=0.6).cover_at(x, y, t))
    one = np.array([field.cover_at(x[i], y[i], t[i]) for i in range(10)])
    np.testing.assert_allclose(one, cc[:10], rtol=1e-12)


def test_the_pattern_drifts_with_the_wind():
    field = CloudField(seed=1, cover=0.4, variability=0.3, wind=(5.0, -2.0), evolution_s=np.inf)
    x, y = np.meshgrid(np.linspace(0, 300, 11), np.linspace(0, 300, 11))
    t = 600.0
    np.testing.assert_allclose(field.cover_at(x + 5.0 * t, y - 2.0 * t, t), field.cover_at(x, y, 0.0), atol=1e-9)
    assert not np.allclose(field.cover_at(x, y, t), field.cover_at(x, y, 0.0))


def test_the_field_is_spatially_correlated():
    field = CloudField(seed=5, cover=0.5, variability=0.3, length_scale=400.0, n_modes=64)
    rng = np.random.default_rng(2)
    p = rng.uniform(0, 5000, (4000, 2))
    near = field.anomaly(p[:, 0], p[:, 1], 0.0) * field.anomaly(p[:, 0] + 20.0, p[:, 1], 0.0)
    far = field.anomaly(p[:, 0], p[:, 1], 0.0) * field.anomaly(p[:, 0] + 3000.0, p[:, 1], 0.0)
    assert near.mean() > 0.8 and abs(far.mean()) < 0.3


def test_uniform_cover_without_variability_and_round_trip():
    field = CloudField(seed=0, cover=0.85, variability=0.0)
    assert np.all(field.cover_at(np.zeros(5), np.ones(5), 100.0) == 0.85)
    again = CloudField.from_dict(field.to_dict())
    np.testing.assert_array_equal(again.wave, field.wave)


@pytest.mark.parametrize("kwargs, word", [
    ({"cover": 1.2}, "cover"), ({"variability": -0.1}, "variability"), ({"length_scale": 0.0}, "length_scale"),
    ({"wind": (1.0,)}, "wind"), ({"evolution_s": 0.0}, "evolution_s"), ({"n_modes": 0}, "n_modes"),
])
def test_bad_parameters_name_themselves(kwargs, word):
    with pytest.raises(ValueError, match=word):
        CloudField(seed=0, **kwargs)


def test_a_set_of_fields_evaluates_each_robot_under_its_own_sky():
    fields = [CloudField(seed=s, cover=c, variability=0.4) for s, c in ((0, 0.2), (1, 0.6), (2, 0.85))]
    stack = CloudFieldSet(fields)
    rng = np.random.default_rng(3)
    index = rng.integers(0, 3, 40)
    x, y = rng.uniform(0, 300, (2, 40))
    t = rng.uniform(0, 86_400, 40)
    expected = [fields[i].cover_at(x[k], y[k], t[k]) for k, i in enumerate(index)]
    np.testing.assert_allclose(stack.cover_at(index, x, y, t), expected, rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="index"):
        stack.cover_at(np.array([3]), 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="n_modes"):
        CloudFieldSet([CloudField(0), CloudField(1, n_modes=4)])
