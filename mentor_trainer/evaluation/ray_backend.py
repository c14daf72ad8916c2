"""Episodes on Ray actors: the runner of ``MENTOR(..., backend="ray")`` (docs/cluster.md).

:class:`RayRunner` has the interface of the local runners of
:mod:`mentor_trainer.evaluation.episodes` (``run(network, genome_index, seeds, scenarios, *,
info_keys, record_transitions)`` and ``close()``). Its work is done by long-lived Ray
actors, one CPU each, started on the first ``run`` and kept until ``close`` (so once per
model, reused by every generation). Each actor holds its own envs, as a local worker
process does: one native batched env (:class:`~mentor_trainer.evaluation.episodes.VectorEnvRunner`)
where the env has one the local backend would use, else single envs.

Per ``run`` call the compiled networks go to Ray's object store once (``ray.put``); the
driver cuts the E requested episodes into ``ceil(E / shard_episodes)`` shards of
consecutive episodes, as equal in size as possible, and hands them to the actors, a
free actor taking the next shard; results are put back by episode. The shard layout
depends on E and ``shard_episodes`` only, never on the number of actors.

Determinism:

* Single envs (LunarLander, CartPole, ...): every episode is seeded on its own, so a
  run equals the local backend's run, whatever the number of actors.
* Native vector envs (the navigation envs) take one seed per batch: a shard runs as one
  batch seeded with its first episode's seed. Noise-free navigation episodes are
  deterministic given their scenario, so such a run equals the local backend's. With
  ``sensor_noise`` the noise draws follow the shard layout: the same seed and
  ``shard_episodes`` give the same run on any number of actors (not the local
  backend's run, whose batches are split by ``n_workers``).

Faults: an actor that dies while running a shard (killed, out of memory) is restarted
by Ray (``max_restarts``) and the shard run again (``max_task_retries``); should the
actor stay dead, a fresh actor takes its place and the shard is sent again. Envs are
reset with each episode's seed, so a shard run again gives the same result and the run
equals the unbroken one. A shard whose actors die
:data:`~mentor_trainer.evaluation.workers.SHARD_ATTEMPTS` times ends the run with
:class:`~mentor_trainer.evaluation.workers.WorkerLost`. An env that raises inside a shard
ends the run with a ``RuntimeError`` naming the env's error, once the shards already sent
have come back (:mod:`mentor_trainer.evaluation.workers`, shared with the process pool).

Ray is imported on the first ``run`` only: a model that is loaded to predict never
starts it.
"""

from __future__ import annotations

import importlib.util
from collections import deque
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.spaces import IOSettings
from mentor_trainer.evaluation.workers import (
    SHARD_ATTEMPTS,
    SHARD_EPISODES,
    ShardTask,
    WorkerEnvs,
    WorkerLost,
    WorkerRunner,
    default_n_workers,
    resolve_spec,
)

#: Ray restarts of a dead actor, and Ray's retries of the calls it was running.
ACTOR_RESTARTS = 1
TASK_RETRIES = 1
#: Shards queued per actor while more shards wait than there are actors: the next one
#: waits in the actor while it runs one. Near the end of a request only idle actors take
#: shards, so that none waits behind a busy actor while another is free.
SHARDS_IN_FLIGHT = 2
#: Seconds the actors have to start before the run fails (their CPUs may be taken).
START_TIMEOUT_S = 300.0

_INSTALL_HINT = 'backend="ray" needs Ray: pip install -e ".[ray]"'


def require_ray() -> None:
    """:raises ImportError: Ray is not installed (without importing it)."""
    if importlib.util.find_spec("ray") is None:
        raise ImportError(_INSTALL_HINT)


def _ray() -> Any:
    try:
        import ray
    except ImportError as error:
        raise ImportError(_INSTALL_HINT) from error
    return ray


@dataclass(frozen=True)
class RaySettings:
    """Where and how the Ray backend runs.

    :param address: ``None``: a Ray instance of this machine's cores, started when none
        is running in this process; ``"auto"`` or ``"host:port"``: join that cluster.
    :param actors: actors to start (``None``: one per CPU of the cluster).
    :param shard_episodes: episodes per shard.
    """

    address: str | None = None
    actors: int | None = None
    shard_episodes: int = SHARD_EPISODES


class _Connection:
    """This process's use of Ray: started (or joined) by the first runner that needs it
    when the user has not initialised Ray, shut down when the last of them closes. A Ray
    the user initialised is never shut down."""

    users = 0
    owned = False

    @classmethod
    def acquire(cls, address: str | None) -> Any:
        ray = _ray()
        if not ray.is_initialized():
            if address is None:
                # "local": a private instance even when RAY_ADDRESS or a `ray start` cluster exists.
                ray.init(address="local", num_cpus=default_n_workers(), include_dashboard=False)
            else:
                ray.init(address=address)
            cls.owned = True
        cls.users += 1
        return ray

    @classmethod
    def release(cls) -> None:
        cls.users -= 1
        if cls.users == 0 and cls.owned:
            cls.owned = False
            _ray().shutdown()


def shard_layout(n_episodes: int, shard_episodes: int) -> list[np.ndarray]:
    """The shards of a request of ``n_episodes``: ``ceil(n_episodes / shard_episodes)``
    runs of consecutive episodes, as equal in size as possible."""
    if n_episodes == 0:
        return []
    return np.array_split(np.arange(n_episodes), -(-n_episodes // shard_episodes))


def _network_arrays(network: BatchedNetwork) -> dict[str, Any]:
    """The compiled networks as numpy arrays: actors read them from the object store
    without a copy per call."""
    return {"weights": network.weights.cpu().numpy(),
            "masks": [(a, m.cpu().numpy()) for a, m in network.activation_masks],
            "depth": network.depth, "depths": network.depths, "layout": network.layout}


def _network_rows(arrays: dict[str, Any], rows: np.ndarray) -> BatchedNetwork:
    # Fancy indexing copies: the tensors own writable memory, the object store's stays read-only.
    return BatchedNetwork(torch.from_numpy(arrays["weights"][rows]),
                          [(a, torch.from_numpy(m[rows])) for a, m in arrays["masks"]],
                          arrays["depth"], arrays["layout"], None if arrays["depths"] is None else arrays["depths"][rows])


class _ShardActor(WorkerEnvs):
    """The envs of one Ray actor; runs one shard per call."""

    def ready(self) -> bool:
        return True

    def run_rows(self, network: dict[str, Any], genome_index: np.ndarray, seeds: np.ndarray,
                 scenarios: np.ndarray | None, info_keys: tuple[str, ...], record_transitions: bool) -> tuple[str, Any]:
        """:meth:`WorkerEnvs.run` on the rows of the object store's networks this shard uses."""
        genomes, local = np.unique(genome_index, return_inverse=True)
        return self.run(_network_rows(network, genomes), local, seeds, scenarios, info_keys, record_transitions)


class RayRunner(WorkerRunner):
    """Episodes run by Ray actors (module docstring: shards, determinism, faults).

    :param env: an env id, or an env made by ``gymnasium.make`` (actors make copies).
    :param env_kwargs: keyword arguments for making the env.
    :param io: how observations and actions are mapped.
    :param settings: where Ray runs, how many actors, episodes per shard.
    :raises ValueError: an env the actors cannot make.
    """

    worker_kind = "Ray actor"

    def __init__(self, env: str | gym.Env, env_kwargs: dict[str, Any] | None, io: IOSettings = IOSettings(),
                 settings: RaySettings = RaySettings()) -> None:
        self.settings = settings
        spec, env_kwargs = resolve_spec(env, env_kwargs)
        if spec is None:
            raise ValueError(f'backend="ray" needs an env id or an env made by gymnasium.make, got {env!r} without a spec')
        super().__init__(spec, env_kwargs, io)
        self._actors: list[Any] = []
        self._actor_class: Any = None
        self._connected = False

    @property
    def n_actors(self) -> int:
        """Actors running (0 before the first ``run`` and after ``close``)."""
        return len(self._actors)

    def processes(self, n_tasks: int) -> int:
        return len(self._actors)

    def _new_actor(self) -> Any:
        return self._actor_class.remote(self.spec, self.env_kwargs, self.io, self.native_vector)

    def _start(self) -> Any:
        if self._connected:
            return _ray()
        ray = _Connection.acquire(self.settings.address)
        self._connected = True
        try:
            cpus = int(ray.cluster_resources().get("CPU", 0))
            count = self.settings.actors or max(1, cpus)
            if count > cpus:
                raise ValueError(f"ray_actors must be at most the Ray cluster's {cpus} CPUs (one actor each), "
                                 f"got {count}")
            self._actor_class = ray.remote(num_cpus=1, max_restarts=ACTOR_RESTARTS,
                                           max_task_retries=TASK_RETRIES)(_ShardActor)
            self._actors = [self._new_actor() for _ in range(count)]
            try:
                ray.get([actor.ready.remote() for actor in self._actors], timeout=START_TIMEOUT_S)
            except ray.exceptions.GetTimeoutError as error:
                raise RuntimeError(f"{count} Ray actors did not start within {START_TIMEOUT_S:g} s: are the cluster's "
                                   "CPUs taken by other work?") from error
            except ray.exceptions.RayActorError as error:
                raise RuntimeError(f"a Ray actor could not make the env {self.spec.id!r}: {error}") from error
        except BaseException:
            self.close()
            raise
        return ray

    def shards(self, n_episodes: int) -> list[np.ndarray]:
        return shard_layout(n_episodes, self.settings.shard_episodes)

    def run_shards(self, network: BatchedNetwork, tasks: list[ShardTask], info_keys: tuple[str, ...],
                   record_transitions: bool) -> list[tuple[str, Any]]:
        """Every task's result, in order, on the actors (started on the first call): free
        actors take the next shard; a shard whose actor died goes back to the queue
        (module docstring, Faults).

        :raises ImportError: Ray is not installed.
        """
        ray = self._start()
        arrays = ray.put(_network_arrays(network))
        calls = [(arrays, t.genome_index, t.seeds, t.scenarios, info_keys, record_transitions) for t in tasks]
        queue = deque(range(len(calls)))
        attempts = [0] * len(calls)
        results: list[Any] = [None] * len(calls)
        in_flight: dict[Any, tuple[int, int, Any]] = {}  # call -> (shard, actor slot, actor)
        load = [0] * len(self._actors)
        failed = False
        while queue or in_flight:
            while queue and not failed:
                slot = int(np.argmin(load))
                if load[slot] >= (SHARDS_IN_FLIGHT if len(queue) > len(self._actors) else 1):
                    break
                shard = queue.popleft()
                actor = self._actors[slot]
                in_flight[actor.run_rows.remote(*calls[shard])] = (shard, slot, actor)
                load[slot] += 1
            if not in_flight:
                break
            (call,), _ = ray.wait(list(in_flight), num_returns=1)
            shard, slot, actor = in_flight.pop(call)
            load[slot] -= 1
            try:
                results[shard] = ray.get(call)
            except ray.exceptions.RayActorError as error:
                attempts[shard] += 1
                if attempts[shard] >= SHARD_ATTEMPTS:
                    raise WorkerLost(f"Ray actor {slot}", f"the Ray actors running shard {shard} died "
                                     f"{attempts[shard]} times; last: {error}") from error
                if self._actors[slot] is actor:  # not yet replaced for another of its calls
                    ray.kill(actor)
                    self._actors[slot] = self._new_actor()
                queue.appendleft(shard)
                continue
            # After an env error no new shard is sent; those already sent come back.
            failed = failed or results[shard][0] != "ok"
        if failed:  # the shards never sent report the first env error
            first = next(r for r in results if r is not None and r[0] != "ok")
            return [first if r is None else r for r in results]
        return results

    def close(self) -> None:
        """Stop the actors; shut Ray down when this runner started it and is the last to use it."""
        if self._actors:
            ray = _ray()
            if ray.is_initialized():
                for actor in self._actors:
                    ray.kill(actor)
            self._actors = []
        if self._connected:
            self._connected = False
            _Connection.release()
