"""Quality on the energy task (``mentor/SolarExploration-v1``): MENTOR (``tuned-solar``) vs
the hand-written reference controller (and PPO, SAC and PPO-Lagrangian at MENTOR's wall
time) on the validation and unseen campuses and days.

For seeds ``FIRST .. FIRST+K-1``: train MENTOR with the ``tuned-solar`` preset (selection
on task completion under the battery constraint, map uncertainty reduction logged, the
final pick among the last generations' champions on the validation suite) for
``--generations`` generations (default: the preset's), and replay its policy, the best
genome that pick leaves, on every scenario-day of the ``validation`` and ``unseen``
suites (each has a cloudy day). Nothing is chosen on ``unseen``. The reference controller
(:mod:`baselines.solar_reference`) runs on the same episodes; with ``--rl`` PPO, SAC and
PPO-Lagrangian (``baselines/hyperparams``) train for as many seconds as that seed's
MENTOR run took and are replayed the same way.

The table: per suite, task completion, uncertainty reduction (means over the
scenario-days), the share of them that kept the constraint, the lowest charge reached on
any of them (Wh), FLOPs per action (:func:`baselines.policy_size.policy_size`) and
training wall seconds.

The full experiment (a run of under 10 minutes a seed on 2 cores)::

    python benchmarks/solar_quality.py --seeds 5 --rl

or split: ``--seeds 3 --csv a.csv`` then ``--first-seed 3 --seeds 2 --csv b.csv``; ``--rl
--rl-seconds S --no-mentor`` trains only the RL algorithms, for ``S`` seconds each
(MENTOR's wall time measured alone on the machine).

A check that it runs (a minute)::

    python benchmarks/solar_quality.py --seeds 1 --generations 1 --population 4 --episodes-per-genome 1
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from baselines.policy_size import policy_size
from baselines.solar_reference import SolarReferenceController
from mentor_envs.catalog import suite_size
from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds
from mentor_trainer.presets import get_preset

ENV = "mentor/SolarExploration-v1"
SUITES = ("validation", "unseen")
RL_ALGOS = ("ppo", "sac", "ppo-lag")
METRICS = ("task completion", "uncertainty reduction", "constraint held", "min charge Wh")
COLUMNS = ("policy", "seed", *(f"{m} ({suite})" for suite in SUITES for m in METRICS), "FLOPs", "wall s")


def suite_report(policy: Any, suite: str) -> dict[str, float]:
    """``policy`` on every scenario-day of ``suite`` (the seeds and scenarios of
    :func:`mentor_trainer.evaluation.assessment.assess`)."""
    n = suite_size(ENV, scenarios=suite)
    keys = ("task_completion", "uncertainty_reduction", "constraint_violation", "min_charge_wh")
    result = evaluate_seeded(policy, ENV, fresh_seeds(n), env_kwargs={"scenarios": suite}, scenarios=list(range(n)),
                             info_keys=keys)
    info = result.info
    values = (float(info["task_completion"].mean()), float(info["uncertainty_reduction"].mean()),
              float(np.mean(info["constraint_violation"] == 0.0)), float(info["min_charge_wh"].min()))
    return {f"{m} ({suite})": v for m, v in zip(METRICS, values)}


def report(policy: Any) -> dict[str, float]:
    """:func:`suite_report` on every suite of :data:`SUITES`."""
    return {k: v for suite in SUITES for k, v in suite_report(policy, suite).items()}


def reference_row() -> dict[str, Any]:
    """The reference controller, built for the env."""
    env = gym.make(ENV)
    controller = SolarReferenceController.for_env(env)
    env.close()
    return {"policy": "reference", "seed": "-", **report(controller), "FLOPs": 0, "wall s": 0.0}


def mentor_row(seed: int, args: argparse.Namespace) -> tuple[dict[str, Any], float]:
    """Train MENTOR for ``seed``; the row of its policy and its wall seconds."""
    overrides = {k: v for k, v in (("population_size", args.population),
                                   ("episodes_per_genome", args.episodes_per_genome)) if v is not None}
    model = MENTOR(ENV, preset="tuned", seed=seed, n_workers=args.n_workers, **overrides)
    started = time.perf_counter()
    model.learn(n_generations=args.generations or get_preset("tuned", ENV).generations)
    wall = time.perf_counter() - started
    row = {"policy": "mentor", "seed": seed, **report(model), "FLOPs": policy_size(model)[1], "wall s": wall}
    if args.save_models:
        Path(args.save_models).mkdir(parents=True, exist_ok=True)
        model.save(Path(args.save_models) / f"mentor_s{seed}.zip")
    model.close()
    return row, wall


def rl_row(algo: str, seed: int, seconds: float, out: Path) -> dict[str, Any]:
    """An RL algorithm of :data:`RL_ALGOS` trained for ``seconds`` (its entry of
    ``baselines/hyperparams``), replayed."""
    from stable_baselines3 import PPO, SAC

    from baselines.compare import RL_SCRIPTS

    script = RL_SCRIPTS[algo]
    run_args = script.Args(env_id=ENV, seed=seed, time_budget_seconds=max(seconds, 1.0), out=str(out / f"{algo}_s{seed}"),
                           train_eval_episodes=1, curve_points=1, curve_episodes=1)
    result = script.train(run_args)
    model = (SAC if algo == "sac" else PPO).load(result.model_path, device="cpu")
    return {"policy": algo, "seed": seed, **report(model), "FLOPs": result.flops, "wall s": result.wall_seconds}


def format_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table of :data:`COLUMNS`."""
    def cell(column: str, value: Any) -> str:
        if column in ("policy", "seed", "FLOPs"):
            return str(value)
        return f"{value:.1f}" if column.startswith("min charge") or column == "wall s" else f"{value:.3f}"

    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(cell(c, row[c]) for c in COLUMNS) + " |" for row in rows]
    return "\n".join(lines)


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """The rows as CSV (the :data:`COLUMNS`), written to a temporary file and renamed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    partial.replace(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="MENTOR (and RL) seeds FIRST .. FIRST+K-1")
    parser.add_argument("--first-seed", type=int, default=0, help="the first seed (to split seeds over processes)")
    parser.add_argument("--generations", type=int, default=None, help="MENTOR generations per seed (default: the preset's)")
    parser.add_argument("--population", type=int, default=None, help="population size (default: the preset's)")
    parser.add_argument("--episodes-per-genome", type=int, default=None, help="default: the preset's")
    parser.add_argument("--n-workers", type=int, default=None, help="MENTOR's evaluation workers (default: one per core)")
    parser.add_argument("--rl", action="store_true", help="also the RL algorithms at each seed's MENTOR wall time")
    parser.add_argument("--rl-seconds", type=float, default=None,
                        help="the RL budget in seconds instead (e.g. MENTOR's wall time measured alone on the machine)")
    parser.add_argument("--no-mentor", action="store_true", help="only the reference and the RL rows (with --rl-seconds)")
    parser.add_argument("--no-reference", action="store_true", help="leave out the reference controller's row")
    parser.add_argument("--rl-algos", nargs="+", choices=RL_ALGOS, default=list(RL_ALGOS), help="with --rl")
    parser.add_argument("--out", default="runs/solar_quality", help="folder for the RL runs")
    parser.add_argument("--csv", default=None, help="also write the rows to this CSV file")
    parser.add_argument("--save-models", default=None, help="save each seed's MENTOR model here (mentor_s<seed>.zip)")
    args = parser.parse_args(argv)
    if args.first_seed < 0:
        parser.error(f"--first-seed must be >= 0, got {args.first_seed}")
    if args.no_mentor and args.rl_seconds is None:
        parser.error("--no-mentor needs --rl-seconds (the RL budget is otherwise MENTOR's wall time)")
    if args.rl_seconds is not None and not args.rl_seconds > 0:
        parser.error(f"--rl-seconds must be > 0, got {args.rl_seconds}")
    for name in ("seeds", "generations"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")

    rows = [] if args.no_reference else [reference_row()]
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        wall = args.rl_seconds
        if not args.no_mentor:
            row, mentor_wall = mentor_row(seed, args)
            rows.append(row)
            wall = mentor_wall if wall is None else wall
        if args.rl:
            rows += [rl_row(algo, seed, wall, Path(args.out)) for algo in args.rl_algos]
        if args.csv:  # after every seed, so that a long run that is cut off keeps what it measured
            write_csv(rows, Path(args.csv))
    print(f"{ENV}: every scenario-day of {', '.join(SUITES)} once, fresh seeds\n")
    print(format_table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
