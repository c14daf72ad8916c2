"""The one simulation core: batched ray casts and swept-body collisions.

Everything here works on arrays with a leading batch axis ``B`` (robots), in float64,
with no Python loop over robots, rays or obstacles. The single env calls it at ``B = 1``,
the vector env at ``B = N``; pymunk is only the independent reference the tests compare
against (:mod:`mentor_envs.reference`).

World model: the arena is the box ``[0, W] x [0, H]`` bounded by walls; obstacles are
axis-aligned rectangles ``(xmin, ymin, xmax, ymax)`` given per robot as four ``(B, K)``
arrays (layouts with fewer obstacles are padded with :data:`PAD_RECT`, far outside).

Conventions (pinned by the tests):

* Touching is a collision, for obstacles and walls alike (all comparisons are ``<=``).
* A sensor whose mount lies inside (or on) an obstacle, or outside the arena, reads 0.
* Readings are clipped to the sensor range.
* A translate move of ``s`` along the heading is checked as the swept body: the body
  stretched to ``length + s`` in the direction of motion, which is exact for
  rotate-then-translate. The in-place rotation before it is not swept.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PAD_RECT", "sensor_origins", "cast_rays", "sweep_collisions", "goal_entry"]

#: A rectangle used to pad obstacle lists; it is far from any arena and never hit.
PAD_RECT = (-1.0e6, -1.0e6, -1.0e6 + 1.0, -1.0e6 + 1.0)

# A zero direction component is replaced by this, so that its slab becomes (-inf, inf)
# when the origin is inside it and empty otherwise, without 0 * inf = nan.
_TINY = 1.0e-300
# Robots per pass of the ray cast: large enough to amortise numpy's per-call cost, small
# enough that a pass's arrays stay in cache (benchmarks/navigation_throughput.py).
RAY_CHUNK = 512
# Robots per pass of the swept-body test.
SWEEP_CHUNK = 512


def _safe_inverse(component: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", over="ignore"):
        return 1.0 / np.where(component == 0.0, _TINY, component)


def sensor_origins(x, y, cos_h, sin_h, mounts, directions):
    """World positions ``(ox, oy)`` and unit directions ``(dx, dy)`` of every sensor ray.

    :param x, y, cos_h, sin_h: ``(B,)`` pose of the body centre and its heading.
    :param mounts: ``(R, 2)`` sensor positions in the body frame.
    :param directions: ``(R,)`` sensor directions in the body frame.
    :return: four ``(B, R)`` arrays.
    """
    mx, my = mounts[:, 0], mounts[:, 1]
    ox = x[:, None] + cos_h[:, None] * mx - sin_h[:, None] * my
    oy = y[:, None] + sin_h[:, None] * mx + cos_h[:, None] * my
    cd, sd = np.cos(directions), np.sin(directions)
    dx = cos_h[:, None] * cd - sin_h[:, None] * sd
    dy = sin_h[:, None] * cd + cos_h[:, None] * sd
    return ox, oy, dx, dy


def cast_rays(ox, oy, dx, dy, rects, arena_w, arena_h, max_range: float,
              chunk: int = RAY_CHUNK) -> np.ndarray:
    """Distance from each ray origin to the first wall or obstacle, clipped to ``max_range``.

    :param ox, oy, dx, dy: ``(B, R)`` ray origins and unit directions.
    :param rects: ``(xmin, ymin, xmax, ymax)``, each ``(B, K)``.
    :param arena_w, arena_h: ``(B,)`` arena sizes.
    :param max_range: the sensor range, m.
    :param chunk: robots per pass over the ``(chunk, R, K)`` work arrays (a speed knob only).
    :return: ``(B, R)`` distances in ``[0, max_range]``.
    """
    inv_dx, inv_dy = _safe_inverse(dx), _safe_inverse(dy)
    w, h = arena_w[:, None], arena_h[:, None]
    n, r = ox.shape
    k = rects[0].shape[1]
    xmin, ymin, xmax, ymax = rects
    with np.errstate(over="ignore", invalid="ignore"):
        # Walls: the exit distance from the arena box along each axis.
        wall_x = np.where(dx > 0, (w - ox) * inv_dx, np.where(dx < 0, -ox * inv_dx, np.inf))
        wall_y = np.where(dy > 0, (h - oy) * inv_dy, np.where(dy < 0, -oy * inv_dy, np.inf))
        best = np.minimum(np.minimum(wall_x, wall_y), max_range)
        best[(ox <= 0) | (ox >= w) | (oy <= 0) | (oy >= h)] = 0.0
        # Obstacles: the slab method on (chunk, R, K) work arrays that are reused, which
        # keeps them in cache and avoids a fresh allocation per operation.
        size = min(chunk, n)
        work = [np.empty((size, r, k)) for _ in range(4)]
        hit_mask = np.empty((size, r, k), dtype=bool)
        for lo in range(0, n, size):
            sl = slice(lo, lo + size)
            b = min(size, n - lo)
            t1, t2, near, far = (a[:b] for a in work)
            hit = hit_mask[:b]
            oxk, oyk = ox[sl, :, None], oy[sl, :, None]
            ix, iy = inv_dx[sl, :, None], inv_dy[sl, :, None]
            np.multiply(np.subtract(xmin[sl, None, :], oxk, out=t1), ix, out=t1)
            np.multiply(np.subtract(xmax[sl, None, :], oxk, out=t2), ix, out=t2)
            np.minimum(t1, t2, out=near)
            np.maximum(t1, t2, out=far)
            np.multiply(np.subtract(ymin[sl, None, :], oyk, out=t1), iy, out=t1)
            np.multiply(np.subtract(ymax[sl, None, :], oyk, out=t2), iy, out=t2)
            np.maximum(near, np.minimum(t1, t2), out=near)
            np.minimum(far, np.maximum(t1, t2, out=t2), out=far)
            # An origin inside gives near < 0 <= far: the reading is 0.
            np.maximum(near, 0.0, out=near)
            np.greater_equal(far, near, out=hit)
            np.minimum(best[sl], np.min(near, axis=2, where=hit, initial=np.inf), out=best[sl])
    return best


def sweep_collisions(x, y, cos_h, sin_h, distance, half_length: float, half_width: float,
                     rects, arena_w, arena_h):
    """Swept-body collision of a translate move along the heading, and the contact distance.

    The body (a ``2 half_length x 2 half_width`` rectangle centred at ``(x, y)``, heading
    ``(cos_h, sin_h)``) moves ``distance`` forward. For each obstacle the separating-axis
    test on the two body axes and the two arena axes gives the interval of travel during
    which body and obstacle overlap; walls give the travel at which a corner reaches them.

    :param x, y, cos_h, sin_h, distance: ``(B,)`` start pose after rotation and the move length.
    :param rects: ``(xmin, ymin, xmax, ymax)``, each ``(B, K)``.
    :return: ``(collided, free)``: ``(B,)`` bool, and the travel before the first contact
        (``distance`` where there is none, 0 where the body already touches something).
    """
    n = len(x)
    if n <= SWEEP_CHUNK:
        return _sweep(x, y, cos_h, sin_h, distance, half_length, half_width, rects, arena_w, arena_h)
    # Chunks keep the (chunk, K) temporaries small enough to stay in cache.
    collided, free = np.empty(n, dtype=bool), np.empty(n)
    for lo in range(0, n, SWEEP_CHUNK):
        sl = slice(lo, lo + SWEEP_CHUNK)
        collided[sl], free[sl] = _sweep(x[sl], y[sl], cos_h[sl], sin_h[sl], distance[sl], half_length,
                                        half_width, tuple(r[sl] for r in rects), arena_w[sl], arena_h[sl])
    return collided, free


def _sweep(x, y, cos_h, sin_h, distance, half_length, half_width, rects, arena_w, arena_h):
    xmin, ymin, xmax, ymax = rects
    c, s = cos_h[:, None], sin_h[:, None]
    abs_c, abs_s = np.abs(c), np.abs(s)
    px, py = x[:, None], y[:, None]
    inv_c, inv_s = _safe_inverse(c), _safe_inverse(s)
    ext_x = half_length * abs_c + half_width * abs_s  # body half-extent on the x axis
    ext_y = half_length * abs_s + half_width * abs_c
    with np.errstate(over="ignore", invalid="ignore"):
        # x axis: overlap while x + t c is within [xmin - ext_x, xmax + ext_x].
        t1 = (xmin - ext_x - px) * inv_c
        t2 = (xmax + ext_x - px) * inv_c
        enter = np.minimum(t1, t2)
        leave = np.maximum(t1, t2)
        t1 = (ymin - ext_y - py) * inv_s
        t2 = (ymax + ext_y - py) * inv_s
        np.maximum(enter, np.minimum(t1, t2), out=enter)
        np.minimum(leave, np.maximum(t1, t2), out=leave)
        # Body axes: the obstacle's half-extents projected on the heading u and its normal v.
        hw, hh = 0.5 * (xmax - xmin), 0.5 * (ymax - ymin)
        cx, cy = xmin + hw, ymin + hh
        rel_u = (cx - px) * c + (cy - py) * s
        rel_v = (cy - py) * c - (cx - px) * s
        reach_u = half_length + hw * abs_c + hh * abs_s
        np.maximum(enter, rel_u - reach_u, out=enter)
        np.minimum(leave, rel_u + reach_u, out=leave)
        apart_v = np.abs(rel_v) > half_width + hw * abs_s + hh * abs_c
        hits = (enter <= leave) & (leave >= 0.0) & ~apart_v
        enter = np.where(hits, np.maximum(enter, 0.0), np.inf).min(axis=1)
        # Walls: travel until a body corner reaches x = 0 / W or y = 0 / H.
        w, h = arena_w, arena_h
        cw, sw = cos_h, sin_h
        ex, ey = ext_x[:, 0], ext_y[:, 0]
        ic, is_ = inv_c[:, 0], inv_s[:, 0]
        wall_x = np.where(cw > 0, (w - ex - x) * ic, np.where(cw < 0, (ex - x) * ic, np.inf))
        wall_y = np.where(sw > 0, (h - ey - y) * is_, np.where(sw < 0, (ey - y) * is_, np.inf))
        wall = np.minimum(wall_x, wall_y)
        touching = (x - ex <= 0) | (x + ex >= w) | (y - ey <= 0) | (y + ey >= h)
        wall = np.where(touching, 0.0, np.maximum(wall, 0.0))
    contact = np.minimum(enter, wall)
    collided = contact <= distance
    return collided, np.where(collided, contact, distance)


def goal_entry(x, y, cos_h, sin_h, distance, goal_x, goal_y, radius: float):
    """Whether a straight move of ``distance`` along the heading enters the goal disc.

    :return: ``(reached, travel)``: ``(B,)`` bool, and the travel at which the body centre
        first comes within ``radius`` of the goal (``distance`` where it does not).
    """
    gx, gy = goal_x - x, goal_y - y
    along = gx * cos_h + gy * sin_h
    dist2 = gx * gx + gy * gy
    perp2 = np.maximum(dist2 - along * along, 0.0)
    r2 = radius * radius
    with np.errstate(invalid="ignore"):
        first = along - np.sqrt(np.maximum(r2 - perp2, 0.0))
    inside = dist2 <= r2
    reached = inside | ((perp2 <= r2) & (first >= 0.0) & (first <= distance))
    travel = np.where(inside, 0.0, np.where(reached, first, distance))
    return reached, travel
