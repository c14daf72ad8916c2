"""Robot-steps per second of the batched solar exploration env, beside the navigation env's.

Random actions on the built-in ``train`` suite, belief included (every step folds a
measurement into every robot's belief and reads it at the observation's pattern). The
vector envs run in Gymnasium's default NEXT_STEP autoreset mode; only simulated
robot-steps are counted. Then the wall time of one whole-day episode (720 decisions of
120 s) for ``--day-robots`` robots at once (autoreset DISABLED, all robots start together).

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 python benchmarks/solar_throughput.py \
        [--seconds 2] [--sizes 1 64 1024] [--day-robots 1024]

Single-threaded numpy is what is measured; set the thread variables to 1 to be sure.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401  (registers the envs)

SOLAR_ID = "mentor/SolarExploration-v0"
NAVIGATION_ID = "mentor/UGVNavigation-v0"


def vector_rate(env_id: str, n: int, seconds: float, **kwargs) -> float:
    venv = gym.make_vec(env_id, num_envs=n, **kwargs)
    rng = np.random.default_rng(0)
    space = venv.single_action_space
    actions = [rng.uniform(space.low, space.high, (n, *space.shape)).astype(np.float32) for _ in range(8)]
    venv.reset(seed=0)
    venv.step(actions[0])  # warm-up
    steps, calls, start = 0, 0, time.perf_counter()
    while time.perf_counter() - start < seconds or calls < 3:
        _, _, _, _, info = venv.step(actions[calls % 8])
        steps += int(info["_is_success"].sum())
        calls += 1
    return steps / (time.perf_counter() - start)


def day_seconds(n: int) -> tuple[float, int]:
    """Wall time of one whole episode for ``n`` robots, and the steps it took."""
    venv = gym.make_vec(SOLAR_ID, num_envs=n, autoreset_mode="Disabled")
    rng = np.random.default_rng(0)
    venv.reset(seed=0)
    space = venv.single_action_space
    steps, start = 0, time.perf_counter()
    for _ in range(venv.unwrapped.episode_steps):
        _, _, terminated, truncated, _ = venv.step(rng.uniform(space.low, space.high, (n, 3)).astype(np.float32))
        steps += 1
        if (terminated | truncated).all():
            break
    return time.perf_counter() - start, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--day-robots", type=int, default=1024)
    args = parser.parse_args()
    print(f"{'N':>6s} {'solar robot-steps/s':>20s} {'navigation robot-steps/s':>25s}")
    for n in args.sizes:
        solar = vector_rate(SOLAR_ID, n, args.seconds)
        navigation = vector_rate(NAVIGATION_ID, n, args.seconds)
        print(f"{n:6d} {solar:20,.0f} {navigation:25,.0f}")
    if args.day_robots:
        wall, steps = day_seconds(args.day_robots)
        print(f"whole day, {args.day_robots} robots: {steps} steps in {wall:.1f} s "
              f"({args.day_robots * steps / wall:,.0f} robot-steps/s)")


if __name__ == "__main__":
    main()
