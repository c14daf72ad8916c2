"""What every baseline script and the comparison share.

* the train / unseen suites of an env and the one evaluation rule
  (:func:`evaluate_suites`, through :func:`mentor_trainer.assessment.evaluate_seeded`);
* RL-Zoo-style hyperparameter files (:func:`load_hyperparameters`);
* the learning-curve callback (:class:`SeededCurveCallback`) and the wall-time budget
  (:class:`WallTimeBudget`), which work for SB3 models (``on_step`` per env step) and
  MENTOR (``on_step`` per generation) alike;
* the policy-size rule (:func:`policy_size`: parameters and FLOPs of one forward pass);
* a CleanRL-style CLI from a dataclass whose fields carry docstrings.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import textwrap
import time
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import TensorBoardOutputFormat

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from baselines.features import ProximityExtractor
from mentor_envs.catalog import is_navigation_env, suite_size
from mentor_envs.layouts import BUILTIN_SUITES
from mentor_trainer.assessment import Assessment, evaluate_seeded, fresh_seeds
from mentor_trainer.genome import ACTIVATION_FLOPS
from mentor_trainer.spaces import PROXIMITY_FLOPS

HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"

#: Success for Gymnasium benchmarks, which report no ``is_success``: an episode return at
#: or above the threshold. LunarLander: its registered ``reward_threshold`` (200, "solved");
#: Pendulum has none registered, -200 is the usual "solved" mark (RL Zoo's plots).
SUCCESS_RETURN = {"LunarLander-v3": 200.0, "Pendulum-v1": -200.0}

#: Evaluation seed offsets: curve points and final evaluations never share seeds.
CURVE_SEED_OFFSET = 1_000_000


#: Observation of the navigation tasks for every algorithm: the thesis's network inputs
#: (sensors, signal, signal gradients; 11 for the UGV, 6 for the Swarm-robot), no pose.
#: MENTOR's navigation presets imply the same (mentor_trainer.presets.PRESET_ENV_KWARGS),
#: so all algorithms see the same observation; a preset that implies more (the tuned ones'
#: narrower moves) is refused by the comparison: pass those as ``--env-kwargs``, for all.
NAVIGATION_ENV_KWARGS: dict[str, Any] = {"include_pose": False}


def suite_env_kwargs(env_id: str, suite: str, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """``gymnasium.make`` kwargs for ``suite`` (``"train"`` / ``"unseen"``) of a navigation env,
    plus the user's ``env_kwargs`` (``--env-kwargs``; they win over the defaults, never
    over ``scenarios``)."""
    extra = dict(env_kwargs or {})
    if not is_navigation_env(env_id):
        return extra
    return {**NAVIGATION_ENV_KWARGS, **extra, "scenarios": suite}


#: The navigation suites every final policy is tested on, beside the train suite.
TEST_SUITES = ("unseen", "unseen-large")
#: Suites an RL baseline may train on (``--train-suite``): every built-in suite but the test ones.
TRAIN_SUITES = tuple(suite for suite in BUILTIN_SUITES if suite not in TEST_SUITES)


def check_train_suite(env_id: str, suite: str) -> None:
    """A ``ValueError`` naming ``train-suite`` unless ``suite`` is one to train on for ``env_id``."""
    if not is_navigation_env(env_id):
        if suite != "train":
            raise ValueError(f"train-suite applies to the navigation envs only; {env_id} trains on its own episodes, "
                             f"got {suite!r}")
        return
    if suite not in TRAIN_SUITES:
        raise ValueError(f"train-suite must be one of {TRAIN_SUITES} (the unseen suites are the test), got {suite!r}")


def train_env_kwargs(env_id: str, env_kwargs: dict[str, Any] | None = None, suite: str = "train") -> dict[str, Any]:
    """``gymnasium.make`` kwargs of the env every algorithm trains on (navigation: the train
    suite, or ``suite``), with the user's ``env_kwargs``."""
    return suite_env_kwargs(env_id, suite, env_kwargs)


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


# --- evaluation ---------------------------------------------------------------------------
@dataclasses.dataclass
class SuiteResult:
    """Outcome of one policy on one evaluation suite."""

    suite: str
    episodes: int
    success_rate: float
    mean_performance: float  # NaN for envs without a performance measure
    mean_return: float
    std_return: float

    @classmethod
    def from_assessment(cls, suite: str, result: Assessment, success_return: float | None) -> SuiteResult:
        if "is_success" in result.info and np.isfinite(result.info["is_success"]).all():
            success = result.info["is_success"]
        elif success_return is not None:
            success = (result.returns >= success_return).astype(float)
        else:
            success = np.full(len(result.returns), np.nan)
        performance = result.info.get("performance", np.full(len(result.returns), np.nan))
        return cls(
            suite=suite,
            episodes=len(result.returns),
            success_rate=float(np.mean(success)),
            mean_performance=float(np.mean(performance)),
            mean_return=result.mean_return,
            std_return=result.std_return,
        )


def evaluation_suites(
    env_id: str, n_episodes: int, train_episodes: int | None = None, env_kwargs: dict[str, Any] | None = None
) -> dict[str, dict[str, Any]]:
    """The suites every final policy is evaluated on, as ``evaluate_seeded`` arguments.

    Navigation: ``train`` (the training scenarios, one episode each; the first
    ``train_episodes`` only if given), ``unseen`` (the thesis's test: a held-out layout's
    10 pairs) and ``unseen-large`` (50 pairs on 5 more held-out layouts).
    Benchmarks: ``test``, ``n_episodes`` fresh seeds. Seeds are fresh (never used in
    training) and the same for every algorithm. ``env_kwargs`` (the user's) go to every suite's env.
    """
    if not is_navigation_env(env_id):
        return {"test": {"seeds": fresh_seeds(n_episodes), "env_kwargs": dict(env_kwargs or {}), "scenarios": None}}
    suites = {}
    for suite in ("train", *TEST_SUITES):
        n = suite_size(env_id, scenarios=suite)
        if suite == "train" and train_episodes is not None:
            n = min(n, train_episodes)
        suites[suite] = {
            "seeds": fresh_seeds(n), "env_kwargs": suite_env_kwargs(env_id, suite, env_kwargs), "scenarios": range(n)
        }
    return suites


def evaluate_suites(
    model: Any, env_id: str, n_episodes: int = 50, train_episodes: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> dict[str, SuiteResult]:
    """Evaluate ``model`` (anything with SB3's ``predict``) on every suite of ``env_id``
    (its envs made with ``env_kwargs`` too)."""
    results = {}
    for name, plan in evaluation_suites(env_id, n_episodes, train_episodes, env_kwargs).items():
        assessment = evaluate_seeded(
            model,
            env_id,
            plan["seeds"],
            env_kwargs=plan["env_kwargs"],
            scenarios=plan["scenarios"],
            info_keys=("is_success", "performance"),
        )
        results[name] = SuiteResult.from_assessment(name, assessment, SUCCESS_RETURN.get(env_id))
    return results


class SeededCurveCallback(BaseCallback):
    """Learning curve: every ``eval_freq`` env steps, evaluate the current policy with
    :func:`evaluate_seeded` on fixed fresh seeds (navigation: the unseen suite) and record
    ``(env steps, mean return, success rate)``; also logs ``eval/mean_reward`` and
    ``eval/success_rate`` like SB3's ``EvalCallback``.

    Points are taken at the start, whenever ``num_timesteps`` has passed the next
    multiple of ``eval_freq`` (SB3: checked every env step; MENTOR: every generation)
    and at the end, on the final policy. ``eval_seconds`` is the time spent evaluating, so the caller can
    report training time without it.

    :param env_id: the env to evaluate on.
    :param eval_freq: env steps between points.
    :param n_episodes: episodes per point (navigation: capped at the unseen suite's size).
    :param eval_interval_seconds: also take a point whenever this many more seconds of
        training (evaluation time excluded) have passed: for runs under a wall-time
        budget, whose env steps are not known in advance.
    """

    def __init__(
        self, env_id: str, eval_freq: int, n_episodes: int = 10, verbose: int = 0,
        eval_interval_seconds: float | None = None, env_kwargs: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(verbose)
        if eval_freq < 1:
            raise ValueError(f"eval_freq must be >= 1, got {eval_freq}")
        if eval_interval_seconds is not None and not eval_interval_seconds > 0:
            raise ValueError(f"eval_interval_seconds must be > 0, got {eval_interval_seconds!r}")
        self.env_id = env_id
        self.eval_freq = int(eval_freq)
        self.eval_interval_seconds = eval_interval_seconds
        self._started = time.perf_counter()
        self._next_seconds = float("inf")
        self.points: list[tuple[int, float, float]] = []
        self.eval_seconds = 0.0
        if is_navigation_env(env_id):
            n = min(n_episodes, suite_size(env_id, scenarios="unseen"))
            self._plan = {"env_kwargs": suite_env_kwargs(env_id, "unseen", env_kwargs), "scenarios": range(n)}
        else:
            n = n_episodes
            self._plan = {"env_kwargs": dict(env_kwargs or {}), "scenarios": None}
        self._seeds = fresh_seeds(n, offset=CURVE_SEED_OFFSET)
        self._next = 0

    def _evaluate(self) -> None:
        started = time.perf_counter()
        result = evaluate_seeded(
            self.model, self.env_id, self._seeds, info_keys=("is_success",), **self._plan
        )
        suite = SuiteResult.from_assessment("curve", result, SUCCESS_RETURN.get(self.env_id))
        steps = int(self.model.num_timesteps)
        self.points.append((steps, suite.mean_return, suite.success_rate))
        self.logger.record("eval/mean_reward", suite.mean_return)
        self.logger.record("eval/success_rate", suite.success_rate)
        self.logger.dump(steps)
        self.eval_seconds += time.perf_counter() - started
        while self._next <= steps:
            self._next += self.eval_freq
        if self.eval_interval_seconds is not None:
            while self._next_seconds <= self._training_seconds():
                self._next_seconds += self.eval_interval_seconds

    def _training_seconds(self) -> float:
        return time.perf_counter() - self._started - self.eval_seconds

    def _on_training_start(self) -> None:
        self._started = time.perf_counter()
        self._next_seconds = 0.0 if self.eval_interval_seconds is not None else float("inf")
        self._evaluate()

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self._next or self._training_seconds() >= self._next_seconds:
            self._evaluate()
        return True

    def _on_training_end(self) -> None:
        # The last point is the final policy: a point taken at the last env step may
        # precede the last update (SB3 trains after its rollout's on_step calls).
        if self.points and self.points[-1][0] == self.model.num_timesteps:
            self.points.pop()
        self._evaluate()


class WallTimeBudget(BaseCallback):
    """Stops training once ``seconds`` of training wall time have passed.

    Training time is the time since ``learn`` started minus the ``eval_seconds`` of the
    ``exclude`` callbacks (the learning curve), i.e. the time the comparison's table
    reports. SB3 checks it every env step, MENTOR every generation: a run stops at its
    first check past the budget (and SB3 skips the update of an unfinished rollout).

    :param seconds: the budget, > 0.
    :param exclude: callbacks with an ``eval_seconds`` attribute whose time is not counted.
    """

    def __init__(self, seconds: float, exclude: Sequence[Any] = ()) -> None:
        super().__init__()
        if not (np.isfinite(seconds) and seconds > 0):
            raise ValueError(f"seconds must be a positive number, got {seconds!r}")
        self.seconds = float(seconds)
        self.exclude = list(exclude)
        self._started = time.perf_counter()

    def _on_training_start(self) -> None:
        self._started = time.perf_counter()

    @property
    def elapsed(self) -> float:
        """Training seconds used so far."""
        return time.perf_counter() - self._started - sum(c.eval_seconds for c in self.exclude)

    def _on_step(self) -> bool:
        return self.elapsed < self.seconds


def training_callbacks(
    env_id: str, budget_timesteps: int, budget_seconds: float | None, curve_points: int, curve_episodes: int,
    env_kwargs: dict[str, Any] | None = None,
) -> tuple[SeededCurveCallback, list[BaseCallback]]:
    """The learning curve (``curve_points`` points over the budget) and, with
    ``budget_seconds``, the :class:`WallTimeBudget` that stops training at that time.

    Every algorithm of the comparison trains with these callbacks, so they all stop by
    the same rules. Returns ``(curve, callbacks to pass to learn)``.
    """
    curve = SeededCurveCallback(
        env_id,
        eval_freq=max(1, budget_timesteps // curve_points),
        n_episodes=curve_episodes,
        eval_interval_seconds=None if budget_seconds is None else budget_seconds / curve_points,
        env_kwargs=env_kwargs,
    )
    callbacks: list[BaseCallback] = [curve]
    if budget_seconds is not None:
        callbacks.append(WallTimeBudget(budget_seconds, exclude=[curve]))
    return curve, callbacks


class HyperparameterTextCallback(BaseCallback):
    """Writes the run's hyperparameters as a Markdown table to TensorBoard (``add_text``)."""

    def __init__(self, hyperparameters: dict[str, Any]) -> None:
        super().__init__()
        self.hyperparameters = hyperparameters

    def _on_training_start(self) -> None:
        rows = "\n".join(f"|{k}|{v}|" for k, v in sorted(self.hyperparameters.items()))
        for output in self.logger.output_formats:
            if isinstance(output, TensorBoardOutputFormat):
                output.writer.add_text("hyperparameters", f"|param|value|\n|-|-|\n{rows}")
                output.writer.flush()

    def _on_step(self) -> bool:
        return True


# --- policy size ----------------------------------------------------------------------------
_TORCH_ACTIVATION_NAMES = {torch.nn.Tanh: "tanh", torch.nn.ReLU: "relu", torch.nn.Sigmoid: "sigmoid"}


def policy_size(model: Any) -> tuple[int, int]:
    """``(parameters, FLOPs)`` of the network that turns one observation into an action.

    One rule for every algorithm (the thesis's cost counts, ``docs/method.md``):

    * a weight (bias included) costs 2 FLOPs (multiply and add) and counts as 1 parameter;
    * an activation costs :data:`mentor_trainer.genome.ACTIVATION_FLOPS` per unit
      (tanh and sigmoid 12, ReLU 1, linear 0);
    * an output squashing by tanh into the action bounds (MENTOR on ``Box`` actions
      with ``action_squashing="tanh"``, SAC) costs 12 per action dimension; clipping
      and argmax cost nothing.

    MENTOR: the best genome (parameters = enabled connections, FLOPs =
    :func:`mentor_trainer.network.forward_flops` + the squashing). SB3: only the modules
    that ``policy.predict(obs, deterministic=True)`` runs (PPO: feature extractor, policy
    MLP, action head, not the value network; SAC: the actor, not the critics).
    """
    if hasattr(model, "best_genome"):
        return _mentor_size(model)
    return _sb3_size(model.policy)


def _mentor_size(model: Any) -> tuple[int, int]:
    from mentor_trainer.network import forward_flops

    genome = model.best_genome if model.best_genome is not None else model.population[0]
    squash = 0
    if isinstance(model.action_space, gym.spaces.Box):
        # Comparisons (the clip) are not counted; tanh costs its activation cost, the
        # linear map a multiply and an add per action dimension.
        per_dimension = {"tanh": ACTIVATION_FLOPS["tanh"], "clip": 0, "linear": 2}[model.config.action_squashing]
        squash = per_dimension * int(np.prod(model.action_space.shape))
    # The proximity map of the sensor readings cannot be folded into the weights: counted.
    encode = PROXIMITY_FLOPS * model.observation_adapter.proximity_sensors
    return int(genome.num_enabled_connections), int(forward_flops(genome)) + squash + encode


def _sb3_size(policy: torch.nn.Module) -> tuple[int, int]:
    used: list[tuple[torch.nn.Module, torch.Tensor]] = []
    leaves = [m for m in policy.modules() if not list(m.children())]
    hooks = [m.register_forward_hook(lambda mod, _inp, out: used.append((mod, out))) for m in leaves]
    try:
        obs = policy.observation_space.sample()
        obs_tensor, _ = policy.obs_to_tensor(obs)
        with torch.no_grad():
            actions = policy._predict(obs_tensor, deterministic=True)
    finally:
        for hook in hooks:
            hook.remove()
    params: dict[int, torch.nn.Parameter] = {}
    flops = 0
    for module, out in used:
        for p in module.parameters(recurse=False):
            params[id(p)] = p
        if isinstance(module, torch.nn.Linear):
            flops += 2 * sum(p.numel() for p in module.parameters(recurse=False))
        elif isinstance(module, ProximityExtractor):
            flops += PROXIMITY_FLOPS * module.n_sensors
        else:
            name = _TORCH_ACTIVATION_NAMES.get(type(module))
            if name is not None:
                flops += ACTIVATION_FLOPS[name] * out.numel()
    if getattr(policy, "squash_output", False):  # SAC's tanh is a function, not a module
        flops += ACTIVATION_FLOPS["tanh"] * actions.numel()
    return int(sum(p.numel() for p in params.values())), int(flops)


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
