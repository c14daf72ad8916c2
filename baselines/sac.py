"""SAC (stable-baselines3) on a MENTOR task, to be read top to bottom (CleanRL style).

    python -m baselines.sac --env-id mentor/UGVNavigation-v0 --seed 0 --total-timesteps 50000

Trains on the env's train suite (navigation) with the RL-Zoo-style entry of
``hyperparams/sac.yml``, logs to ``<out>/tensorboard/SAC_<n>/`` (MENTOR's layout and
tags: ``rollout/``, ``train/``, ``time/``, ``eval/``), saves ``<out>/model.zip``, then
evaluates the final policy on the train and unseen suites with the one evaluation rule
(:func:`baselines.suites.evaluate_suites`) and prints the result.
"""

from __future__ import annotations

from baselines.common import RunResult, parse_args
from baselines.sb3_run import Args, run_script, train_sb3

__all__ = ["Args", "main", "train"]


def train(args: Args) -> RunResult:
    """Train SAC on ``args.env_id``, save it and evaluate it (see :mod:`baselines.sb3_run`)."""
    return train_sb3("sac", args)


def main(argv: list[str] | None = None) -> int:
    return run_script(train, parse_args(Args, argv, description=__doc__.splitlines()[0]))


if __name__ == "__main__":
    raise SystemExit(main())
