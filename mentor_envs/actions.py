"""The action check every env's ``step`` shares (navigation and the energy task, single and vector)."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

__all__ = ["checked_actions"]


def checked_actions(space: spaces.Box, actions: object, num: int | None = None) -> np.ndarray:
    """``actions`` as a float64 array of the shape ``step`` needs, or a ``ValueError``.

    Only the shape and finiteness are checked: finite values outside ``space`` pass
    unchanged (the envs clip them, as documented in their action tables).

    :param space: a single env's action space.
    :param actions: one action of ``space.shape`` (``num`` is ``None``) or one per sub-env,
        ``(num, *space.shape)``.
    :param num: the number of sub-envs of a vector env; ``None`` for a single env.
    :returns: the actions as a float64 array of that shape (no copy when they already are one).
    :raises ValueError: naming ``space``, for actions of another shape, that are not numbers,
        or that hold a NaN or an infinity (with the first one's index).
    """
    shape = tuple(space.shape) if num is None else (int(num), *space.shape)
    what = "action" if num is None else "actions (one row per sub-env)"
    expected = f"{what} must be an array of shape {shape} inside {space}"
    try:
        array = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{expected}, got {actions!r}") from None
    if array.shape != shape:
        raise ValueError(f"{expected}, got shape {array.shape}")
    finite = np.isfinite(array)
    if not finite.all():
        index = tuple(int(i) for i in np.argwhere(~finite)[0])
        where = index[0] if len(index) == 1 else index
        raise ValueError(f"{what} must be finite, inside {space}, got {array[index]} at index {where}")
    return array
