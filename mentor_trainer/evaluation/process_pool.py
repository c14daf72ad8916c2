"""Episodes spread over worker processes: :class:`ShardedRunner`.

Each worker process holds its own envs (single envs, or one native vector env) and
receives the compiled weights of its genomes once per call; it runs its episodes to the
end and sends back their results. Nothing crosses a process boundary per step
(:mod:`mentor_trainer.evaluation.episodes` has the hot loop itself and the determinism notes).
"""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.evaluation.episodes import EnvShard, EpisodeBook, EpisodeResults, EvaluationTiming, VectorEnvRunner
from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.spaces import IOSettings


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
    def make() -> gym.Env:
        return gym.make(spec, disable_env_checker=True, **kwargs)

    return make


def _worker_main(conn: Any, spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any],
                 io: IOSettings, native_vector: bool = False) -> None:
    # One core per worker: torch's own thread pool would only fight the other workers.
    torch.set_num_threads(1)
    shard: EnvShard | VectorEnvRunner
    # The spec itself, not its id: make_vec imports the entry point's module, so a worker
    # started by "spawn" finds the mentor/ envs without importing mentor_envs first.
    shard = VectorEnvRunner(spec, kwargs, io) if native_vector else EnvShard(make_from_spec(spec, kwargs), io)
    try:
        while True:
            command, payload = conn.recv()
            if command == "run":
                network, genome_index, seeds, scenarios, info_keys, record_transitions = payload
                try:
                    conn.send(("ok", shard.run(network, genome_index, seeds, scenarios, info_keys=info_keys,
                                               record_transitions=record_transitions)))
                except Exception as error:  # report env errors to the trainer, keep serving
                    conn.send(("error", f"{type(error).__name__}: {error}"))
            elif command == "close":
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        shard.close()
        conn.close()


class ShardedRunner:
    """Episodes spread over ``n_workers`` processes (0: single envs in this process).

    :param make_env: makes one env; used in this process when ``n_workers == 0``.
    :param spec: the env's spec; workers make their envs from it (so it needs an
        importable entry point). Required when ``n_workers > 0``.
    :param native_vector: each worker runs its episodes as sub-envs of one native vector
        env (:class:`VectorEnvRunner`) instead of single envs; needs ``n_workers > 0``.
    """

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        *,
        spec: gym.envs.registration.EnvSpec | None = None,
        env_kwargs: dict[str, Any] | None = None,
        n_workers: int = 0,
        io: IOSettings = IOSettings(),
        native_vector: bool = False,
    ) -> None:
        if native_vector and n_workers < 1:
            raise ValueError(f"native_vector needs n_workers >= 1 (0 is VectorEnvRunner in this process), got {n_workers}")
        self._inline = EnvShard(make_env, io) if n_workers == 0 else None
        probe = self._inline.envs[0] if self._inline else make_env()
        self.observation_adapter, self.action_adapter = io.adapters(probe.observation_space, probe.action_space)
        if self._inline is None:
            probe.close()
        self._workers: list[Any] = []
        self._processes: list[mp.Process] = []
        if n_workers > 0:
            if spec is None:
                raise ValueError("n_workers > 0 needs an env with a spec (made by gymnasium.make or an id)")
            # "fork" (Linux's default, as in Gymnasium's AsyncVectorEnv) starts workers in
            # milliseconds and needs no ``if __name__ == "__main__"`` guard in user scripts.
            methods = mp.get_all_start_methods()
            context = mp.get_context("fork" if "fork" in methods else "spawn")
            for _ in range(n_workers):
                parent, child = context.Pipe()
                process = context.Process(target=_worker_main,
                                          args=(child, spec, dict(env_kwargs or {}), io, native_vector), daemon=True)
                process.start()
                child.close()
                self._workers.append(parent)
                self._processes.append(process)

    @property
    def n_workers(self) -> int:
        return len(self._processes)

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
        genome_index = np.asarray(genome_index)
        seeds = np.asarray(seeds)
        scenarios = None if scenarios is None else np.asarray(scenarios)
        info_keys = tuple(info_keys)
        if self._inline is not None:
            return self._inline.run(network, genome_index, seeds, scenarios, info_keys, record_transitions)
        started = time.monotonic()  # the loops' clock (evaluation.py)
        n = len(seeds)
        shards = [np.arange(w, n, len(self._workers)) for w in range(len(self._workers))]
        busy = []
        for worker, episodes in zip(self._workers, shards, strict=True):
            if len(episodes) == 0:
                continue
            genomes, local = np.unique(genome_index[episodes], return_inverse=True)
            sc = None if scenarios is None else scenarios[episodes]
            worker.send(("run", (network.select(genomes), local, seeds[episodes], sc, info_keys, record_transitions)))
            busy.append((worker, episodes))
        book = EpisodeBook(n, info_keys, False)
        timing = EvaluationTiming(processes=len(busy))
        transitions: list[np.ndarray] | None = [np.zeros((0, 0))] * n if record_transitions else None
        errors = []
        for worker, episodes in busy:
            status, part = worker.recv()
            if status != "ok":
                errors.append(part)
                continue
            timing.gather(part.timing)
            book.returns[episodes] = part.returns
            book.lengths[episodes] = part.lengths
            for key in info_keys:
                book.info[key][episodes] = part.info[key]
            if transitions is not None:
                for k, episode in enumerate(episodes):
                    transitions[episode] = part.transitions[k]
        if errors:
            raise RuntimeError(f"an env raised in a worker process: {errors[0]}")
        timing.wall = time.monotonic() - started
        results = book.results(timing)
        results.transitions = transitions
        return results

    def close(self) -> None:
        if self._inline is not None:
            self._inline.close()
        for worker in self._workers:
            try:
                worker.send(("close", ()))
            except (BrokenPipeError, OSError):
                pass
            worker.close()
        for process in self._processes:
            process.join(timeout=5)
            if process.is_alive():
                process.terminate()
        self._processes.clear()
        self._workers = []


def default_n_workers() -> int:
    """One worker process per CPU core available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
