"""EvoTorch's PGPE with a linear policy on LunarLanderContinuous-v3, within a wall-time
budget, scored like MENTOR: the final policy on 100 fresh seeds.

The anchor of the project's LunarLanderContinuous comparison; this script measures it on
the machine at hand, so that MENTOR's figure (``benchmarks/gym_quality.py --tasks
lunarlander-continuous --seconds 90``) can be read beside it. Needs the ``bench`` extra
(``pip install -c constraints.txt -e ".[bench]"``), which brings EvoTorch and Ray.

    python benchmarks/evotorch_reference.py --seconds 90 --seed 0

Settings (``--setting``):

* ``published`` (the default): EvoTorch's own settings for this task, from its example
  notebook "Gym Experiments with PGPE and CoSyNE" (the ClipUp paper's LunarLander
  experiment, Toklu et al., 2020): a linear policy without bias, no observation
  normalisation, PGPE with population 200, ``radius_init`` 4.5, ClipUp with
  ``max_speed`` 0.3 and momentum 0.9, centre learning rate ``max_speed / 2``, standard
  deviation learning rate 0.1, one episode per solution.
* ``weak``: the setting this project first measured, kept as a labelled extra row: a
  linear policy with bias and online observation normalisation, population 50, ClipUp
  ``max_speed`` 0.15 (EvoTorch's default momentum), centre learning rate
  ``max_speed / 2``, ``radius_init`` ``15 x max_speed``.

Both run on 2 Ray actors (one per core). The policy kept is the search distribution's
centre after the last generation that fitted in the budget, actions clipped to the
bounds. Every generation is timed as a whole: the budget bounds training, not the
fresh-seed replay.
"""

from __future__ import annotations

import argparse
import random
import time

import gymnasium as gym
import numpy as np
import torch

from mentor_trainer.evaluation.assessment import fresh_seeds

#: The two settings (module docstring).
SETTINGS = {
    "published": {"network": "Linear(obs_length, act_length, bias=False)", "observation_normalization": False,
                  "popsize": 200, "max_speed": 0.3, "momentum": 0.9, "radius_init": 4.5},
    "weak": {"network": "Linear(obs_length, act_length)", "observation_normalization": True,
             "popsize": 50, "max_speed": 0.15, "momentum": None, "radius_init": 15 * 0.15},
}


def train(seconds: float, seed: int, actors: int, setting: str):
    from evotorch.algorithms import PGPE
    from evotorch.neuroevolution import GymNE

    chosen = SETTINGS[setting]
    # GymNE takes no seed: EvoTorch seeds its actors from the global generators.
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    problem = GymNE(
        env="LunarLanderContinuous-v3",
        network=chosen["network"],
        observation_normalization=chosen["observation_normalization"],
        num_actors=actors,
    )
    clipup = {"max_speed": chosen["max_speed"]}
    if chosen["momentum"] is not None:
        clipup["momentum"] = chosen["momentum"]
    searcher = PGPE(
        problem,
        popsize=chosen["popsize"],
        center_learning_rate=chosen["max_speed"] / 2,
        stdev_learning_rate=0.1,
        radius_init=chosen["radius_init"],
        optimizer="clipup",
        optimizer_config=clipup,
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
    parser.add_argument("--setting", choices=sorted(SETTINGS), default="published",
                        help="published: EvoTorch's notebook settings for this task (default); weak: the first ones")
    parser.add_argument("--episodes", type=int, default=100, help="fresh evaluation episodes")
    args = parser.parse_args()
    policy, generations, steps, wall = train(args.seconds, args.seed, args.actors, args.setting)
    returns = score(policy, args.episodes)
    print("| setting | seed | generations | env steps | wall s | fresh mean +- std |")
    print("|---|---|---|---|---|---|")
    print(f"| {args.setting} | {args.seed} | {generations} | {steps:,} | {wall:.0f} | "
          f"{returns.mean():.1f} +- {returns.std():.1f} |")


if __name__ == "__main__":
    main()
