"""Episodes spread over worker processes: :class:`ShardedRunner`.

Each worker process holds its own envs (single envs, or one native vector env) and
receives the compiled weights of its genomes once per call; it runs its episodes to the
end and sends back their results. Nothing crosses a process boundary per step
(:mod:`mentor_trainer.evaluation.episodes` has the hot loop itself and the determinism
notes). A worker process that dies while it runs its shard (killed, out of memory) is
started again and the shard sent to it again (:mod:`mentor_trainer.evaluation.workers`).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from mentor_trainer.evaluation.episodes import EnvShard
from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.spaces import IOSettings
from mentor_trainer.evaluation.workers import SHARD_ATTEMPTS, ShardTask, WorkerEnvs, WorkerLost, WorkerRunner

#: What a worker's pipe raises when its process has died.
_DEAD_WORKER = (EOFError, BrokenPipeError, ConnectionResetError, OSError)


def _worker_main(conn: Any, spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any],
                 io: IOSettings, native_vector: bool = False) -> None:
    envs = WorkerEnvs(spec, kwargs, io, native_vector)
    try:
        while True:
            command, payload = conn.recv()
            if command == "run":
                conn.send(envs.run(*payload))
            elif command == "close":
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        envs.close()
        conn.close()


class ShardedRunner(WorkerRunner):
    """Episodes spread over ``n_workers`` processes (0: single envs in this process).

    Episode e of a request runs in worker ``e % n_workers``.

    :param make_env: makes one env; used in this process when ``n_workers == 0``.
    :param spec: the env's spec; workers make their envs from it (so it needs an
        importable entry point). Required when ``n_workers > 0``.
    :raises ValueError: ``n_workers > 0`` without a spec.
    """

    worker_kind = "worker process"

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        *,
        spec: gym.envs.registration.EnvSpec | None = None,
        env_kwargs: dict[str, Any] | None = None,
        n_workers: int = 0,
        io: IOSettings = IOSettings(),
    ) -> None:
        self._workers: list[Any] = []
        self._processes: list[mp.Process] = []
        self._inline: EnvShard | None = None
        if n_workers == 0:
            self._inline = EnvShard(make_env, io)
            self.observation_adapter, self.action_adapter = self._inline.observation_adapter, self._inline.action_adapter
            return
        if spec is None:
            raise ValueError("n_workers > 0 needs an env with a spec (made by gymnasium.make or an id)")
        super().__init__(spec, dict(env_kwargs or {}), io)
        # "fork" (Linux's default, as in Gymnasium's AsyncVectorEnv) starts workers in
        # milliseconds and needs no ``if __name__ == "__main__"`` guard in user scripts.
        methods = mp.get_all_start_methods()
        self._context = mp.get_context("fork" if "fork" in methods else "spawn")
        for _ in range(n_workers):
            self._workers.append(None)
            self._processes.append(None)  # type: ignore[arg-type]
            self._start_worker(len(self._workers) - 1)

    def _start_worker(self, slot: int) -> None:
        parent, child = self._context.Pipe()
        process = self._context.Process(target=_worker_main,
                                        args=(child, self.spec, self.env_kwargs, self.io, self.native_vector),
                                        daemon=True)
        process.start()
        child.close()
        self._workers[slot], self._processes[slot] = parent, process

    def _restart_worker(self, slot: int) -> None:
        self._workers[slot].close()
        dead = self._processes[slot]
        dead.join(timeout=5)
        if dead.is_alive():
            dead.kill()
        self._start_worker(slot)

    @property
    def n_workers(self) -> int:
        return len(self._processes)

    def shards(self, n_episodes: int) -> list[np.ndarray]:
        if self._inline is not None:
            return [np.arange(n_episodes)]
        return [np.arange(w, n_episodes, self.n_workers) for w in range(self.n_workers)]

    def run_shards(self, network: BatchedNetwork, tasks: list[ShardTask], info_keys: tuple[str, ...],
                   record_transitions: bool) -> list[tuple[str, Any]]:
        if self._inline is not None:  # in this process: an env's error is raised as it is
            return [("ok", self._inline.run(network, t.genome_index, t.seeds, t.scenarios, info_keys,
                                            record_transitions)) for t in tasks]
        # Worker w runs the w-th shard (shards() gives one per worker; empty ones are dropped).
        slots = [int(task.episodes[0]) % self.n_workers for task in tasks]
        payloads = []
        for task in tasks:
            genomes, local = np.unique(task.genome_index, return_inverse=True)
            payloads.append((network.select(genomes), local, task.seeds, task.scenarios, info_keys,
                             record_transitions))
        attempts = [0] * len(tasks)
        results: list[tuple[str, Any] | None] = [None] * len(tasks)
        sent = [self._send(slot, payload) for slot, payload in zip(slots, payloads, strict=True)]
        for k, slot in enumerate(slots):
            while results[k] is None:
                try:
                    if not sent[k]:
                        raise EOFError
                    results[k] = self._workers[slot].recv()
                except _DEAD_WORKER as error:
                    attempts[k] += 1
                    if attempts[k] >= SHARD_ATTEMPTS:
                        raise WorkerLost(f"worker process {slot}",
                                         f"worker process {slot} died {attempts[k]} times running its shard of "
                                         f"{len(tasks[k].episodes)} episodes (last: {type(error).__name__})") from error
                    self._restart_worker(slot)
                    sent[k] = self._send(slot, payloads[k])
        return results  # type: ignore[return-value]

    def _send(self, slot: int, payload: tuple[Any, ...]) -> bool:
        """Send a shard to worker ``slot``; False when its process is gone."""
        try:
            self._workers[slot].send(("run", payload))
        except _DEAD_WORKER:
            return False
        return True

    def close(self) -> None:
        if self._inline is not None:
            self._inline.close()
        for worker in self._workers:
            try:
                worker.send(("close", ()))
            except _DEAD_WORKER:
                pass
            worker.close()
        for process in self._processes:
            process.join(timeout=5)
            if process.is_alive():
                process.terminate()
        self._processes = []
        self._workers = []
