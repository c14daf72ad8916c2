"""What saved navigation policies do: how they move, and how close they come before they collide.

Replays each model once on every scenario of a suite (``predict(deterministic=True)``,
the comparison's evaluation seeds and env keyword arguments: ``baselines.suites``) and
prints one row per model: episode outcomes, moves per episode, the rotations and
translations it chose (medians, and the shares at the bounds), and the nearest sensor
reading before the move that collided. It is how ``docs/results.md`` explains why one
policy generalises and another does not (MENTOR's clipped policies creep at the
shortest move; SAC's vary it and turn earlier).

Models are given as ``ALGO:PATH`` with ``ALGO`` one of ``mentor``, ``ppo``, ``sac``::

    python benchmarks/policy_behaviour.py --env mentor/UGVNavigation-v0 --suite unseen-large \\
        --env-kwargs '{"rotate_range": [-1.5707963267948966, 1.5707963267948966], "translate_range": [0.1, 1.0]}' \\
        mentor:docs/results/ugv-150s-narrow-5seeds/models/mentor-single_s0.zip \\
        sac:docs/results/ugv-150s-narrow-5seeds-sac/models/sac_s0.zip
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import mentor_envs  # noqa: F401
from baselines.suites import suite_env_kwargs
from mentor_envs.catalog import is_navigation_env, suite_size
from mentor_envs.layouts import BUILTIN_SUITES
from mentor_trainer.evaluation.assessment import OUTCOMES, episode_outcome, fresh_seeds, parse_env_kwargs

ALGORITHMS = ("mentor", "ppo", "sac")
COLUMNS = ("model", *OUTCOMES, "moves/episode", "median |rotation| (rad)",
           "rotations at the bound", "median translation (m)", "translations at the minimum",
           "nearest reading before a collision (median, m)")


def load_model(spec: str):
    """``ALGO:PATH`` -> (label, model)."""
    algo, sep, path = spec.partition(":")
    if not sep or algo not in ALGORITHMS:
        raise ValueError(f"a model must be given as ALGO:PATH with ALGO one of {ALGORITHMS}, got {spec!r}")
    if not Path(path).is_file():
        raise ValueError(f"model file not found: {path!r}")
    if algo == "mentor":
        from mentor_trainer import MENTOR

        return f"{algo}:{Path(path).stem}", MENTOR.load(path)
    from stable_baselines3 import PPO, SAC

    return f"{algo}:{Path(path).stem}", {"ppo": PPO, "sac": SAC}[algo].load(path, device="cpu")


def replay(model, env_id: str, suite: str, env_kwargs: dict) -> dict:
    """Every scenario of ``suite`` once; per-move actions and the episodes' ends."""
    n = suite_size(env_id, scenarios=suite)
    env = gym.make(env_id, **suite_env_kwargs(env_id, suite, env_kwargs))
    robot = env.unwrapped.robot
    low, high = env.action_space.low, env.action_space.high
    rotations, translations, moves, nearest_before_collision = [], [], [], []
    outcomes = dict.fromkeys(OUTCOMES, 0)
    for scenario, seed in enumerate(fresh_seeds(n)):
        obs, _ = env.reset(seed=int(seed), options={"scenario": scenario})
        done, count = False, 0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            action = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), low, high)  # what the env applies
            rotations.append(abs(action[0]))
            translations.append(action[1])
            nearest = float(np.min(obs[: robot.n_sensors]))
            obs, _, terminated, truncated, info = env.step(action)
            done, count = terminated or truncated, count + 1
        moves.append(count)
        outcome = episode_outcome(info)
        outcomes[outcome] += 1
        if outcome == "collision":
            nearest_before_collision.append(nearest)
    env.close()
    rotations, translations = np.array(rotations), np.array(translations)
    # "At the bound": within 1% of the range of it (a clipped or saturated output).
    rotate_tol = 0.01 * (robot.rotate_range[1] - robot.rotate_range[0])
    translate_tol = 0.01 * (robot.translate_range[1] - robot.translate_range[0])
    return {
        **outcomes,
        "moves/episode": float(np.mean(moves)),
        "median |rotation| (rad)": float(np.median(rotations)),
        "rotations at the bound": float(np.mean(rotations >= robot.rotate_range[1] - rotate_tol)),
        "median translation (m)": float(np.median(translations)),
        "translations at the minimum": float(np.mean(translations <= robot.translate_range[0] + translate_tol)),
        "nearest reading before a collision (median, m)": (
            float(np.median(nearest_before_collision)) if nearest_before_collision else float("nan")),
    }


def _cell(key: str, value) -> str:
    if isinstance(value, (str, int)):
        return str(value)
    if "at the" in key:
        return f"{value:.0%}"
    return f"{value:.2f}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("models", nargs="+", help="ALGO:PATH, ALGO one of mentor, ppo, sac")
    parser.add_argument("--env", required=True, help="a navigation env id, e.g. mentor/UGVNavigation-v0")
    parser.add_argument("--suite", default="unseen-large", choices=BUILTIN_SUITES, help="the suite replayed")
    parser.add_argument("--env-kwargs", default=None,
                        help="JSON keyword arguments of the env, as given to baselines.compare (the moves' ranges)")
    args = parser.parse_args(argv)
    if not is_navigation_env(args.env):
        parser.error(f"--env must be a navigation env id ({sorted(mentor_envs.ENV_IDS)}), got {args.env!r}")
    try:
        env_kwargs = parse_env_kwargs(args.env_kwargs)
        models = [load_model(spec) for spec in args.models]
    except ValueError as error:
        parser.error(str(error))
    torch.set_num_threads(1)
    print(f"{args.env}, suite {args.suite!r}, env kwargs {env_kwargs}")
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for label, model in models:
        row = {"model": label, **replay(model, args.env, args.suite, env_kwargs)}
        print("| " + " | ".join(_cell(key, row[key]) for key in COLUMNS) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
