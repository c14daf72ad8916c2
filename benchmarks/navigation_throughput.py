"""Robot-steps per second of the batched navigation env, beside a pymunk-based step.

Random actions, both robots, the built-in ``train`` suite. The vector env runs in
Gymnasium's default NEXT_STEP autoreset mode; only simulated robot-steps are counted
(the steps that reset a finished sub-env are not). The pymunk baseline does the same
work per step from Python in the same world (layout 0 of the suite): one shape query
for the swept body, then a point query and a segment query per sensor.

    python benchmarks/navigation_throughput.py [--seconds 1.5] [--sizes 1 64 1024 8192]

Single-threaded numpy is what is measured; set OMP_NUM_THREADS=1 to be sure.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

import mentor_envs
from mentor_envs.reference import PymunkWorld


@dataclass
class Args:
    seconds: float = 1.5
    """wall-clock budget per measurement"""
    sizes: list[int] = field(default_factory=lambda: [1, 64, 1024, 8192])
    """numbers of sub-envs N"""


def pymunk_rate(env_id: str, seconds: float) -> float:
    venv = gym.make_vec(env_id, num_envs=1)
    robot, suite = venv.robot, venv.scenarios
    scenario = suite[0]
    world = PymunkWorld(scenario.layout.obstacle_array, scenario.layout.arena_size, robot)
    rng = np.random.default_rng(0)
    actions = rng.uniform([-math.pi, robot.translate_range[0]], [math.pi, robot.translate_range[1]], (4096, 2))
    x, y, heading = scenario.start
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for rotate, translate in actions[:256]:
            x, y, heading, collided, _ = world.step(x, y, heading, rotate, translate)
            if collided:
                x, y, heading = scenario.start
        steps += 256
        actions = np.roll(actions, 256, axis=0)
    return steps / (time.perf_counter() - start)


def vector_rate(env_id: str, n: int, seconds: float) -> float:
    venv = gym.make_vec(env_id, num_envs=n)
    rng = np.random.default_rng(0)
    low, high = venv.single_action_space.low, venv.single_action_space.high
    actions = [rng.uniform(low, high, (n, 2)).astype(np.float32) for _ in range(8)]
    venv.reset(seed=0)
    steps, calls, start = 0, 0, time.perf_counter()
    while time.perf_counter() - start < seconds or calls < 3:
        _, _, _, _, info = venv.step(actions[calls % 8])
        steps += int(info["_is_success"].sum())
        calls += 1
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=Args.seconds)
    parser.add_argument("--sizes", type=int, nargs="+", default=Args().sizes)
    args = parser.parse_args()
    print(f"{'env':28s} {'simulator':>16s} {'robot-steps/s':>14s} {'x pymunk':>9s}")
    for env_id in mentor_envs.ENV_IDS:
        base = pymunk_rate(env_id, args.seconds)
        print(f"{env_id:28s} {'pymunk (Python)':>16s} {base:14,.0f} {1.0:9.2f}")
        for n in args.sizes:
            rate = vector_rate(env_id, n, args.seconds)
            print(f"{env_id:28s} {f'vector N={n}':>16s} {rate:14,.0f} {rate / base:9.2f}")


if __name__ == "__main__":
    main()
