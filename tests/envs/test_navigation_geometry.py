"""The array geometry core agrees with pymunk, and pins the simulator's conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mentor_envs import SWARM_ROBOT, UGV, ScenarioSuite
from mentor_envs.geometry import cast_rays, goal_entry, sensor_origins, sweep_collisions
from mentor_envs.reference import PymunkWorld
from mentor_envs.simulation import sensor_readings

N_POSES = 2000


def _batch(layout, n):
    rects = layout.obstacle_array
    return tuple(np.broadcast_to(rects[:, i], (n, len(rects))) for i in range(4))


def _random_poses(rng, layout, n, robot):
    w, h = layout.arena_size
    margin = robot.length  # some poses poke through the walls
    x = rng.uniform(-margin, w + margin, n)
    y = rng.uniform(-margin, h + margin, n)
    heading = rng.uniform(-math.pi, math.pi, n)
    heading[: n // 20] = rng.choice([0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi], n // 20)  # axis-parallel rays
    return x, y, heading


def _array_readings(layout, robot, x, y, heading):
    n = len(x)
    w, h = layout.arena_size
    return sensor_readings(robot, x, y, np.cos(heading), np.sin(heading), _batch(layout, n),
                           np.full(n, w), np.full(n, h))


CASES = [(robot, name) for robot in (UGV, SWARM_ROBOT) for name in ("train", "unseen")]


@pytest.mark.parametrize("robot,suite_name", CASES, ids=[f"{r.name}-{s}" for r, s in CASES])
def test_rays_agree_with_pymunk_segment_queries(robot, suite_name):
    layout = ScenarioSuite.builtin(suite_name, robot).layouts[0]
    rng = np.random.default_rng(1)
    x, y, heading = _random_poses(rng, layout, N_POSES, robot)
    ours = _array_readings(layout, robot, x, y, heading)
    world = PymunkWorld(layout.obstacle_array, layout.arena_size, robot)
    ref = np.array([world.sensor_readings(*p) for p in zip(x, y, heading)])
    # The sample must exercise every regime: free rays, hits, and mounts inside things.
    assert (ref == robot.sensor_range).mean() > 0.03  # fewer with beams: a beam sees more
    assert ((ref > 0) & (ref < robot.sensor_range)).mean() > 0.2
    assert (ref == 0).mean() > 0.01
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9)


@pytest.mark.parametrize("robot,suite_name", CASES, ids=[f"{r.name}-{s}" for r, s in CASES])
def test_swept_collisions_agree_with_pymunk_shape_queries(robot, suite_name):
    layout = ScenarioSuite.builtin(suite_name, robot).layouts[0]
    rng = np.random.default_rng(2)
    x, y, heading = _random_poses(rng, layout, N_POSES, robot)
    move = rng.uniform(0.0, robot.translate_range[1], N_POSES)
    w, h = layout.arena_size
    collided, free = sweep_collisions(x, y, np.cos(heading), np.sin(heading), move, 0.5 * robot.length,
                                      0.5 * robot.width, _batch(layout, N_POSES), np.full(N_POSES, w),
                                      np.full(N_POSES, h))
    world = PymunkWorld(layout.obstacle_array, layout.arena_size, robot)
    ref = np.array([world.body_collides(*p) for p in zip(x, y, heading, move)])
    assert 0.1 < ref.mean() < 0.9
    np.testing.assert_array_equal(collided, ref)
    np.testing.assert_array_equal(free[~collided], move[~collided])
    # The contact distance is where pymunk starts to see the collision.
    eps = 1e-7 * robot.translate_range[1]
    for i in np.flatnonzero(collided & (free > 2 * eps))[:300]:
        assert not world.body_collides(x[i], y[i], heading[i], free[i] - eps)
        assert world.body_collides(x[i], y[i], heading[i], free[i] + eps)


def _one(*values):
    return tuple(np.array([float(v)]) for v in values)


ARENA = _one(10.0, 10.0)
BOX = tuple(np.array([[v]]) for v in (4.0, 4.0, 6.0, 6.0))  # one 2 m x 2 m obstacle


def test_touching_an_obstacle_or_wall_is_a_collision():
    # Binary-exact numbers, so "touching" is exact in floating point.
    # Body 0.5 m long heading +x from x = 3.0: its front reaches the box at x = 4 after 0.75 m.
    x, y, c, s = _one(3.0, 5.0, 1.0, 0.0)
    collided, free = sweep_collisions(x, y, c, s, np.array([0.75]), 0.25, 0.125, BOX, *ARENA)
    assert collided[0] and free[0] == 0.75
    collided, _ = sweep_collisions(x, y, c, s, np.array([0.75 - 1e-9]), 0.25, 0.125, BOX, *ARENA)
    assert not collided[0]
    # Side by side exactly touching (y + half width = ymin) collides at once.
    collided, free = sweep_collisions(*_one(5.0, 3.875, 1.0, 0.0), np.array([0.125]), 0.25, 0.125, BOX, *ARENA)
    assert collided[0] and free[0] == 0.0
    collided, _ = sweep_collisions(*_one(5.0, 3.875 - 1e-9, 1.0, 0.0), np.array([0.125]), 0.25, 0.125, BOX, *ARENA)
    assert not collided[0]
    # The wall: the front at x = 9.75 reaches x = 10 after 0.25 m.
    collided, free = sweep_collisions(*_one(9.5, 8.0, 1.0, 0.0), np.array([0.25]), 0.25, 0.125, BOX, *ARENA)
    assert collided[0] and free[0] == 0.25
    collided, _ = sweep_collisions(*_one(9.5, 8.0, 1.0, 0.0), np.array([0.25 - 1e-9]), 0.25, 0.125, BOX, *ARENA)
    assert not collided[0]


def test_sensor_inside_obstacle_reads_zero_and_readings_are_clipped_to_range():
    ox, oy = np.array([[5.0, 1.0, 1.0, 1.0]]), np.array([[5.0, 5.0, 5.0, 0.5]])
    dx, dy = np.array([[1.0, 1.0, -1.0, 0.0]]), np.array([[0.0, 0.0, 0.0, 1.0]])
    d = cast_rays(ox, oy, dx, dy, BOX, *ARENA, max_range=4.0)
    # inside the box; 3 m to the box; 1 m to the left wall; 4 m clipped (9.5 m to the top wall)
    np.testing.assert_allclose(d[0], [0.0, 3.0, 1.0, 4.0])
    outside = cast_rays(np.array([[-0.1]]), np.array([[5.0]]), np.array([[1.0]]), np.array([[0.0]]),
                        BOX, *ARENA, max_range=4.0)
    assert outside[0, 0] == 0.0


def test_goal_entry_along_the_move():
    x, y, c, s = _one(0.0, 0.0, 1.0, 0.0)
    gx, gy = np.array([5.0]), np.array([0.6])
    reached, travel = goal_entry(x, y, c, s, np.array([6.0]), gx, gy, 1.0)
    assert reached[0] and travel[0] == pytest.approx(5.0 - math.sqrt(1 - 0.36))
    reached, travel = goal_entry(x, y, c, s, np.array([3.0]), gx, gy, 1.0)  # stops short
    assert not reached[0] and travel[0] == 3.0
    reached, _ = goal_entry(x, y, c, s, np.array([9.0]), gx, np.array([1.2]), 1.0)  # passes by
    assert not reached[0]


def test_batch_results_do_not_depend_on_batch_size_or_chunking():
    # The vector env's robots go through the chunked passes, a single env's one robot does
    # not: both must give the same floats.
    robot = UGV
    layout = ScenarioSuite.builtin("train", robot).layouts[1]
    rng = np.random.default_rng(7)
    n = 1300  # more than one chunk of rays and of swept bodies
    x, y, heading = _random_poses(rng, layout, n, robot)
    move = rng.uniform(0.0, 2.0, n)
    w, h = layout.arena_size
    args = (0.5 * robot.length, 0.5 * robot.width)
    batch = _array_readings(layout, robot, x, y, heading)
    col, free = sweep_collisions(x, y, np.cos(heading), np.sin(heading), move, *args, _batch(layout, n),
                                 np.full(n, w), np.full(n, h))
    for i in rng.choice(n, 60, replace=False):
        one = slice(i, i + 1)
        np.testing.assert_array_equal(_array_readings(layout, robot, x[one], y[one], heading[one]), batch[one])
        c1, f1 = sweep_collisions(x[one], y[one], np.cos(heading[one]), np.sin(heading[one]), move[one], *args,
                                  _batch(layout, 1), np.full(1, w), np.full(1, h))
        assert c1[0] == col[i] and f1[0] == free[i]


#: The UGV's sensor directions if every sensor faced along its edge's normal.
NORMALS = (0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, math.pi, math.pi, -0.5 * math.pi, -0.5 * math.pi)


def test_the_ugvs_fanned_pairs_see_a_corner_just_ahead_of_a_front_corner():
    """Each sensor faces 15 degrees off its edge's normal, so the front
    beams reach the body's sides 0.19 m ahead and the side beams reach past the front
    edge; with both along the normal a corner there was invisible (docs/navigation.md)."""
    import dataclasses

    facing = dataclasses.replace(UGV, sensor_directions=NORMALS)
    assert UGV.sensor_mounts == facing.sensor_mounts
    np.testing.assert_allclose(np.degrees(UGV.sensor_directions), [15, -15, 75, 105, 195, 165, -105, -75])
    # UGV at (1, 1) facing +x: front edge at x = 1.2, left side at y = 1.15. A box whose
    # near corner lies 0.1 m ahead of the front edge, 0.02 m inside the left side's line
    # (a 0.1 m move brings the body's front-left corner onto it).
    box = tuple(np.array([[v]]) for v in (1.3, 1.13, 1.5, 1.6))
    args = (np.array([1.0]), np.array([1.0]), np.array([1.0]), np.array([0.0]), box, np.array([12.0]), np.array([12.0]))
    fanned, normal = sensor_readings(UGV, *args)[0], sensor_readings(facing, *args)[0]
    assert normal[:4].min() > 1.0  # front and left pairs: nothing near (the walls are farther)
    assert fanned[0] < 0.25  # the front-left beam sees the corner about to hit the body
    # A box ahead of the front-left corner and 0.2 m out to the left, where a quarter turn
    # would take the body: now the left-front beam sees it.
    box = tuple(np.array([[v]]) for v in (1.3, 1.35, 1.6, 1.8))
    fanned = sensor_readings(UGV, *args[:4], box, *args[5:])[0]
    normal = sensor_readings(facing, *args[:4], box, *args[5:])[0]
    assert normal[:4].min() > 1.0 and fanned[2] < 1.0


def test_a_beam_reads_the_nearest_of_its_rays_and_sees_what_a_ray_misses():
    import dataclasses

    # UGV facing +x at (1, 1); a small box 2 m ahead, 0.4 m to the left of the front rays:
    # outside a single ray's line, inside the 30 degree beam (tan 15 deg * 2 m = 0.54 m).
    # (Sensors facing along their edges' normals, so that the front rays run straight ahead.)
    assert UGV.beam_rays == 5 and math.isclose(UGV.beam_width, math.radians(30))
    facing = dataclasses.replace(UGV, sensor_directions=NORMALS)
    single = dataclasses.replace(facing, beam_width=0.0, beam_rays=1)
    box = tuple(np.array([[v]]) for v in (3.2, 1.2, 3.4, 1.45))
    args = (np.array([1.0]), np.array([1.0]), np.array([1.0]), np.array([0.0]), box, np.array([12.0]), np.array([12.0]))
    beam, ray = sensor_readings(facing, *args)[0], sensor_readings(single, *args)[0]
    assert ray[0] == ray[1] == UGV.sensor_range  # the front rays pass beside the box
    assert beam[0] < 2.5 and beam[1] < 2.5  # both front beams see the box
    # Each beam reading is the minimum over its rays, cast one by one.
    ox, oy, dx, dy = sensor_origins(*args[:4], facing.ray_mounts, facing.ray_directions)
    rays = cast_rays(ox, oy, dx, dy, box, args[5], args[6], UGV.sensor_range).reshape(UGV.n_sensors, 5)
    assert np.array_equal(beam, rays.min(axis=1))
    with pytest.raises(ValueError, match="beam_rays"):
        dataclasses.replace(UGV, beam_rays=1)
    with pytest.raises(ValueError, match="beam_width"):
        dataclasses.replace(UGV, beam_width=4.0)
