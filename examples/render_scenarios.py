"""Render one train and one unseen scenario of each robot to PNG files.

Each picture shows the arena, the obstacles (grey), the start (green dot), the goal and
its success disc (red), the robot (orange) with its sensor rays (pink) and the path of
a short rollout of a simple goal-seeking controller (blue).

    python examples/render_scenarios.py [--out-dir out/render] [--steps 60]
"""

from __future__ import annotations

import argparse
import math
import os
from dataclasses import dataclass

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: rgb_array needs no display

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401  (registers the ids)


@dataclass
class Args:
    out_dir: str = "out/render"
    """folder for the PNG files"""
    steps: int = 60
    """moves of the demo controller before the picture is taken"""
    scenario: int = 0
    """scenario index in each suite"""


def steer_to_goal(env) -> np.ndarray:
    """A hand-written controller that reads the env's state: turn to the goal, short move."""
    x, y, heading = env.unwrapped.pose
    goal = env.unwrapped.scenarios[env.unwrapped.scenario_index].goal
    turn = (math.atan2(goal[1] - y, goal[0] - x) - heading + math.pi) % (2 * math.pi) - math.pi
    lo, hi = env.unwrapped.robot.translate_range
    return np.array([turn, lo + 0.25 * (hi - lo)], dtype=np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default=Args.out_dir)
    parser.add_argument("--steps", type=int, default=Args.steps)
    parser.add_argument("--scenario", type=int, default=Args.scenario)
    args = parser.parse_args()
    import pygame

    os.makedirs(args.out_dir, exist_ok=True)
    for env_id, tag in (("mentor/UGVNavigation-v0", "ugv"), ("mentor/SwarmNavigation-v0", "swarm")):
        for suite in ("train", "unseen"):
            env = gym.make(env_id, scenarios=suite, render_mode="rgb_array")
            env.reset(options={"scenario": args.scenario})
            info = {}
            for _ in range(args.steps):
                _, _, terminated, truncated, info = env.step(steer_to_goal(env))
                if terminated or truncated:
                    break
            frame = env.render()
            path = os.path.join(args.out_dir, f"{tag}_{suite}.png")
            pygame.image.save(pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), path)
            outcome = ("success" if info.get("is_success") else "collision" if info.get("collision")
                       else "running")
            print(f"{path}: {env_id} {suite} scenario {args.scenario}, {outcome}, "
                  f"{len(env.unwrapped.scenarios[args.scenario].layout.obstacles)} obstacles")
            env.close()


if __name__ == "__main__":
    main()
