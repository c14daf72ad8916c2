"""The ``mentor`` command line: ``mentor train``, ``evaluate``, ``plot`` and ``compare``.

``mentor train`` evolves a controller, saves ``model.zip``, ``history.json`` and
``generations.jsonl`` in the run directory (TensorBoard logs beside them), then replays
the best genome on fresh seeds -- or, for a navigation env, on every scenario of its
train and unseen suites -- and prints the result. ``mentor evaluate MODEL`` does the
replay alone; ``mentor plot RUN_DIR`` draws the thesis's figures from a run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from mentor_trainer.presets import PRESET_GENERATIONS, TUNED_PRESET_OF_ENV, resolve_preset

DEFAULT_ENV = "LunarLander-v3"
DEFAULT_GENERATIONS = 60
#: The preset each env trains with unless --preset says otherwise (``--preset thesis``:
#: the thesis's tables and action ranges; ``--preset default``: MENTOR's defaults): the
#: settings measured best here (docs/results.md). For the robots that is the thesis's
#: hyperparameters on narrower moves, which the saved model's env kwargs keep.
ENV_PRESETS = dict(TUNED_PRESET_OF_ENV)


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


def parse_env_kwargs(text: str | None, argument: str = "--env-kwargs") -> dict[str, Any]:
    """A JSON object of env keyword arguments from the command line (``None`` or ``""``: none).

    Navigation envs take pairs as JSON lists: ``'{"rotate_range": [-1.5708, 1.5708]}'``.

    :raises ValueError: naming ``argument`` when the text is not a JSON object.
    """
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"{argument} must be a JSON object such as '{{\"sensor_noise\": 0.01}}', got {text!r} ({error})") from None
    if not isinstance(value, dict):
        raise ValueError(f"{argument} must be a JSON object of keyword arguments, got {text!r}")
    return value


def _import_env_packages() -> None:
    import mentor_envs  # noqa: F401  (registers mentor/... ids)


def _suite_size(env_id: str, env_kwargs: dict[str, Any]) -> int:
    import gymnasium as gym

    env = gym.make(env_id, **env_kwargs)
    try:
        suite = getattr(env.unwrapped, "scenarios", None)
        return 0 if suite is None else len(suite)
    finally:
        env.close()


def assess(
    model: Any, env_id: str, env_kwargs: dict[str, Any] | None, episodes: int, suites: list[str]
) -> dict[str, Any]:
    """Replay ``model`` on fresh seeds, or on every scenario of each named suite.

    ``env_kwargs=None`` takes the model's own (``model.env_kwargs``) without its suite.
    """
    from mentor_trainer.assessment import evaluate_seeded, fresh_seeds

    if env_kwargs is None:
        env_kwargs = {k: v for k, v in getattr(model, "env_kwargs", {}).items() if k != "scenarios"}

    if _suite_size(env_id, env_kwargs) == 0:
        result = evaluate_seeded(model, env_id, fresh_seeds(episodes), env_kwargs=env_kwargs)
        return {k: round(v, 3) for k, v in result.summary().items()}
    report = {}
    for suite in suites:
        kwargs = {**env_kwargs, "scenarios": suite}
        n = _suite_size(env_id, kwargs)
        result = evaluate_seeded(
            model,
            env_id,
            fresh_seeds(n),
            env_kwargs=kwargs,
            scenarios=list(range(n)),
            info_keys=("is_success", "performance"),
        )
        report[suite] = {k: round(v, 3) for k, v in result.summary().items()}
    return report


def _train(args: argparse.Namespace) -> int:
    _import_env_packages()
    from mentor_trainer import MENTOR

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    hyperparameters = _parse_hyperparameters(args.set or [])
    env_kwargs = parse_env_kwargs(args.env_kwargs)
    objectives = args.objectives.split(",") if args.objectives else None
    if objectives is None and _suite_size(args.env, env_kwargs):
        objectives = ["performance", "experience"] if args.schedule == "dual" else ["performance"]
    if args.preset is None and args.env in ENV_PRESETS:
        args.preset = ENV_PRESETS[args.env]
    args.preset = resolve_preset(args.preset, args.env)
    generations = args.generations
    if generations is None:
        generations = PRESET_GENERATIONS.get(args.preset or "", DEFAULT_GENERATIONS)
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
        (out / "history.json").write_text(json.dumps(model.history, indent=1))
        result = assess(model, args.env, None, args.eval_episodes, ["train", "unseen", "unseen-large"])
    finally:
        model.close()
    summary = {
        "env": args.env,
        "schedule": args.schedule,
        "preset": model.preset,
        "generations": model.generation,
        "env_steps": int(model.num_timesteps),
        "validation_env_steps": int(model.validation_timesteps),
        "train_seconds": round(train_seconds, 1),
        "model": str(path),
        "evaluation": result,
    }
    print(json.dumps(summary, indent=1))
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    _import_env_packages()
    from mentor_trainer import MENTOR
    model = MENTOR.load(args.model, env=args.env, n_workers=0)
    env = args.env or model.env_id
    try:
        result = assess(model, env, None, args.episodes, [args.scenarios])
    finally:
        model.close()
    print(json.dumps({"env": env, "evaluation": result}, indent=1))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mentor", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)

    train = commands.add_parser("train", help="evolve a controller, save it, evaluate it on fresh seeds")
    train.add_argument("--env", default=DEFAULT_ENV, help=f"Gymnasium env id (default {DEFAULT_ENV})")
    train.add_argument("--preset", default=None, help="hyperparameter preset: thesis or tuned (the env's thesis or measured preset), "
                       "default (MENTOR's defaults) or a name such as thesis-lunarlander "
                       f"(default: tuned for {', '.join(ENV_PRESETS)}; the robots' tuned presets narrow the moves)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--schedule", choices=("single", "dual"), default="single")
    train.add_argument("--objectives", default=None,
                       help="comma-separated objectives (default: return; performance[,experience] for navigation)")
    train.add_argument("--env-kwargs", default=None, help='JSON keyword arguments for the env, e.g. \'{"sensor_noise": 0.01}\'')
    train.add_argument("--generations", type=int, default=None,
                       help=f"generations (default: the preset's, else {DEFAULT_GENERATIONS})")
    train.add_argument("--total-timesteps", type=int, default=None, help="env-step budget (overrides --generations)")
    train.add_argument("--max-seconds", type=float, default=None,
                       help="also stop after this many seconds of training (the dual stage then switches at "
                       "stage1_fraction of them, or of the generations or steps, whichever comes first)")
    train.add_argument("--out", default="runs/mentor", help="run directory")
    train.add_argument("--eval-episodes", type=int, default=100)
    train.add_argument("--set", nargs="*", metavar="NAME=VALUE", help="hyperparameters, e.g. population_size=200")
    train.add_argument("--verbose", type=int, default=0)
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.set_defaults(func=_train)

    evaluate = commands.add_parser("evaluate", help="replay a saved model on fresh seeds")
    evaluate.add_argument("model")
    evaluate.add_argument("--env", default=None, help="env id (default: the one it was trained on)")
    evaluate.add_argument("--episodes", type=int, default=100)
    evaluate.add_argument("--scenarios", default="unseen", help="suite for navigation envs: train, validation, unseen or unseen-large")
    evaluate.set_defaults(func=_evaluate)

    from mentor_trainer.plotting import add_plot_arguments

    add_plot_arguments(commands.add_parser("plot", help="draw the figures of a run directory (PNG)"))

    from baselines.compare import add_compare_arguments, run_compare

    compare = commands.add_parser("compare", help="MENTOR vs PPO/SAC at the same env-step budget (table + curves)")
    add_compare_arguments(compare)
    compare.set_defaults(func=lambda args: run_compare(args, command="mentor " + " ".join(sys.argv[1:])))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ValueError as error:
        print(f"mentor: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
