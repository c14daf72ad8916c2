"""Drifting, spatially correlated cloud cover, and what it does to the irradiance.

The cloud cover ``cc(x, y, t)`` in [0, 1] (0: clear sky, 1: overcast) is a smooth,
seeded random field: a sum of ``n_modes`` random Fourier modes (random-feature
approximation of a Gaussian process with a squared-exponential covariance of length
scale ``length_scale``), carried across the campus by a constant ``wind`` and slowly
changing its shape (every mode's phase drifts at its own rate, with time scale
``evolution_s``)::

    z(p, t) = sqrt(2 / K) * sum_k cos(w_k . (p - wind * t) + phi_k + nu_k * t)
    cc(p, t) = clip(cover + variability * z(p, t), 0, 1)

with wave vectors ``w_k ~ N(0, I / length_scale^2)``, phases ``phi_k ~ U[0, 2 pi)`` and
drift rates ``nu_k ~ N(0, 1 / evolution_s^2)``, all drawn from ``seed``. ``z`` has mean 0
and variance 1 at every point, so ``cover`` is the typical cover and ``variability`` its
spread; the clip makes patches of exactly clear sky and of overcast.

Clear sky to actual irradiance: the linear cloud-cover rule of pvlib's former forecast
module (Larson et al. 2016), ``GHI = (0.35 + 0.65 * (1 - cc)) * GHI_clear``, applied to
the panel's irradiance as a whole: ``I = (0.35 + 0.65 * (1 - cc)) * (lit * I_direct +
I_diffuse)``, where ``lit`` is 0 in a building's shadow (the direct part is blocked, the
diffuse part is not). The ratio ``I / I_clear`` (``I_clear = I_direct + I_diffuse``, the
clear-sky irradiance on the open panel) is the clear-sky fraction a robot measures.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CLOUD_OFFSET", "CloudField", "CloudFieldSet", "cloud_factor", "panel_irradiance"]

#: The share of the clear-sky irradiance that reaches the ground under full overcast in
#: the linear cloud-cover rule.
CLOUD_OFFSET = 0.35


def cloud_factor(cover) -> np.ndarray:
    """``0.35 + 0.65 * (1 - cover)``: the fraction of clear-sky irradiance that passes a
    cloud cover in [0, 1] (1 for a clear sky, 0.35 under overcast)."""
    cover = np.asarray(cover)
    return CLOUD_OFFSET + (1.0 - CLOUD_OFFSET) * (1.0 - cover)


def panel_irradiance(poa_direct, poa_diffuse, cover, lit) -> np.ndarray:
    """Actual irradiance on the open panel, W/m^2: ``cloud_factor(cover) * (lit * direct
    + diffuse)``, broadcast over its arguments (``lit`` boolean or in [0, 1])."""
    return cloud_factor(cover) * (np.asarray(lit, dtype=np.float64) * poa_direct + poa_diffuse)


class CloudField:
    """A seeded field of cloud cover over the campus, drifting with the wind.

    :param seed: seed of the field's random modes (the same seed gives the same field).
    :param cover: the typical cover, in [0, 1] (0.3: fair weather; 0.85: a cloudy day).
    :param variability: the field's spread around ``cover`` (standard deviation before
        the clip), >= 0; 0 gives a uniform cover.
    :param length_scale: correlation length of the cover in metres (> 0): cloud patches
        of this size (cumulus fields: a few hundred metres to a few kilometres).
    :param wind: ``(east, north)`` velocity of the clouds in m/s (winds at cloud level are
        a few to ~15 m/s).
    :param evolution_s: time scale in seconds on which the pattern changes shape besides
        drifting (> 0; ``inf`` freezes it).
    :param n_modes: number of Fourier modes (more: a closer approximation of a Gaussian
        random field, slower to evaluate).
    """

    def __init__(self, seed: int, cover: float = 0.3, variability: float = 0.25,
                 length_scale: float = 400.0, wind: tuple[float, float] = (4.0, 1.0),
                 evolution_s: float = 3600.0, n_modes: int = 12) -> None:
        if not 0.0 <= float(cover) <= 1.0:
            raise ValueError(f"cover must be in [0, 1], got {cover!r}")
        if not (np.isfinite(float(variability)) and float(variability) >= 0.0):
            raise ValueError(f"variability must be a finite number >= 0, got {variability!r}")
        if not (np.isfinite(float(length_scale)) and float(length_scale) > 0.0):
            raise ValueError(f"length_scale must be a positive number of metres, got {length_scale!r}")
        wind = np.asarray(wind, dtype=np.float64).ravel()
        if wind.shape != (2,) or not np.all(np.isfinite(wind)):
            raise ValueError(f"wind must be (east, north) in m/s, got {wind!r}")
        if not float(evolution_s) > 0.0:
            raise ValueError(f"evolution_s must be > 0 seconds (inf freezes the pattern), got {evolution_s!r}")
        if int(n_modes) != n_modes or int(n_modes) < 1:
            raise ValueError(f"n_modes must be a positive whole number, got {n_modes!r}")
        self.seed = int(seed)
        self.cover, self.variability = float(cover), float(variability)
        self.length_scale, self.evolution_s = float(length_scale), float(evolution_s)
        self.wind = wind
        self.n_modes = int(n_modes)
        rng = np.random.default_rng(self.seed)
        #: Wave vectors (K, 2) in rad/m, phases (K,) and phase drift rates (K,) in rad/s.
        self.wave = rng.normal(0.0, 1.0 / self.length_scale, size=(self.n_modes, 2))
        self.phase = rng.uniform(0.0, 2.0 * np.pi, size=self.n_modes)
        self.drift = rng.normal(0.0, 1.0, size=self.n_modes) / self.evolution_s
        # A mode's phase at time t is w . (p - wind t) + phi + nu t: fold the wind in.
        self._rate = self.drift - self.wave @ self.wind

    def anomaly(self, x, y, t) -> np.ndarray:
        """The unit-variance field ``z`` at points ``(x, y)`` (metres) and times ``t``
        (seconds), broadcast together."""
        x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x, y, t)))
        arg = (x[..., None] * self.wave[:, 0] + y[..., None] * self.wave[:, 1]
               + t[..., None] * self._rate + self.phase)
        return np.sqrt(2.0 / self.n_modes) * np.cos(arg).sum(axis=-1)

    def cover_at(self, x, y, t) -> np.ndarray:
        """Cloud cover in [0, 1] at points ``(x, y)`` (metres, campus frame) and times ``t``
        (seconds), broadcast together."""
        if self.variability == 0.0:
            return np.full(np.broadcast_shapes(np.shape(x), np.shape(y), np.shape(t)), self.cover)
        return np.clip(self.cover + self.variability * self.anomaly(x, y, t), 0.0, 1.0)

    def factor_at(self, x, y, t) -> np.ndarray:
        """The clear-sky fraction the clouds let through at ``(x, y, t)``:
        :func:`cloud_factor` of :meth:`cover_at`."""
        return cloud_factor(self.cover_at(x, y, t))

    def to_dict(self) -> dict:
        return {"seed": self.seed, "cover": self.cover, "variability": self.variability,
                "length_scale": self.length_scale, "wind": [float(v) for v in self.wind],
                "evolution_s": self.evolution_s, "n_modes": self.n_modes}

    @classmethod
    def from_dict(cls, data: dict) -> CloudField:
        return cls(**{**data, "wind": tuple(data["wind"])})

    def __repr__(self) -> str:
        return (f"CloudField(seed={self.seed}, cover={self.cover}, variability={self.variability}, "
                f"length_scale={self.length_scale}, wind={tuple(self.wind)})")


class CloudFieldSet:
    """Several cloud fields stacked, for robots under different skies in one batch.

    :param fields: :class:`CloudField` objects with the same ``n_modes``.

    ``cover_at(index, x, y, t)`` evaluates field ``index[i]`` at robot ``i``'s point; it
    equals ``fields[index[i]].cover_at(x[i], y[i], t[i])``.
    """

    def __init__(self, fields) -> None:
        self.fields = tuple(fields)
        if not self.fields or not all(isinstance(f, CloudField) for f in self.fields):
            raise ValueError("fields must hold at least one CloudField, and only those")
        if len({f.n_modes for f in self.fields}) != 1:
            raise ValueError("fields must share n_modes")
        self.wave = np.stack([f.wave for f in self.fields])        # (F, K, 2)
        self.phase = np.stack([f.phase for f in self.fields])      # (F, K)
        self.rate = np.stack([f._rate for f in self.fields])       # (F, K)
        self.cover = np.array([f.cover for f in self.fields])
        self.variability = np.array([f.variability for f in self.fields])
        self.n_modes = self.fields[0].n_modes

    def __len__(self) -> int:
        return len(self.fields)

    def cover_at(self, index, x, y, t) -> np.ndarray:
        """Cloud cover of field ``index`` at ``(x, y, t)``, all broadcast together."""
        index = np.asarray(index, dtype=np.int64)
        if index.size and (index.min() < 0 or index.max() >= len(self.fields)):
            raise ValueError(f"index must be in [0, {len(self.fields)}), got values in [{index.min()}, {index.max()}]")
        index, x, y, t = np.broadcast_arrays(index, *(np.asarray(v, dtype=np.float64) for v in (x, y, t)))
        wave = self.wave[index]
        arg = x[..., None] * wave[..., 0] + y[..., None] * wave[..., 1] + t[..., None] * self.rate[index] + self.phase[index]
        z = np.sqrt(2.0 / self.n_modes) * np.cos(arg).sum(axis=-1)
        return np.clip(self.cover[index] + self.variability[index] * z, 0.0, 1.0)

    def factor_at(self, index, x, y, t) -> np.ndarray:
        """:func:`cloud_factor` of :meth:`cover_at`."""
        return cloud_factor(self.cover_at(index, x, y, t))
