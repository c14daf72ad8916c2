"""Figures of a MENTOR run (the thesis's result plots; docs/method.md), in one namespace.

Everything here reads what a run writes: ``RUN_DIR/generations.jsonl`` (one line per
generation, every genome's objectives, non-dominated rank, niche and complexity; see
``MENTOR(run_dir=...)``) and ``RUN_DIR/model.zip``. The functions live in modules of their
own, gathered here:

* :mod:`mentor_trainer.run_files`: :func:`load_generations`, the records of a run.
* :mod:`mentor_trainer.run_plots`: :func:`plot_pareto_front`, :func:`plot_convergence`,
  :func:`plot_niche_sizes`, :func:`plot_performance_vs_complexity`, and :func:`plot_run`
  (all that apply, as PNG files).
* :mod:`mentor_trainer.trajectory`: :func:`record_trajectory` and
  :func:`plot_trajectory`, the best network driven through one navigation scenario.
* :mod:`mentor_trainer.figures`: :func:`figure_pareto` and :func:`figure_niches`, the same
  drawings from plain arrays, for TensorBoard.
* :mod:`mentor_trainer.plot_command`: :func:`add_plot_arguments` and :func:`run_plot`,
  the ``mentor plot`` command.
"""

from __future__ import annotations

from mentor_trainer.figures import figure_niches, figure_pareto
from mentor_trainer.plot_command import add_plot_arguments, run_plot
from mentor_trainer.run_files import GENERATIONS_FILE, MODEL_FILE, load_generations
from mentor_trainer.run_plots import (
    PLOTS_DIR,
    plot_convergence,
    plot_niche_sizes,
    plot_pareto_front,
    plot_performance_vs_complexity,
    plot_run,
)
from mentor_trainer.trajectory import plot_trajectory, record_trajectory

__all__ = [
    "GENERATIONS_FILE",
    "MODEL_FILE",
    "PLOTS_DIR",
    "load_generations",
    "plot_pareto_front",
    "plot_convergence",
    "plot_niche_sizes",
    "plot_performance_vs_complexity",
    "record_trajectory",
    "plot_trajectory",
    "plot_run",
    "figure_pareto",
    "figure_niches",
    "add_plot_arguments",
    "run_plot",
]
