"""The ``mentor`` command line: ``mentor train``, ``evaluate``, ``plot`` and ``export``, plus
the commands other packages add (``mentor compare``, from ``baselines``).

``mentor train`` evolves a controller, saves ``model.zip``, ``history.json`` and
``generations.jsonl`` in the run directory (TensorBoard logs beside them), then replays
the best genome on fresh seeds -- or, for a navigation env, on every scenario of its
train and unseen suites -- and prints the result. ``mentor evaluate MODEL`` does the
replay alone; ``mentor plot RUN_DIR`` draws the thesis's figures from a run; ``mentor
export MODEL`` writes the policy as an ONNX or ``.pt2`` file (docs/export.md).

Other packages add commands through the entry-point group :data:`COMMAND_GROUP`: an
entry point ``NAME = "module:register"`` names a function ``register(subparsers)`` that
adds the ``NAME`` parser and sets its ``func`` (called with the parsed arguments, it
returns the exit status). An entry point is loaded only when the command line names it,
or to list every command (``mentor --help``), so ``mentor train`` never imports it.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from collections.abc import Sequence
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import Any

from mentor_envs.catalog import training_objectives
from mentor_trainer.evaluation.assessment import OUTCOMES, assess, parse_env_kwargs
from mentor_trainer.presets import get_preset, preset_records, resolve_preset
from mentor_trainer.run.directory import write_json
from mentor_trainer.run.schedule import SCHEDULES

#: The entry-point group of the commands other packages add to ``mentor``.
COMMAND_GROUP = "mentor.commands"
BUILTIN_COMMANDS = ("train", "evaluate", "plot", "export")

DEFAULT_ENV = "LunarLander-v3"
#: The full run of a preset that records no generation count of its own (its ``generations``).
DEFAULT_GENERATIONS = 60
#: What ``mentor train`` runs by default for the presets that have one (their
#: ``quick_generations``): a short budget, to see the command work end to end; ``--full`` runs the
#: preset's full count instead. Presets without one run in full by default.
QUICK_GENERATIONS = {name: p.quick_generations for name, p in preset_records().items()
                     if p.quick_generations is not None}
#: The preset each env trains with unless --preset says otherwise (``--preset thesis``:
#: the thesis's tables and action ranges; ``--preset default``: MENTOR's defaults): the
#: settings measured best here (docs/results.md). For the robots that is the thesis's
#: hyperparameters on narrower moves, which the saved model's env kwargs keep.
ENV_PRESETS = {p.env: name for name, p in preset_records().items() if p.family == "tuned"}
OUTCOME_WORDS = {"success": "success", "collision": "collision", "time_out": "time-out"}


def _parse_hyperparameters(pairs: list[str]) -> dict[str, Any]:
    values: dict[str, Any] = {}
    for pair in pairs:
        if "=" not in pair:
            raise SystemExit(f"--set expects NAME=VALUE, got {pair!r}")
        name, raw = pair.split("=", 1)
        try:
            values[name] = json.loads(raw)
        except json.JSONDecodeError:
            values[name] = raw
    return values


def full_generations(preset: str | None) -> int:
    """The generations of ``preset``'s full run (``mentor train --full``)."""
    return get_preset(preset).generations or DEFAULT_GENERATIONS


def default_generations(preset: str | None, full: bool = False) -> int:
    """The generations ``mentor train`` runs without ``--generations``: the quick budget of
    :data:`QUICK_GENERATIONS` where the preset has one and ``full`` is false, else the full run."""
    if not full and preset in QUICK_GENERATIONS:
        return QUICK_GENERATIONS[preset]
    return full_generations(preset)


# --- printing ---------------------------------------------------------------------------------
def _suite_lines(name: str, result: dict[str, Any]) -> list[str]:
    episodes = int(result["episodes"])
    line = f"  {name} ({episodes} episodes): mean return {result['mean_return']:.1f} +- {result['std_return']:.1f}"
    # The env's own final-info means (success rate, performance, task completion, ...).
    for key, value in result.items():
        if key.startswith("mean_") and key not in ("mean_return", "mean_length"):
            line += f", {key.removeprefix('mean_').replace('_', ' ')} {value:.3f}"
    if "constraint_held" in result:
        line += f", constraint held {result['constraint_held']:.0%}"
    lines = [line]
    if "outcomes" in result:
        counts, shares = result["outcomes"], result["outcome_shares"]
        lines.append("    " + ", ".join(f"{OUTCOME_WORDS[k]} {counts[k]} ({shares[k]:.0%})" for k in OUTCOMES))
    return lines


def format_evaluation(result: dict[str, Any]) -> list[str]:
    """Lines of an :func:`mentor_trainer.evaluation.assessment.assess` report (one block per suite)."""
    if "episodes" in result:  # fresh seeds of a Gymnasium task
        return _suite_lines("fresh seeds", result)
    return [line for name, suite in result.items() for line in _suite_lines(name, suite)]


def _print_train_report(summary: dict[str, Any], out: Path, full: int | None = None) -> None:
    validation = summary["validation_env_steps"]
    print(
        f"{summary['env']}, " + (f"preset {summary['preset']}" if summary["preset"] else "MENTOR's defaults")
        + f", {summary['schedule']} stage: {summary['generations']} generations, "
        f"{summary['env_steps']:,} env steps" + (f" (+ {validation:,} for the validation pick)" if validation else "")
        + f", {summary['train_seconds']:.1f} s of training"
    )
    print("evaluation of the policy:")
    for line in format_evaluation(summary["evaluation"]):
        print(line)
    print("written:")
    print(f"  model        {summary['model']}")
    print(f"  history      {summary['history']}  (per generation: {summary['generations_log']})")
    print(f"  TensorBoard  {summary['tensorboard']}")
    print("next:")
    print(f"  mentor evaluate {shlex.quote(summary['model'])}")
    print(f"  mentor plot {shlex.quote(str(out))}")
    print(f"  tensorboard --logdir {shlex.quote(summary['tensorboard'])}")
    if full is not None:
        print(f"  the same train command with --full: the preset's full {full} generations")


# --- commands -----------------------------------------------------------------------------------
def _train(args: argparse.Namespace) -> int:
    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_trainer import MENTOR

    if args.generations is not None and args.full:
        raise ValueError("--full runs the preset's full generation count; give it or --generations, not both")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    hyperparameters = _parse_hyperparameters(args.set or [])
    env_kwargs = parse_env_kwargs(args.env_kwargs)
    objectives = args.objectives.split(",") if args.objectives else None
    if objectives is None:
        objectives = training_objectives(args.env, args.schedule or "single")
    if args.preset is None and args.env in ENV_PRESETS:
        args.preset = ENV_PRESETS[args.env]
    args.preset = resolve_preset(args.preset, args.env)
    generations = args.generations
    if generations is None:
        generations = default_generations(args.preset, args.full)
    quick = args.generations is None and not args.total_timesteps and generations != full_generations(args.preset)
    model = MENTOR(
        args.env,
        preset=args.preset,
        objectives=objectives,
        schedule=args.schedule,
        seed=args.seed,
        env_kwargs=env_kwargs,
        tensorboard_log=str(out / "tensorboard"),
        run_dir=out,
        verbose=args.verbose,
        **hyperparameters,
    )
    started = time.perf_counter()
    try:
        budget = {"total_timesteps": args.total_timesteps} if args.total_timesteps else {"n_generations": generations}
        model.learn(**budget, max_seconds=args.max_seconds, progress_bar=not args.no_progress)
        train_seconds = time.perf_counter() - started
        path = model.save(out / "model.zip")
        history = out / "history.json"
        write_json(history, model.history)
        result = assess(model, args.env, None, args.eval_episodes)
    finally:
        model.close()
    summary = {
        "env": args.env,
        "schedule": model.schedule,
        "preset": model.preset,
        "generations": model.generation,
        "env_steps": int(model.num_timesteps),
        "validation_env_steps": int(model.validation_timesteps),
        "train_seconds": round(train_seconds, 1),
        "model": str(path),
        "history": str(history),
        "generations_log": str(out / "generations.jsonl"),
        "tensorboard": str(out / "tensorboard"),
        "evaluation": result,
    }
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        _print_train_report(summary, out, full_generations(args.preset) if quick else None)
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_trainer import MENTOR

    model = MENTOR.load(args.model, env=args.env, n_workers=0)
    env = args.env or model.env_id
    try:
        result = assess(model, env, None, args.episodes, [args.scenarios])
    finally:
        model.close()
    if args.json:
        print(json.dumps({"env": env, "evaluation": result}, indent=1))
    else:
        print(f"{env}, model {args.model}:")
        for line in format_evaluation(result):
            print(line)
    return 0


def _export(args: argparse.Namespace) -> int:
    import mentor_envs  # noqa: F401  (registers mentor/... ids)
    from mentor_trainer import MENTOR
    from mentor_trainer.export import FORMAT_SUFFIXES

    out = Path(args.out) if args.out else Path(args.model).with_suffix(FORMAT_SUFFIXES[args.format])
    model = MENTOR.load(args.model, n_workers=0)
    try:
        path = model.export(out, format=args.format)
    finally:
        model.close()
    print(f"wrote {path} ({args.format}; input 'observation', output 'action': docs/export.md)")
    return 0


# --- the parser ---------------------------------------------------------------------------------
def command_entry_points() -> dict[str, EntryPoint]:
    """The commands other packages add (entry-point group :data:`COMMAND_GROUP`), by name.

    :raises ValueError: for an entry point that takes a built-in command's name.
    """
    found: dict[str, EntryPoint] = {}
    for entry in entry_points(group=COMMAND_GROUP):
        if entry.name in BUILTIN_COMMANDS:
            raise ValueError(f"entry point {entry.value!r} of {COMMAND_GROUP} takes the built-in command {entry.name!r}")
        found.setdefault(entry.name, entry)
    return found


def _named_command(argv: Sequence[str] | None) -> str | None:
    """The command ``argv`` names (its first word that is not an option), if any."""
    for word in argv or ():
        if not word.startswith("-"):
            return word
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``mentor`` parser for ``argv``.

    The built-in commands are always there; a command of :data:`COMMAND_GROUP` is loaded
    when ``argv`` names it or names no built-in command (``mentor --help``, a typo);
    ``argv=None`` loads them all.
    """
    parser = argparse.ArgumentParser(
        prog="mentor", description="Train, evaluate, plot and export MENTOR runs, and the commands other packages add.",
        epilog=f"Commands besides train, evaluate, plot and export come from installed packages (entry-point group "
        f"{COMMAND_GROUP}; this project's own: compare). A command missing from an editable install appears "
        "after reinstalling it (pip install -e .).",
    )
    commands = parser.add_subparsers(dest="command", required=True)

    train = commands.add_parser(
        "train", help="evolve a controller, save it, evaluate it on fresh seeds",
        description="Evolve a controller, save it in --out and replay it on fresh seeds (navigation: on every "
        "scenario of the train and unseen suites). Without arguments: LunarLander-v3 with its tuned preset, "
        f"{QUICK_GENERATIONS['tuned-lunarlander']} generations (a few minutes); --full runs the preset's "
        f"{full_generations('tuned-lunarlander')}.",
    )
    train.add_argument("--env", default=DEFAULT_ENV, help=f"Gymnasium env id (default {DEFAULT_ENV})")
    train.add_argument("--preset", default=None,
                       help="hyperparameter preset: thesis or tuned (the env's thesis or measured preset), "
                       "default (MENTOR's defaults) or a name such as thesis-lunarlander "
                       f"(default: tuned for {', '.join(ENV_PRESETS)}; the robots' tuned presets narrow the moves)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--schedule", choices=SCHEDULES, default=None,
                       help="single, dual or multi (default: the preset's, else single)")
    train.add_argument("--objectives", default=None,
                       help="comma-separated objectives (default: return; performance[,experience] for navigation)")
    train.add_argument("--env-kwargs", default=None, help='JSON keyword arguments for the env, e.g. \'{"sensor_noise": 0.01}\'')
    quick = ", ".join(f"{name} {n}" for name, n in QUICK_GENERATIONS.items())
    train.add_argument("--generations", type=int, default=None,
                       help=f"generations (default: a quick run for the presets that have one ({quick}), else the "
                       f"preset's full count, {DEFAULT_GENERATIONS} for a preset without one)")
    train.add_argument("--full", action="store_true",
                       help="run the preset's full generation count instead of its quick one "
                       f"(tuned-lunarlander: {full_generations('tuned-lunarlander')})")
    train.add_argument("--total-timesteps", type=int, default=None, help="env-step budget (overrides --generations)")
    train.add_argument("--max-seconds", type=float, default=None,
                       help="also stop after this many seconds of training (the dual stage then switches at "
                       "stage1_fraction of them, or of the generations or steps, whichever comes first)")
    train.add_argument("--out", default="runs/mentor", help="run directory (default runs/mentor)")
    train.add_argument("--eval-episodes", type=int, default=100, help="fresh seeds of the final evaluation (default 100)")
    train.add_argument("--set", nargs="*", metavar="NAME=VALUE", help="hyperparameters, e.g. population_size=200")
    train.add_argument("--verbose", type=int, default=0)
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    train.set_defaults(func=_train)

    evaluate = commands.add_parser(
        "evaluate", help="replay a saved model on fresh seeds (navigation: on a suite, with its outcomes)")
    evaluate.add_argument("model")
    evaluate.add_argument("--env", default=None, help="env id (default: the one it was trained on)")
    evaluate.add_argument("--episodes", type=int, default=100, help="fresh seeds for an env without suites (default 100)")
    evaluate.add_argument("--scenarios", default="unseen",
                          help="suite for navigation envs: train, validation, unseen (default) or unseen-large; "
                          "every scenario runs once and the episodes are counted by outcome: success, collision, time-out")
    evaluate.add_argument("--json", action="store_true", help="print the result as one JSON object")
    evaluate.set_defaults(func=_evaluate)

    export = commands.add_parser(
        "export", help="write a saved model's policy as ONNX or a torch.export program (.pt2)",
        description="Write the best genome's policy, with the observation encoding and the action post-processing, "
        "as one file: input 'observation' float32 [batch, obs_dim], output 'action' (docs/export.md).")
    export.add_argument("model", help="a model.zip written by mentor train or MENTOR.save")
    export.add_argument("--format", choices=("onnx", "pt2"), default="onnx", help="onnx (default) or pt2")
    export.add_argument("--out", default=None, help="file to write (default: the model path with .onnx or .pt2)")
    export.set_defaults(func=_export)

    from mentor_trainer.figures import add_plot_arguments

    add_plot_arguments(commands.add_parser("plot", help="draw the figures of a run directory (PNG)"))

    named = _named_command(argv)
    load_all = argv is None or named not in BUILTIN_COMMANDS
    for name, entry in command_entry_points().items():
        if load_all or named == name:
            entry.load()(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser(argv).parse_args(argv)
        args.command_line = "mentor " + " ".join(shlex.quote(a) for a in argv)
        return int(args.func(args))
    except ValueError as error:
        print(f"mentor: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
