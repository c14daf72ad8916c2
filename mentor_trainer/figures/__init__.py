"""Figures of a MENTOR run (the thesis's result plots; docs/method.md), in one namespace.

Everything here reads what a run writes: ``RUN_DIR/generations.jsonl`` (one line per
generation, every genome's objectives, non-dominated rank, niche and complexity; see
``MENTOR(run_dir=...)``) and ``RUN_DIR/model.zip``. The functions live in the modules of
this package, and are loaded on first use (importing the trainer loads no plotting):

* :mod:`mentor_trainer.figures.records`: :func:`load_generations`, the records of a run.
* :mod:`mentor_trainer.figures.run_plots`: :func:`plot_pareto_front`, :func:`plot_convergence`,
  :func:`plot_niche_sizes`, :func:`plot_performance_vs_complexity`, and :func:`plot_run`
  (all that apply, as PNG files, the env's own figures of the trained policy among them:
  :func:`mentor_envs.catalog.policy_figures`).
* :mod:`mentor_trainer.figures.drawing`: :func:`figure_pareto` and :func:`figure_niches`,
  the same drawings from plain arrays, for TensorBoard.
* :mod:`mentor_trainer.figures.plot_command`: :func:`add_plot_arguments` and
  :func:`run_plot`, the ``mentor plot`` command.

The navigation trajectory and the energy task's day plot are their envs' figures:
:mod:`mentor_envs.navigation_figures` and :mod:`mentor_envs.solar.figures`.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "GENERATIONS_FILE": "records",
    "MODEL_FILE": "records",
    "load_generations": "records",
    "PLOTS_DIR": "run_plots",
    "plot_pareto_front": "run_plots",
    "plot_convergence": "run_plots",
    "plot_niche_sizes": "run_plots",
    "plot_performance_vs_complexity": "run_plots",
    "plot_run": "run_plots",
    "figure_pareto": "drawing",
    "figure_niches": "drawing",
    "add_plot_arguments": "plot_command",
    "run_plot": "plot_command",
}

__all__ = list(_WHERE)


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
