"""An SB3 ``VecEnv`` over a Gymnasium native vector env (``vector_entry_point``).

SB3's ``make_vec_env`` steps ``n_envs`` single envs one by one (``DummyVecEnv``). The
navigation envs also have a native vector env that simulates all robots as one array
batch; :class:`NativeVecEnv` lets SB3 drive it. It follows SB3's ``VecEnv`` contract:
an episode that ends on a step is reset on that same step, its last observation goes
to ``infos[i]["terminal_observation"]``, ``infos[i]["TimeLimit.truncated"]`` says
whether it was cut by the time limit, and the env's end-of-episode ``info`` values
(``is_success``, ``performance``, ...) are in ``infos[i]``, so ``VecMonitor``,
``EvalCallback`` and ``evaluate_policy`` read them as usual.

Scenarios are drawn the same way as by the single envs that ``make_vec_env`` makes
(uniformly from the suite, from the env's seeded generator), but not the same draws:
runs are reproducible for a seed, not equal to ``DummyVecEnv`` runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from mentor_envs.catalog import has_native_vector_env
from mentor_trainer.evaluation.episodes import make_native_vector_env

__all__ = ["NativeVecEnv", "make_native_vec_env", "has_native_vector_env"]


class NativeVecEnv(VecEnv):
    """SB3 view of :func:`mentor_trainer.evaluation.episodes.make_native_vector_env` (the env's own
    vector env, autoreset disabled: this class resets finished sub-envs itself).

    :param env_id: a registered id with a native vector env.
    :param n_envs: number of sub-envs.
    :param seed: seed of the first reset (``VecEnv.seed`` sets the next one).
    :param env_kwargs: keyword arguments of the env.
    """

    def __init__(self, env_id: str, n_envs: int, seed: int | None = None,
                 env_kwargs: dict[str, Any] | None = None) -> None:
        if int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
        self.vector_env = make_native_vector_env(env_id, int(n_envs), env_kwargs)
        self.render_mode = None
        super().__init__(int(n_envs), self.vector_env.single_observation_space, self.vector_env.single_action_space)
        self._next_seed = seed
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        obs, _ = self.vector_env.reset(seed=self._next_seed)
        self._next_seed = None
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.vector_env.step(self._actions)
        dones = np.asarray(terminated) | np.asarray(truncated)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for key, values in info.items():
            if key.startswith("_"):
                continue
            mask = info.get(f"_{key}", np.ones(self.num_envs, dtype=bool))
            for i in np.flatnonzero(mask):
                value = values[i]
                infos[i][key] = value.item() if isinstance(value, np.generic) else value
        if dones.any():
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            fresh, _ = self.vector_env.reset(options={"reset_mask": dones})
            obs = np.where(dones[:, None], fresh, obs)
        return obs, np.asarray(rewards, dtype=np.float32), dones, infos

    def close(self) -> None:
        self.vector_env.close()

    def seed(self, seed: int | None = None):
        self._next_seed = seed
        return [seed] * self.num_envs

    # The sub-envs share one simulator: attributes are the vector env's own.
    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        if attr_name == "render_mode":
            return [None for _ in self._indices(indices)]
        return [getattr(self.vector_env, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.vector_env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        method = getattr(self.vector_env, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]


def make_native_vec_env(env_id: str, n_envs: int, seed: int | None = None,
                        env_kwargs: dict[str, Any] | None = None) -> VecEnv:
    """:class:`NativeVecEnv` wrapped in SB3's ``VecMonitor`` (episode returns, lengths,
    ``is_success``), the counterpart of ``make_vec_env`` for native vector envs."""
    return VecMonitor(NativeVecEnv(env_id, n_envs, seed, env_kwargs), info_keywords=("is_success",))
