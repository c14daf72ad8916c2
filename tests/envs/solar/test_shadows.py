"""Building shadows against hand geometry."""

from __future__ import annotations

import numpy as np
import pytest

from mentor_envs.solar.shadows import shaded, shadow_length, shadow_polygons

# A 10 m tall building with a 10 m x 10 m footprint; its north face is at y = 10.
BUILDING = np.array([[0.0, 0.0, 10.0, 10.0, 10.0]])


def test_the_sun_due_south_at_45_degrees_casts_a_10_m_shadow_due_north():
    x = np.array([5.0, 5.0, 5.0, 5.0, 15.0, -5.0])
    y = np.array([15.0, 25.0, -5.0, 5.0, 15.0, 15.0])  # 5 m north, 15 m north, south, inside, NE, NW
    hit = shaded(x, y, BUILDING, elevation=45.0, azimuth=180.0)
    np.testing.assert_array_equal(hit, [True, False, False, True, False, False])
    assert shadow_length(10.0, 45.0) == pytest.approx(10.0)


def test_a_low_sun_in_the_west_casts_a_long_shadow_east():
    # Elevation atan(1/3): the shadow is 30 m long, to the east (sun at azimuth 270).
    elevation = np.degrees(np.arctan(1.0 / 3.0))
    x = np.array([20.0, 39.0, 41.0, -1.0])
    hit = shaded(x, np.full(4, 5.0), BUILDING, elevation=elevation, azimuth=270.0)
    np.testing.assert_array_equal(hit, [True, True, False, False])


def test_a_diagonal_sun_shades_along_the_diagonal():
    # Sun in the south-west at 45 degrees: the shadow goes north-east, 10 m long.
    hit = shaded(np.array([14.0, 18.0, 14.0]), np.array([14.0, 18.0, 2.0]), BUILDING, 45.0, 225.0)
    np.testing.assert_array_equal(hit, [True, False, False])


def test_with_the_sun_below_the_horizon_everything_is_dark():
    x, y = np.meshgrid(np.linspace(-50, 50, 7), np.linspace(-50, 50, 7))
    assert shaded(x, y, BUILDING, elevation=-3.0, azimuth=180.0).all()
    assert shaded(x, y, np.zeros((0, 5)), elevation=0.0, azimuth=90.0).all()
    assert not shaded(x, y, np.zeros((0, 5)), elevation=30.0, azimuth=90.0).any()


def test_batched_over_robots_equals_one_at_a_time():
    rng = np.random.default_rng(1)
    buildings = np.column_stack([rng.uniform(0, 80, 6), rng.uniform(0, 80, 6)])
    buildings = np.column_stack([buildings, buildings + rng.uniform(5, 20, (6, 2)), rng.uniform(5, 30, 6)])
    x, y = rng.uniform(-20, 120, (2, 50))
    elevation, azimuth = rng.uniform(-5, 80, 50), rng.uniform(0, 360, 50)
    batched = shaded(x, y, buildings, elevation, azimuth)
    single = [shaded(x[i], y[i], buildings, elevation[i], azimuth[i]) for i in range(50)]
    np.testing.assert_array_equal(batched, single)
    # One campus per robot, padded with zero-height rows off the campus, gives the same.
    per_robot = np.broadcast_to(np.vstack([buildings, [[-900, -900, -899, -899, 0.0]]]), (50, 7, 5))
    np.testing.assert_array_equal(shaded(x, y, per_robot, elevation, azimuth), batched)
    # Per building: shaded by the set is shaded by one of them.
    any_one = np.any([shaded(x, y, b[None], elevation, azimuth) for b in buildings], axis=0)
    np.testing.assert_array_equal(batched, any_one)


def test_the_shadow_polygon_contains_the_shaded_points():
    (polygon,) = shadow_polygons(BUILDING, 45.0, 180.0)
    assert polygon.shape == (4, 2)  # the footprint swept due north is a rectangle
    np.testing.assert_allclose(np.sort(polygon[:, 1]), [0.0, 0.0, 20.0, 20.0], atol=1e-9)
    assert shadow_polygons(BUILDING, -1.0, 180.0) == []
    (diagonal,) = shadow_polygons(BUILDING, 45.0, 225.0)
    assert len(diagonal) == 6


@pytest.mark.parametrize("buildings", [np.zeros((2, 4)), [[0, 0, -1, 1, 5]], [[0, 0, 1, 1, -5]], [[0, 0, 1, np.nan, 5]]])
def test_bad_buildings_are_refused(buildings):
    with pytest.raises(ValueError, match="buildings"):
        shaded(np.zeros(1), np.zeros(1), buildings, 30.0, 180.0)
