"""The campus-scale solar UGV as a :class:`~mentor_envs.robots.RobotSpec`.

The same robot description as the navigation robots, so the same array core
(:mod:`mentor_envs.geometry`) casts its sensor rays and sweeps its body against the
campus's buildings. The spec's navigation-suite fields (``goal_radius``, ``arena_size``,
``start_goal_distance``, ``obstacle_size``, ``min_gap``) describe the campuses it meets
(:func:`~mentor_envs.solar.campus.generate_campus`'s defaults) and are not used by the
solar env otherwise.
"""

from __future__ import annotations

import math

from mentor_envs.robots import RobotSpec

__all__ = ["SOLAR_UGV"]

_HALF_LENGTH, _HALF_WIDTH = 0.20, 0.15
# Eight rangefinders, one at the middle of each edge and one at each corner, each facing
# straight out (0, 45, ..., 315 degrees from the heading): all-round cover at 45 degrees.
_DIRECTIONS = tuple(i * math.pi / 4.0 for i in range(8))
_MOUNTS = ((_HALF_LENGTH, 0.0), (_HALF_LENGTH, _HALF_WIDTH), (0.0, _HALF_WIDTH), (-_HALF_LENGTH, _HALF_WIDTH),
           (-_HALF_LENGTH, 0.0), (-_HALF_LENGTH, -_HALF_WIDTH), (0.0, -_HALF_WIDTH), (_HALF_LENGTH, -_HALF_WIDTH))

#: The solar UGV: a 0.40 m x 0.30 m body (the thesis's UGV size; a TurtleBot3 Waffle is
#: 0.28 m x 0.31 m); eight single-ray time-of-flight rangefinders of 12 m (TFmini Plus
#: class parts read 0.1-12 m outdoors); 0.5 m/s and pi/2 rad/s (a TurtleBot3 Waffle does
#: 0.26 m/s, a Clearpath Jackal 2 m/s; 10 W of driving, the battery's default, is a
#: small platform's cruise); rotations of up to pi and straight moves of 0.5-50 m, so
#: that one 120 s decision can cross a sixth of a 300 m campus and still leave time.
SOLAR_UGV = RobotSpec(
    name="solar_ugv",
    length=2 * _HALF_LENGTH,
    width=2 * _HALF_WIDTH,
    sensor_mounts=_MOUNTS,
    sensor_directions=_DIRECTIONS,
    sensor_range=12.0,
    rotate_range=(-math.pi, math.pi),
    translate_range=(0.5, 50.0),
    linear_speed=0.5,
    angular_speed=0.5 * math.pi,
    goal_radius=8.0,
    arena_size=300.0,
    unseen_arena_size=300.0,
    start_goal_distance=(10.0, 300.0),
    obstacle_size=(14.0, 60.0),
    min_gap=10.0,
)
