"""Replay a trained policy on seeded episodes: the one evaluation rule for every model.

Any object with SB3's ``predict(obs, deterministic=True)`` is evaluated the same way
(MENTOR, PPO, SAC, ...): one env per episode, ``reset(seed=seeds[i])``, all running
episodes stepped together with one batched ``predict`` call per step. The default
seeds, ``FRESH_SEED_BASE + i``, are never drawn by training (training draws its seeds
from ``[0, 2**31 - 1)`` with the run's generator, so a collision has probability of
order 1e-7 per episode).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

FRESH_SEED_BASE = 2_000_000_000


def fresh_seeds(n_episodes: int, offset: int = 0) -> np.ndarray:
    """``n_episodes`` evaluation seeds that training never uses."""
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    return FRESH_SEED_BASE + offset + np.arange(n_episodes, dtype=np.int64)


@dataclass
class Assessment:
    """Per-episode outcome of :func:`evaluate_seeded`."""

    seeds: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def mean_return(self) -> float:
        return float(self.returns.mean())

    @property
    def std_return(self) -> float:
        return float(self.returns.std())

    def summary(self) -> dict[str, float]:
        out = {
            "episodes": float(len(self.returns)),
            "mean_return": self.mean_return,
            "std_return": self.std_return,
            "mean_length": float(self.lengths.mean()),
        }
        for key, values in self.info.items():
            finite = values[np.isfinite(values)]
            if len(finite):
                out[f"mean_{key}"] = float(finite.mean())
        return out


def evaluate_seeded(
    model: Any,
    env: str | gym.envs.registration.EnvSpec,
    seeds: Sequence[int] | np.ndarray,
    *,
    env_kwargs: dict[str, Any] | None = None,
    scenarios: Sequence[int] | None = None,
    info_keys: Sequence[str] = ("is_success",),
) -> Assessment:
    """Run ``model.predict`` on one episode per seed (and scenario, for suites).

    :param model: anything with SB3's ``predict(observation, deterministic=True)``
        accepting a batch of observations.
    :param env: env id or spec; envs are made with ``gymnasium.make(env, **env_kwargs)``.
    :param scenarios: scenario index per episode (``reset(options={"scenario": i})``).
    :param info_keys: final-info values to collect (NaN where absent).
    """
    seeds = np.asarray(seeds, dtype=np.int64)
    n = len(seeds)
    if n == 0:
        raise ValueError("seeds must not be empty")
    if scenarios is not None and len(scenarios) != n:
        raise ValueError(f"scenarios must have one entry per seed ({n}), got {len(scenarios)}")
    envs = [gym.make(env, **(env_kwargs or {})) for _ in range(n)]
    try:
        observations = []
        for i, e in enumerate(envs):
            options = None if scenarios is None else {"scenario": int(scenarios[i])}
            obs, _ = e.reset(seed=int(seeds[i]), options=options)
            observations.append(obs)
        obs_batch = np.stack(observations)
        returns = np.zeros(n)
        lengths = np.zeros(n, dtype=np.int64)
        info_values = {k: np.full(n, np.nan) for k in info_keys}
        active = np.ones(n, dtype=bool)
        while active.any():
            running = np.flatnonzero(active)
            actions, _ = model.predict(obs_batch[running], deterministic=True)
            for k, i in enumerate(running):
                obs, reward, terminated, truncated, info = envs[i].step(actions[k])
                obs_batch[i] = obs
                returns[i] += float(reward)
                lengths[i] += 1
                if terminated or truncated:
                    active[i] = False
                    for key in info_keys:
                        if key in info:
                            info_values[key][i] = float(info[key])
        return Assessment(seeds, returns, lengths, info_values)
    finally:
        for e in envs:
            e.close()
