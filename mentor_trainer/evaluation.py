"""Run a compiled population on environments: the trainer's hot loop.

One call runs E episodes at once, episode e by network row ``genome_index[e]``, from
``reset(seed=seeds[e])`` (and scenario ``scenarios[e]`` when the env has a scenario
suite). Each env step evaluates the networks of all running episodes in one batched
forward pass; finished episodes are masked, never stepped again.

Two backends, picked by :func:`make_runner`:

* :class:`VectorEnvRunner` -- envs registered with a ``vector_entry_point`` that
  accepts ``autoreset_mode`` (the navigation tasks): built with ``gymnasium.make_vec`` in this process; all E episodes
  are sub-envs of one native batched env in ``AutoresetMode.DISABLED``, which stops
  simulating finished sub-envs.
* :class:`ShardedRunner` -- every other env (LunarLander, Pendulum, ...): W worker
  processes each hold a shard of single envs made from the env's spec and step only
  the episodes still running. Gymnasium's ``AsyncVectorEnv`` would run one process per
  sub-env (hundreds of processes on 2 cores for a generation) and steps finished
  sub-envs too, so it is not used here; ``benchmarks/throughput.py`` measures both.
  The episodes are split in two groups that alternate, so while the workers step one
  group the main process computes the other group's actions: the workers never wait
  for the network.

Both produce identical results for the same requests: every episode is seeded, and
nothing depends on which process or group ran it.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.network import BatchedNetwork
from mentor_trainer.spaces import ActionAdapter, ObservationAdapter

#: ``on_transition(episodes, observations, actions, next_observations)``: called after
#: every step with the episodes that stepped and their raw (env-space) arrays.
TransitionHook = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]


@dataclass
class EpisodeResults:
    """Outcome of E episodes, aligned with the requests.

    :param returns: sum of rewards per episode.
    :param lengths: env steps per episode.
    :param info: for each requested key, the value in the episode's final ``info``
        (NaN where the env did not report it).
    """

    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def total_steps(self) -> int:
        return int(self.lengths.sum())


class _EpisodeBook:
    """Returns, lengths and final infos of running episodes (shared by both backends)."""

    def __init__(self, n_episodes: int, info_keys: Sequence[str]) -> None:
        self.returns = np.zeros(n_episodes, dtype=np.float64)
        self.lengths = np.zeros(n_episodes, dtype=np.int64)
        self.active = np.ones(n_episodes, dtype=bool)
        self.info = {k: np.full(n_episodes, np.nan) for k in info_keys}

    def record(self, episodes: np.ndarray, rewards: np.ndarray, done: np.ndarray) -> None:
        self.returns[episodes] += rewards
        self.lengths[episodes] += 1
        self.active[episodes[done]] = False

    def results(self) -> EpisodeResults:
        return EpisodeResults(self.returns, self.lengths, self.info)


class VectorEnvRunner:
    """Episodes as sub-envs of native vector envs built by ``gymnasium.make_vec``.

    One vector env is kept per batch size asked for (a generation asks for two: all
    genomes, then the top genomes' extra episodes).
    """

    def __init__(self, env_id: str | gym.envs.registration.EnvSpec, env_kwargs: dict[str, Any] | None = None) -> None:
        self.env_id = env_id
        self.env_kwargs = dict(env_kwargs or {})
        self._envs: dict[int, gym.vector.VectorEnv] = {}
        probe = self._env(1)
        self.observation_adapter = ObservationAdapter(probe.single_observation_space)
        self.action_adapter = ActionAdapter(probe.single_action_space)

    def _env(self, num_envs: int) -> gym.vector.VectorEnv:
        env = self._envs.get(num_envs)
        if env is None:
            if len(self._envs) >= 4:
                self._envs.pop(next(iter(self._envs))).close()
            env = gym.make_vec(
                self.env_id,
                num_envs=num_envs,
                vectorization_mode="vector_entry_point",
                autoreset_mode=gym.vector.AutoresetMode.DISABLED,
                **self.env_kwargs,
            )
            self._envs[num_envs] = env
        return env

    def run(
        self,
        network: BatchedNetwork,
        genome_index: np.ndarray,
        seeds: np.ndarray,
        scenarios: np.ndarray | None = None,
        *,
        info_keys: Sequence[str] = (),
        on_transition: TransitionHook | None = None,
    ) -> EpisodeResults:
        n = len(seeds)
        env = self._env(n)
        nets = network.select(genome_index)
        book = _EpisodeBook(n, info_keys)
        options = None if scenarios is None else {"scenario": np.asarray(scenarios, dtype=np.int64)}
        obs, _ = env.reset(seed=[int(s) for s in seeds], options=options)
        episodes = np.arange(n)
        while book.active.any():
            running = book.active.copy()
            actions = self.action_adapter(nets.forward(self.observation_adapter(obs)))
            next_obs, rewards, terminated, truncated, info = env.step(actions)
            done = (terminated | truncated)[running]
            stepped = episodes[running]
            book.record(stepped, np.asarray(rewards, dtype=np.float64)[running], done)
            if on_transition is not None:
                on_transition(stepped, obs[running], actions[running], next_obs[running])
            finished = stepped[done]
            for key in info_keys:
                if key in info:
                    mask = info.get(f"_{key}", np.ones(n, dtype=bool))
                    has = finished[np.asarray(mask)[finished]]
                    book.info[key][has] = np.asarray(info[key], dtype=np.float64)[has]
            obs = next_obs
        return book.results()

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()


class _EnvShard:
    """Single envs, made on demand from a spec, stepped by slot (runs in a worker)."""

    def __init__(self, make_env: Callable[[], gym.Env]) -> None:
        self.make_env = make_env
        self.envs: list[gym.Env] = []

    def reset(self, slots: np.ndarray, seeds: np.ndarray, scenarios: np.ndarray | None) -> np.ndarray:
        while len(self.envs) <= int(slots.max(initial=-1)):
            self.envs.append(self.make_env())
        observations = []
        for k, slot in enumerate(slots):
            options = None if scenarios is None else {"scenario": int(scenarios[k])}
            obs, _ = self.envs[slot].reset(seed=int(seeds[k]), options=options)
            observations.append(obs)
        return np.stack(observations)

    def step(self, slots: np.ndarray, actions: np.ndarray, info_keys: Sequence[str]) -> tuple:
        observations, rewards, dones = [], np.empty(len(slots)), np.empty(len(slots), dtype=bool)
        final_info: dict[int, dict[str, float]] = {}
        for k, slot in enumerate(slots):
            obs, reward, terminated, truncated, info = self.envs[slot].step(actions[k])
            observations.append(obs)
            rewards[k] = reward
            dones[k] = terminated or truncated
            if dones[k] and info_keys:
                final_info[k] = {key: float(info[key]) for key in info_keys if key in info}
        return np.stack(observations), rewards, dones, final_info

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.envs.clear()


def _make_from_spec(spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any]) -> Callable[[], gym.Env]:
    def make() -> gym.Env:
        return gym.make(spec, disable_env_checker=True, **kwargs)

    return make


def _worker_main(conn: Any, spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any]) -> None:
    # Each worker steps envs on one core; torch is never used here.
    shard = _EnvShard(_make_from_spec(spec, kwargs))
    try:
        while True:
            command, payload = conn.recv()
            if command == "reset":
                conn.send(shard.reset(*payload))
            elif command == "step":
                conn.send(shard.step(*payload))
            elif command == "close":
                break
    except (EOFError, KeyboardInterrupt):
        pass
    finally:
        shard.close()
        conn.close()


class _InlineWorker:
    """A shard in this process with the pipe protocol of a worker (``n_workers=0``)."""

    def __init__(self, make_env: Callable[[], gym.Env]) -> None:
        self.shard = _EnvShard(make_env)
        self._replies: list[Any] = []

    def send(self, message: tuple[str, tuple]) -> None:
        command, payload = message
        if command == "reset":
            self._replies.append(self.shard.reset(*payload))
        elif command == "step":
            self._replies.append(self.shard.step(*payload))

    def recv(self) -> Any:
        return self._replies.pop(0)

    def close(self) -> None:
        self.shard.close()


class ShardedRunner:
    """Episodes of single envs spread over ``n_workers`` processes (0: this process).

    :param make_env: used in this process when ``n_workers == 0`` (and to read the spaces).
    :param spec: the env's spec; workers make their envs from it (so it needs an
        importable entry point). Required when ``n_workers > 0``.
    :param groups: episodes are split in this many alternating groups (2 overlaps the
        network forward of one group with the env steps of the other).
    """

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        *,
        spec: gym.envs.registration.EnvSpec | None = None,
        env_kwargs: dict[str, Any] | None = None,
        n_workers: int = 0,
        groups: int = 2,
    ) -> None:
        probe = make_env()
        self.observation_adapter = ObservationAdapter(probe.observation_space)
        self.action_adapter = ActionAdapter(probe.action_space)
        probe.close()
        self.groups = max(1, int(groups))
        self._processes: list[mp.Process] = []
        if n_workers == 0:
            self._workers: list[Any] = [_InlineWorker(make_env)]
        else:
            if spec is None:
                raise ValueError("n_workers > 0 needs an env with a spec (made by gymnasium.make or an id)")
            # "fork" (Linux's default, as in Gymnasium's AsyncVectorEnv) starts workers in
            # milliseconds and needs no ``if __name__ == "__main__"`` guard in user scripts;
            # the workers never touch torch, so its threads are no hazard to them.
            methods = mp.get_all_start_methods()
            context = mp.get_context("fork" if "fork" in methods else "spawn")
            self._workers = []
            for _ in range(n_workers):
                parent, child = context.Pipe()
                process = context.Process(target=_worker_main, args=(child, spec, dict(env_kwargs or {})), daemon=True)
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
        on_transition: TransitionHook | None = None,
    ) -> EpisodeResults:
        n = len(seeds)
        n_workers = len(self._workers)
        book = _EpisodeBook(n, info_keys)
        episode_ids = np.arange(n)
        worker_of = episode_ids % n_workers
        slot_of = episode_ids // n_workers
        group_of = slot_of % self.groups
        info_keys = tuple(info_keys)
        observation_shape = self.observation_adapter.raw_shape
        observations = np.zeros((n, *observation_shape), dtype=np.float64)

        groups = []
        for g in range(self.groups):
            members = episode_ids[group_of == g]
            if len(members):
                groups.append((members, network.select(genome_index[members])))
        # pending[g][w]: the episodes whose reply from worker w for group g is awaited.
        pending: list[dict[int, np.ndarray]] = []
        for members, _ in groups:
            expected = {}
            for w in range(n_workers):
                mine = members[worker_of[members] == w]
                if len(mine):
                    sc = None if scenarios is None else np.asarray(scenarios)[mine]
                    self._workers[w].send(("reset", (slot_of[mine], np.asarray(seeds)[mine], sc)))
                    expected[w] = mine
            pending.append(expected)
        first_reply = [True] * len(groups)
        last_actions: list[np.ndarray | None] = [None] * len(groups)
        while any(pending):
            for g, (members, nets) in enumerate(groups):
                if not pending[g]:
                    continue
                previous = observations[members].copy() if on_transition is not None else None
                for w, episodes in pending[g].items():
                    reply = self._workers[w].recv()
                    if first_reply[g]:
                        observations[episodes] = reply
                        continue
                    obs, rewards, dones, final_info = reply
                    observations[episodes] = obs
                    book.record(episodes, rewards, dones)
                    for k, values in final_info.items():
                        for key, value in values.items():
                            book.info[key][episodes[k]] = value
                if on_transition is not None and not first_reply[g]:
                    stepped = np.concatenate(list(pending[g].values()))
                    position = np.searchsorted(members, stepped)
                    on_transition(stepped, previous[position], last_actions[g][position], observations[stepped])
                first_reply[g] = False
                running = book.active[members]
                pending[g] = {}
                if not running.any():
                    continue
                actions = self.action_adapter(nets.forward(self.observation_adapter(observations[members])))
                last_actions[g] = actions
                for w in range(n_workers):
                    mask = running & (worker_of[members] == w)
                    if mask.any():
                        episodes = members[mask]
                        self._workers[w].send(("step", (slot_of[episodes], actions[mask], info_keys)))
                        pending[g][w] = episodes
        return book.results()

    def close(self) -> None:
        for worker in self._workers:
            try:
                worker.send(("close", ()))
            except (BrokenPipeError, OSError):
                pass
            if hasattr(worker, "close"):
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


Runner = VectorEnvRunner | ShardedRunner


def make_runner(env: str | gym.Env | gym.vector.VectorEnv, env_kwargs: dict[str, Any] | None, n_workers: int | None) -> Runner:
    """The fastest backend for ``env`` (an id, an Env or a VectorEnv's spec).

    :raises ValueError: for an unknown env id or an env this trainer cannot run.
    """
    env_kwargs = dict(env_kwargs or {})
    if isinstance(env, str):
        try:
            spec = gym.spec(env)
        except gym.error.Error as error:
            raise ValueError(f"env: unknown Gymnasium env id {env!r} ({error})") from error
    else:
        spec = getattr(env, "spec", None)
        if spec is not None and not env_kwargs:
            # An instance made by gymnasium.make: rebuild copies from its spec, with its kwargs.
            env_kwargs = dict(spec.kwargs)
            spec = _spec_without_kwargs(spec)
    if spec is not None and spec.vector_entry_point is not None:
        try:
            return VectorEnvRunner(spec.id, env_kwargs)
        except TypeError:
            # A native vector env without AutoresetMode.DISABLED (e.g. Gymnasium's
            # CartPoleVectorEnv) cannot seed sub-envs one by one or leave finished ones
            # unstepped: run its single envs instead.
            pass
    workers = default_n_workers() if n_workers is None else n_workers
    if spec is not None:
        return ShardedRunner(_make_from_spec(spec, env_kwargs), spec=spec, env_kwargs=env_kwargs, n_workers=workers)
    if isinstance(env, gym.Env):
        # No spec: the only way to get more copies is to copy this instance (in process).
        import copy

        template = copy.deepcopy(env)
        return ShardedRunner(lambda: copy.deepcopy(template), n_workers=0)
    raise ValueError(f"env must be a Gymnasium env id or a gymnasium.Env, got {type(env).__name__}")


def _spec_without_kwargs(spec: gym.envs.registration.EnvSpec) -> gym.envs.registration.EnvSpec:
    import dataclasses

    return dataclasses.replace(spec, kwargs={})

