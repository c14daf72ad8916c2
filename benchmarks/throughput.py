"""Env steps per second of MENTOR's evaluation vs raw stepping and neat-python.

Measured in one run on the same machine, with the same number of processes:

1. raw: W processes each stepping ``gymnasium.make(env)`` with random actions in a
   tight loop (the simulator's limit for W processes);
2. gymnasium AsyncVectorEnv with W sub-envs (one process each) and random actions;
3. MENTOR: one generation's evaluation of a population (P genomes x episodes) with W
   worker processes (median of the generations run);
4. neat-python ``ParallelEvaluator(W)`` evaluating a population of the same size, one
   episode per genome, one generation at a time.

Then where MENTOR's evaluating processes spent their time (the generations'
``evaluation_split``, summed): inside the env, in the batched forward pass with the
adapters, in the loop's bookkeeping, and idle (waiting for the slowest process, and for
the trainer between calls); the env share is the first over the processes' whole time.

    python benchmarks/throughput.py --env LunarLander-v3 --workers 2 --population 150
    python benchmarks/throughput.py --env mentor/UGVNavigation-v0 --preset tuned --skip-raw --skip-neat
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import statistics
import time
from pathlib import Path

import gymnasium as gym
import numpy as np


def _raw_worker(env_id: str, seconds: float, seed: int, queue: mp.Queue) -> None:
    env = gym.make(env_id)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(200):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            steps += 1
            if terminated or truncated:
                env.reset()
    queue.put((steps, time.perf_counter() - start))


def raw_rate(env_id: str, workers: int, seconds: float) -> float:
    context = mp.get_context("fork")
    queue = context.Queue()
    processes = [context.Process(target=_raw_worker, args=(env_id, seconds, i, queue)) for i in range(workers)]
    for p in processes:
        p.start()
    results = [queue.get() for _ in processes]
    for p in processes:
        p.join()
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


def mentor_rate(env_id: str, workers: int, population: int, generations: int,
                preset: str | None = None) -> tuple[float, int, dict[str, float]]:
    """MENTOR's median steps per second over the generations, their median env steps, and
    the generations' evaluation split summed (process-seconds by part)."""
    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_trainer import MENTOR

    model = MENTOR(env_id, preset=preset, population_size=population, n_workers=workers, seed=0)
    try:
        model.learn(n_generations=generations)
        rates = [h["steps_per_second"] for h in model.history]
        steps = [h["env_steps"] for h in model.history]
        split: dict[str, float] = {}
        for h in model.history:
            for key in ("env", "forward", "bookkeeping", "idle"):
                split[key] = split.get(key, 0.0) + h["evaluation_split"][key]
    finally:
        model.close()
    return statistics.median(rates), int(statistics.median(steps)), split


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
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--skip-neat", action="store_true")
    parser.add_argument("--skip-raw", action="store_true", help="no raw and AsyncVectorEnv rows (vector envs)")
    parser.add_argument("--preset", default=None, help="MENTOR's preset (e.g. tuned); default: the defaults")
    args = parser.parse_args()

    rows = []
    raw = None
    if not args.skip_raw:
        raw = raw_rate(args.env, args.workers, args.seconds)
        rows.append(("raw gym.make, random actions", raw))
        rows.append(("gymnasium AsyncVectorEnv, random actions", async_rate(args.env, args.workers, args.seconds)))
    mentor, steps, split = mentor_rate(args.env, args.workers, args.population, args.generations, args.preset)
    rows.append((f"MENTOR evaluation (pop {args.population}, {steps} steps/gen)", mentor))
    if not args.skip_neat:
        neat = neat_rate(args.env, args.workers, args.population, args.generations)
        rows.append((f"neat-python ParallelEvaluator (pop {args.population})", neat))

    print(f"\n{args.env}, {args.workers} processes, {os.cpu_count()} cores")
    print(f"| {'method':<52} | {'steps/s':>9} | {'vs raw':>6} |")
    print(f"|{'-' * 54}|{'-' * 11}|{'-' * 8}|")
    for name, rate in rows:
        ratio = f"{rate / raw:>6.2f}" if raw else f"{'-':>6}"
        print(f"| {name:<52} | {rate:>9.0f} | {ratio} |")
    total = sum(split.values())
    print(f"\nMENTOR's evaluating processes, {args.generations} generations: env share {split['env'] / total:.2f}")
    print(f"| {'part':<12} | {'process s':>9} | {'share':>6} |")
    print(f"|{'-' * 14}|{'-' * 11}|{'-' * 8}|")
    for key, seconds in split.items():
        print(f"| {key:<12} | {seconds:>9.2f} | {seconds / total:>6.2f} |")


if __name__ == "__main__":
    main()
