"""The ``mentor`` command line: ``mentor train`` and ``mentor evaluate``.

``mentor train`` evolves a controller, saves ``model.zip`` and ``history.json`` in the
run directory (TensorBoard logs beside them), then replays the best genome on fresh
seeds and prints the result. ``mentor evaluate MODEL`` does the replay alone.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

DEFAULT_ENV = "LunarLander-v3"
DEFAULT_GENERATIONS = 60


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


def _import_env_packages() -> None:
    import mentor_envs  # noqa: F401  (registers mentor/... ids)


def _train(args: argparse.Namespace) -> int:
    _import_env_packages()
    from mentor_trainer import MENTOR
    from mentor_trainer.assessment import evaluate_seeded, fresh_seeds

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    hyperparameters = _parse_hyperparameters(args.set or [])
    model = MENTOR(
        args.env,
        preset=args.preset,
        seed=args.seed,
        tensorboard_log=str(out / "tensorboard"),
        verbose=args.verbose,
        **hyperparameters,
    )
    started = time.perf_counter()
    try:
        if args.total_timesteps:
            model.learn(total_timesteps=args.total_timesteps, progress_bar=not args.no_progress)
        else:
            model.learn(n_generations=args.generations, progress_bar=not args.no_progress)
        train_seconds = time.perf_counter() - started
        path = model.save(out / "model.zip")
        (out / "history.json").write_text(json.dumps(model.history, indent=1))
        result = evaluate_seeded(model, args.env, fresh_seeds(args.eval_episodes))
    finally:
        model.close()
    summary = {
        "env": args.env,
        "generations": model.generation,
        "env_steps": int(model.num_timesteps),
        "train_seconds": round(train_seconds, 1),
        "model": str(path),
        **{k: round(v, 3) for k, v in result.summary().items()},
    }
    print(json.dumps(summary, indent=1))
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    _import_env_packages()
    from mentor_trainer import MENTOR
    from mentor_trainer.assessment import evaluate_seeded, fresh_seeds

    model = MENTOR.load(args.model, env=args.env, n_workers=0)
    env = args.env or model.env_id
    try:
        result = evaluate_seeded(model, env, fresh_seeds(args.episodes, offset=args.seed_offset))
    finally:
        model.close()
    print(json.dumps({"env": env, **{k: round(v, 3) for k, v in result.summary().items()}}, indent=1))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mentor", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)

    train = commands.add_parser("train", help="evolve a controller, save it, evaluate it on fresh seeds")
    train.add_argument("--env", default=DEFAULT_ENV, help=f"Gymnasium env id (default {DEFAULT_ENV})")
    train.add_argument("--preset", default=None, help="hyperparameter preset, e.g. thesis-lunarlander")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--generations", type=int, default=DEFAULT_GENERATIONS)
    train.add_argument("--total-timesteps", type=int, default=None, help="env-step budget (overrides --generations)")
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
    evaluate.add_argument("--seed-offset", type=int, default=0)
    evaluate.set_defaults(func=_evaluate)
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
