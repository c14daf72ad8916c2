"""Env steps per second of MENTOR's evaluation vs raw stepping and neat-python.

Measured in one run on the same machine, with the same number of processes W:

1. raw, random actions: W processes each stepping the env with random actions in a
   tight loop (the simulator's limit for W processes): ``gymnasium.make(env)`` one
   episode after another, or, for an env with a native vector env (the navigation and
   energy tasks), that vector env with as many sub-envs as a MENTOR worker runs at once
   (with Gymnasium's default autoreset: a sub-env's reset step, which ignores its action
   and simulates nothing, is not counted as an env step);
2. raw, the policies' actions: the same, replaying the actions of the trained
   population's episodes (recorded once, after the generations below) from the same
   seeds, so that the envs do exactly the work MENTOR's episodes make them do (a lander
   that hovers or lands costs more per step than one that tumbles at random);
3. gymnasium AsyncVectorEnv with W sub-envs (one process each) and random actions
   (single envs only);
4. MENTOR: its evaluation of a population (P genomes x episodes, the top genomes' extra
   episodes included) with W worker processes, in env steps over the evaluation's wall
   time, summed over the generations after the first;
5. neat-python ``ParallelEvaluator(W)`` evaluating a population of the same size, one
   episode per genome, one generation at a time.

Then the account of MENTOR's evaluation: its W x wall process-seconds cut into parts that
add up to it. ``env at raw speed`` is the generations' env steps at the replay's speed,
so its share is MENTOR's ratio to the replay; the others are what the ratio loses:

* ``env beyond raw``: the env's own seconds inside the loop over the replay's;
* ``forward``: the batched forward pass with the observation and action adapters;
* ``loop bookkeeping``: the rest of the workers' loop (episode books, batch compaction);
* ``waiting and transfer``: workers waiting for the slowest one, and the requests and
  results crossing the pipes;
* ``trainer``: the trainer's own part of the evaluation (compiling the population,
  planning the episodes, choosing the top genomes, merging the results).

    python benchmarks/throughput.py --env LunarLander-v3 --workers 2 --population 150
    python benchmarks/throughput.py --env mentor/UGVNavigation-v0 --preset tuned --skip-neat
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np


def vector_step(env: gym.vector.VectorEnv, ended: np.ndarray) -> tuple[int, np.ndarray]:
    """One step of random actions on a vector env in Gymnasium's default autoreset mode:
    how many sub-envs really stepped, and which episodes ended on it. ``ended`` is what the
    previous call returned (all ``False`` after a reset): those sub-envs only reset on this
    step, ignoring their actions, so they are not counted as env steps."""
    _, _, terminated, truncated, _ = env.step(env.action_space.sample())
    return env.num_envs - int(ended.sum()), np.asarray(terminated) | np.asarray(truncated)


def _raw_worker(env_id: str, env_kwargs: dict[str, Any], num_envs: int | None, seconds: float, seed: int,
                queue: mp.Queue) -> None:
    if num_envs is None:
        env = gym.make(env_id, **env_kwargs)
        env.action_space.seed(seed)
        env.reset(seed=seed)
        steps, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            for _ in range(200):
                _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                steps += 1
                if terminated or truncated:
                    env.reset()
    else:
        env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **env_kwargs)
        env.action_space.seed(seed)
        env.reset(seed=seed)
        steps, start = 0, time.perf_counter()
        ended = np.zeros(num_envs, dtype=bool)
        while time.perf_counter() - start < seconds:
            stepped, ended = vector_step(env, ended)
            steps += stepped
    queue.put((steps, time.perf_counter() - start))
    env.close()


def _in_processes(target, args_per_worker: list[tuple]) -> list:
    """What each of the processes running ``target(*args, queue)`` put on the queue, in
    the order they finished."""
    context = mp.get_context("fork")
    queue = context.Queue()
    processes = [context.Process(target=target, args=(*args, queue)) for args in args_per_worker]
    for p in processes:
        p.start()
    results = [queue.get() for _ in processes]
    for p in processes:
        p.join()
    return results


def raw_rate(env_id: str, workers: int, seconds: float, num_envs: int | None = None,
             env_kwargs: dict[str, Any] | None = None) -> float:
    """Steps per second of W processes stepping with random actions (single envs, or
    native vector envs of ``num_envs`` sub-envs each)."""
    results = _in_processes(_raw_worker, [(env_id, dict(env_kwargs or {}), num_envs, seconds, i)
                                          for i in range(workers)])
    return sum(steps / elapsed for steps, elapsed in results)


def async_rate(env_id: str, workers: int, seconds: float) -> float:
    envs = gym.make_vec(env_id, num_envs=workers, vectorization_mode="async")
    envs.reset(seed=0)
    envs.action_space.seed(0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        envs.step(envs.action_space.sample())
        steps += workers
    rate = steps / (time.perf_counter() - start)
    envs.close()
    return rate


@dataclass
class Episodes:
    """A shard of recorded episodes: their seeds, scenarios (or ``None``), actions (one
    array ``[T, ...]`` each, in the env's units) and returns."""

    seeds: np.ndarray
    scenarios: np.ndarray | None
    actions: list[np.ndarray]
    returns: np.ndarray


def _replay_once(env_id: str, env_kwargs: dict[str, Any], native: bool, shard: Episodes) -> tuple[int, float, np.ndarray]:
    """Env steps, seconds inside reset and step, and the returns of one replay of ``shard``."""
    from mentor_trainer.evaluation.episodes import make_native_vector_env
    from mentor_trainer.evaluation.workers import make_from_spec

    lengths = np.array([len(a) for a in shard.actions])
    returns = np.zeros(len(lengths))
    if native:
        env = make_native_vector_env(env_id, len(lengths), env_kwargs)
        padded = np.zeros((lengths.max(), len(lengths), *shard.actions[0].shape[1:]), dtype=shard.actions[0].dtype)
        for k, actions in enumerate(shard.actions):
            padded[: len(actions), k] = actions
        options = None if shard.scenarios is None else {"scenario": shard.scenarios}
        start = time.perf_counter()
        env.reset(seed=int(shard.seeds[0]), options=options)
        rewards = [env.step(padded[t])[1] for t in range(len(padded))]
        elapsed = time.perf_counter() - start
        alive = np.arange(len(padded))[:, None] < lengths[None, :]
        returns = np.where(alive, np.asarray(rewards, dtype=np.float64), 0.0).sum(0)
    else:
        env = make_from_spec(gym.spec(env_id), env_kwargs)()
        elapsed = 0.0
        for k, actions in enumerate(shard.actions):
            options = None if shard.scenarios is None else {"scenario": int(shard.scenarios[k])}
            steps = actions.tolist() if actions.ndim == 1 else list(actions)
            start = time.perf_counter()
            env.reset(seed=int(shard.seeds[k]), options=options)
            total = 0.0
            for action in steps:
                total += env.step(action)[1]
            elapsed += time.perf_counter() - start
            returns[k] = total
    env.close()
    return int(lengths.sum()), elapsed, returns


def _replay_worker(index: int, env_id: str, env_kwargs: dict[str, Any], native: bool, shard: Episodes,
                   seconds: float, queue: mp.Queue) -> None:
    steps = elapsed = 0.0
    returns = None
    while elapsed < seconds:
        n, t, returns = _replay_once(env_id, env_kwargs, native, shard)
        steps, elapsed = steps + n, elapsed + t
    queue.put((index, steps, elapsed, returns))


def replay_rate(env_id: str, env_kwargs: dict[str, Any], native: bool, shards: list[Episodes],
                seconds: float) -> tuple[float, float]:
    """Steps per second of one process per shard replaying its episodes (again until
    ``seconds`` of stepping), and the largest difference between a replayed return and
    the recorded one (0: the replay ran the very same episodes)."""
    results = _in_processes(_replay_worker, [(k, env_id, env_kwargs, native, shard, seconds)
                                             for k, shard in enumerate(shards)])
    worst = max(float(np.max(np.abs(r - shards[k].returns))) for k, _, _, r in results)
    return sum(steps / elapsed for _, steps, elapsed, _ in results), worst


def record_episodes(model: Any, seed: int = 10**6) -> list[Episodes]:
    """The population's episodes (one generation's common episodes, fresh seeds) with
    their actions, cut into the shards that the model's workers run."""
    from mentor_trainer.evaluation.scoring import episode_plan

    evaluator = model._env.evaluator
    network = evaluator.compile(model.population)
    n = len(model.population)
    seeds, scenarios = episode_plan(np.random.default_rng(seed), model.config.episodes_per_genome,
                                    model._env.training_suite.scenario_count)
    genome_index = np.repeat(np.arange(n), len(seeds))
    seeds = np.tile(seeds, n)
    scenarios = None if scenarios is None else np.tile(scenarios, n)
    result = evaluator.runner.run(network, genome_index, seeds, scenarios, record_transitions=True)
    space = model.action_space
    act_dim = int(np.prod(space.shape)) if space.shape else 1
    obs_dim = (result.transitions[0].shape[1] - act_dim) // 2
    shards = []
    for episodes in evaluator.runner.shards(len(seeds)):
        actions = []
        for e in episodes:
            columns = result.transitions[e][:, obs_dim: obs_dim + act_dim]
            actions.append(columns[:, 0].astype(np.int64) if isinstance(space, gym.spaces.Discrete)
                           else columns.reshape(len(columns), *space.shape).astype(space.dtype))
        shards.append(Episodes(seeds[episodes], None if scenarios is None else scenarios[episodes], actions,
                               result.returns[episodes]))
    return shards


@dataclass
class MentorRun:
    """MENTOR's evaluations over the measured generations: env steps, wall seconds and the
    account of the processes' seconds (see the module docstring)."""

    steps: int
    seconds: float
    processes: float
    split: dict[str, float]
    steps_per_generation: int
    sub_envs: int
    shards: list[Episodes]
    env_kwargs: dict[str, Any]

    @property
    def rate(self) -> float:
        return self.steps / self.seconds

    def account(self, raw_policy_rate: float) -> dict[str, float]:
        """Process-seconds by part; they add up to ``processes x seconds``."""
        at_raw = self.steps * self.processes / raw_policy_rate
        return {
            "env at raw speed": at_raw,
            "env beyond raw": self.split["env"] - at_raw,
            "forward": self.split["forward"],
            "loop bookkeeping": self.split["bookkeeping"],
            "waiting and transfer": self.split["idle"],
            "trainer": self.processes * (self.seconds - self.split["wall"]),
        }


def mentor_run(env_id: str, workers: int, population: int, generations: int, preset: str | None = None) -> MentorRun:
    """MENTOR's evaluations over ``generations`` generations after a first one (which
    makes the workers' envs), then the trained population's episodes recorded."""
    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_trainer import MENTOR

    model = MENTOR(env_id, preset=preset, population_size=population, n_workers=workers, seed=0)
    try:
        model.learn(n_generations=generations + 1)
        measured = model.history[1:]
        split = {key: sum(h["evaluation_split"][key] for h in measured)
                 for key in ("env", "forward", "bookkeeping", "idle", "wall")}
        processes = max(h["evaluation_split"]["processes"] for h in measured)
        shards = record_episodes(model)
    finally:
        model.close()
    steps = [h["env_steps"] for h in measured]
    sub_envs = max(len(shard.seeds) for shard in shards)
    return MentorRun(int(sum(steps)), float(sum(h["eval_seconds"] for h in measured)), processes, split,
                     int(statistics.median(steps)), sub_envs, shards, dict(model.env_kwargs))


_NEAT_ENV = None


def _neat_eval(genome, config) -> float:
    import neat

    global _NEAT_ENV
    if _NEAT_ENV is None:
        _NEAT_ENV = gym.make(os.environ["MENTOR_BENCH_ENV"])
    net = neat.nn.FeedForwardNetwork.create(genome, config)
    obs, _ = _NEAT_ENV.reset(seed=genome.key)
    steps, done = 0, False
    while not done:
        action = int(np.argmax(net.activate(obs)))
        obs, _, terminated, truncated, _ = _NEAT_ENV.step(action)
        steps += 1
        done = terminated or truncated
    return float(steps)  # the step count is the "fitness" here: we only measure speed


def neat_rate(env_id: str, workers: int, population: int, generations: int) -> float:
    import neat

    os.environ["MENTOR_BENCH_ENV"] = env_id
    config_path = Path(__file__).with_name("neat_lunarlander.ini")
    config = neat.Config(
        neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet, neat.DefaultStagnation, str(config_path)
    )
    config.pop_size = population
    pop = neat.Population(config)
    evaluator = neat.ParallelEvaluator(workers, _neat_eval)
    rates = []
    try:
        for _ in range(generations):
            genomes = list(pop.population.items())
            start = time.perf_counter()
            evaluator.evaluate(genomes, config)
            elapsed = time.perf_counter() - start
            rates.append(sum(g.fitness for _, g in genomes) / elapsed)
            # advance one generation without re-evaluating
            pop.population = pop.reproduction.reproduce(config, pop.species, config.pop_size, pop.generation)
            pop.species.speciate(config, pop.population, pop.generation)
            pop.generation += 1
    finally:
        evaluator.close() if hasattr(evaluator, "close") else None
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="LunarLander-v3")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--population", type=int, default=150)
    parser.add_argument("--generations", type=int, default=3, help="measured generations (after a first one)")
    parser.add_argument("--seconds", type=float, default=10.0, help="stepping time of each raw row")
    parser.add_argument("--skip-neat", action="store_true")
    parser.add_argument("--skip-async", action="store_true", help="no AsyncVectorEnv row")
    parser.add_argument("--preset", default=None, help="MENTOR's preset (e.g. tuned); default: the defaults")
    args = parser.parse_args()

    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_envs.catalog import has_native_vector_env

    native = has_native_vector_env(args.env)
    # MENTOR first: the raw rows step as many sub-envs as one of its workers runs at once.
    run = mentor_run(args.env, args.workers, args.population, args.generations, args.preset)
    sub_envs = run.sub_envs if native else None
    random_raw = raw_rate(args.env, args.workers, args.seconds, sub_envs, run.env_kwargs)
    policy_raw, worst = replay_rate(args.env, run.env_kwargs, native, run.shards, args.seconds)
    rows = [("raw, random actions", random_raw), ("raw, the policies' actions", policy_raw)]
    if not native and not args.skip_async:
        rows.append(("gymnasium AsyncVectorEnv, random actions", async_rate(args.env, args.workers, args.seconds)))
    rows.append((f"MENTOR evaluation (pop {args.population}, {run.steps_per_generation} steps/gen)", run.rate))
    if not args.skip_neat and not native:
        rows.append((f"neat-python ParallelEvaluator (pop {args.population})",
                     neat_rate(args.env, args.workers, args.population, args.generations)))

    unit = f"its native vector env, {sub_envs} sub-envs a process" if native else "gym.make"
    print(f"\n{args.env}, {args.workers} processes, {os.cpu_count()} cores; raw: {unit}; the replay reproduced the "
          f"recorded returns to {worst:.1e}")
    print(f"| {'method':<60} | {'steps/s':>9} | {'vs random':>9} | {'vs policies':>11} |")
    print(f"|{'-' * 62}|{'-' * 11}|{'-' * 11}|{'-' * 13}|")
    for name, rate in rows:
        print(f"| {name:<60} | {rate:>9.0f} | {rate / random_raw:>9.2f} | {rate / policy_raw:>11.2f} |")
    account = run.account(policy_raw)
    total = run.processes * run.seconds
    print(f"\nMENTOR's evaluation, {args.generations} generations: {run.processes:.0f} processes x {run.seconds:.2f} s "
          f"= {total:.2f} process-s; parts sum to {sum(account.values()):.2f}")
    print(f"| {'part':<22} | {'process s':>9} | {'share':>6} |")
    print(f"|{'-' * 24}|{'-' * 11}|{'-' * 8}|")
    for key, seconds in account.items():
        print(f"| {key:<22} | {seconds:>9.2f} | {seconds / total:>6.2f} |")


if __name__ == "__main__":
    main()
