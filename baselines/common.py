"""What every baseline script and the comparison share besides the suites
(:mod:`baselines.suites`), the callbacks (:mod:`baselines.callbacks`) and the size rule
(:mod:`baselines.policy_size`):

* RL-Zoo-style hyperparameter files (:func:`load_hyperparameters`);
* a CleanRL-style CLI from a dataclass whose fields carry docstrings (:func:`parse_args`);
* the torch thread count (:func:`configure_torch`);
* one run's outcome (:class:`RunResult`, :func:`finish_run`, :func:`print_result`).
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import textwrap
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
import yaml

from baselines.callbacks import SeededCurveCallback
from baselines.policy_size import policy_size
from baselines.suites import SuiteResult, evaluate_suites

HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"


def load_hyperparameters(algo: str, env_id: str, directory: str | Path | None = None) -> dict[str, Any]:
    """The entry for ``env_id`` in ``<directory>/<algo>.yml`` (RL-Zoo layout: one top-level
    key per env id). ``policy_kwargs`` is a YAML mapping, not RL Zoo's Python string. A
    folder that lacks ``<algo>.yml`` takes it from the default folder
    (``baselines/hyperparams``), so a folder with one file changes one algorithm's settings.

    :raises ValueError: if the file (in both folders) or the entry is missing.
    """
    folder = Path(directory or HYPERPARAMS_DIR)
    if not folder.is_dir():
        raise ValueError(f"hyperparams: no folder {folder}")
    path = folder / f"{algo}.yml"
    if not path.is_file() and (HYPERPARAMS_DIR / f"{algo}.yml").is_file():
        path = HYPERPARAMS_DIR / f"{algo}.yml"
    if not path.is_file():
        raise ValueError(f"no hyperparameter file {path} for algo {algo!r}")
    entries = yaml.safe_load(path.read_text()) or {}
    if env_id not in entries:
        raise ValueError(f"{path} has no entry for env {env_id!r}; entries: {sorted(entries)}")
    return dict(entries[env_id])


def rl_zoo_schedules(hyperparameters: dict[str, Any]) -> dict[str, Any]:
    """``hyperparameters`` with RL Zoo's schedule strings made SB3 schedules: ``"lin_X"``
    (for ``learning_rate``, ``clip_range``, ...) is X decayed linearly to 0 over training,
    RL Zoo's ``linear_schedule`` (SB3's ``LinearSchedule(X, 0, 1)``).

    :raises ValueError: a ``lin_`` value whose rest is not a number.
    """
    from stable_baselines3.common.utils import LinearSchedule

    out = dict(hyperparameters)
    for key, value in hyperparameters.items():
        if isinstance(value, str) and value.startswith("lin_"):
            try:
                start = float(value[len("lin_"):])
            except ValueError:
                raise ValueError(f"hyperparameter {key}: {value!r} is not 'lin_<number>' (RL Zoo's linear "
                                 "schedule)") from None
            out[key] = LinearSchedule(start, 0.0, 1.0)
    return out



# --- CleanRL-style arguments ----------------------------------------------------------------
def field_docstrings(cls: type) -> dict[str, str]:
    """The string literal after each field of a dataclass (CleanRL's argument docs)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, following in zip(body, body[1:]):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(following, ast.Expr)
            and isinstance(following.value, ast.Constant)
            and isinstance(following.value.value, str)
        ):
            docs[node.target.id] = following.value.value.strip()
    return docs


def parse_args(cls: type, argv: Sequence[str] | None = None, description: str | None = None) -> Any:
    """Build an argparse CLI from a dataclass (``--field-name``, help from its docstring)."""
    hints = typing.get_type_hints(cls)
    docs = field_docstrings(cls)
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    for f in dataclasses.fields(cls):
        flag = "--" + f.name.replace("_", "-")
        kind = hints[f.name]
        options = [a for a in typing.get_args(kind) if a is not type(None)]
        base = options[0] if options else kind
        if base is bool:
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default, help=docs.get(f.name))
        else:
            parser.add_argument(flag, type=base, default=f.default, help=docs.get(f.name))
    return cls(**vars(parser.parse_args(argv)))


def configure_torch(threads: int) -> None:
    """Same torch thread count for every algorithm (the machine is shared)."""
    if threads > 0:
        torch.set_num_threads(threads)


# --- one run's outcome ----------------------------------------------------------------------
@dataclasses.dataclass
class RunResult:
    """One trained policy: budget used, cost, size, evaluation per suite, learning curve."""

    algo: str
    env_id: str
    seed: int
    env_steps: int
    wall_seconds: float  # training only: the learning-curve evaluations are not counted
    parameters: int
    flops: int
    suites: dict[str, SuiteResult]
    curve: list[tuple[int, float, float]]
    model_path: str
    notes: str = ""

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["curve"] = [list(p) for p in self.curve]
        return data


def finish_run(
    algo: str,
    env_id: str,
    seed: int,
    model: Any,
    *,
    wall_seconds: float,
    curve: SeededCurveCallback,
    model_path: str | Path,
    eval_episodes: int,
    train_eval_episodes: int | None = None,
    notes: str = "",
    env_kwargs: dict[str, Any] | None = None,
) -> RunResult:
    """Evaluate the final policy on every suite (envs made with ``env_kwargs``) and measure its size."""
    parameters, flops = policy_size(model)
    return RunResult(
        algo=algo,
        env_id=env_id,
        seed=seed,
        # MENTOR's validation pick steps the env too: its steps are reported with training's.
        env_steps=int(model.num_timesteps) + int(getattr(model, "validation_timesteps", 0)),
        wall_seconds=float(wall_seconds),
        parameters=parameters,
        flops=flops,
        suites=evaluate_suites(model, env_id, eval_episodes, train_eval_episodes, env_kwargs),
        curve=list(curve.points),
        model_path=str(model_path),
        notes=notes,
    )


def print_result(result: RunResult) -> None:
    """The evaluation, one line per suite, then the cost."""
    for suite in result.suites.values():
        print(
            f"{result.algo} {result.env_id} seed {result.seed} [{suite.suite}, {suite.episodes} episodes] "
            f"success {suite.success_rate:.2f}  performance {suite.mean_performance:.3f}  "
            f"return {suite.mean_return:.2f} +- {suite.std_return:.2f}"
        )
    print(
        f"{result.algo}: {result.env_steps} env steps in {result.wall_seconds:.1f} s; "
        f"policy {result.parameters} parameters, {result.flops} FLOPs; model {result.model_path}"
    )
