"""The argument checks the native vector envs share (navigation and the energy task)."""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode

#: The autoreset modes the native vector envs run in; their classes list them as
#: ``metadata["autoreset_modes"]`` (what :func:`mentor_envs.catalog.has_native_vector_env` reads).
AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED)


def checked_vector_args(num_envs: object, autoreset_mode: object) -> AutoresetMode:
    """The native vector envs' shared argument checks: ``num_envs`` a positive integer and
    ``autoreset_mode`` one they support; returns the mode as an :class:`AutoresetMode`."""
    if isinstance(num_envs, bool) or int(num_envs) != num_envs or num_envs < 1:
        raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
    try:
        mode = AutoresetMode(autoreset_mode)
    except ValueError:
        mode = None
    if mode not in AUTORESET_MODES:
        raise ValueError(f"autoreset_mode must be AutoresetMode.NEXT_STEP or DISABLED, got {autoreset_mode!r}")
    return mode


def checked_reset_mask(options: dict, n: int) -> np.ndarray:
    """``options["reset_mask"]`` as a bool array of shape ``(n,)`` (all ``True`` when absent)."""
    mask = options.get("reset_mask")
    if mask is None:
        return np.ones(n, dtype=bool)
    mask = np.asarray(mask)
    if mask.shape != (n,) or mask.dtype != np.bool_:
        raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},), got {options['reset_mask']!r}")
    return mask
