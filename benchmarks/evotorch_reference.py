"""EvoTorch's PGPE with a linear policy on LunarLanderContinuous-v3, within a wall-time
budget, scored like MENTOR: the final policy on 100 fresh seeds.

The project's LunarLanderContinuous goal is quoted against this reference (EvoTorch PGPE
with a linear policy, 2 Ray actors, 90 seconds); this script measures it on the machine
at hand, so that
MENTOR's figure (``benchmarks/gym_quality.py --tasks lunarlander-continuous --seconds
90``) can be read beside it. Needs the ``bench`` extra (``pip install -c constraints.txt
-e ".[bench]"``), which brings EvoTorch and Ray.

    python benchmarks/evotorch_reference.py --seconds 90 --seed 0

Settings: a linear policy ``Linear(obs_length, act_length)`` with EvoTorch's online
observation normalisation, PGPE with ClipUp (EvoTorch's defaults) and the step sizes of
the ClipUp paper's rule of thumb (Toklu et al., 2020), as read here: centre learning
rate = max speed / 2, initial radius = 15 x max speed; max speed 0.15, population 50,
one episode per solution, 2 Ray actors (one per core); larger populations did worse in
90 s (docs/results.md). The policy kept is the search distribution's centre after the
last generation that fitted in the budget, actions clipped to the bounds. Every
generation is timed as a whole: the budget bounds training, not the fresh-seed replay.
"""

from __future__ import annotations

import argparse
import random
import time

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.evaluation.assessment import fresh_seeds


def train(seconds: float, seed: int, actors: int, popsize: int, max_speed: float):
    from evotorch.algorithms import PGPE
    from evotorch.neuroevolution import GymNE

    # GymNE takes no seed: EvoTorch seeds its actors from the global generators.
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    problem = GymNE(
        env="LunarLanderContinuous-v3",
        network="Linear(obs_length, act_length)",
        observation_normalization=True,
        num_actors=actors,
    )
    searcher = PGPE(
        problem,
        popsize=popsize,
        center_learning_rate=max_speed / 2,
        stdev_learning_rate=0.1,
        radius_init=15 * max_speed,
        optimizer="clipup",
        optimizer_config={"max_speed": max_speed},
    )
    started = time.perf_counter()
    generations, last = 0, 0.0
    # Stop when the next generation, assumed as long as the last, would not fit.
    while time.perf_counter() - started + last <= seconds:
        t = time.perf_counter()
        searcher.step()
        last = time.perf_counter() - t
        generations += 1
    wall = time.perf_counter() - started
    steps = int(problem.status.get("total_interaction_count", 0))
    policy = problem.to_policy(searcher.status["center"])
    return policy, generations, steps, wall


def score(policy: torch.nn.Module, n_episodes: int) -> np.ndarray:
    env = gym.make("LunarLanderContinuous-v3")
    returns = []
    with torch.no_grad():
        for s in fresh_seeds(n_episodes):
            obs, _ = env.reset(seed=int(s))
            total, done = 0.0, False
            while not done:
                action = policy(torch.as_tensor(obs, dtype=torch.float32)).numpy()
                obs, reward, terminated, truncated, _ = env.step(action)
                total += float(reward)
                done = terminated or truncated
            returns.append(total)
    env.close()
    return np.asarray(returns)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=90.0, help="wall-time budget of training")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--actors", type=int, default=2, help="Ray actors (processes)")
    parser.add_argument("--popsize", type=int, default=50)
    parser.add_argument("--max-speed", type=float, default=0.15, help="ClipUp's max speed")
    parser.add_argument("--episodes", type=int, default=100, help="fresh evaluation episodes")
    args = parser.parse_args()
    policy, generations, steps, wall = train(args.seconds, args.seed, args.actors, args.popsize, args.max_speed)
    returns = score(policy, args.episodes)
    print("| seed | generations | env steps | wall s | fresh mean +- std |")
    print("|---|---|---|---|---|")
    print(f"| {args.seed} | {generations} | {steps:,} | {wall:.0f} | {returns.mean():.1f} +- {returns.std():.1f} |")


if __name__ == "__main__":
    main()
