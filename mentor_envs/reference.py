"""pymunk as the independent reference for the array core (tests and benchmarks only).

:class:`PymunkWorld` builds the same world as :mod:`mentor_envs.geometry` in a pymunk
space (obstacles as static boxes, walls as thick static boxes around the arena) and
answers the same questions one robot at a time from Python: a sensor reading is a
point query (inside a shape reads 0) then a segment query; a translate move is a shape
query with the swept body.
"""

from __future__ import annotations

import math

import numpy as np

from mentor_envs.robots import RobotSpec

__all__ = ["PymunkWorld"]

_WALL_THICKNESS = 50.0


class PymunkWorld:
    """One layout in a pymunk space.

    :param obstacles: ``(K, 4)`` rectangles ``(xmin, ymin, xmax, ymax)``.
    :param arena_size: ``(W, H)`` of the arena.
    :param robot: the robot whose sensors and body are queried.
    """

    def __init__(self, obstacles, arena_size, robot: RobotSpec) -> None:
        import pymunk  # imported here: only tests and benchmarks need it

        self._pymunk = pymunk
        self.robot = robot
        self.space = pymunk.Space()
        static = self.space.static_body
        w, h = float(arena_size[0]), float(arena_size[1])
        t = _WALL_THICKNESS
        boxes = [tuple(map(float, r)) for r in np.asarray(obstacles).reshape(-1, 4)]
        boxes += [(-t, -t, 0.0, h + t), (w, -t, w + t, h + t),  # left, right walls
                  (-t, -t, w + t, 0.0), (-t, h, w + t, h + t)]  # bottom, top walls
        for x0, y0, x1, y1 in boxes:
            self.space.add(pymunk.Poly(static, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]))
        self._filter = pymunk.ShapeFilter()
        self._body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)

    def sensor_readings(self, x: float, y: float, heading: float) -> np.ndarray:
        """The robot's sensor distances at a pose, from pymunk queries."""
        robot, space, filt = self.robot, self.space, self._filter
        c, s = math.cos(heading), math.sin(heading)
        out = np.empty(robot.n_sensors)
        for i, ((mx, my), d) in enumerate(zip(robot.sensor_mounts, robot.sensor_directions)):
            ox, oy = x + c * mx - s * my, y + s * mx + c * my
            inside = space.point_query_nearest((ox, oy), 0.0, filt)
            if inside is not None and inside.distance <= 0.0:
                out[i] = 0.0
                continue
            out[i] = self._beam_reading(ox, oy, heading + d)
        return out

    def _beam_reading(self, ox: float, oy: float, direction: float) -> float:
        """The nearest hit of a sensor's rays from ``(ox, oy)`` around ``direction``
        (one segment query per ray), clipped to the range."""
        r = self.robot.sensor_range
        nearest = r
        for offset in self.robot.ray_offsets:
            end = (ox + r * math.cos(direction + offset), oy + r * math.sin(direction + offset))
            hit = self.space.segment_query_first((ox, oy), end, 0.0, self._filter)
            if hit is not None:
                nearest = min(nearest, hit.alpha * r)
        return nearest

    def body_collides(self, x: float, y: float, heading: float, distance: float) -> bool:
        """Whether the body swept ``distance`` forward from a pose touches anything."""
        pymunk = self._pymunk
        robot = self.robot
        self._body.position = (x + 0.5 * distance * math.cos(heading),
                               y + 0.5 * distance * math.sin(heading))
        self._body.angle = heading
        shape = pymunk.Poly.create_box(self._body, (robot.length + distance, robot.width))
        return len(self.space.shape_query(shape)) > 0

    def step(self, x: float, y: float, heading: float, rotate: float, translate: float):
        """One move as a lean pymunk-based simulator would do it (the throughput baseline).

        One shape query with a reused swept box, then one segment query per sensor ray (pymunk
        itself reports alpha 0 for a segment that starts inside a shape). Returns
        ``(x, y, heading, collided, readings)``.
        """
        robot, space = self.robot, self.space
        heading = heading + rotate
        c, s = math.cos(heading), math.sin(heading)
        if not hasattr(self, "_sweep"):
            self._sweep = self._pymunk.Poly.create_box(self._body, (robot.length, robot.width))
        half_l, half_w = 0.5 * (robot.length + translate), 0.5 * robot.width
        self._sweep.unsafe_set_vertices([(-half_l, -half_w), (half_l, -half_w), (half_l, half_w), (-half_l, half_w)])
        self._body.position = (x + 0.5 * translate * c, y + 0.5 * translate * s)
        self._body.angle = heading
        self._sweep.cache_bb()
        collided = len(space.shape_query(self._sweep)) > 0
        if not collided:
            x, y = x + translate * c, y + translate * s
        readings = []
        for (mx, my), d in zip(robot.sensor_mounts, robot.sensor_directions):
            ox, oy = x + c * mx - s * my, y + s * mx + c * my
            readings.append(self._beam_reading(ox, oy, heading + d))
        return x, y, heading, collided, readings
