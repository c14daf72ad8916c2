"""Building shadows on flat ground, from the buildings' heights and the sun's direction.

A building is an axis-aligned box: footprint ``(xmin, ymin, xmax, ymax)`` in metres
(campus frame, ``x`` east, ``y`` north) and a height ``h``. With the sun at elevation
``e`` and azimuth ``a`` (degrees clockwise from north), its shadow on the ground is the
footprint swept away from the sun, along ``-(sin a, cos a)``, by the length
``L = h / tan(e)``. A ground point ``p`` is in that shadow exactly when the horizontal
segment from ``p`` towards the sun, ``p + s (sin a, cos a)`` for ``s`` in ``[0, L]``,
meets the footprint (there the ray to the sun passes below the roof), which is what
:func:`shaded` tests, by the slab method, for many points and buildings at once. A point
inside a footprint counts as shaded; with the sun at or below the horizon every point is
dark.

pvlib's own shading tools cover rows of PV panels only, so the buildings' shadows are
this module's geometry.
"""

from __future__ import annotations

import numpy as np

__all__ = ["shaded", "shaded_valid", "shadow_length", "shadow_polygons", "validate_buildings"]

# Shadows longer than this many metres count as reaching to the horizon (a sun a hair
# above it); it keeps the arithmetic finite.
_MAX_SHADOW = 1.0e6
_TINY = 1.0e-12


def validate_buildings(buildings) -> np.ndarray:
    """``buildings`` as a ``(..., K, 5)`` float64 array of rows ``(xmin, ymin, xmax, ymax,
    height)``, or ``ValueError`` naming it (finite, ``xmin <= xmax``, ``ymin <= ymax``,
    height >= 0; a row of height 0 outside the campus pads a batch)."""
    b = np.asarray(buildings, dtype=np.float64)
    if b.ndim == 1 and b.size == 0:
        b = b.reshape(0, 5)
    if b.ndim < 2 or b.shape[-1] != 5:
        raise ValueError(f"buildings must have shape (..., K, 5) of (xmin, ymin, xmax, ymax, height), got {b.shape}")
    if not np.all(np.isfinite(b)):
        raise ValueError("buildings must be finite")
    if np.any(b[..., 2] < b[..., 0]) or np.any(b[..., 3] < b[..., 1]) or np.any(b[..., 4] < 0):
        raise ValueError("buildings must be rows (xmin, ymin, xmax, ymax, height) with xmin <= xmax, "
                         "ymin <= ymax and height >= 0")
    return b


def shadow_length(height, elevation) -> np.ndarray:
    """``height / tan(elevation)`` in metres (elevation in degrees), capped for a sun at
    the horizon; ``inf`` where the sun is at or below it."""
    el = np.radians(np.asarray(elevation, dtype=np.float64))
    with np.errstate(divide="ignore"):
        length = np.asarray(height, dtype=np.float64) / np.tan(np.clip(el, _TINY, None))
    return np.where(el > 0.0, np.minimum(length, _MAX_SHADOW), np.inf)


def shaded(x, y, buildings, elevation, azimuth) -> np.ndarray:
    """Whether ground points are in a building's shadow (or the sun is down).

    :param x: east coordinates of the points, metres, any shape ``P``.
    :param y: north coordinates, broadcastable with ``x``.
    :param buildings: ``(K, 5)`` rows ``(xmin, ymin, xmax, ymax, height)`` shared by all
        points, or ``P' + (K, 5)`` with ``P'`` broadcastable to the points' shape (one
        campus per robot, padded with height-0 rows outside the campus).
    :param elevation: the sun's elevation in degrees, broadcastable to the points.
    :param azimuth: the sun's azimuth in degrees clockwise from north, broadcastable to
        the points.
    :returns: a boolean array of the points' broadcast shape: True in shadow (or dark).
    """
    return shaded_valid(x, y, validate_buildings(buildings), elevation, azimuth)


def shaded_valid(x, y, buildings: np.ndarray, elevation, azimuth) -> np.ndarray:
    """:func:`shaded` for ``buildings`` that :func:`validate_buildings` has returned
    (checked once, then looked up every step)."""
    b = buildings
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    elevation = np.asarray(elevation, dtype=np.float64)
    az = np.radians(np.asarray(azimuth, dtype=np.float64))
    shape = np.broadcast_shapes(x.shape, y.shape, elevation.shape, az.shape, b.shape[:-2])
    if b.shape[-2] == 0:
        return np.broadcast_to(elevation <= 0.0, shape).copy()
    # Direction towards the sun on the ground; a zero component is nudged so that the
    # slab arithmetic stays finite (the nudge moves the ray by far less than a millimetre
    # over the longest shadow).
    ux, uy = np.sin(az), np.cos(az)
    ux = np.where(np.abs(ux) < _TINY, _TINY, ux)[..., None]
    uy = np.where(np.abs(uy) < _TINY, _TINY, uy)[..., None]
    px, py = x[..., None], y[..., None]
    length = shadow_length(b[..., 4], elevation[..., None])
    tx0, tx1 = (b[..., 0] - px) / ux, (b[..., 2] - px) / ux
    ty0, ty1 = (b[..., 1] - py) / uy, (b[..., 3] - py) / uy
    s_in = np.maximum(np.maximum(np.minimum(tx0, tx1), np.minimum(ty0, ty1)), 0.0)
    s_out = np.minimum(np.minimum(np.maximum(tx0, tx1), np.maximum(ty0, ty1)), length)
    hit = (s_in <= s_out).any(axis=-1)
    return np.broadcast_to(hit | (elevation <= 0.0), shape).copy()


def shadow_polygons(buildings, elevation: float, azimuth: float) -> list[np.ndarray]:
    """The ground shadow of each building as a convex polygon (``(n, 2)`` vertices,
    counter-clockwise), for drawing: the hull of the footprint and the footprint moved by
    the shadow's length away from the sun. Empty list with the sun down."""
    b = validate_buildings(buildings).reshape(-1, 5)
    if float(elevation) <= 0.0:
        return []
    az = np.radians(float(azimuth))
    away = -np.array([np.sin(az), np.cos(az)])
    polygons = []
    for xmin, ymin, xmax, ymax, height in b:
        corners = np.array([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]])
        moved = corners + float(shadow_length(height, elevation)) * away
        polygons.append(_convex_hull(np.vstack([corners, moved])))
    return polygons


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain on a handful of points; counter-clockwise, no repeats."""
    pts = sorted(set(map(tuple, np.round(points, 9))))
    if len(pts) <= 2:
        return np.asarray(pts, dtype=np.float64)

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    upper: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.asarray(lower[:-1] + upper[:-1], dtype=np.float64)
