"""The figures of a run, from its run directory (the thesis's result plots; docs/method.md):

* :func:`plot_pareto_front`: performance vs experience gain of one generation's genomes,
  coloured by non-dominated rank, the Pareto front (rank 0) marked and connected.
* :func:`plot_convergence`: best and mean of the performance objective per generation
  (or per env step) of several runs on one axes, the stage switch of dual runs marked.
* :func:`plot_niche_sizes`: the niches' shares of the population per generation (stacked)
  with the largest niche's share as a line.
* :func:`plot_performance_vs_complexity`: performance vs network complexity (FLOPs ratio).
* :func:`plot_run`: all that apply, as PNG files (the trajectory too, from
  :mod:`mentor_envs.navigation_figures`; for the energy-autonomy task the day plot and a
  rendered frame, from :mod:`mentor_envs.solar.figures`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mentor_envs.catalog import policy_figures
from mentor_envs.figure_files import new_figure, save_figure
from mentor_trainer.figures.drawing import (
    axis_label,
    check_fitness,
    draw_constrained_front,
    draw_niches,
    draw_pareto,
    integer_ticks,
    niche_matrix,
)
from mentor_trainer.figures.records import (
    MODEL_FILE,
    load_generations,
    objective_index,
    read_records,
    require,
    select_generation,
    source_name,
    stage_switch_position,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

PLOTS_DIR = "plots"
_RUN_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray")


def plot_pareto_front(run_dir_or_records: Any, generation: int = -1, save: str | Path | None = None) -> Figure:
    """Objective 0 (performance) vs objective 1 (experience gain) of every genome of one
    generation, coloured by non-dominated rank; the Pareto front (rank 0) is ringed in
    red and connected. A run with constraints (its records hold ``genome_violation``)
    is drawn by feasibility instead: feasible genomes (violation 0) as dots, infeasible
    ones as crosses coloured by their violation, the non-dominated feasible genomes
    ringed (:func:`mentor_trainer.figures.drawing.draw_constrained_front`).

    :param run_dir_or_records: a run directory or its list of generation records.
    :param generation: the generation number as recorded (from 1); negative counts from
        the end (-1: the last).
    :param save: write the figure there too (PNG, or any format matplotlib knows).
    :raises ValueError: the run has fewer than two objectives, or no such generation.
    """
    records = read_records(run_dir_or_records)
    record = select_generation(records, generation)
    require(record, "genome_objectives", "genome_ranks", "objective_names")
    names = record["objective_names"]
    if len(names) < 2:
        raise ValueError(f"a Pareto front needs two objectives; the run has {names}")
    fitness, ranks = check_fitness(record["genome_objectives"], record["genome_ranks"])
    fig = new_figure()
    ax = fig.add_subplot()
    constrained = "genome_violation" in record
    if constrained:
        violation = np.asarray(record["genome_violation"], dtype=np.float64)
        draw_constrained_front(ax, fitness, violation, names)
    else:
        draw_pareto(ax, fitness, ranks, names)
    stage = record.get("stage")
    ax.set_title(f"{source_name(run_dir_or_records)}: generation {record['generation']}"
                 + (f" (stage {stage})" if stage is not None else "") + f", {len(fitness)} genomes"
                 + (f", {int(np.sum(violation <= 0.0))} feasible" if constrained else ""))
    save_figure(fig, save)
    return fig


def plot_convergence(
    runs: Sequence[Any],
    labels: Sequence[str] | None = None,
    x: str = "generation",
    objective: int | str = 0,
    save: str | Path | None = None,
) -> Figure:
    """Best (solid) and mean (dashed) of one objective per generation for several runs on
    one axes, e.g. single vs dual stage; a dotted line marks where a dual run's stage 2
    starts.

    :param runs: run directories (or lists of generation records); one alone is accepted.
    :param labels: one per run (default: the folder names).
    :param x: ``"generation"`` or ``"timesteps"`` (cumulative env steps).
    :param objective: index or name (default the first, performance).
    """
    if isinstance(runs, (str, Path)):
        runs = [runs]
    runs = list(runs)
    if not runs:
        raise ValueError("plot_convergence needs at least one run")
    if x not in ("generation", "timesteps"):
        raise ValueError(f"x must be 'generation' or 'timesteps', got {x!r}")
    if labels is None:
        labels = [source_name(r) if not isinstance(r, (str, Path)) else Path(r).name for r in runs]
        if len(set(labels)) < len(labels):
            labels = [f"{label} ({k})" for k, label in enumerate(labels)]
    labels = list(labels)
    if len(labels) != len(runs):
        raise ValueError(f"labels: {len(labels)} given for {len(runs)} runs")
    fig = new_figure()
    ax = fig.add_subplot()
    by_timesteps = x == "timesteps"
    names_seen: set[str] = set()
    for k, (run, label) in enumerate(zip(runs, labels)):
        records = read_records(run)
        names = records[-1].get("objective_names") or list(records[-1]["objectives"])
        index = objective_index(names, objective)
        name = names[index]
        names_seen.add(name)
        xs = np.array([r["num_timesteps"] if by_timesteps else r["generation"] for r in records], dtype=np.float64)
        best = np.array([r["objectives"][name]["best"] for r in records], dtype=np.float64)
        mean = np.array([r["objectives"][name]["mean"] for r in records], dtype=np.float64)
        colour = _RUN_COLOURS[k % len(_RUN_COLOURS)]
        ax.plot(xs, best, color=colour, lw=1.8, marker="o" if len(xs) < 30 else None, ms=3,
                label=f"{label}: best", gid=f"best:{label}")
        ax.plot(xs, mean, color=colour, lw=1.2, ls="--", label=f"{label}: mean", gid=f"mean:{label}")
        switch = stage_switch_position(records, xs, by_timesteps)
        if switch is not None:
            ax.axvline(switch, color=colour, ls=":", lw=1.2, label=f"{label}: stage 2 starts", gid=f"switch:{label}")
    ax.set_xlabel("env steps" if by_timesteps else "generation")
    if not by_timesteps:
        integer_ticks(ax)
    ax.set_ylabel(axis_label(names_seen.pop()) if len(names_seen) == 1 else f"objective {objective}")
    ax.set_title("convergence history")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    save_figure(fig, save)
    return fig


def plot_niche_sizes(run_dir_or_records: Any, relative: bool = True, save: str | Path | None = None) -> Figure:
    """The niches' sizes per generation, stacked (shares of the population by default,
    as in the thesis's figures 4.6-4.7 and 4.12-4.13), the largest niche's share as a
    black line; a dotted line marks where stage 2 starts."""
    records = read_records(run_dir_or_records)
    for r in records:
        require(r, "niche_sizes")
    gens = np.array([r["generation"] for r in records], dtype=np.float64)
    sizes, _ = niche_matrix([r["niche_sizes"] for r in records])
    fig = new_figure()
    ax = fig.add_subplot()
    draw_niches(ax, gens, sizes, relative)
    switch = stage_switch_position(records, gens, False)
    if switch is not None:
        ax.axvline(switch, color="black", ls=":", lw=1.2, label="stage 2 starts", gid="switch")
        ax.legend(loc="upper right", fontsize="small", title=ax.get_legend().get_title().get_text(),
                  title_fontsize="small")
    ax.set_title(f"{source_name(run_dir_or_records)}: niche sizes")
    save_figure(fig, save)
    return fig


def plot_performance_vs_complexity(
    run_dir_or_records: Any, generation: int = -1, objective: int | str = 0, save: str | Path | None = None
) -> Figure:
    """Objective 0 (performance) vs complexity (FLOPs of a forward pass over those of the
    minimal network) of every genome of one generation (default the last), with a
    least-squares trend line (and its correlation r) and the best genome starred
    (thesis figures 4.8-4.9, 4.14-4.15)."""
    records = read_records(run_dir_or_records)
    record = select_generation(records, generation)
    require(record, "genome_objectives", "genome_complexity", "objective_names")
    names = record["objective_names"]
    index = objective_index(names, objective)
    fitness = np.asarray(record["genome_objectives"], dtype=np.float64).reshape(len(record["genome_complexity"]), -1)
    perf = fitness[:, index]
    complexity = np.asarray(record["genome_complexity"], dtype=np.float64)
    fig = new_figure()
    ax = fig.add_subplot()
    points = ax.scatter(complexity, perf, s=28, color="tab:blue", alpha=0.75, edgecolors="none",
                        label=f"genomes ({len(perf)})", zorder=2)
    points.set_gid("population")
    levels = np.unique(complexity)
    finite = np.isfinite(perf) & np.isfinite(complexity)
    if len(np.unique(complexity[finite])) >= 3:
        slope, intercept = np.polyfit(complexity[finite], perf[finite], 1)
        r = float(np.corrcoef(complexity[finite], perf[finite])[0, 1])
        span = np.array([complexity[finite].min(), complexity[finite].max()])
        ax.plot(span, intercept + slope * span, color="black", lw=1.0, ls="--",
                label=f"least-squares trend (r = {r:+.2f})", gid="trend")
    best = int(np.nanargmax(perf)) if np.isfinite(perf).any() else 0
    ax.scatter([complexity[best]], [perf[best]], marker="*", s=180, color="tab:red", zorder=3,
               label="best genome", gid="best")
    if len(levels) == 1:
        span = max(0.05 * abs(levels[0]), 0.05)
        ax.set_xlim(levels[0] - span, levels[0] + span)
    ax.set_xlabel("complexity (FLOPs / FLOPs of the minimal network)")
    ax.set_ylabel(axis_label(names[index]))
    ax.set_title(f"{source_name(run_dir_or_records)}: generation {record['generation']}, performance vs complexity")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    save_figure(fig, save)
    return fig


def plot_run(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    compare_with: Iterable[str | Path] = (),
    scenario: int = 0,
    scenarios: Any = "unseen",
    frame_hour: float = 12.0,
    log: Callable[[str], Any] | None = print,
) -> list[Path]:
    """Write every figure that applies to ``run_dir`` as PNG into ``out_dir`` (default
    ``run_dir/plots``) and return their paths:

    ``pareto_front.png`` (runs with two or more objectives), ``convergence.png`` (with the
    ``compare_with`` runs on the same axes), ``niche_sizes.png``,
    ``performance_vs_complexity.png`` and, when ``model.zip`` is there and its env draws
    figures of a policy (:func:`mentor_envs.catalog.policy_figures`), the model driven
    through scenario ``scenario`` of the suite ``scenarios``: ``trajectory.png`` for a
    navigation env; for the energy-autonomy task the day plot ``solar_day.png`` and
    ``solar_frame.png``, the episode rendered at local time ``frame_hour``. For a run with
    constraints ``pareto_front.png`` marks feasible and infeasible genomes. What is
    skipped is reported through ``log`` (``None``: silent). Bad options are refused
    before anything is drawn.
    """
    say = log or (lambda message: None)
    run_dir = Path(run_dir)
    records = load_generations(run_dir)
    others = [Path(p) for p in compare_with]
    for other in others:
        load_generations(other)   # fail before drawing anything
    model_path = run_dir / MODEL_FILE
    model = env_figures = None
    if model_path.is_file():
        model = open_model(model_path)
        env_figures = policy_figures(model.env_id)
    try:
        if env_figures is not None:
            env_figures.check_figure_options(scenario=scenario, scenarios=scenarios, frame_hour=frame_hour)
        out = Path(out_dir) if out_dir is not None else run_dir / PLOTS_DIR
        out.mkdir(parents=True, exist_ok=True)
        written: list[Path] = []

        def emit(name: str, draw: Callable[[], Figure]) -> None:
            path = out / name
            fig = draw()
            save_figure(fig, path)
            written.append(path)

        names = records[-1].get("objective_names") or list(records[-1].get("objectives", {}))
        if len(names) >= 2 and "genome_objectives" in records[-1]:
            emit("pareto_front.png", lambda: plot_pareto_front(run_dir, -1))
        else:
            say(f"skipped pareto_front.png: the run has a single objective ({', '.join(names)})")
        labels = _compare_labels([run_dir, *others])
        emit("convergence.png", lambda: plot_convergence([run_dir, *others], labels=labels))
        emit("niche_sizes.png", lambda: plot_niche_sizes(run_dir))
        emit("performance_vs_complexity.png", lambda: plot_performance_vs_complexity(run_dir, -1))
        if model is None:
            say(f"skipped the policy's figures: no {MODEL_FILE} in {str(run_dir)!r}")
        elif env_figures is None:
            say(f"skipped the policy's figures: {model.env_id or 'the env'} draws none")
        else:
            written += env_figures.draw_policy_figures(model, out, scenario=scenario, scenarios=scenarios,
                                                       frame_hour=frame_hour)
        return written
    finally:
        if model is not None:
            model.close()


def open_model(path: str | Path) -> Any:
    """The model saved at ``path`` (``model.zip``, or a run directory holding one), loaded
    to run in this process."""
    path = Path(path)
    if path.is_dir():
        path = path / MODEL_FILE
    if not path.is_file() and path.suffix != ".zip" and path.with_suffix(".zip").is_file():
        path = path.with_suffix(".zip")
    if not path.is_file():
        raise FileNotFoundError(f"model file {str(path)!r} does not exist")
    import mentor_envs  # noqa: F401  (registers the mentor/... ids)
    from mentor_trainer.algorithm import MENTOR

    return MENTOR.load(path, n_workers=0)


def _compare_labels(paths: Sequence[Path]) -> list[str]:
    labels = [p.resolve().name for p in paths]
    if len(set(labels)) < len(labels):
        labels = [f"{p.resolve().parent.name}/{p.resolve().name}" for p in paths]
    if len(set(labels)) < len(labels):
        labels = [f"{label} ({k})" for k, label in enumerate(labels)]
    return labels
