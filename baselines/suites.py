"""The suites of an env and the one evaluation rule every final policy goes through.

* the ``gymnasium.make`` kwargs of each suite (:func:`suite_env_kwargs`,
  :func:`train_env_kwargs`) and the suites an RL baseline may train on
  (:data:`TRAIN_SUITES`, :func:`check_train_suite`);
* which envs have suites (:func:`has_suites`: the navigation envs and the energy task,
  :func:`mentor_envs.catalog.report_suites`) and their held-out ones (:func:`held_out_suites`);
* the suites a final policy is evaluated on (:func:`evaluation_suites`) and the
  evaluation itself (:func:`evaluate_suites`, through
  :func:`mentor_trainer.evaluation.assessment.evaluate_seeded`), one :class:`SuiteResult` per suite.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from mentor_envs.catalog import is_navigation_env, report_info_keys, report_suites, suite_size
from mentor_envs.layouts import BUILTIN_SUITES
from mentor_trainer.evaluation.assessment import Assessment, evaluate_seeded, fresh_seeds

#: Success for Gymnasium benchmarks, which report no ``is_success``: an episode return at
#: or above the threshold. LunarLander: its registered ``reward_threshold`` (200, "solved");
#: Pendulum has none registered, -200 is the usual "solved" mark (RL Zoo's plots).
SUCCESS_RETURN = {"LunarLander-v3": 200.0, "Pendulum-v1": -200.0}

#: Evaluation seed offsets: curve points and final evaluations never share seeds.
CURVE_SEED_OFFSET = 1_000_000


#: Observation of the navigation tasks for every algorithm: the thesis's network inputs
#: (sensors, signal, signal gradients; 11 for the UGV, 6 for the Swarm-robot), no pose.
#: MENTOR's navigation presets imply the same (their records' env_kwargs, mentor_trainer.presets.get_preset),
#: so all algorithms see the same observation; a preset that implies more (the tuned ones'
#: narrower moves) is refused by the comparison: pass those as ``--env-kwargs``, for all.
NAVIGATION_ENV_KWARGS: dict[str, Any] = {"include_pose": False}


def has_suites(env_id: str) -> bool:
    """Whether ``env_id`` trains and reports on built-in suites of scenarios (the navigation
    envs, the energy task: :func:`mentor_envs.catalog.report_suites`)."""
    return bool(report_suites(env_id))


def suite_env_kwargs(env_id: str, suite: str, env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """``gymnasium.make`` kwargs for ``suite`` (``"train"`` / ``"unseen"``) of an env with
    suites (navigation: with :data:`NAVIGATION_ENV_KWARGS`), plus the user's
    ``env_kwargs`` (``--env-kwargs``; they win over the defaults, never over ``scenarios``)."""
    extra = dict(env_kwargs or {})
    if not has_suites(env_id):
        return extra
    defaults = NAVIGATION_ENV_KWARGS if is_navigation_env(env_id) else {}
    return {**defaults, **extra, "scenarios": suite}


def held_out_suites(env_id: str) -> tuple[str, ...]:
    """The suites a final policy is tested on beside the train suite: navigation
    :data:`TEST_SUITES`, another env with suites its report suites after the first."""
    if is_navigation_env(env_id):
        return TEST_SUITES
    return report_suites(env_id)[1:]


#: The navigation suites every final policy is tested on, beside the train suite.
TEST_SUITES = ("unseen", "unseen-large")
#: Suites an RL baseline may train on (``--train-suite``): every built-in suite but the test ones.
TRAIN_SUITES = tuple(suite for suite in BUILTIN_SUITES if suite not in TEST_SUITES)


def check_train_suite(env_id: str, suite: str) -> None:
    """A ``ValueError`` naming ``train-suite`` unless ``suite`` is one to train on for ``env_id``."""
    if not is_navigation_env(env_id):
        if suite != "train":
            where = "its train suite" if has_suites(env_id) else "its own episodes"
            raise ValueError(f"train-suite applies to the navigation envs only; {env_id} trains on {where}, "
                             f"got {suite!r}")
        return
    if suite not in TRAIN_SUITES:
        raise ValueError(f"train-suite must be one of {TRAIN_SUITES} (the unseen suites are the test), got {suite!r}")


def train_env_kwargs(env_id: str, env_kwargs: dict[str, Any] | None = None, suite: str = "train") -> dict[str, Any]:
    """``gymnasium.make`` kwargs of the env every algorithm trains on (navigation: the train
    suite, or ``suite``), with the user's ``env_kwargs``."""
    return suite_env_kwargs(env_id, suite, env_kwargs)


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
    #: Mean final ``task_completion`` (``None`` for envs that report none; the energy task does).
    task_completion: float | None = None
    #: Share of episodes whose final ``constraint_violation`` is 0 (``None`` for envs without constraints).
    constraint_held: float | None = None

    @classmethod
    def from_assessment(cls, suite: str, result: Assessment, success_return: float | None) -> SuiteResult:
        if "is_success" in result.info and np.isfinite(result.info["is_success"]).all():
            success = result.info["is_success"]
        elif success_return is not None:
            success = (result.returns >= success_return).astype(float)
        else:
            success = np.full(len(result.returns), np.nan)
        performance = result.info.get("performance", np.full(len(result.returns), np.nan))
        completion = result.info.get("task_completion")
        violation = result.info.get("constraint_violation")
        return cls(
            suite=suite,
            episodes=len(result.returns),
            success_rate=float(np.mean(success)),
            mean_performance=float(np.mean(performance)),
            mean_return=result.mean_return,
            std_return=result.std_return,
            task_completion=None if completion is None else float(np.mean(completion)),
            constraint_held=None if violation is None else float(np.mean(violation == 0.0)),
        )


def evaluation_suites(
    env_id: str, n_episodes: int, train_episodes: int | None = None, env_kwargs: dict[str, Any] | None = None
) -> dict[str, dict[str, Any]]:
    """The suites every final policy is evaluated on, as ``evaluate_seeded`` arguments.

    Navigation: ``train`` (the training scenarios, one episode each; the first
    ``train_episodes`` only if given), ``unseen`` (the thesis's test: a held-out layout's
    10 pairs) and ``unseen-large`` (50 pairs on 5 more held-out layouts).
    Another env with suites (the energy task): every scenario of each of its
    :func:`~mentor_envs.catalog.report_suites` (``train``, ``unseen``), the train suite
    cut as for navigation. Benchmarks: ``test``, ``n_episodes`` fresh seeds. Seeds are
    fresh (never used in training) and the same for every algorithm. ``env_kwargs`` (the
    user's) go to every suite's env.
    """
    if not has_suites(env_id):
        return {"test": {"seeds": fresh_seeds(n_episodes), "env_kwargs": dict(env_kwargs or {}), "scenarios": None}}
    suites = {}
    for suite in ("train", *held_out_suites(env_id)):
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
    info_keys = tuple(dict.fromkeys(("is_success", "performance", *report_info_keys(env_id))))
    results = {}
    for name, plan in evaluation_suites(env_id, n_episodes, train_episodes, env_kwargs).items():
        assessment = evaluate_seeded(
            model,
            env_id,
            plan["seeds"],
            env_kwargs=plan["env_kwargs"],
            scenarios=plan["scenarios"],
            info_keys=info_keys,
        )
        results[name] = SuiteResult.from_assessment(name, assessment, SUCCESS_RETURN.get(env_id))
    return results
