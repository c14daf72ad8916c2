"""How one ``learn`` call spends its budget: the generations' share and the weight
refinement's (:class:`Budget`), and the dual-stage schedule's switch from stage 1 to
stage 2 (:class:`StageSchedule`; docs/method.md, the dual-stage schedule).

Dual stage 1 selects on all objectives (non-dominated rank, then crowding) for
``stage1_fraction`` of the generations' budget; stage 2 selects on the first objective
alone. The single schedule is stage 1 of one objective for the whole run.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: ``"single"``: the first objective all run; ``"dual"``: all objectives in stage 1, the
#: first in stage 2; ``"multi"``: all objectives all run (stage 1 that never ends).
SCHEDULES = ("single", "dual", "multi")


def check_schedule(schedule: Any, n_objectives: int | None = None) -> None:
    """:raises ValueError: ``schedule`` is not one of :data:`SCHEDULES`, or it is
        ``"dual"`` or ``"multi"`` with fewer than two objectives (when ``n_objectives`` is given)."""
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule must be one of {list(SCHEDULES)}, got {schedule!r}")
    if schedule != "single" and n_objectives is not None and n_objectives < 2:
        raise ValueError(f"objectives: schedule={schedule!r} needs at least two objectives "
                         "(e.g. ['performance', 'experience'])")


def _check_budget(total_timesteps: Any, n_generations: Any, max_seconds: Any) -> None:
    if total_timesteps is None and n_generations is None and max_seconds is None:
        raise ValueError("learn needs total_timesteps, n_generations or max_seconds")
    if max_seconds is not None and (
        isinstance(max_seconds, bool) or not isinstance(max_seconds, (int, float, np.integer, np.floating))
        or not (np.isfinite(max_seconds) and max_seconds > 0)
    ):
        raise ValueError(f"max_seconds must be a positive number of seconds, got {max_seconds!r}")
    if total_timesteps is not None and (not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 1):
        raise ValueError(f"total_timesteps must be a positive integer, got {total_timesteps!r}")
    if n_generations is not None and (not isinstance(n_generations, (int, np.integer)) or n_generations < 1):
        raise ValueError(f"n_generations must be a positive integer, got {n_generations!r}")


@dataclass(frozen=True)
class Budget:
    """A ``learn`` call's budget (any of env steps, generations, training seconds; the
    first to run out ends it) and the generations' share of each: with weight
    refinement the generations get ``1 - refinement_fraction`` of every budget.
    """

    total_timesteps: int | None
    n_generations: int | None
    max_seconds: float | None
    generation_steps: int | None
    generations: int | None
    generation_seconds: float | None

    @classmethod
    def split(cls, total_timesteps: int | None, n_generations: int | None, max_seconds: float | None,
              refinement_fraction: float) -> Budget:
        """The budget of one call, checked.

        :raises ValueError: no budget at all, or one that is not a positive number.
        """
        _check_budget(total_timesteps, n_generations, max_seconds)
        share = 1.0 - refinement_fraction
        return cls(
            total_timesteps, n_generations, max_seconds,
            generation_steps=None if total_timesteps is None else int(share * total_timesteps),
            generations=None if n_generations is None else max(1, round(share * n_generations)),
            generation_seconds=None if max_seconds is None else share * float(max_seconds),
        )

    def generations_spent(self, steps: int, generations: int, seconds: float) -> bool:
        """Whether the generations' share is used up after ``steps`` env steps,
        ``generations`` generations and ``seconds`` training seconds of this call."""
        return (
            (self.generation_steps is not None and steps >= self.generation_steps)
            or (self.generations is not None and generations >= self.generations)
            or (self.generation_seconds is not None and seconds >= self.generation_seconds)
        )

    def deadline(self, start_seconds: float) -> float | None:
        """The training seconds at which this call's time budget, begun at
        ``start_seconds``, runs out (``None``: no time budget)."""
        return None if self.max_seconds is None else start_seconds + float(self.max_seconds)

    def refinement_steps(self, steps: int, generations: int) -> int | None:
        """The refinement's env steps after ``generations`` generations that took
        ``steps``: the generations it stands for at their mean cost, or what is left of
        ``total_timesteps``, the smaller (``None``: no step budget)."""
        per_generation = steps / generations
        budget = [] if self.n_generations is None else [
            int(round((self.n_generations - self.generations) * per_generation))]
        if self.total_timesteps is not None:
            budget.append(int(self.total_timesteps) - steps)
        return min(budget) if budget else None


@dataclass
class StageSchedule:
    """Where the run stands in its schedule, carried by checkpoints.

    :param dual: the dual-stage schedule (otherwise the single or multi one, which never switch).
    :param stage1_fraction: the share of the generations' budget stage 1 gets.
    :param stage: 1 or 2.
    :param switch: when stage 1 ends: the ``generation``, ``timesteps`` and ``seconds``
        reached first (each ``None`` when that budget is not set); ``None`` until planned.
    :param train_seconds: training seconds (the generations' and the refinement's own
        time) over every ``learn`` call; they go with the switch planned on them, so that
        a resumed run with a time budget switches after the same total seconds.
    """

    dual: bool
    stage1_fraction: float
    stage: int = 1
    switch: dict[str, float | None] | None = None
    train_seconds: float = 0.0
    #: The multi schedule: every generation selects on all objectives.
    all_objectives: bool = False

    @property
    def multi_objective(self) -> bool:
        """Whether selection is on all objectives now (dual stage 1, the multi schedule)
        or on the first."""
        return self.all_objectives or (self.dual and self.stage == 1)

    def selection(self, stage2_selection: str) -> str:
        """The parent selection now: ``stage2_selection`` in dual stage 2, else ``"tournament"``."""
        return stage2_selection if (self.dual and self.stage == 2) else "tournament"

    def plan(self, generation: int, num_timesteps: int, budget: Budget, reset: bool) -> None:
        """Fix when dual stage 1 ends: after ``stage1_fraction`` of the generations' share
        of this call's budget (of each of generations, env steps and seconds).

        The switch point is kept across ``learn(..., reset_num_timesteps=False)`` calls
        (resuming a checkpoint), so a resumed run switches where the unbroken run does.
        """
        if not self.dual or self.stage != 1:
            return
        if self.switch is not None and not reset:
            return
        fraction = self.stage1_fraction
        self.switch = {
            "generation": None if budget.generations is None else generation + max(1, round(fraction * budget.generations)),
            "timesteps": None if budget.generation_steps is None else num_timesteps + int(fraction * budget.generation_steps),
            "seconds": None if budget.generation_seconds is None else self.train_seconds + fraction * budget.generation_seconds,
        }

    def switch_due(self, generation: int, num_timesteps: int, trained_seconds: float) -> bool:
        """Whether stage 2 starts now, after ``generation`` generations and
        ``num_timesteps`` env steps, with ``trained_seconds`` of training so far."""
        if not self.dual or self.stage != 1 or self.switch is None:
            return False
        generations, timesteps, seconds = self.switch["generation"], self.switch["timesteps"], self.switch.get("seconds")
        return (
            (generations is not None and generation >= generations)
            or (timesteps is not None and num_timesteps >= timesteps)
            or (seconds is not None and trained_seconds >= seconds)
        )

    def advance(self, seconds: float, stage2_starts: bool) -> None:
        """Take on one generation: its training ``seconds``, and stage 2 when it switched."""
        self.train_seconds += seconds
        if stage2_starts:
            self.stage = 2

    def state_dict(self) -> dict[str, Any]:
        return {"stage": self.stage, "switch": self.switch, "train_seconds": self.train_seconds}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state_dict`'s values; missing ones (older files) start afresh."""
        self.stage = int(state.get("stage", 1))
        self.switch = state.get("switch")
        self.train_seconds = float(state.get("train_seconds", 0.0))
