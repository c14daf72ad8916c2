"""A finite-basis Gaussian-process belief over the campus's solar map, batched over robots.

The map ``f(p)``, the clear-sky fraction at ground point ``p`` (measured irradiance over
clear-sky irradiance, about 1 in open sun under a clear sky, lower under clouds and in
shadows), is modelled with ``B`` Gaussian radial basis functions on a regular grid of
centres ``c_j`` over the campus::

    f(p) = m + phi(p)' w,    phi_j(p) = exp(-|p - c_j|^2 / (2 l^2)),    w ~ N(mu, S)

with a known constant prior mean ``m`` and weights ``w`` whose prior is ``N(0, S0)``,
``S0 = s_w^2 I``. This is a Gaussian process with the (degenerate) kernel
``k(p, p') = phi(p)' S0 phi(p')``; ``s_w^2`` is set so that the prior standard deviation of
``f``, averaged over the evaluation grid, is ``prior_std``.

A measurement ``y = f(p) + eps``, ``eps ~ N(0, r)``, ``r = noise_std^2``, is folded in by
the rank-1 Kalman update (exact Gaussian conditioning)::

    u = S phi,  s = phi' u + r,  k = u / s,
    mu <- mu + k (y - m - phi' mu),  S <- S - k u'

Moving clouds make old measurements stale: between steps the weights take a random walk,
``S <- S + q I`` (process noise ``q`` per step).

The map uncertainty is the mean predictive variance of ``f`` over a fixed evaluation
grid of ``M`` points with basis matrix ``Phi`` (``M x B``)::

    U = tr(Phi S Phi') / M = tr(S G),    G = Phi' Phi / M

and a measurement lowers it by exactly ``u' G u / s`` (returned by :meth:`update`).
Every array is batched over robots: ``mu`` is ``(N, B)``, ``S`` is ``(N, B, B)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SolarBelief", "rbf_centres"]

_BLOCK = 64
_CUTOFF = 1e-8
#: An increasing index array is worked on in place, one contiguous run of robots at a
#: time, when its runs average at least this many robots; otherwise gathered in blocks.
_RUN_ROBOTS = 6


def _runs(index: np.ndarray) -> np.ndarray | None:
    """Bounds ``b`` of the contiguous runs of a strictly increasing ``index``: run ``j`` is
    ``index[b[j]:b[j + 1]]``, robots ``index[b[j]]`` onwards. ``None`` when ``index`` is not
    increasing or its runs are too short to pay for a call each."""
    if index.ndim != 1 or len(index) == 0 or not np.issubdtype(index.dtype, np.integer):
        return None
    step = np.diff(index)
    if len(step) and step.min() < 1:
        return None
    breaks = np.flatnonzero(step != 1) + 1
    if (len(breaks) + 1) * _RUN_ROBOTS > len(index):
        return None
    return np.concatenate([[0], breaks, [len(index)]])


def rbf_centres(extent: tuple[float, float], per_side: int | tuple[int, int]) -> np.ndarray:
    """A ``(nx * ny, 2)`` grid of centres over ``[0, W] x [0, H]``, cell-centred."""
    w, h = map(float, extent)
    nx, ny = (per_side, per_side) if np.isscalar(per_side) else per_side
    xs = (np.arange(int(nx)) + 0.5) * w / int(nx)
    ys = (np.arange(int(ny)) + 0.5) * h / int(ny)
    gx, gy = np.meshgrid(xs, ys, indexing="xy")
    return np.column_stack([gx.ravel(), gy.ravel()])


class SolarBelief:
    """The belief of ``n`` robots over one campus's solar map (see the module docstring).

    :param n: number of robots (independent beliefs).
    :param extent: the campus ``(W, H)`` in metres (> 0).
    :param basis_per_side: RBF centres per side (``B = basis_per_side^2``, default 8: 64).
    :param length_scale: RBF width ``l`` in metres (> 0); default the centres' spacing
        (the larger of ``W / nx`` and ``H / ny``), so neighbouring functions overlap.
    :param prior_mean: the map's prior mean ``m`` (clear-sky fraction; default 0.75, a
        fair-weather day).
    :param prior_std: prior standard deviation of ``f`` averaged over the grid (> 0;
        default 0.25).
    :param noise_std: a measurement's noise standard deviation (> 0; default 0.05, the
        accuracy of a silicon reference cell).
    :param grid_per_side: evaluation grid points per side for ``U`` (default 32).
    :param dtype: ``np.float32`` (default, fast) or ``np.float64``.
    """

    def __init__(self, n: int, extent: tuple[float, float], basis_per_side: int = 8,
                 length_scale: float | None = None, prior_mean: float = 0.75, prior_std: float = 0.25,
                 noise_std: float = 0.05, grid_per_side: int = 32, dtype=np.float32) -> None:
        if int(n) != n or int(n) < 1:
            raise ValueError(f"n must be a positive whole number of robots, got {n!r}")
        ext = np.asarray(extent, dtype=np.float64).ravel()
        if ext.shape != (2,) or not np.all(np.isfinite(ext) & (ext > 0)):
            raise ValueError(f"extent must be (W, H) in metres, both > 0, got {extent!r}")
        for name, value in (("basis_per_side", basis_per_side), ("grid_per_side", grid_per_side)):
            if int(value) != value or int(value) < 1:
                raise ValueError(f"{name} must be a positive whole number, got {value!r}")
        for name, value in (("prior_std", prior_std), ("noise_std", noise_std)):
            if not (np.isfinite(float(value)) and float(value) > 0.0):
                raise ValueError(f"{name} must be > 0, got {value!r}")
        if not np.isfinite(float(prior_mean)):
            raise ValueError(f"prior_mean must be finite, got {prior_mean!r}")
        if np.dtype(dtype) not in (np.dtype(np.float32), np.dtype(np.float64)):
            raise ValueError(f"dtype must be float32 or float64, got {dtype!r}")
        self.n = int(n)
        self.extent = (float(ext[0]), float(ext[1]))
        self.dtype = np.dtype(dtype)
        self.centres = rbf_centres(self.extent, int(basis_per_side))
        # The centres' coordinates along each axis (the grid is separable: centre
        # iy * nx + ix sits at (axis_x[ix], axis_y[iy])).
        self._axis_x = (np.arange(int(basis_per_side)) + 0.5) * self.extent[0] / int(basis_per_side)
        self._axis_y = (np.arange(int(basis_per_side)) + 0.5) * self.extent[1] / int(basis_per_side)
        spacing = max(self.extent[0], self.extent[1]) / int(basis_per_side)
        if length_scale is None:
            length_scale = spacing
        if not (np.isfinite(float(length_scale)) and float(length_scale) > 0.0):
            raise ValueError(f"length_scale must be > 0 metres, got {length_scale!r}")
        self.length_scale = float(length_scale)
        self.prior_mean = float(prior_mean)
        self.prior_std = float(prior_std)
        self.noise_var = float(noise_std) ** 2
        #: The evaluation grid ``(M, 2)`` and its basis matrix ``Phi`` (``M x B``).
        self.grid = rbf_centres(self.extent, int(grid_per_side))
        phi_grid = self._features64(self.grid)
        # Prior weight variance so that the grid-averaged prior variance of f is prior_std^2.
        self.weight_var = self.prior_std ** 2 / float(np.mean(np.sum(phi_grid ** 2, axis=1)))
        self.grid_basis = phi_grid.astype(self.dtype)
        #: ``G = Phi' Phi / M``: U = tr(S G).
        self.gram = (phi_grid.T @ phi_grid / len(self.grid)).astype(self.dtype)
        self.reset()

    @property
    def n_basis(self) -> int:
        return len(self.centres)

    def _features64(self, points: np.ndarray) -> np.ndarray:
        d2 = (points[..., 0, None] - self.centres[:, 0]) ** 2 + (points[..., 1, None] - self.centres[:, 1]) ** 2
        phi = np.exp(-0.5 * d2 / self.length_scale ** 2)
        # Far tails are cut to exact zeros: their products would be subnormal floats,
        # which make every later update many times slower, and they carry no weight.
        phi[phi < _CUTOFF] = 0.0
        return phi

    def features(self, points) -> np.ndarray:
        """``phi(p)`` for points ``(..., 2)`` in metres: ``(..., B)`` in the belief's dtype."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise ValueError(f"points must have shape (..., 2), got {p.shape}")
        return self._features64(p).astype(self.dtype)

    def prior_covariance(self) -> np.ndarray:
        """``S0 = s_w^2 I``, ``(B, B)`` float64."""
        return self.weight_var * np.eye(self.n_basis)

    # -- state ------------------------------------------------------------------------------
    def reset(self, mask=None) -> None:
        """Back to the prior for all robots (or those where ``mask`` is True)."""
        prior_s = (self.weight_var * np.eye(self.n_basis)).astype(self.dtype)
        if mask is None:
            self.mean = np.zeros((self.n, self.n_basis), dtype=self.dtype)
            self.cov = np.broadcast_to(prior_s, (self.n, self.n_basis, self.n_basis)).copy()
            return
        mask = np.asarray(mask, dtype=bool)
        self.mean[mask] = 0.0
        self.cov[mask] = prior_s

    def uncertainty(self) -> np.ndarray:
        """``U = tr(S G)`` per robot, ``(N,)``: the grid-averaged predictive variance of f."""
        return np.einsum("nij,ij->n", self.cov, self.gram)

    def prior_uncertainty(self) -> float:
        """``U`` of the prior (``prior_std^2`` by construction)."""
        return float(self.weight_var * np.trace(self.gram.astype(np.float64)))

    # -- measurements and time ---------------------------------------------------------------
    def update(self, positions, values, mask=None) -> np.ndarray:
        """Fold one measurement per robot into its belief (rank-1 Kalman update).

        :param positions: ``(N, 2)`` where each robot measured, metres.
        :param values: ``(N,)`` the measured clear-sky fractions.
        :param mask: ``(N,)`` booleans, robots that measured (default all).
        :returns: ``(N,)`` the drop of ``U`` from this measurement (``u' G u / s``; 0 for
            masked-out robots).
        """
        positions = np.asarray(positions, dtype=np.float64)
        if positions.shape != (self.n, 2):
            raise ValueError(f"positions must have shape ({self.n}, 2), got {positions.shape}")
        values = np.asarray(values, dtype=np.float64)
        if values.shape != (self.n,):
            raise ValueError(f"values must have shape ({self.n},), got {values.shape}")
        phi = self.features(positions)
        u = np.matmul(self.cov, phi[:, :, None])[:, :, 0]
        s = np.einsum("ni,ni->n", phi, u) + self.dtype.type(self.noise_var)
        k = u / s[:, None]
        if mask is not None:
            k = k * np.asarray(mask, dtype=bool)[:, None]
        residual = (values - self.prior_mean).astype(self.dtype) - np.einsum("ni,ni->n", phi, self.mean)
        self.mean += k * residual[:, None]
        # S -= k u' in blocks of robots: the outer products of a block stay in cache.
        for i in range(0, self.n, _BLOCK):
            block = self.cov[i:i + _BLOCK]
            block -= k[i:i + _BLOCK, :, None] * u[i:i + _BLOCK, None, :]
        return np.einsum("ni,ni->n", k, u @ self.gram)

    def predict(self, q: float) -> None:
        """Process noise for moving clouds: ``S <- S + q I`` for every robot (``q >= 0``)."""
        if not (np.isfinite(float(q)) and float(q) >= 0.0):
            raise ValueError(f"q must be a finite number >= 0, got {q!r}")
        if q:
            idx = np.arange(self.n_basis)
            self.cov[:, idx, idx] += self.dtype.type(q)

    # -- the same equations on precomputed features, for a subset of robots --------------------
    def separable_features(self, points) -> np.ndarray:
        """``phi(p)`` as :meth:`features` (equal up to the dtype's rounding), from the grid's
        separable form ``phi_j(p) = exp(-dx^2 / 2l^2) exp(-dy^2 / 2l^2)``: ``2 sqrt(B)``
        exponentials a point instead of ``B``. ``(..., 2)`` points in, ``(..., B)`` out."""
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise ValueError(f"points must have shape (..., 2), got {p.shape}")
        scale = -0.5 / self.length_scale ** 2
        ex = np.exp(scale * (p[..., 0, None] - self._axis_x) ** 2).astype(self.dtype)
        ey = np.exp(scale * (p[..., 1, None] - self._axis_y) ** 2).astype(self.dtype)
        phi = (ey[..., :, None] * ex[..., None, :]).reshape(*p.shape[:-1], self.n_basis)
        phi *= phi >= self.dtype.type(_CUTOFF)
        return phi

    def update_features(self, phi, values, index=slice(None), mask=None, decay=None) -> np.ndarray:
        """:meth:`update` for the robots ``index`` (a slice or an integer array) with their
        features ``phi`` ``(b, B)`` already evaluated; returns the drop of ``U``, ``(b,)``.

        ``decay`` (``(b,)`` in (0, 1], optional) first ages the belief as a stationary
        (Ornstein-Uhlenbeck) process that relaxes to the prior, as :meth:`relax` does:
        ``mu <- a mu``, ``S <- a^2 S + (1 - a^2) S0``, in the same pass over ``S``."""
        values = np.asarray(values, dtype=np.float64)
        if isinstance(index, slice):
            return self._update_rows(self.cov[index], self.mean[index], phi, values, mask, decay)
        index = np.asarray(index)
        drops = np.empty(len(index), dtype=self.dtype)
        bounds = _runs(index)
        if bounds is not None:
            # Long runs of neighbouring robots: their rows are views, updated in place
            # (a gather and a write-back would each cost another pass over the covariances).
            for k0, k1 in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
                rows = slice(int(index[k0]), int(index[k0]) + k1 - k0)
                drops[k0:k1] = self._update_rows(self.cov[rows], self.mean[rows], phi[k0:k1], values[k0:k1],
                                                 None if mask is None else np.asarray(mask)[k0:k1],
                                                 None if decay is None else np.asarray(decay)[k0:k1])
            return drops
        # Scattered robots: gathered and written back a block at a time, so that the copies
        # stay in cache instead of duplicating the whole covariance array.
        for i in range(0, len(index), _BLOCK):
            rows, part = index[i:i + _BLOCK], slice(i, i + _BLOCK)
            cov, mean = self.cov[rows], self.mean[rows]
            drops[part] = self._update_rows(cov, mean, phi[part], values[part],
                                            None if mask is None else np.asarray(mask)[part],
                                            None if decay is None else np.asarray(decay)[part])
            self.cov[rows], self.mean[rows] = cov, mean
        return drops

    def _update_rows(self, cov, mean, phi, values, mask, decay) -> np.ndarray:
        """The ageing and rank-1 update of ``cov`` ``(b, B, B)`` and ``mean`` ``(b, B)`` in place."""
        u = np.matmul(cov, phi[:, :, None])[:, :, 0]
        if decay is not None:
            a = np.asarray(decay, dtype=self.dtype)
            a2 = a * a
            relief = (1.0 - a2) * self.dtype.type(self.weight_var)
            mean *= a[:, None]
            u = a2[:, None] * u + relief[:, None] * phi
        s = np.einsum("ni,ni->n", phi, u) + self.dtype.type(self.noise_var)
        k = u / s[:, None]
        if mask is not None:
            k = k * np.asarray(mask, dtype=bool)[:, None]
        residual = (values - self.prior_mean).astype(self.dtype) - np.einsum("ni,ni->n", phi, mean)
        mean += k * residual[:, None]
        # Blocks of robots small enough that ageing and the rank-1 update share the cache.
        step = _BLOCK // 4
        for i in range(0, len(cov), step):
            block = cov[i:i + step]
            if decay is not None:
                block *= a2[i:i + step, None, None]
            block -= k[i:i + step, :, None] * u[i:i + step, None, :]
        if decay is not None:
            cov.reshape(len(cov), -1)[:, ::self.n_basis + 1] += relief[:, None]
        return np.einsum("ni,ni->n", k, np.matmul(u[:, None, :], self.gram)[:, 0])

    def relax(self, decay, index=slice(None)) -> None:
        """Age the belief of robots ``index`` towards the prior, a stationary process:
        ``mu <- a mu``, ``S <- a^2 S + (1 - a^2) S0`` with ``a = decay`` in (0, 1] (a
        number or one per robot); ``U`` becomes ``a^2 U + (1 - a^2) U0``."""
        a = np.asarray(decay, dtype=self.dtype)
        if not (np.all(a > 0.0) and np.all(a <= 1.0)):
            raise ValueError(f"decay must be in (0, 1], got {decay!r}")
        cov, mean = self.cov[index], self.mean[index]
        a = np.broadcast_to(a, (len(cov),))
        mean *= a[:, None]
        cov *= (a * a)[:, None, None]
        cov.reshape(len(cov), -1)[:, ::self.n_basis + 1] += ((1.0 - a * a) * self.dtype.type(self.weight_var))[:, None]
        if not isinstance(index, slice):
            self.cov[index], self.mean[index] = cov, mean

    def predict_at(self, q, index=slice(None)) -> None:
        """:meth:`predict` for the robots ``index``; ``q`` a number or one per robot (>= 0)."""
        q = np.asarray(q, dtype=self.dtype)
        if not (np.all(np.isfinite(q)) and np.all(q >= 0.0)):
            raise ValueError(f"q must be finite numbers >= 0, got {q!r}")
        cov = self.cov[index]
        diagonal = cov.reshape(len(cov), -1)[:, ::self.n_basis + 1]
        diagonal += q[..., None] if q.ndim else q
        if not isinstance(index, slice):
            self.cov[index] = cov

    def mean_std_features(self, phi, index=slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`mean_std` for the robots ``index`` with features ``phi`` ``(b, P, B)``
        already evaluated: ``(mean, std)``, each ``(b, P)``."""
        if isinstance(index, slice):
            return self._mean_std_rows(self.cov[index], self.mean[index], phi)
        index = np.asarray(index)
        m = np.empty(phi.shape[:2], dtype=self.dtype)
        std = np.empty(phi.shape[:2], dtype=self.dtype)
        bounds = _runs(index)
        if bounds is not None:  # runs read in place, as in update_features
            for k0, k1 in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
                rows = slice(int(index[k0]), int(index[k0]) + k1 - k0)
                m[k0:k1], std[k0:k1] = self._mean_std_rows(self.cov[rows], self.mean[rows], phi[k0:k1])
            return m, std
        for i in range(0, len(index), _BLOCK):  # blocks, as in update_features
            rows, part = index[i:i + _BLOCK], slice(i, i + _BLOCK)
            m[part], std[part] = self._mean_std_rows(self.cov[rows], self.mean[rows], phi[part])
        return m, std

    def _mean_std_rows(self, cov, mean, phi) -> tuple[np.ndarray, np.ndarray]:
        m = self.prior_mean + np.matmul(phi, mean[:, :, None])[:, :, 0]
        var = np.einsum("npi,npi->np", np.matmul(phi, cov), phi)
        return m, np.sqrt(np.maximum(var, 0.0))

    # -- reading the map ------------------------------------------------------------------------
    def mean_std(self, points) -> tuple[np.ndarray, np.ndarray]:
        """The predictive mean and standard deviation of ``f`` at points.

        :param points: ``(N, P, 2)`` (P points per robot, metres) or ``(P, 2)`` (the same
            points for every robot).
        :returns: ``(mean, std)``, each ``(N, P)``.
        """
        p = np.asarray(points, dtype=np.float64)
        if p.ndim == 2:
            p = np.broadcast_to(p, (self.n, *p.shape))
        if p.ndim != 3 or p.shape[0] != self.n or p.shape[2] != 2:
            raise ValueError(f"points must have shape ({self.n}, P, 2) or (P, 2), got {np.shape(points)}")
        phi = self.features(p)
        mean = self.prior_mean + np.matmul(phi, self.mean[:, :, None])[:, :, 0]
        var = np.einsum("npi,npi->np", np.matmul(phi, self.cov), phi)
        return mean, np.sqrt(np.maximum(var, 0.0))

    def grid_mean_std(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean and standard deviation on the evaluation grid, ``(N, M)`` each (for maps)."""
        return self.mean_std(self.grid)
