"""Run a compiled population on environments: the trainer's hot loop.

One call runs E episodes at once, episode e by network row ``genome_index[e]``, from
``reset(seed=seeds[e])`` (and scenario ``scenarios[e]`` when the env has a scenario
suite). Each env step evaluates the networks of all running episodes in one batched
forward pass; finished episodes are masked, never stepped again.

Two loops, in this process or inside each worker of
:class:`~mentor_trainer.evaluation.process_pool.ShardedRunner` (:func:`mentor_trainer.evaluation.runners.make_runner`
picks the backend):

* :class:`VectorEnvRunner` -- envs registered with a ``vector_entry_point`` that runs
  with autoreset disabled (:func:`mentor_envs.catalog.has_native_vector_env`: the
  navigation and energy tasks): built with
  ``gymnasium.make_vec``; all E episodes are sub-envs of one native batched env in
  ``AutoresetMode.DISABLED``, which stops simulating finished sub-envs. With more than
  one worker the episodes are dealt round-robin to W processes, each running its share
  as one native batched env: the array simulator runs on one core per process, so W
  processes step up to W times as many robots per second (less in practice: each
  process waits for its longest episode; docs/architecture.md).
* :class:`EnvShard` -- every other env (LunarLander, Pendulum, ...): single envs, one
  per running episode, with one batched forward pass over the running episodes per env
  step. Gymnasium's ``AsyncVectorEnv`` is not used: it runs one process per sub-env
  (hundreds for a generation) and steps finished sub-envs too;
  ``benchmarks/throughput.py`` compares it.

Every result carries an :class:`EvaluationTiming`: the seconds inside the env, in the
forward pass and in the loop's own bookkeeping.

Both produce identical results for the same requests: every episode is seeded, and
nothing depends on which process ran it. One exception: a native vector env takes one
seed per batch (Gymnasium's convention), so where its episodes draw random numbers (the
navigation envs' ``sensor_noise``) the draws depend on how the episodes were split
between processes: the same seed and the same ``n_workers`` give the same run.
Noise-free navigation episodes are deterministic given their scenario and do not depend
on the split at all.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.spaces import IOSettings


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
    timing: EvaluationTiming = field(default_factory=lambda: EvaluationTiming())


@dataclass
class EvaluationTiming:
    """Where an evaluation's seconds went, summed over the processes that ran episodes.

    :param env: inside the env's ``reset`` and ``step`` (a vector env's whole step).
    :param forward: the batched forward pass with the observation and action adapters.
    :param busy: the processes' whole share of the work: ``env + forward`` plus the
        bookkeeping (episode books, batch compaction, moving results).
    :param wall: wall-clock seconds of the evaluation, seen by the caller.
    :param processes: how many processes ran episodes (in parallel).
    """

    env: float = 0.0
    forward: float = 0.0
    busy: float = 0.0
    wall: float = 0.0
    processes: int = 1

    def __add__(self, other: EvaluationTiming) -> EvaluationTiming:
        """Two evaluations run one after the other."""
        return EvaluationTiming(self.env + other.env, self.forward + other.forward, self.busy + other.busy,
                                self.wall + other.wall, max(self.processes, other.processes))

    def gather(self, share: EvaluationTiming) -> None:
        """Add one process's share of this (parallel) evaluation: its env, forward and busy
        seconds; the wall clock and the process count stay this evaluation's."""
        self.env += share.env
        self.forward += share.forward
        self.busy += share.busy

    @property
    def env_share(self) -> float:
        """The share of the processes' time (``processes x wall``) spent inside the env:
        1 would be an evaluation that costs no more than stepping the envs."""
        return self.env / max(self.processes * self.wall, 1e-12)

    def split(self) -> dict[str, float]:
        """Process-seconds by part: ``env``, ``forward``, ``bookkeeping`` and ``idle``
        (processes waiting for the slowest one, and the caller's own share)."""
        return {"env": self.env, "forward": self.forward, "bookkeeping": max(self.busy - self.env - self.forward, 0.0),
                "idle": max(self.processes * self.wall - self.busy, 0.0)}


class EpisodeBook:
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

    def results(self, timing: EvaluationTiming) -> EpisodeResults:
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
        return EpisodeResults(self.returns, self.lengths, self.info, transitions, timing)


def make_native_vector_env(env_id: str | gym.envs.registration.EnvSpec, num_envs: int,
                           env_kwargs: dict[str, Any] | None = None) -> gym.vector.VectorEnv:
    """The env's own vector env (its ``vector_entry_point``) with
    ``AutoresetMode.DISABLED``: finished sub-envs are left unstepped until reset.

    Ask :func:`mentor_envs.catalog.has_native_vector_env` first: a vector env that does
    not run with autoreset disabled refuses ``autoreset_mode`` (``TypeError`` from
    Gymnasium's CartPole vector env, for one).

    :raises TypeError: (or the env's own error) for an env keyword the vector env does not take.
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
        clock = time.monotonic  # not perf_counter: time budgets read that one, and a test may drive it
        started = clock()
        env_seconds = forward_seconds = 0.0
        n = len(seeds)
        env = self._env(n)
        nets = network.select(genome_index)
        book = EpisodeBook(n, info_keys, record_transitions)
        options = None if scenarios is None else {"scenario": np.asarray(scenarios, dtype=np.int64)}
        # Native vector envs take one seed for the batch (Gymnasium's convention for
        # vector_entry_point envs); the scenario of every sub-env is set explicitly.
        t0 = clock()
        obs, _ = env.reset(seed=int(seeds[0]), options=options)
        env_seconds += clock() - t0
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
            t0 = clock()
            actions[rows] = self.action_adapter(nets.forward(self.observation_adapter(obs[rows])))
            t1 = clock()
            next_obs, rewards, terminated, truncated, info = env.step(actions)
            t2 = clock()
            forward_seconds += t1 - t0
            env_seconds += t2 - t1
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
        elapsed = clock() - started
        return book.results(EvaluationTiming(env_seconds, forward_seconds, elapsed, elapsed))

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()


class EnvShard:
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
        clock = time.monotonic  # not perf_counter: time budgets read that one, and a test may drive it
        started = clock()
        env_seconds = forward_seconds = 0.0
        n = len(seeds)
        while len(self.envs) < n:
            self.envs.append(self.make_env())
        book = EpisodeBook(n, info_keys, record_transitions)
        observations = []
        t0 = clock()
        for k in range(n):
            options = None if scenarios is None else {"scenario": int(scenarios[k])}
            obs, _ = self.envs[k].reset(seed=int(seeds[k]), options=options)
            observations.append(obs)
        env_seconds += clock() - t0
        obs_all = np.stack(observations)
        running = np.arange(n)  # episodes still running, in the row order of `nets`
        nets = network.select(genome_index)
        discrete = self.action_adapter.discrete
        while len(running):
            t0 = clock()
            actions = self.action_adapter(nets.forward(self.observation_adapter(obs_all[running])))
            forward_seconds += clock() - t0
            # Discrete actions as Python ints: a Discrete space checks an int in a fraction
            # of the time it takes for a numpy integer, and the env does the same with both.
            step_actions = actions.tolist() if discrete else actions
            rewards = np.empty(len(running))
            done = np.zeros(len(running), dtype=bool)
            previous = obs_all[running].copy() if record_transitions else None
            for j, k in enumerate(running.tolist()):
                t0 = clock()
                obs, reward, terminated, truncated, info = self.envs[k].step(step_actions[j])
                env_seconds += clock() - t0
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
        elapsed = clock() - started
        return book.results(EvaluationTiming(env_seconds, forward_seconds, elapsed, elapsed))

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.envs.clear()
