"""Env steps per second of the Ray backend vs the local process backend vs raw stepping.

Measured in one run on the same machine, per env:

1. raw: one process, and ``--workers`` processes, each stepping ``gymnasium.make(env)``
   with random actions in a tight loop (the simulator's limit);
2. local: MENTOR's evaluation with ``n_workers=--workers`` worker processes (median of
   the generations run);
3. ray: MENTOR's evaluation with ``backend="ray"`` and 1, 2, ... actors (``--actors``)
   on a local Ray of as many CPUs (median of the generations after a first, warm-up
   one, which also starts the actors).

Ray's start-up is reported apart: ``ray.init`` once, and per model the actors' start
(the warm-up generation's wall time less a generation's). The scaling table gives the
generation time per actor count, measured, and for larger counts the model fitted to
the measured points (stated under the table).

    python benchmarks/ray_throughput.py --envs LunarLander-v3 mentor/UGVNavigation-v0 --population 150
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from throughput import raw_rate  # noqa: E402  (the raw stepping loop of benchmarks/throughput.py)

#: Actor counts the scaling model predicts for, beyond those measured.
MODEL_ACTORS = (4, 8, 16, 32, 64)


def _generations(model, generations: int) -> tuple[float, float, float]:
    """Median steps per second, generation seconds and evaluation seconds of ``generations``
    more generations of ``model``."""
    before = len(model.history)
    model.learn(n_generations=generations, reset_num_timesteps=False)
    rows = model.history[before:]
    return (statistics.median(h["steps_per_second"] for h in rows),
            statistics.median(h["generation_seconds"] for h in rows),
            statistics.median(h["eval_seconds"] for h in rows))


def local_rate(env_id: str, workers: int, population: int, generations: int) -> tuple[float, float]:
    from mentor_trainer import MENTOR

    model = MENTOR(env_id, population_size=population, n_workers=workers, seed=0)
    try:
        rate, seconds, _ = _generations(model, generations)
    finally:
        model.close()
    return rate, seconds


def ray_rate(env_id: str, actors: int, population: int, generations: int,
             shard_episodes: int) -> tuple[float, float, float, float, int]:
    """Steps per second, generation and evaluation seconds, actor start-up seconds and
    the shards of a generation's first (largest) request, for ``actors`` actors."""
    from mentor_trainer import MENTOR

    model = MENTOR(env_id, population_size=population, backend="ray", ray_actors=actors,
                   ray_shard_episodes=shard_episodes, seed=0)
    try:
        start = time.perf_counter()
        model.learn(n_generations=1)  # warm-up: starts the actors
        warm_up = time.perf_counter() - start
        rate, seconds, eval_seconds = _generations(model, generations)
        first_request = population * model.config.episodes_per_genome  # every genome's first episodes
    finally:
        model.close()
    shards = -(-first_request // shard_episodes)
    return rate, seconds, eval_seconds, max(0.0, warm_up - seconds), shards


def scaling_model(measured: dict[int, float]) -> tuple[float, float]:
    """``(D, W)`` of ``T(a) = D + W / a`` fitted to the generation seconds of the two
    smallest actor counts measured: D is what does not spread over actors (the driver's
    selection and variation, dispatch), W the actors' work."""
    (a1, t1), (a2, t2) = sorted(measured.items())[:2]
    work = (t1 - t2) / (1 / a1 - 1 / a2)
    if work <= 0:  # no gain measured: all of it counts as fixed
        return min(t1, t2), 0.0
    return max(0.0, t1 - work / a1), work


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=["LunarLander-v3", "mentor/UGVNavigation-v0"])
    parser.add_argument("--workers", type=int, default=2, help="local backend's processes (and raw's)")
    parser.add_argument("--actors", type=int, nargs="+", default=[1, 2], help="Ray actor counts (at least two)")
    parser.add_argument("--population", type=int, default=150)
    parser.add_argument("--generations", type=int, default=3, help="timed generations per run")
    parser.add_argument("--shard-episodes", type=int, default=128)
    parser.add_argument("--seconds", type=float, default=10.0, help="raw stepping time per measurement")
    args = parser.parse_args()
    if len(set(args.actors)) < 2:
        parser.error("--actors: give at least two actor counts (the scaling model is fitted to two)")

    import mentor_envs  # noqa: F401  (registers mentor/... ids before raw's worker processes fork)

    rows, scaling, startups = [], {}, {}
    # Raw and local first: their processes fork, which must not happen after ray.init.
    for env_id in args.envs:
        raw1 = raw_rate(env_id, 1, args.seconds)
        raw_w = raw_rate(env_id, args.workers, args.seconds)
        rows.append((env_id, "raw gym.make, 1 process", raw1, None, raw_w))
        rows.append((env_id, f"raw gym.make, {args.workers} processes", raw_w, None, raw_w))
        rate, seconds = local_rate(env_id, args.workers, args.population, args.generations)
        rows.append((env_id, f"local backend, n_workers={args.workers}", rate, seconds, raw_w))

    import ray

    start = time.perf_counter()
    ray.init(num_cpus=max(args.actors), include_dashboard=False)
    ray_init = time.perf_counter() - start
    try:
        for env_id in args.envs:
            raw_w = next(r[2] for r in rows if r[0] == env_id and r[1].endswith(f"{args.workers} processes"))
            for actors in sorted(set(args.actors)):
                rate, seconds, _, startup, shards = ray_rate(env_id, actors, args.population, args.generations,
                                                             args.shard_episodes)
                rows.append((env_id, f"ray backend, {actors} actor{'s' if actors > 1 else ''}", rate, seconds, raw_w))
                scaling.setdefault(env_id, {})[actors] = (seconds, shards)
                startups[(env_id, actors)] = startup
    finally:
        ray.shutdown()

    print(f"\nPopulation {args.population}, {args.generations} timed generations, {os.cpu_count()} cores, "
          f"ray_shard_episodes {args.shard_episodes}\n")
    print(f"| env | method | env steps/s | generation s | vs raw, {args.workers} processes |")
    print("|---|---|---:|---:|---:|")
    for env_id, name, rate, seconds, raw_w in rows:
        shown = "" if seconds is None else f"{seconds:.2f}"
        print(f"| {env_id} | {name} | {rate:.0f} | {shown} | {rate / raw_w:.2f} |")

    print(f"\nRay start-up: ray.init {ray_init:.1f} s (once per process)\n")
    print("| env | actors | actor start-up s |")
    print("|---|---:|---:|")
    for (env_id, actors), seconds in startups.items():
        print(f"| {env_id} | {actors} | {seconds:.1f} |")

    print("\nGeneration seconds vs actors (measured; `model`: T(a) = D + W / min(a, shards))\n")
    print("| env | actors | generation s | source |")
    print("|---|---:|---:|---|")
    notes = []
    for env_id, measured in scaling.items():
        times = {a: s for a, (s, _) in measured.items()}
        shards = max(n for _, n in measured.values())
        fixed, work = scaling_model(times)
        for actors, seconds in sorted(times.items()):
            print(f"| {env_id} | {actors} | {seconds:.2f} | measured |")
        for actors in MODEL_ACTORS:
            if actors > max(times):
                print(f"| {env_id} | {actors} | {fixed + work / min(actors, shards):.2f} | model |")
        notes.append(f"{env_id}: D = {fixed:.2f} s, W = {work:.2f} s, about {shards} shards per generation")
    print("\nModel: D (driver work and dispatch, not spread) and W (actor work, spread evenly) fitted to the "
          "two smallest actor counts measured; no actor count helps past the shards of a generation "
          "(lower --shard-episodes for more), and the slowest shard bounds a generation from below, "
          "so the model is optimistic for large counts. Added nodes add CPUs at the same rate when "
          "the network moves only the compiled networks and the results (a few MB per generation).")
    for note in notes:
        print(f"- {note}")


if __name__ == "__main__":
    main()
