"""The evaluation backend for an env: :func:`make_runner`.

* :class:`~mentor_trainer.evaluation.episodes.VectorEnvRunner`: envs whose ``vector_entry_point``
  runs with autoreset disabled (:func:`mentor_envs.catalog.has_native_vector_env`: the
  navigation and energy tasks), in this process;
* :class:`~mentor_trainer.evaluation.process_pool.ShardedRunner`: worker processes, each with single
  envs or, for those envs, a native vector env of its own; or single envs in this process;
* :class:`~mentor_trainer.evaluation.ray_backend.RayRunner`: Ray actors (``backend="ray"``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from mentor_trainer.evaluation.episodes import VectorEnvRunner
from mentor_trainer.evaluation.process_pool import ShardedRunner
from mentor_trainer.evaluation.ray_backend import RayRunner, RaySettings
from mentor_trainer.evaluation.spaces import IOSettings
from mentor_trainer.evaluation.workers import default_n_workers, make_from_spec, resolve_spec

#: A runner of the local backend.
Runner = VectorEnvRunner | ShardedRunner
#: What runs a model's episodes: a local backend's runner or Ray actors.
AnyRunner = Runner | RayRunner


def ray_settings(config: Any) -> RaySettings | None:
    """The Ray settings of a :class:`~mentor_trainer.config.MENTORConfig` (``None``: the local backend)."""
    if config.backend != "ray":
        return None
    return RaySettings(config.ray_address, config.ray_actors, config.ray_shard_episodes)


def open_runner(env: Any, env_kwargs: dict[str, Any] | None, n_workers: int | None, io: IOSettings,
                ray: RaySettings | None = None) -> AnyRunner:
    """The runner of ``env``: the local backend's (:func:`make_runner`) or, with ``ray``
    settings, a :class:`~mentor_trainer.evaluation.ray_backend.RayRunner`."""
    if ray is None:
        return make_runner(env, env_kwargs, n_workers, io)
    return RayRunner(env, env_kwargs, io, ray)


def make_runner(env: str | gym.Env | gym.vector.VectorEnv, env_kwargs: dict[str, Any] | None, n_workers: int | None,
                io: IOSettings = IOSettings()) -> Runner:
    """The fastest backend for ``env`` (an id, an Env or a VectorEnv's spec).

    Every backend and worker builds its observation and action adapters from ``io``.

    :raises ValueError: for an unknown env id or an env this trainer cannot run.
    :raises TypeError: (or the env's own error) for env keywords the env does not take.
    """
    # Imported here: loading a saved model (which imports this module) registers no envs.
    from mentor_envs.catalog import has_native_vector_env

    spec, env_kwargs = resolve_spec(env, env_kwargs)
    workers = default_n_workers() if n_workers is None else n_workers
    # A native vector env runs in this process unless several workers share its episodes
    # (the worker runners ask the same capability for their own envs).
    if spec is not None and workers <= 1 and has_native_vector_env(spec):
        return VectorEnvRunner(spec.id, env_kwargs, io)
    if spec is not None:
        return ShardedRunner(make_from_spec(spec, env_kwargs), spec=spec, env_kwargs=env_kwargs, n_workers=workers,
                             io=io)
    if isinstance(env, gym.Env):
        # No spec: the only way to get more copies is to copy this instance (in process).
        import copy

        template = copy.deepcopy(env)
        return ShardedRunner(lambda: copy.deepcopy(template), n_workers=0, io=io)
    raise ValueError(f"env must be a Gymnasium env id or a gymnasium.Env, got {type(env).__name__}")
