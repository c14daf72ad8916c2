"""The callbacks every algorithm of the comparison trains with.

The learning-curve callback (:class:`SeededCurveCallback`) and the wall-time budget
(:class:`WallTimeBudget`) work for SB3 models (``on_step`` per env step) and MENTOR
(``on_step`` per generation) alike; :func:`training_callbacks` builds both for a run.
:class:`HyperparameterTextCallback` writes a run's hyperparameters to TensorBoard.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import TensorBoardOutputFormat

from baselines.suites import CURVE_SEED_OFFSET, SUCCESS_RETURN, SuiteResult, held_out_suites, suite_env_kwargs
from mentor_envs.catalog import suite_size
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds


class SeededCurveCallback(BaseCallback):
    """Learning curve: every ``eval_freq`` env steps, evaluate the current policy with
    :func:`evaluate_seeded` on fixed fresh seeds (an env with suites: its first held-out
    suite, ``unseen``) and record
    ``(env steps, mean return, success rate)``; also logs ``eval/mean_reward`` and
    ``eval/success_rate`` like SB3's ``EvalCallback``.

    Points are taken at the start, whenever ``num_timesteps`` has passed the next
    multiple of ``eval_freq`` (SB3: checked every env step; MENTOR: every generation)
    and at the end, on the final policy. ``eval_seconds`` is the time spent evaluating, so the caller can
    report training time without it.

    :param env_id: the env to evaluate on.
    :param eval_freq: env steps between points.
    :param n_episodes: episodes per point (an env with suites: capped at the held-out suite's size).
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
        held_out = held_out_suites(env_id)
        if held_out:
            suite = held_out[0]
            n = min(n_episodes, suite_size(env_id, scenarios=suite))
            self._plan = {"env_kwargs": suite_env_kwargs(env_id, suite, env_kwargs), "scenarios": range(n)}
        else:
            n = n_episodes
            self._plan = {"env_kwargs": dict(env_kwargs or {}), "scenarios": None}
        self._seeds = fresh_seeds(n, offset=CURVE_SEED_OFFSET)
        self._next = 0

    def point(self, policy: Any) -> tuple[float, float]:
        """``(mean return, success rate)`` of ``policy`` (anything with SB3's ``predict``)
        on this curve's seeds: one curve point, for a policy that does not train too."""
        result = evaluate_seeded(policy, self.env_id, self._seeds, info_keys=("is_success",), **self._plan)
        suite = SuiteResult.from_assessment("curve", result, SUCCESS_RETURN.get(self.env_id))
        return suite.mean_return, suite.success_rate

    def _evaluate(self) -> None:
        started = time.perf_counter()
        mean_return, success_rate = self.point(self.model)
        steps = int(self.model.num_timesteps)
        self.points.append((steps, mean_return, success_rate))
        self.logger.record("eval/mean_reward", mean_return)
        self.logger.record("eval/success_rate", success_rate)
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
