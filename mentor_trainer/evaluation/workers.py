"""What the runners with workers share: the process pool
(:class:`~mentor_trainer.evaluation.process_pool.ShardedRunner`) and Ray
(:class:`~mentor_trainer.evaluation.ray_backend.RayRunner`).

* :func:`resolve_spec`: the spec workers make their envs from, and the unknown-env error;
* :class:`WorkerEnvs`: the envs inside one worker (a native vector env, or single envs)
  and how a shard's env error comes back;
* :class:`WorkerRunner`: the base of both runners: the env's adapters and its
  native-vector capability asked once, a request cut into shards, each shard's results
  put back by episode, and a worker that dies while running a shard replaced and the
  shard run again (:data:`SHARD_ATTEMPTS` times at most, then :class:`WorkerLost`).

Envs are reset with each episode's seed, so a shard run again on a fresh worker gives
the same results, and a run that lost a worker equals the unbroken run.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.evaluation.episodes import EnvShard, EpisodeResults, EvaluationTiming, VectorEnvRunner
from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.spaces import IOSettings

#: How many times one shard is sent to a worker before the run fails with WorkerLost.
SHARD_ATTEMPTS = 3
#: Episodes per shard of the Ray backend when the config does not say
#: (``ray_shard_episodes``). A shard runs as one batch whose last few long episodes step
#: alone, and a native vector env steps its robots together: larger shards pay those
#: costs less often, smaller ones spread over more actors (docs/cluster.md).
SHARD_EPISODES = 128


class WorkerLost(RuntimeError):
    """A worker died running a shard :data:`SHARD_ATTEMPTS` times.

    :param worker: which worker (for example ``"worker process 1"`` or ``"Ray actor 0"``).
    """

    def __init__(self, worker: str, message: str) -> None:
        super().__init__(message)
        self.worker = worker


def default_n_workers() -> int:
    """One worker per CPU core available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def resolve_spec(env: Any, env_kwargs: dict[str, Any] | None) -> tuple[gym.envs.registration.EnvSpec | None,
                                                                     dict[str, Any]]:
    """The spec other processes make ``env`` from (an id, or an env made by
    ``gymnasium.make``; ``None`` for an instance without one) and the kwargs to make it with.

    :raises ValueError: an unknown env id.
    """
    env_kwargs = dict(env_kwargs or {})
    if isinstance(env, str):
        if env.startswith("mentor/"):
            # The project's own envs register on import: a saved navigation model loads in a
            # script that never imported mentor_envs.
            import mentor_envs  # noqa: F401
        try:
            return gym.spec(env), env_kwargs
        except gym.error.Error as error:
            raise ValueError(f"env: unknown Gymnasium env id {env!r} ({error})") from error
    spec = getattr(env, "spec", None)
    if spec is not None and not env_kwargs:
        # An instance made by gymnasium.make: rebuild copies from its spec, with its kwargs.
        env_kwargs = dict(spec.kwargs)
        spec = dataclasses.replace(spec, kwargs={})
    return spec, env_kwargs


def make_from_spec(spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any]) -> Callable[[], gym.Env]:
    """A function that makes one env of ``spec`` with ``kwargs`` (no env checker)."""
    def make() -> gym.Env:
        return gym.make(spec, disable_env_checker=True, **kwargs)

    return make


class WorkerEnvs:
    """The envs of one worker: one native vector env (``native_vector``) or single envs."""

    def __init__(self, spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any], io: IOSettings,
                 native_vector: bool) -> None:
        # One core per worker: torch's own thread pool would only fight the other workers.
        torch.set_num_threads(1)
        # The spec itself, not its id: make_vec imports the entry point's module, so a worker
        # started by "spawn" finds the mentor/ envs without importing mentor_envs first.
        self.shard: VectorEnvRunner | EnvShard = (
            VectorEnvRunner(spec, kwargs, io) if native_vector else EnvShard(make_from_spec(spec, kwargs), io))

    def run(self, network: BatchedNetwork, genome_index: np.ndarray, seeds: np.ndarray, scenarios: np.ndarray | None,
            info_keys: tuple[str, ...], record_transitions: bool) -> tuple[str, Any]:
        """``("ok", EpisodeResults)``, or ``("error", "Type: message")`` when the env raised:
        the worker keeps serving and the driver raises it."""
        try:
            return "ok", self.shard.run(network, genome_index, seeds, scenarios, info_keys=info_keys,
                                        record_transitions=record_transitions)
        except Exception as error:
            return "error", f"{type(error).__name__}: {error}"

    def close(self) -> None:
        self.shard.close()


@dataclass(frozen=True)
class ShardTask:
    """One shard of a request: its episodes (indices into the request) and their genome
    rows, seeds and scenarios."""

    episodes: np.ndarray
    genome_index: np.ndarray
    seeds: np.ndarray
    scenarios: np.ndarray | None


class WorkerRunner:
    """The base of the runners whose episodes run in workers (module docstring).

    A subclass says how a request is cut (:meth:`shards`) and how its shards run
    (:meth:`run_shards`: every shard's ``(status, part)`` in order, replacing a worker that
    dies and sending its shard again); ``run`` and the merge are here.

    :param spec: the env's spec, which workers make their envs from.
    :param env_kwargs: the kwargs to make it with.
    :param io: how observations and actions are mapped.
    """

    #: How the workers are named in errors ("an env raised in a ...").
    worker_kind = "worker"

    def __init__(self, spec: gym.envs.registration.EnvSpec, env_kwargs: dict[str, Any], io: IOSettings) -> None:
        # Imported here: loading a saved model (which imports this module) registers no envs.
        from mentor_envs.catalog import has_native_vector_env

        self.spec, self.env_kwargs, self.io = spec, dict(env_kwargs), io
        # Without AutoresetMode.DISABLED a vector env cannot leave finished sub-envs
        # unstepped (Gymnasium's CartPoleVectorEnv, say): its single envs run instead.
        self.native_vector = has_native_vector_env(spec)
        if self.native_vector:
            probe = VectorEnvRunner(spec, self.env_kwargs, io)  # a bad env keyword fails here, before any worker
            self.observation_adapter, self.action_adapter = probe.observation_adapter, probe.action_adapter
            probe.close()
        else:
            single = gym.make(spec, disable_env_checker=True, **self.env_kwargs)
            self.observation_adapter, self.action_adapter = io.adapters(single.observation_space, single.action_space)
            single.close()

    def processes(self, n_tasks: int) -> int:
        """How many workers ran a request of ``n_tasks`` shards in parallel (its timing's
        ``processes``): one per shard unless the subclass says otherwise."""
        return n_tasks

    def shards(self, n_episodes: int) -> list[np.ndarray]:
        """The episodes of each shard of a request of ``n_episodes``."""
        raise NotImplementedError

    def run_shards(self, network: BatchedNetwork, tasks: list[ShardTask], info_keys: tuple[str, ...],
                   record_transitions: bool) -> list[tuple[str, Any]]:
        """Every task's ``(status, part)`` from :meth:`WorkerEnvs.run`, in order."""
        raise NotImplementedError

    def run(
        self,
        network: BatchedNetwork,
        genome_index: np.ndarray,
        seeds: np.ndarray,
        scenarios: np.ndarray | None = None,
        *,
        info_keys: Sequence[str] = (),
        record_transitions: bool = False,
    ) -> EpisodeResults:
        """Run episode e with ``network`` row ``genome_index[e]`` from
        ``reset(seed=seeds[e])`` (scenario ``scenarios[e]``), in the workers.

        :raises RuntimeError: an env raised (its error named, once the shards already sent
            have come back).
        :raises WorkerLost: a shard's workers kept dying.
        """
        started = time.monotonic()  # the loops' clock (episodes.py)
        genome_index, seeds = np.asarray(genome_index), np.asarray(seeds)
        scenarios = None if scenarios is None else np.asarray(scenarios)
        info_keys = tuple(info_keys)
        n = len(seeds)
        tasks = [ShardTask(e, genome_index[e], seeds[e], None if scenarios is None else scenarios[e])
                 for e in self.shards(n) if len(e)]
        parts = self.run_shards(network, tasks, info_keys, record_transitions)
        errors = [part for status, part in parts if status != "ok"]
        if errors:
            raise RuntimeError(f"an env raised in a {self.worker_kind}: {errors[0]}")
        returns, lengths = np.zeros(n, dtype=np.float64), np.zeros(n, dtype=np.int64)
        info = {key: np.full(n, np.nan) for key in info_keys}
        transitions: list[np.ndarray] | None = [np.zeros((0, 0))] * n if record_transitions else None
        timing = EvaluationTiming(processes=self.processes(len(tasks)))
        for task, (_, part) in zip(tasks, parts, strict=True):
            timing.gather(part.timing)
            returns[task.episodes], lengths[task.episodes] = part.returns, part.lengths
            for key in info_keys:
                info[key][task.episodes] = part.info[key]
            if transitions is not None:
                for k, episode in enumerate(task.episodes):
                    transitions[episode] = part.transitions[k]
        timing.wall = time.monotonic() - started
        return EpisodeResults(returns, lengths, info, transitions, timing)
