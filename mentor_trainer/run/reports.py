"""What the trainer reports as it trains: in Stable-Baselines3's logger each generation's
scalars (and every :data:`FIGURE_INTERVAL` generations the Pareto front and niche-size
figures, for TensorBoard), the validation pick and each weight-refinement iteration; and
the progress bars.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.logger import Figure, Logger

from mentor_trainer.figures.drawing import figure_niches, figure_pareto
from mentor_trainer.run.generation import GenerationStats, GenomeMeasures

#: Generations between the figures (Pareto front, niche sizes) logged to TensorBoard.
FIGURE_INTERVAL = 10
#: Figures go to TensorBoard only, never to the text outputs.
_FIGURE_EXCLUDE = ("stdout", "log", "json", "csv")


def log_generation(logger: Logger, stats: GenerationStats, measures: GenomeMeasures, objective_names: Sequence[str],
                   history: Sequence[dict[str, Any]], figures: bool, fps: int) -> None:
    """One generation's scalars; with ``figures`` (a TensorBoard log) the figures too, in
    the first generation and every :data:`FIGURE_INTERVAL` generations. ``fps`` is SB3's
    ``time/fps``: env steps of this ``learn`` call over its wall time so far;
    ``time/eval_fps`` is the generation's evaluation alone."""
    logger.record("rollout/ep_rew_mean", stats.ep_rew_mean)
    logger.record("rollout/ep_len_mean", stats.ep_len_mean)
    for name, summary in stats.objectives.items():
        for key, value in summary.items():
            logger.record(f"objectives/{key}_{name}", value)
    for key, value in stats.constraints.items():
        logger.record(f"constraints/{key}", value)
    logger.record("niches/count", stats.n_niches)
    logger.record("niches/largest_share", stats.largest_niche_share)
    logger.record("population/mean_complexity", stats.mean_complexity)
    logger.record("population/mean_nodes", stats.mean_nodes)
    logger.record("population/mean_connections", stats.mean_connections)
    logger.record("time/generation", stats.generation)
    logger.record("time/evaluations", stats.episodes)
    logger.record("time/fps", int(fps))
    logger.record("time/eval_fps", int(stats.steps_per_second))
    logger.record("time/generation_seconds", stats.generation_seconds)
    if stats.evaluation_split:
        logger.record("time/env_share", stats.evaluation_split["env_share"])
    logger.record("time/total_timesteps", stats.num_timesteps, exclude="tensorboard")
    if figures and (stats.generation % FIGURE_INTERVAL == 0 or stats.generation == 1):
        if measures.fitness.shape[1] >= 2:
            figure = figure_pareto(measures.fitness, measures.ranks, names=list(objective_names),
                                   violation=measures.violation)
            logger.record("objectives/pareto_front", Figure(figure, close=True), exclude=_FIGURE_EXCLUDE)
        sizes = [{int(k): v for k, v in h["niche_sizes"].items()} for h in history]
        logger.record("niches/sizes", Figure(figure_niches(sizes), close=True), exclude=_FIGURE_EXCLUDE)
    logger.dump(step=stats.num_timesteps)


def log_validation(logger: Logger, means: np.ndarray, chosen: int, picked_generation: int, last_best: int,
                   validation_timesteps: int, num_timesteps: int) -> None:
    """The validation pick: the picked champion's mean and generation, the newest
    generation's best's mean (``last_best``: its index), the validation steps so far."""
    logger.record("validation/picked_mean", float(means[chosen]))
    logger.record("validation/last_champion_mean", float(means[last_best]))
    logger.record("validation/picked_generation", picked_generation)
    logger.record("validation/env_steps", validation_timesteps)
    logger.dump(step=num_timesteps)


def log_refinement(logger: Logger, fitness: np.ndarray, step_size: float, iteration: int, num_timesteps: int) -> None:
    """One refinement iteration: its candidates' best and mean, CMA-ES's step size."""
    logger.record("refinement/best", float(fitness.max()))
    logger.record("refinement/mean", float(fitness.mean()))
    logger.record("refinement/step_size", step_size)
    logger.record("refinement/iteration", iteration)
    logger.record("time/total_timesteps", num_timesteps)
    logger.dump(step=num_timesteps)


def new_progress_bar(enabled: bool, total: int | None, unit: str, desc: str) -> Any:
    """A tqdm bar of ``total`` ``unit``s (``None`` when not ``enabled``)."""
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, unit=unit, desc=desc)


class GenerationProgress:
    """When ``enabled``, a bar of the generations' env steps (``steps``, when the budget
    has them) or of their count (``generations``); called after every generation with the
    env steps so far and the generation's best first objective; a context manager that
    closes the bar."""

    def __init__(self, enabled: bool, steps: int | None, generations: int | None) -> None:
        self.by_steps = steps is not None
        self.bar = new_progress_bar(enabled, steps if self.by_steps else generations,
                                    "step" if self.by_steps else "gen", "MENTOR")

    def __call__(self, steps_done: int, best: float) -> None:
        if self.bar is not None:
            self.bar.update(min(steps_done, self.bar.total) - self.bar.n if self.by_steps else 1)
            self.bar.set_postfix(best=f"{best:.1f}")

    def __enter__(self) -> GenerationProgress:
        return self

    def __exit__(self, *exc_info: Any) -> None:
        if self.bar is not None:
            self.bar.close()


class RefinementProgress:
    """Reports each weight-refinement iteration (:func:`log_refinement`) and, when
    ``enabled``, counts its env steps up to ``step_budget`` on a bar of its own; a context
    manager that closes the bar, and the ``on_iteration`` of
    :func:`mentor_trainer.run.refinement.refine`."""

    def __init__(self, logger: Logger, enabled: bool, step_budget: int | None) -> None:
        self.logger = logger
        self.step_budget = step_budget
        self.bar = new_progress_bar(enabled, step_budget, "step", "MENTOR refinement")

    def __call__(self, search: Any, fitness: np.ndarray, steps: int, num_timesteps: int) -> None:
        log_refinement(self.logger, fitness, search.step_size, search.iterations, num_timesteps)
        if self.bar is not None:
            self.bar.update(steps if self.step_budget is None else min(steps, self.step_budget - self.bar.n))
            self.bar.set_postfix(best=f"{search.best_fitness:.3f}")

    def __enter__(self) -> RefinementProgress:
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self.bar is not None:
            self.bar.close()
