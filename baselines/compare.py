"""MENTOR vs PPO vs SAC on one task at the same env-step budget: one table, one plot,
one TensorBoard.

    python -m baselines.compare --env mentor/UGVNavigation-v0 \\
        --algos mentor-single,mentor-dual,ppo,sac --seeds 5 --budget-timesteps 50000 --out runs/compare_ugv

With ``--budget-seconds S`` every run also stops after ``S`` seconds of training (the
same :class:`baselines.callbacks.WallTimeBudget` for all): an equal-wall-time comparison,
``--budget-timesteps`` then being the cap.

The energy task (``mentor/SolarExploration-v1``) is compared the same way, its train
suite for training and its report suites (``train``, ``validation``, ``unseen``) for evaluation::

    python -m baselines.compare --env mentor/SolarExploration-v1 \\
        --algos mentor,ppo,sac,ppo-lag,reference --seeds 5 --budget-timesteps 500000 --out runs/compare_solar

with task completion and the share of episodes that kept the battery constraint beside
the success rate (``is_success``), and ``reference``, the hand-written controller
(:mod:`baselines.solar_reference`), evaluated untrained. ``ppo-lag`` (PPO-Lagrangian,
:mod:`baselines.ppo_lag`) runs on envs that report a per-step ``info["cost"]`` and is
skipped, with a message, on the others.

For every algorithm and seed ``0 .. seeds-1``: train with the budget (each algorithm
stops at its first update boundary past it; the steps it really used are reported),
time the training (learning-curve evaluations excluded), save the final model, evaluate
it on the train and unseen suites (benchmarks: fresh seeds) through the one rule,
:func:`baselines.suites.evaluate_suites`, and measure its size
(:func:`baselines.policy_size.policy_size`). Writes to ``--out``:

* ``summary.md`` / ``summary.csv``: one row per algorithm, mean and std over seeds;
* ``runs.csv``: one row per (algorithm, seed); ``curves.csv`` and ``curves.png``: the
  learning curves (evaluation return vs env steps, mean and std over seeds);
* ``tensorboard/<algo>_s<seed>_1/``: every run in one TensorBoard folder;
  ``models/<algo>_s<seed>.zip``: the final models.

:func:`register` adds this CLI to ``mentor`` as ``mentor compare`` (the entry point
``compare`` of the ``mentor.commands`` group, in ``pyproject.toml``).
"""

from __future__ import annotations

import argparse
import json
import platform
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines import ppo, ppo_lag, sac
from baselines.callbacks import HyperparameterTextCallback, SeededCurveCallback, training_callbacks
from baselines.common import (
    HYPERPARAMS_DIR,
    RunResult,
    configure_torch,
    finish_run,
    load_hyperparameters,
    print_result,
)
from baselines.compare_tables import curve_rows, markdown_table, plot_curves, run_metrics, summarize, write_csv
from baselines.solar_reference import SolarReferenceController
from baselines.suites import NAVIGATION_ENV_KWARGS, check_train_suite, train_env_kwargs
from mentor_envs.catalog import is_navigation_env
from mentor_trainer.evaluation.assessment import parse_env_kwargs
from mentor_trainer.presets import get_preset, resolve_preset
from mentor_trainer.run.directory import write_json, write_text_atomic

#: ``mentor``: MENTOR on its preset's own schedule and objectives (``mentor.yml``'s
#: preset; ``tuned-solar``: the multi schedule on tasks and map under the battery
#: constraint); ``mentor-single`` / ``-dual`` / ``-multi``: that schedule; ``ppo-lag``:
#: PPO-Lagrangian under ``ppo-lag.yml``'s cost limit (envs that report ``info["cost"]``);
#: ``reference``: the env's hand-written controller (:data:`REFERENCE_CONTROLLERS`), no training.
ALGOS = ("mentor-single", "mentor-dual", "mentor-multi", "mentor", "ppo", "sac", "ppo-lag", "reference")

#: The single-run script of each RL algorithm (``Args``, ``train``).
RL_SCRIPTS = {"ppo": ppo, "sac": sac, "ppo-lag": ppo_lag}

#: The hand-written controller of each env that has one: ``reference`` runs it untrained.
#: A controller is made for the env it runs on (``for_env``: its observation layout and settings).
REFERENCE_CONTROLLERS = {"mentor/SolarExploration-v1": SolarReferenceController,
                         "mentor/SolarExploration-v0": SolarReferenceController}


# --- which algorithms apply where -----------------------------------------------------------
def mentor_schedule(algo: str, env_id: str, preset: str | None = None) -> tuple[str, list[str]]:
    """MENTOR's ``schedule`` and ``objectives`` for ``algo`` (the thesis's schedules,
    ``docs/method.md``), ``preset`` the (resolved) preset of ``mentor.yml``.

    Navigation: single stage on performance ``f``; dual stage, or multi, on (performance,
    experience gain). Other envs: single stage on the episode return; multi on the
    preset's objectives. ``mentor``: the preset's own schedule and objectives (where the
    preset names none, the single stage above). Constraints are always the preset's.
    """
    own = list(get_preset(preset, env_id).objectives or ())
    if algo == "mentor" and own:
        return get_preset(preset, env_id).schedule or "single", own
    if not is_navigation_env(env_id):
        if algo == "mentor-multi":
            return "multi", own
        return "single", ["return"]
    if algo in ("mentor-dual", "mentor-multi"):
        return algo.removeprefix("mentor-"), ["performance", "experience"]
    return "single", ["performance"]


def mentor_preset(env_id: str, hyperparams: str | Path | None = None) -> str | None:
    """The resolved preset of ``env_id``'s entry in ``<hyperparams>/mentor.yml``."""
    return resolve_preset(load_hyperparameters("mentor", env_id, hyperparams).get("preset"), env_id)


def skip_reason(algo: str, env_id: str, preset: str | None = None) -> str | None:
    """Why ``algo`` does not run on ``env_id`` (``None``: it runs); ``preset``: MENTOR's
    (resolved) preset, which says what ``mentor-multi`` optimises off navigation."""
    if algo not in ALGOS:
        raise ValueError(f"algos: unknown algorithm {algo!r}; choose from {', '.join(ALGOS)}")
    if algo == "reference" and env_id not in REFERENCE_CONTROLLERS:
        return f"no hand-written reference controller for this env (there is one for {', '.join(REFERENCE_CONTROLLERS)})"
    if algo == "mentor-multi" and not is_navigation_env(env_id) and len(get_preset(preset, env_id).objectives or ()) < 2:
        return f"the multi schedule needs two objectives; MENTOR's preset {preset!r} names fewer"
    if algo == "sac":
        env = gym.make(env_id)
        continuous = isinstance(env.action_space, gym.spaces.Box)
        env.close()
        if not continuous:
            return "SAC needs a continuous action space"
    if algo == "mentor-dual" and not is_navigation_env(env_id):
        return "the dual stage needs the navigation objectives (performance, experience gain)"
    if algo == "ppo-lag":
        try:
            ppo_lag.check_reports_cost(env_id)
        except ValueError as error:
            return str(error)
    return None


# --- one run ----------------------------------------------------------------------------------
def train_mentor(
    algo: str,
    env_id: str,
    seed: int,
    budget: int,
    *,
    budget_seconds: float | None = None,
    tensorboard_log: Path,
    model_path: Path,
    hyperparams: str | Path,
    eval_episodes: int,
    train_eval_episodes: int | None,
    curve_points: int,
    curve_episodes: int,
    env_kwargs: dict[str, Any] | None = None,
) -> RunResult:
    """Train MENTOR (single or dual stage) with the budget (env steps, and seconds of
    training when ``budget_seconds`` is given) and evaluate it; ``env_kwargs`` go to every env."""
    from mentor_trainer import MENTOR

    settings = load_hyperparameters("mentor", env_id, hyperparams)
    preset = settings.pop("preset", None)
    schedule, objectives = mentor_schedule(algo, env_id, resolve_preset(preset, env_id))
    implied = get_preset(preset, env_id).env_kwargs or {}
    changed = {k: v for k, v in implied.items() if NAVIGATION_ENV_KWARGS.get(k, object()) != v}
    if changed:
        # The env is the comparison's, the same for every algorithm: a MENTOR preset must not change it.
        raise ValueError(
            f"mentor.yml: preset {preset!r} changes the env ({changed}); the comparison gives every algorithm the "
            "same env: use a thesis preset and pass these as --env-kwargs"
        )
    model = MENTOR(
        env_id,
        preset=preset,
        schedule=schedule,
        objectives=objectives,
        seed=seed,
        env_kwargs=train_env_kwargs(env_id, env_kwargs),
        tensorboard_log=str(tensorboard_log),
        **settings,
    )
    curve, callbacks = training_callbacks(env_id, budget, budget_seconds, curve_points, curve_episodes, env_kwargs)
    table = HyperparameterTextCallback(
        {"algo": algo, "preset": preset, "schedule": schedule, "objectives": objectives, "env_kwargs": env_kwargs or {},
         **model.config.to_dict()}
    )
    try:
        started = time.perf_counter()
        # max_seconds puts the dual stage's switch at stage1_fraction of the time budget (the
        # step cap is then rarely reached); the WallTimeBudget callback stops it as it stops RL.
        model.learn(
            total_timesteps=budget, callback=[table, *callbacks], tb_log_name=f"{algo}_s{seed}", max_seconds=budget_seconds
        )
        wall_seconds = time.perf_counter() - started - curve.eval_seconds
        model.save(model_path)
        return finish_run(
            algo,
            env_id,
            seed,
            model,
            wall_seconds=wall_seconds,
            curve=curve,
            model_path=model_path,
            eval_episodes=eval_episodes,
            train_eval_episodes=train_eval_episodes,
            env_kwargs=env_kwargs,
        )
    finally:
        model.close()


def run_reference(
    env_id: str, seed: int, *, eval_episodes: int, train_eval_episodes: int | None, curve_episodes: int,
    env_kwargs: dict[str, Any] | None = None,
) -> RunResult:
    """Evaluate ``env_id``'s hand-written controller as a trained model is evaluated: the
    same suites, no training (0 env steps, 0 s), a learning curve of one point, no model file."""
    probe = gym.make(env_id, **(env_kwargs or {}))
    controller = REFERENCE_CONTROLLERS[env_id].for_env(probe)
    probe.close()
    curve = SeededCurveCallback(env_id, eval_freq=1, n_episodes=curve_episodes, env_kwargs=env_kwargs)
    curve.points.append((0, *curve.point(controller)))
    return finish_run(
        "reference", env_id, seed, controller, wall_seconds=0.0, curve=curve, model_path="",
        eval_episodes=eval_episodes, train_eval_episodes=train_eval_episodes, env_kwargs=env_kwargs,
        notes="hand-written rule (baselines/solar_reference.py), not trained; no network: 0 parameters, 0 FLOPs",
    )


def train_one(
    algo: str, env_id: str, seed: int, args: argparse.Namespace, out: Path, env_kwargs: dict[str, Any] | None = None
) -> RunResult:
    """Train and evaluate one (algorithm, seed) with the budget of ``args``, every env made
    with ``env_kwargs`` too."""
    tensorboard_log = out / "tensorboard"
    models = out / "models"
    models.mkdir(parents=True, exist_ok=True)
    common = dict(
        eval_episodes=args.eval_episodes,
        train_eval_episodes=args.train_eval_episodes,
        curve_points=args.curve_points,
        curve_episodes=args.curve_episodes,
    )
    if algo == "reference":
        return run_reference(env_id, seed, eval_episodes=args.eval_episodes,
                             train_eval_episodes=args.train_eval_episodes, curve_episodes=args.curve_episodes,
                             env_kwargs=env_kwargs)
    if algo.startswith("mentor"):
        return train_mentor(
            algo,
            env_id,
            seed,
            args.budget_timesteps,
            budget_seconds=args.budget_seconds,
            tensorboard_log=tensorboard_log,
            model_path=models / f"{algo}_s{seed}.zip",
            hyperparams=args.hyperparams,
            env_kwargs=env_kwargs,
            **common,
        )
    script = RL_SCRIPTS[algo]
    run_args = script.Args(
        env_id=env_id,
        seed=seed,
        total_timesteps=args.budget_timesteps,
        time_budget_seconds=args.budget_seconds,
        out=str(out / "runs" / f"{algo}_s{seed}"),
        tensorboard_log=str(tensorboard_log),
        tb_log_name=f"{algo}_s{seed}",
        hyperparams=str(args.hyperparams),
        torch_threads=args.torch_threads,
        env_kwargs=json.dumps(env_kwargs) if env_kwargs else None,
        train_suite=getattr(args, "train_suite", "train"),
        **common,
    )
    result = script.train(run_args)
    target = models / f"{algo}_s{seed}.zip"
    Path(result.model_path).replace(target)
    result.model_path = str(target)
    write_json(Path(run_args.out) / "result.json", result.to_dict())
    return result


# --- CLI --------------------------------------------------------------------------------------
def add_compare_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The comparison's options (shared by ``python -m baselines.compare`` and ``mentor compare``)."""
    parser.add_argument("--env", required=True, help="env id, e.g. mentor/UGVNavigation-v0 or Pendulum-v1")
    parser.add_argument("--algos", default="mentor-single,mentor-dual,ppo,sac", help=f"comma-separated, from {', '.join(ALGOS)}")
    parser.add_argument("--seeds", type=int, default=5, help="runs per algorithm, seeds 0 .. N-1")
    parser.add_argument("--budget-timesteps", type=int, required=True, help="env steps of training per run")
    parser.add_argument(
        "--budget-seconds", type=float, default=None,
        help="also stop each run after this many seconds of training (curve evaluations excluded): "
        "an equal-wall-time comparison, with --budget-timesteps as the cap",
    )
    parser.add_argument("--out", default=None, help="output folder (default runs/compare/<env>)")
    parser.add_argument("--eval-episodes", type=int, default=50, help="final-evaluation episodes on benchmarks")
    parser.add_argument("--train-eval-episodes", type=int, default=None, help="evaluate only the first N train scenarios")
    parser.add_argument("--curve-points", type=int, default=10, help="learning-curve evaluations per run")
    parser.add_argument("--curve-episodes", type=int, default=10, help="episodes per learning-curve point")
    parser.add_argument("--hyperparams", default=str(HYPERPARAMS_DIR),
                        help="folder with ppo.yml, sac.yml, ppo-lag.yml, mentor.yml "
                        "(a file it lacks comes from the default folder)")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch threads for every algorithm (0: default)")
    parser.add_argument(
        "--env-kwargs", default=None,
        help="JSON keyword arguments of every env (training, curves, suites), the same for all algorithms, "
        "e.g. '{\"rotate_range\": [-1.5708, 1.5708], \"translate_range\": [0.1, 1.0]}'",
    )
    parser.add_argument(
        "--train-suite", default="train",
        help="navigation: the suite PPO and SAC train on (train, train-large or validation; default train); "
        "MENTOR's suites are its hyperparameters' (episodes from train, refinement_scenarios)",
    )
    return parser


def _validate(args: argparse.Namespace) -> tuple[list[str], dict[str, Any]]:
    """The algorithms and the env kwargs of ``args``, or a ``ValueError`` naming the bad option."""
    algos = [a.strip() for a in args.algos.split(",") if a.strip()]
    if not algos:
        raise ValueError("algos must name at least one algorithm")
    for name in ("seeds", "budget_timesteps", "eval_episodes", "curve_points", "curve_episodes"):
        if getattr(args, name) < 1:
            raise ValueError(f"{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if args.budget_seconds is not None and not (np.isfinite(args.budget_seconds) and args.budget_seconds > 0):
        raise ValueError(f"budget-seconds must be a positive number of seconds, got {args.budget_seconds}")
    try:
        gym.spec(args.env)
    except gym.error.Error as error:
        raise ValueError(f"env: unknown env id {args.env!r} ({error})") from error
    env_kwargs = parse_env_kwargs(getattr(args, "env_kwargs", None))
    if "scenarios" in env_kwargs:
        raise ValueError("--env-kwargs must not set scenarios: every algorithm trains on the train suite (PPO and "
                         "SAC: --train-suite) and is evaluated on the train, unseen and unseen-large suites")
    train_suite = getattr(args, "train_suite", "train")
    check_train_suite(args.env, train_suite)
    if train_suite != "train" and any(a.startswith("mentor") for a in algos):
        # MENTOR runs every genome on every scenario of its training suite: 800 would make
        # each generation ten times dearer; its refinement takes a suite of its own instead.
        raise ValueError(f"train-suite {train_suite!r} applies to ppo and sac; MENTOR trains on the train suite "
                         "(give its refinement more layouts with refinement_scenarios in mentor.yml)")
    return algos, env_kwargs


def run_compare(args: argparse.Namespace, command: str | None = None) -> int:
    """Entry point for a CLI (``mentor compare``): run :func:`compare_algorithms`, return 0.

    ``command`` is the command line the summary quotes; default: ``args.command_line``
    where the CLI sets it (``mentor``'s does), else ``sys.argv``.
    """
    compare_algorithms(args, command or getattr(args, "command_line", None))
    return 0


def register(commands: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``compare`` to a CLI's subcommands (``mentor compare``; see ``mentor_trainer.cli``):
    this module's options, ``func`` set to :func:`run_compare`."""
    parser = commands.add_parser(
        "compare", help="MENTOR vs PPO/SAC at the same env-step budget (table + curves)",
        description=" ".join(__doc__.split("\n\n")[0].split()),
    )
    add_compare_arguments(parser)
    parser.set_defaults(func=run_compare)
    return parser


def compare_algorithms(args: argparse.Namespace, command: str | None = None) -> list[dict[str, Any]]:
    """Run the comparison described by ``args``; write and print the table; return its rows."""
    algos, env_kwargs = _validate(args)
    configure_torch(args.torch_threads)
    out = Path(args.out or Path("runs") / "compare" / args.env.replace("/", "_"))
    out.mkdir(parents=True, exist_ok=True)
    preset = mentor_preset(args.env, args.hyperparams) if any(a.startswith("mentor") for a in algos) else None
    skipped = {a: reason for a in algos if (reason := skip_reason(a, args.env, preset))}
    for algo, reason in skipped.items():
        print(f"compare: skipping {algo} on {args.env}: {reason}")
    results: list[RunResult] = []
    for algo in (a for a in algos if a not in skipped):
        for seed in range(args.seeds):
            result = train_one(algo, args.env, seed, args, out, env_kwargs)
            print_result(result)
            results.append(result)
    if not results:
        raise ValueError(f"none of the algorithms {algos} runs on {args.env}")

    rows = summarize(results)
    write_csv(out / "summary.csv", rows)
    write_csv(out / "runs.csv", [{"algo": r.algo, "seed": r.seed, **run_metrics(r), "notes": r.notes} for r in results])
    write_csv(out / "curves.csv", curve_rows(results))
    write_json(out / "runs.json", [r.to_dict() for r in results])
    plot_curves(results, out / "curves.png", f"{args.env}, budget {budget_text(args)}")
    table = markdown_table(rows)
    command = command or " ".join(shlex.quote(a) for a in [Path(sys.argv[0]).name, *sys.argv[1:]])
    notes = [f"- {row['algo']}: {row['notes']}" for row in rows if row["notes"]]
    notes += [f"- {algo}: not run ({reason})" for algo, reason in skipped.items()]
    env_line = (f"Every env (all algorithms, training and evaluation) made with `{json.dumps(env_kwargs)}`.\n\n"
                if env_kwargs else "")
    train_suite = getattr(args, "train_suite", "train")
    if train_suite != "train":
        env_line += (f"PPO and SAC trained on the `{train_suite}` suite; the evaluation is on the usual suites.\n\n")
    write_text_atomic(out / "summary.md",
        f"# {args.env}: MENTOR vs RL at {budget_text(args)}\n\n"
        f"```\n{command}\n```\n\n"
        f"Machine: {platform.machine()}, {_cpu_count()} CPU cores, torch threads {args.torch_threads}; "
        f"{time.strftime('%Y-%m-%d')}. Mean ± std over seeds 0..{args.seeds - 1}.\n\n"
        f"{env_line}{table}\n\n" + ("\n".join(notes) + "\n\n" if notes else "") + "![learning curves](curves.png)\n"
    )
    print(table)
    return rows


def budget_text(args: argparse.Namespace) -> str:
    """The budget in words, for titles."""
    steps = f"{args.budget_timesteps:,} env steps"
    if args.budget_seconds is None:
        return steps
    return f"{args.budget_seconds:g} s of training (at most {steps})"


def _cpu_count() -> int:
    import os

    return os.cpu_count() or 1


def build_parser() -> argparse.ArgumentParser:
    return add_compare_arguments(argparse.ArgumentParser(prog="compare", description=__doc__.splitlines()[0]))


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    try:
        compare_algorithms(args, command="python -m baselines.compare " + " ".join(shlex.quote(a) for a in argv))
    except ValueError as error:
        print(f"compare: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
