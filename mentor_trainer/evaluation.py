"""Run a compiled population on environments: the trainer's hot loop.

One call runs E episodes at once, episode e by network row ``genome_index[e]``, from
``reset(seed=seeds[e])`` (and scenario ``scenarios[e]`` when the env has a scenario
suite). Each env step evaluates the networks of all running episodes in one batched
forward pass; finished episodes are masked, never stepped again.

Two backends, picked by :func:`make_runner`:

* :class:`VectorEnvRunner` -- envs registered with a ``vector_entry_point`` that
  accepts ``autoreset_mode`` (the navigation tasks): built with ``gymnasium.make_vec``;
  all E episodes are sub-envs of one native batched env in ``AutoresetMode.DISABLED``,
  which stops simulating finished sub-envs. With more than one worker the episodes are
  dealt round-robin to W processes, each running its share as one native batched env
  (:class:`ShardedRunner` with ``native_vector=True``): the array simulator runs on one
  core per process, so W processes step up to W times as many robots per second (less in
  practice: each process waits for its longest episode; docs/architecture.md).
* :class:`ShardedRunner` -- every other env (LunarLander, Pendulum, ...): the episodes
  are dealt round-robin to W worker processes; each worker receives the compiled
  weights of its genomes once per call and runs its episodes to the end, with one
  batched forward pass over its running episodes per env step. Nothing crosses a
  process boundary per step: exchanging observations every step would cost more than
  the steps themselves once only a few long episodes are left. Gymnasium's
  ``AsyncVectorEnv`` is not used: it runs one process per sub-env (hundreds for a
  generation) and steps finished sub-envs too; ``benchmarks/throughput.py`` compares it.

Both produce identical results for the same requests: every episode is seeded, and
nothing depends on which process ran it. One exception: a native vector env takes one
seed per batch (Gymnasium's convention), so where its episodes draw random numbers (the
navigation envs' ``sensor_noise``) the draws depend on how the episodes were split
between processes: the same seed and the same ``n_workers`` give the same run.
Noise-free navigation episodes are deterministic given their scenario and do not depend
on the split at all.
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
from mentor_trainer.spaces import IOSettings


@dataclass
class EpisodeResults:
    """Outcome of E episodes, aligned with the requests.

    :param returns: sum of rewards per episode.
    :param lengths: env steps per episode.
    :param info: for each requested key, the value in the episode's final ``info``
        (NaN where the env did not report it).
    :param transitions: with ``record_transitions=True``, per episode an array
        ``[T, 2 * obs_dim + act_dim]`` of ``(observation, action, next observation)``
        rows in the env's own units (flattened).
    """

    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)
    transitions: list[np.ndarray] | None = None

    @property
    def total_steps(self) -> int:
        return int(self.lengths.sum())


class _EpisodeBook:
    """Returns, lengths, final infos and transitions of running episodes."""

    def __init__(self, n_episodes: int, info_keys: Sequence[str], record_transitions: bool) -> None:
        self.returns = np.zeros(n_episodes, dtype=np.float64)
        self.lengths = np.zeros(n_episodes, dtype=np.int64)
        self.active = np.ones(n_episodes, dtype=bool)
        self.info = {k: np.full(n_episodes, np.nan) for k in info_keys}
        self._record = record_transitions
        self._rows: list[np.ndarray] = []
        self._owners: list[np.ndarray] = []

    def record(self, episodes: np.ndarray, rewards: np.ndarray, done: np.ndarray) -> None:
        self.returns[episodes] += rewards
        self.lengths[episodes] += 1
        self.active[episodes[done]] = False

    def record_transitions(self, episodes: np.ndarray, obs: np.ndarray, actions: np.ndarray, next_obs: np.ndarray) -> None:
        if self._record:
            n = len(episodes)
            self._rows.append(
                np.concatenate([obs.reshape(n, -1), actions.reshape(n, -1), next_obs.reshape(n, -1)], axis=1)
            )
            self._owners.append(episodes)

    def results(self) -> EpisodeResults:
        transitions = None
        if self._record:
            n = len(self.returns)
            if self._rows:
                rows, owners = np.concatenate(self._rows), np.concatenate(self._owners)
                order = np.argsort(owners, kind="stable")  # keeps time order within an episode
                bounds = np.cumsum(np.bincount(owners, minlength=n))[:-1]
                transitions = np.split(rows[order], bounds)
            else:
                transitions = [np.zeros((0, 0)) for _ in range(n)]
        return EpisodeResults(self.returns, self.lengths, self.info, transitions)


def make_native_vector_env(env_id: str, num_envs: int, env_kwargs: dict[str, Any] | None = None) -> gym.vector.VectorEnv:
    """The env's own vector env (its ``vector_entry_point``) with
    ``AutoresetMode.DISABLED``: finished sub-envs are left unstepped until reset.

    :raises TypeError: when the vector env does not take ``autoreset_mode`` (Gymnasium's
        CartPole vector env, for one).
    """
    return gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=gym.vector.AutoresetMode.DISABLED,
        **(env_kwargs or {}),
    )


class VectorEnvRunner:
    """Episodes as sub-envs of native vector envs built by ``gymnasium.make_vec``.

    One vector env is kept per batch size asked for (a generation asks for two: all
    genomes, then the top genomes' extra episodes).
    """

    def __init__(self, env_id: str | gym.envs.registration.EnvSpec, env_kwargs: dict[str, Any] | None = None,
                 io: IOSettings = IOSettings()) -> None:
        self.env_id = env_id
        self.env_kwargs = dict(env_kwargs or {})
        self._envs: dict[int, gym.vector.VectorEnv] = {}
        probe = self._env(1)
        self.observation_adapter, self.action_adapter = io.adapters(probe.single_observation_space,
                                                                    probe.single_action_space)

    def _env(self, num_envs: int) -> gym.vector.VectorEnv:
        env = self._envs.get(num_envs)
        if env is None:
            if len(self._envs) >= 4:
                self._envs.pop(next(iter(self._envs))).close()
            env = make_native_vector_env(self.env_id, num_envs, self.env_kwargs)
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
        record_transitions: bool = False,
    ) -> EpisodeResults:
        n = len(seeds)
        env = self._env(n)
        nets = network.select(genome_index)
        book = _EpisodeBook(n, info_keys, record_transitions)
        options = None if scenarios is None else {"scenario": np.asarray(scenarios, dtype=np.int64)}
        # Native vector envs take one seed for the batch (Gymnasium's convention for
        # vector_entry_point envs); the scenario of every sub-env is set explicitly.
        obs, _ = env.reset(seed=int(seeds[0]), options=options)
        episodes = np.arange(n)
        rows = episodes  # the episodes whose networks `nets` holds, in row order
        actions = np.zeros((n, *self.action_adapter.space.shape), dtype=self.action_adapter.space.dtype)
        while book.active.any():
            running = book.active.copy()
            if running.sum() * 2 < len(rows):
                # Drop finished episodes' networks once they are half of the batch: the
                # gather costs about one forward pass, so compacting less often would
                # waste forwards and compacting every step would waste gathers.
                keep = running[rows]
                nets, rows = nets.select(np.flatnonzero(keep)), rows[keep]
            # Finished sub-envs ignore their actions (AutoresetMode.DISABLED).
            actions[rows] = self.action_adapter(nets.forward(self.observation_adapter(obs[rows])))
            next_obs, rewards, terminated, truncated, info = env.step(actions)
            done = (terminated | truncated)[running]
            stepped = episodes[running]
            book.record(stepped, np.asarray(rewards, dtype=np.float64)[running], done)
            book.record_transitions(stepped, obs[running], actions[running], next_obs[running])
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
    """Single envs made on demand, each running one episode at a time (in a worker)."""

    def __init__(self, make_env: Callable[[], gym.Env], io: IOSettings = IOSettings()) -> None:
        self.make_env = make_env
        self.envs: list[gym.Env] = []
        probe = make_env()
        self.observation_adapter, self.action_adapter = io.adapters(probe.observation_space, probe.action_space)
        self.envs.append(probe)

    def run(
        self,
        network: BatchedNetwork,
        genome_index: np.ndarray,
        seeds: np.ndarray,
        scenarios: np.ndarray | None,
        info_keys: Sequence[str],
        record_transitions: bool,
    ) -> EpisodeResults:
        """Run episode k with ``network`` row ``genome_index[k]`` until all have ended."""
        n = len(seeds)
        while len(self.envs) < n:
            self.envs.append(self.make_env())
        book = _EpisodeBook(n, info_keys, record_transitions)
        observations = []
        for k in range(n):
            options = None if scenarios is None else {"scenario": int(scenarios[k])}
            obs, _ = self.envs[k].reset(seed=int(seeds[k]), options=options)
            observations.append(obs)
        obs_all = np.stack(observations)
        running = np.arange(n)  # episodes still running, in the row order of `nets`
        nets = network.select(genome_index)
        while len(running):
            actions = self.action_adapter(nets.forward(self.observation_adapter(obs_all[running])))
            rewards = np.empty(len(running))
            done = np.zeros(len(running), dtype=bool)
            previous = obs_all[running].copy() if record_transitions else None
            for j, k in enumerate(running):
                obs, reward, terminated, truncated, info = self.envs[k].step(actions[j])
                obs_all[k] = obs
                rewards[j] = reward
                if terminated or truncated:
                    done[j] = True
                    for key in info_keys:
                        if key in info:
                            book.info[key][k] = float(info[key])
            book.record(running, rewards, done)
            if previous is not None:
                book.record_transitions(running, previous, actions, obs_all[running])
            if done.any():
                keep = ~done
                running = running[keep]
                # Drop finished rows so the forward pass only covers running episodes.
                nets = nets.select(np.flatnonzero(keep))
        return book.results()

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.envs.clear()


def _make_from_spec(spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any]) -> Callable[[], gym.Env]:
    def make() -> gym.Env:
        return gym.make(spec, disable_env_checker=True, **kwargs)

    return make


def _worker_main(conn: Any, spec: gym.envs.registration.EnvSpec, kwargs: dict[str, Any],
                 io: IOSettings, native_vector: bool = False) -> None:
    # One core per worker: torch's own thread pool would only fight the other workers.
    torch.set_num_threads(1)
    shard: _EnvShard | VectorEnvRunner
    # The spec itself, not its id: make_vec imports the entry point's module, so a worker
    # started by "spawn" finds the mentor/ envs without importing mentor_envs first.
    shard = VectorEnvRunner(spec, kwargs, io) if native_vector else _EnvShard(_make_from_spec(spec, kwargs), io)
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
        self._inline = _EnvShard(make_env, io) if n_workers == 0 else None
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
        book = _EpisodeBook(n, info_keys, False)
        transitions: list[np.ndarray] | None = [np.zeros((0, 0))] * n if record_transitions else None
        errors = []
        for worker, episodes in busy:
            status, part = worker.recv()
            if status != "ok":
                errors.append(part)
                continue
            book.returns[episodes] = part.returns
            book.lengths[episodes] = part.lengths
            for key in info_keys:
                book.info[key][episodes] = part.info[key]
            if transitions is not None:
                for k, episode in enumerate(episodes):
                    transitions[episode] = part.transitions[k]
        if errors:
            raise RuntimeError(f"an env raised in a worker process: {errors[0]}")
        results = book.results()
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


Runner = VectorEnvRunner | ShardedRunner


def make_runner(env: str | gym.Env | gym.vector.VectorEnv, env_kwargs: dict[str, Any] | None, n_workers: int | None,
                io: IOSettings = IOSettings()) -> Runner:
    """The fastest backend for ``env`` (an id, an Env or a VectorEnv's spec).

    Every backend and worker builds its observation and action adapters from ``io``.

    :raises ValueError: for an unknown env id or an env this trainer cannot run.
    """
    env_kwargs = dict(env_kwargs or {})
    if isinstance(env, str):
        if env.startswith("mentor/"):
            # The project's own envs register on import: a saved navigation model loads in a
            # script that never imported mentor_envs.
            import mentor_envs  # noqa: F401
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
    workers = default_n_workers() if n_workers is None else n_workers
    if spec is not None and spec.vector_entry_point is not None:
        try:
            runner = VectorEnvRunner(spec.id, env_kwargs, io)  # also the probe: does it take autoreset_mode?
        except TypeError:
            # A native vector env without AutoresetMode.DISABLED (e.g. Gymnasium's
            # CartPoleVectorEnv) cannot seed sub-envs one by one or leave finished ones
            # unstepped: run its single envs instead.
            pass
        else:
            if workers <= 1:
                return runner
            runner.close()
            return ShardedRunner(_make_from_spec(spec, env_kwargs), spec=spec, env_kwargs=env_kwargs, n_workers=workers,
                                 io=io, native_vector=True)
    if spec is not None:
        return ShardedRunner(_make_from_spec(spec, env_kwargs), spec=spec, env_kwargs=env_kwargs, n_workers=workers,
                             io=io)
    if isinstance(env, gym.Env):
        # No spec: the only way to get more copies is to copy this instance (in process).
        import copy

        template = copy.deepcopy(env)
        return ShardedRunner(lambda: copy.deepcopy(template), n_workers=0, io=io)
    raise ValueError(f"env must be a Gymnasium env id or a gymnasium.Env, got {type(env).__name__}")


def _spec_without_kwargs(spec: gym.envs.registration.EnvSpec) -> gym.envs.registration.EnvSpec:
    import dataclasses

    return dataclasses.replace(spec, kwargs={})

