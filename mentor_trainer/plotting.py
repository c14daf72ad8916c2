"""Figures of a MENTOR run (the thesis's result plots, SPEC section 12).

Everything here reads what a run writes: ``RUN_DIR/generations.jsonl`` (one line per
generation, every genome's objectives, non-dominated rank, niche and complexity; see
``MENTOR(run_dir=...)``) and ``RUN_DIR/model.zip``.

* :func:`plot_pareto_front`: performance vs experience gain of one generation's genomes,
  coloured by non-dominated rank, the Pareto front (rank 0) marked and connected.
* :func:`plot_convergence`: best and mean of the performance objective per generation
  (or per env step) of several runs on one axes, the stage switch of dual runs marked.
* :func:`plot_niche_sizes`: the niches' shares of the population per generation (stacked)
  with the largest niche's share as a line.
* :func:`plot_performance_vs_complexity`: performance vs network complexity (FLOPs ratio).
* :func:`plot_trajectory`: the best network driven through one navigation scenario: the
  path on the layout, and the sensor readings and actions over time.
* :func:`plot_run`: all that apply, as PNG files; :func:`add_plot_arguments` and
  :func:`run_plot` give the ``mentor plot`` command.
* :func:`figure_pareto` and :func:`figure_niches`: the same drawings from plain arrays,
  for TensorBoard (``stable_baselines3.common.logger.Figure``).

Figures are built with :class:`matplotlib.figure.Figure` on an Agg canvas, never through
``pyplot``: nothing needs a display, no global backend is changed, and figures are freed
when they go out of scope (no ``plt.close`` needed). matplotlib is imported on first use.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterable, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "GENERATIONS_FILE",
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

GENERATIONS_FILE = "generations.jsonl"
MODEL_FILE = "model.zip"
PLOTS_DIR = "plots"
SAVE_DPI = 120

_RUN_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray")


# --- matplotlib, lazily --------------------------------------------------------------
def _new_figure(figsize: tuple[float, float] = (6.4, 4.8)) -> "Figure":
    """A figure on its own Agg canvas (no pyplot, no display, no global state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: "Figure", path: str | Path | None) -> None:
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=SAVE_DPI)


# --- reading a run ---------------------------------------------------------------------
def load_generations(run_dir: str | Path) -> list[dict]:
    """The records of ``run_dir/generations.jsonl``, in order.

    When the file holds more than one run (a new model started in the same folder, so
    the generation counter starts again), only the last run is kept, with a warning.

    :raises FileNotFoundError: the folder or its ``generations.jsonl`` does not exist.
    :raises ValueError: the file is empty or a line is not a JSON object.
    """
    run_dir = Path(run_dir)
    if not run_dir.exists():
        raise FileNotFoundError(f"run directory {str(run_dir)!r} does not exist")
    if not run_dir.is_dir():
        raise FileNotFoundError(f"run directory {str(run_dir)!r} is not a directory")
    path = run_dir / GENERATIONS_FILE
    if not path.is_file():
        raise FileNotFoundError(
            f"{str(path)!r} does not exist: {str(run_dir)!r} is not a run directory "
            f"(train with MENTOR(..., run_dir=...) to write {GENERATIONS_FILE})"
        )
    records: list[dict] = []
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, start=1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                raise ValueError(f"{str(path)!r} line {number} is not valid JSON: {error}") from None
            if not isinstance(record, dict) or "generation" not in record:
                raise ValueError(f"{str(path)!r} line {number} is not a generation record")
            records.append(record)
    if not records:
        raise ValueError(f"{str(path)!r} holds no generation records")
    starts = [i for i in range(1, len(records)) if records[i]["generation"] <= records[i - 1]["generation"]]
    if starts:
        warnings.warn(
            f"{str(path)!r} holds {len(starts) + 1} runs (the generation counter restarts); plotting the last one",
            stacklevel=3,
        )
        records = records[starts[-1]:]
    return records


def _records(source: Any) -> list[dict]:
    if isinstance(source, (str, Path)):
        return load_generations(source)
    if isinstance(source, dict):
        raise ValueError("expected a run directory or a list of generation records, got one dict")
    records = list(source)
    if not records:
        raise ValueError("no generation records to plot (empty list)")
    if not all(isinstance(r, dict) for r in records):
        raise ValueError("generation records must be dicts (lines of generations.jsonl)")
    return records


def _source_name(source: Any) -> str:
    return Path(source).name or str(source) if isinstance(source, (str, Path)) else "run"


def _select(records: list[dict], generation: int) -> dict:
    """The record with ``generation`` number, or counted from the end when negative."""
    numbers = [int(r["generation"]) for r in records]
    generation = int(generation)
    if generation < 0:
        if -generation > len(records):
            raise ValueError(
                f"generation {generation} is out of range: the run has {len(records)} generations "
                f"({numbers[0]}..{numbers[-1]})"
            )
        return records[generation]
    if generation not in numbers:
        raise ValueError(
            f"generation {generation} is out of range: the run has generations {numbers[0]}..{numbers[-1]} "
            "(or use -1 for the last)"
        )
    return records[numbers.index(generation)]


def _need(record: dict, *keys: str) -> None:
    missing = [k for k in keys if k not in record]
    if missing:
        raise ValueError(
            f"generation {record.get('generation')} record lacks {', '.join(missing)} "
            f"(written by an older MENTOR?)"
        )


def _objective_index(names: Sequence[str], objective: int | str) -> int:
    if isinstance(objective, str):
        if objective not in names:
            raise ValueError(f"objective {objective!r} is not one of the run's objectives {list(names)}")
        return list(names).index(objective)
    index = int(objective)
    if not -len(names) <= index < len(names):
        raise ValueError(f"objective index {index} is out of range for the run's objectives {list(names)}")
    return index % len(names)


def _axis_label(name: str) -> str:
    return {"performance": "performance F", "experience": "experience gain G", "return": "episode return"}.get(name, name)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def _integer_ticks(ax: "Axes") -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def _stage_switch(records: list[dict], x: np.ndarray, by_timesteps: bool) -> float | None:
    """Where stage 2 starts on the x axis, or ``None`` (a single-stage run)."""
    stages = np.array([int(r.get("stage", 1)) for r in records])
    later = np.flatnonzero(stages >= 2)
    if len(later) == 0:
        return None
    first = int(later[0])
    if first == 0:
        return float(x[0]) - (0 if by_timesteps else 0.5)
    if by_timesteps:
        return float(x[first - 1])   # cumulative steps at the end of the last stage-1 generation
    return 0.5 * (float(x[first - 1]) + float(x[first]))


# --- Pareto front ------------------------------------------------------------------------
def _draw_pareto(ax: "Axes", fitness: np.ndarray, ranks: np.ndarray, names: Sequence[str], objectives=(0, 1)) -> None:
    import matplotlib
    from matplotlib.colors import BoundaryNorm

    i, j = objectives
    x, y = fitness[:, i], fitness[:, j]
    top = int(ranks.max()) if len(ranks) else 0
    cmap = matplotlib.colormaps["viridis_r"].resampled(top + 1)
    norm = BoundaryNorm(np.arange(-0.5, top + 1.5), cmap.N)
    points = ax.scatter(x, y, c=ranks, cmap=cmap, norm=norm, s=28, edgecolors="none", alpha=0.85,
                        label="_population", zorder=2)
    ax.scatter([], [], s=28, color="0.45", label=f"genomes ({len(x)}), colour: rank")
    points.set_gid("population")
    front = np.flatnonzero(ranks == 0)
    order = front[np.lexsort((-y[front], x[front]))]
    ax.plot(x[order], y[order], color="tab:red", lw=1.2, zorder=3, label="_front_line", gid="front_line")
    marked = ax.scatter(x[front], y[front], s=70, facecolors="none", edgecolors="tab:red", linewidths=1.5,
                        label=f"Pareto front (rank 0, {len(front)})", zorder=4)
    marked.set_gid("pareto_front")
    cbar = ax.figure.colorbar(points, ax=ax, ticks=np.arange(top + 1) if top < 12 else None)
    cbar.set_label("non-dominated rank")
    ax.set_xlabel(_axis_label(names[i]))
    ax.set_ylabel(_axis_label(names[j]))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")


def _check_fitness(fitness: Any, ranks: Any) -> tuple[np.ndarray, np.ndarray]:
    fitness = np.asarray(fitness, dtype=np.float64)
    ranks = np.asarray(ranks)
    if fitness.ndim != 2 or fitness.shape[1] < 2:
        raise ValueError(f"fitness must be [P, K] with K >= 2 objectives, got shape {fitness.shape}")
    if ranks.shape != (len(fitness),):
        raise ValueError(f"ranks must be [P] = [{len(fitness)}], got shape {ranks.shape}")
    return fitness, ranks.astype(np.int64)


def figure_pareto(fitness: Any, ranks: Any, names: Sequence[str] | None = None, title: str | None = None) -> "Figure":
    """Objective 0 vs objective 1 of a population (``fitness`` ``[P, K]``, ``ranks`` ``[P]``,
    0 = Pareto front), for ``logger.record(key, Figure(fig, close=True))``."""
    fitness, ranks = _check_fitness(fitness, ranks)
    names = list(names) if names is not None else [f"objective {k}" for k in range(fitness.shape[1])]
    fig = _new_figure()
    ax = fig.add_subplot()
    _draw_pareto(ax, fitness, ranks, names)
    if title:
        ax.set_title(title)
    return fig


def plot_pareto_front(run_dir_or_records: Any, generation: int = -1, save: str | Path | None = None) -> "Figure":
    """Performance (objective 0) vs experience gain (objective 1) of every genome of one
    generation, coloured by non-dominated rank; the Pareto front (rank 0) is ringed in
    red and connected.

    :param run_dir_or_records: a run directory or its list of generation records.
    :param generation: the generation number as recorded (from 1); negative counts from
        the end (-1: the last).
    :param save: write the figure there too (PNG, or any format matplotlib knows).
    :raises ValueError: the run has fewer than two objectives, or no such generation.
    """
    records = _records(run_dir_or_records)
    record = _select(records, generation)
    _need(record, "genome_objectives", "genome_ranks", "objective_names")
    names = record["objective_names"]
    if len(names) < 2:
        raise ValueError(f"a Pareto front needs two objectives; the run has {names}")
    fitness, ranks = _check_fitness(record["genome_objectives"], record["genome_ranks"])
    fig = _new_figure()
    ax = fig.add_subplot()
    _draw_pareto(ax, fitness, ranks, names)
    stage = record.get("stage")
    ax.set_title(f"{_source_name(run_dir_or_records)}: generation {record['generation']}"
                 + (f" (stage {stage})" if stage is not None else "") + f", {len(fitness)} genomes")
    _save(fig, save)
    return fig


# --- convergence ---------------------------------------------------------------------------
def plot_convergence(
    runs: Sequence[Any],
    labels: Sequence[str] | None = None,
    x: str = "generation",
    objective: int | str = 0,
    save: str | Path | None = None,
) -> "Figure":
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
        labels = [_source_name(r) if not isinstance(r, (str, Path)) else Path(r).name for r in runs]
        if len(set(labels)) < len(labels):
            labels = [f"{label} ({k})" for k, label in enumerate(labels)]
    labels = list(labels)
    if len(labels) != len(runs):
        raise ValueError(f"labels: {len(labels)} given for {len(runs)} runs")
    fig = _new_figure()
    ax = fig.add_subplot()
    by_timesteps = x == "timesteps"
    names_seen: set[str] = set()
    for k, (run, label) in enumerate(zip(runs, labels)):
        records = _records(run)
        names = records[-1].get("objective_names") or list(records[-1]["objectives"])
        index = _objective_index(names, objective)
        name = names[index]
        names_seen.add(name)
        xs = np.array([r["num_timesteps"] if by_timesteps else r["generation"] for r in records], dtype=np.float64)
        best = np.array([r["objectives"][name]["best"] for r in records], dtype=np.float64)
        mean = np.array([r["objectives"][name]["mean"] for r in records], dtype=np.float64)
        colour = _RUN_COLOURS[k % len(_RUN_COLOURS)]
        ax.plot(xs, best, color=colour, lw=1.8, marker="o" if len(xs) < 30 else None, ms=3,
                label=f"{label}: best", gid=f"best:{label}")
        ax.plot(xs, mean, color=colour, lw=1.2, ls="--", label=f"{label}: mean", gid=f"mean:{label}")
        switch = _stage_switch(records, xs, by_timesteps)
        if switch is not None:
            ax.axvline(switch, color=colour, ls=":", lw=1.2, label=f"{label}: stage 2 starts", gid=f"switch:{label}")
    ax.set_xlabel("env steps" if by_timesteps else "generation")
    if not by_timesteps:
        _integer_ticks(ax)
    ax.set_ylabel(_axis_label(names_seen.pop()) if len(names_seen) == 1 else f"objective {objective}")
    ax.set_title("convergence history")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    _save(fig, save)
    return fig


# --- niches ---------------------------------------------------------------------------------
def _niche_matrix(history: Any) -> tuple[np.ndarray, list[str]]:
    """``[G, N]`` sizes and the niche ids from a list of ``{id: size}`` or a 2-D array."""
    if isinstance(history, np.ndarray) or (len(history) and not isinstance(history[0], dict)):
        sizes = np.asarray(history, dtype=np.float64)
        if sizes.ndim != 2:
            raise ValueError(f"niche sizes must be [G, N] or a list of {{niche: size}}, got shape {sizes.shape}")
        return sizes, [str(n) for n in range(sizes.shape[1])]
    ids = sorted({str(n) for sizes in history for n in sizes}, key=lambda s: (len(s), s))
    index = {n: c for c, n in enumerate(ids)}
    sizes = np.zeros((len(history), len(ids)))
    for g, row in enumerate(history):
        for n, size in row.items():
            sizes[g, index[str(n)]] = size
    return sizes, ids


def _draw_niches(ax: "Axes", gens: np.ndarray, sizes: np.ndarray, relative: bool) -> None:
    import matplotlib

    totals = sizes.sum(axis=1, keepdims=True)
    values = sizes / np.where(totals > 0, totals, 1.0) if relative else sizes
    # Order the layers by first appearance so long-lived niches sit at the bottom.
    present = sizes > 0
    first = np.where(present.any(axis=0), present.argmax(axis=0), len(gens))
    order = np.argsort(first, kind="stable")
    cmap = matplotlib.colormaps["tab20"]
    colours = [cmap(c % 20) for c in range(len(order))]
    if len(gens) > 1:
        ax.stackplot(gens, values[:, order].T, colors=colours, linewidth=0.3, edgecolor="white")
    else:
        bottom = np.zeros(len(gens))
        for c, n in enumerate(order):
            ax.bar(gens, values[:, n], bottom=bottom, color=colours[c], width=0.8, edgecolor="white", lw=0.3)
            bottom = bottom + values[:, n]
    largest = values.max(axis=1) if values.size else np.zeros(len(gens))
    ax.plot(gens, largest, color="black", lw=2.0, marker="o" if len(gens) < 3 else None,
            label="largest niche", gid="largest_niche")
    ax.set_xlabel("generation")
    _integer_ticks(ax)
    ax.set_ylabel("share of the population" if relative else "genomes")
    if relative:
        ax.set_ylim(0, 1.03)
    ax.set_xlim(gens[0] - 0.5, gens[-1] + 0.5) if len(gens) == 1 else ax.set_xlim(gens[0], gens[-1])
    counts = present.sum(axis=1)
    ax.legend(loc="upper right", fontsize="small",
              title=f"{_plural(sizes.shape[1], 'niche')} in all, {counts.min()}-{counts.max()} per generation",
              title_fontsize="small")
    ax.grid(True, alpha=0.3)


def figure_niches(niche_sizes_history: Any, relative: bool = True, generations: Sequence[int] | None = None) -> "Figure":
    """Stacked niche sizes per generation from a list of ``{niche id: size}`` (one per
    generation) or a ``[G, N]`` array, for TensorBoard."""
    if len(niche_sizes_history) == 0:
        raise ValueError("niche_sizes_history is empty")
    sizes, _ = _niche_matrix(niche_sizes_history)
    gens = np.arange(1, len(sizes) + 1) if generations is None else np.asarray(generations)
    if len(gens) != len(sizes):
        raise ValueError(f"generations: {len(gens)} given for {len(sizes)} rows of niche sizes")
    fig = _new_figure()
    _draw_niches(fig.add_subplot(), gens, sizes, relative)
    return fig


def plot_niche_sizes(run_dir_or_records: Any, relative: bool = True, save: str | Path | None = None) -> "Figure":
    """The niches' sizes per generation, stacked (shares of the population by default,
    as in the thesis's figures 4.6-4.7 and 4.12-4.13), the largest niche's share as a
    black line; a dotted line marks where stage 2 starts."""
    records = _records(run_dir_or_records)
    for r in records:
        _need(r, "niche_sizes")
    gens = np.array([r["generation"] for r in records], dtype=np.float64)
    sizes, _ = _niche_matrix([r["niche_sizes"] for r in records])
    fig = _new_figure()
    ax = fig.add_subplot()
    _draw_niches(ax, gens, sizes, relative)
    switch = _stage_switch(records, gens, False)
    if switch is not None:
        ax.axvline(switch, color="black", ls=":", lw=1.2, label="stage 2 starts", gid="switch")
        ax.legend(loc="upper right", fontsize="small", title=ax.get_legend().get_title().get_text(),
                  title_fontsize="small")
    ax.set_title(f"{_source_name(run_dir_or_records)}: niche sizes")
    _save(fig, save)
    return fig


# --- complexity ------------------------------------------------------------------------------
def plot_performance_vs_complexity(
    run_dir_or_records: Any, generation: int = -1, objective: int | str = 0, save: str | Path | None = None
) -> "Figure":
    """Objective 0 (performance) vs complexity (FLOPs of a forward pass over those of the
    minimal network) of every genome of one generation (default the last), with a
    least-squares trend line (and its correlation r) and the best genome starred
    (thesis figures 4.8-4.9, 4.14-4.15)."""
    records = _records(run_dir_or_records)
    record = _select(records, generation)
    _need(record, "genome_objectives", "genome_complexity", "objective_names")
    names = record["objective_names"]
    index = _objective_index(names, objective)
    fitness = np.asarray(record["genome_objectives"], dtype=np.float64).reshape(len(record["genome_complexity"]), -1)
    perf = fitness[:, index]
    complexity = np.asarray(record["genome_complexity"], dtype=np.float64)
    fig = _new_figure()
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
    ax.set_ylabel(_axis_label(names[index]))
    ax.set_title(f"{_source_name(run_dir_or_records)}: generation {record['generation']}, performance vs complexity")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    _save(fig, save)
    return fig


# --- trajectory -----------------------------------------------------------------------------
def _load_model(model: Any) -> tuple[Any, bool]:
    """(model, whether we loaded it and so must close it)."""
    if isinstance(model, (str, Path)):
        path = Path(model)
        if path.is_dir():
            path = path / MODEL_FILE
        if not path.is_file() and path.suffix != ".zip" and path.with_suffix(".zip").is_file():
            path = path.with_suffix(".zip")
        if not path.is_file():
            raise FileNotFoundError(f"model file {str(path)!r} does not exist")
        import mentor_envs  # noqa: F401  (registers the mentor/... ids)
        from mentor_trainer import MENTOR

        return MENTOR.load(path, n_workers=0), True
    return model, False


def _make_navigation_env(model: Any, scenarios: Any) -> Any:
    import gymnasium as gym

    import mentor_envs  # noqa: F401

    if model.env_id is None:
        raise ValueError("the model has no env id (trained on an env instance without a spec); cannot rebuild its env")
    kwargs = {**dict(model.env_kwargs or {}), "scenarios": scenarios}
    try:
        env = gym.make(model.env_id, disable_env_checker=True, **kwargs)
    except TypeError as error:
        raise ValueError(f"{model.env_id} is not a navigation env (it takes no scenarios: {error})") from None
    unwrapped = env.unwrapped
    if not all(hasattr(unwrapped, a) for a in ("pose", "robot", "scenarios")):
        env.close()
        raise ValueError(f"{model.env_id} is not a navigation env (no pose, robot and scenarios)")
    return env


def is_navigation_env_id(env_id: str | None) -> bool:
    """Whether ``env_id`` is registered with a :class:`mentor_envs.NavigationEnv` entry point."""
    if not env_id:
        return False
    import gymnasium as gym

    import mentor_envs  # noqa: F401

    spec = gym.registry.get(env_id)
    if spec is None:
        return False
    entry = spec.entry_point
    if isinstance(entry, str):
        return entry.startswith("mentor_envs") and "Navigation" in entry
    from mentor_envs.navigation import NavigationEnv

    return isinstance(entry, type) and issubclass(entry, NavigationEnv)


def record_trajectory(model: Any, scenario: int = 0, scenarios: Any = "unseen") -> dict[str, Any]:
    """Run the model's best network through one scenario of a navigation env.

    :param model: a ``MENTOR`` model or the path of its ``model.zip`` (or its run dir).
    :param scenario: index in the suite.
    :param scenarios: ``"unseen"``, ``"train"`` or a ``ScenarioSuite``.
    :returns: ``poses`` ``[T+1, 3]`` (x, y, heading after reset and after each step),
        ``sensors`` ``[T+1, S]`` (the first ``S`` observation entries, at the same times),
        ``actions`` ``[T, 2]`` (rotate, translate as applied: clipped to the action space),
        ``rewards`` ``[T]``, ``info`` (the last step's), ``scenario`` (the ``Scenario``),
        ``robot`` (the ``RobotSpec``), ``env_id``, ``suite`` (its name).
    """
    model, owned = _load_model(model)
    try:
        env = _make_navigation_env(model, scenarios)
        try:
            unwrapped = env.unwrapped
            n = len(unwrapped.scenarios)
            if not isinstance(scenario, (int, np.integer)) or not 0 <= int(scenario) < n:
                raise ValueError(f"scenario {scenario!r} is out of range: the suite {unwrapped.scenarios.name!r} "
                                 f"has {n} scenarios (0..{n - 1})")
            robot = unwrapped.robot
            s = robot.n_sensors
            low, high = env.action_space.low, env.action_space.high
            obs, _ = env.reset(options={"scenario": int(scenario)})
            poses, sensors, actions, rewards = [unwrapped.pose], [np.asarray(obs[:s])], [], []
            info: dict = {}
            while True:
                action, _ = model.predict(obs, deterministic=True)
                action = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), low, high)
                obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
                poses.append(unwrapped.pose)
                sensors.append(np.asarray(obs[:s]))
                actions.append(action)
                rewards.append(reward)
                if terminated or truncated:
                    break
            return {
                "poses": np.asarray(poses, dtype=np.float64),
                "sensors": np.asarray(sensors, dtype=np.float64),
                "actions": np.asarray(actions, dtype=np.float64).reshape(-1, 2),
                "rewards": np.asarray(rewards, dtype=np.float64),
                "info": dict(info),
                "scenario": unwrapped.scenarios[int(scenario)],
                "scenario_index": int(scenario),
                "robot": robot,
                "env_id": model.env_id,
                "suite": getattr(unwrapped.scenarios, "name", str(scenarios)),
            }
        finally:
            env.close()
    finally:
        if owned:
            model.close()


def _body_corners(robot: Any, pose: Sequence[float]) -> np.ndarray:
    x, y, h = pose
    hl, hw = 0.5 * robot.length, 0.5 * robot.width
    local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
    c, s = math.cos(h), math.sin(h)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def _outcome(info: dict) -> str:
    if info.get("is_success"):
        return "reached the goal"
    if info.get("collision"):
        return "collided"
    return "time ran out"


def plot_trajectory(
    model_path: Any, scenario: int = 0, scenarios: Any = "unseen", save: str | Path | None = None
) -> "Figure":
    """The best network driven through one navigation scenario: (left) the path on the
    layout (arena walls, obstacles, start pose, goal and goal radius, the body at the
    start and the end, the sensor rays at the end); (right) the sensor readings, the
    rotate action and the translate action per step.

    :param model_path: ``model.zip`` (or its run directory), or a loaded ``MENTOR``.
    :param scenario: index in the suite; ``scenarios``: ``"unseen"`` (default), ``"train"``
        or a ``ScenarioSuite``.
    :raises ValueError: the model's env is not a navigation env, or no such scenario.
    """
    from matplotlib.patches import Circle, Polygon, Rectangle

    data = record_trajectory(model_path, scenario, scenarios)
    robot, sc, poses = data["robot"], data["scenario"], data["poses"]
    layout = sc.layout
    w, h = layout.arena_size
    fig = _new_figure(figsize=(12.0, 5.6))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.0, 1.15))
    ax = fig.add_subplot(grid[:, 0])
    ax.add_patch(Rectangle((0, 0), w, h, fill=False, edgecolor="black", lw=2.0, gid="arena"))
    for x0, y0, x1, y1 in layout.obstacles:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="0.45", edgecolor="0.2", lw=0.6, gid="obstacle"))
    ax.add_patch(Circle(sc.goal, robot.goal_radius, facecolor="tab:green", alpha=0.18, edgecolor="tab:green",
                        ls="--", gid="goal_radius"))
    ax.plot(*sc.goal, marker="*", ms=14, color="tab:green", ls="none", label="goal", gid="goal")
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", lw=1.5, marker=".", ms=4, label=f"path ({len(poses) - 1} moves)",
            gid="path")
    ax.plot(*sc.start[:2], marker="o", ms=8, color="tab:blue", ls="none", label="start", gid="start")
    arrow = 2.5 * max(robot.length, 0.02 * max(w, h))
    ax.annotate("", xy=(sc.start[0] + arrow * math.cos(sc.start[2]), sc.start[1] + arrow * math.sin(sc.start[2])),
                xytext=sc.start[:2], arrowprops={"arrowstyle": "->", "color": "tab:blue", "lw": 1.2})
    ax.add_patch(Polygon(_body_corners(robot, poses[0]), closed=True, facecolor="tab:blue", alpha=0.5, gid="body_start"))
    outcome = _outcome(data["info"])
    end_colour = {"reached the goal": "tab:green", "collided": "tab:red"}.get(outcome, "tab:orange")
    ax.add_patch(Polygon(_body_corners(robot, poses[-1]), closed=True, facecolor=end_colour, alpha=0.8, gid="body_end"))
    # The rays of the last reading, from each mount along its direction, as long as the reading.
    xe, ye, he = poses[-1]
    c, s = math.cos(he), math.sin(he)
    for (mx, my), direction, reading in zip(robot.sensor_mounts, robot.sensor_directions, data["sensors"][-1]):
        px, py = xe + c * mx - s * my, ye + s * mx + c * my
        free = reading >= robot.sensor_range
        ax.plot([px, px + reading * math.cos(he + direction)], [py, py + reading * math.sin(he + direction)],
                color="tab:purple", lw=0.8, alpha=0.5 if free else 0.9, ls=":" if free else "-", gid="ray")
    ax.plot(xe, ye, color=end_colour, marker="X", ms=9, mec="black", mew=0.6, ls="none",
            label=f"end: {outcome}", gid="end")
    ax.plot([], [], color="tab:purple", lw=0.8, label="sensor rays at the end")
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_ylim(-0.02 * h, 1.02 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    perf = data["info"].get("performance")
    ax.set_title(f"{data['env_id']}, {data['suite']} scenario {data['scenario_index']}"
                 + (f"\nperformance {perf:.3f}, final distance {data['info'].get('final_distance', float('nan')):.2f} m"
                    if perf is not None else ""), fontsize="medium")
    ax.legend(loc="upper left", fontsize="x-small", framealpha=0.85)

    steps = np.arange(len(poses))
    ax_s = fig.add_subplot(grid[0, 1])
    for k in range(data["sensors"].shape[1]):
        ax_s.plot(steps, data["sensors"][:, k], lw=1.2, label=f"sensor {k}", gid=f"sensor:{k}")
    ax_s.axhline(robot.sensor_range, color="0.5", lw=0.8, ls=":")
    ax_s.set_ylim(-0.03 * robot.sensor_range, 1.35 * robot.sensor_range)   # room for the legend above the range
    ax_s.set_ylabel("reading (m)")
    ax_s.set_title("sensor readings and actions per step", fontsize="medium")
    ax_s.legend(loc="upper right", fontsize="x-small", ncol=min(4, data["sensors"].shape[1]))
    moves = np.arange(1, len(poses))
    ax_r = fig.add_subplot(grid[1, 1], sharex=ax_s)
    # Markers keep a one-move episode visible (a step line of one point draws nothing).
    ax_r.step(moves, data["actions"][:, 0], where="mid", color="tab:red", lw=1.2, marker=".", gid="rotate")
    ax_r.axhline(0.0, color="0.5", lw=0.6)
    ax_r.set_ylim(robot.rotate_range[0] * 1.05, robot.rotate_range[1] * 1.05)
    ax_r.set_ylabel("rotate (rad)")
    ax_t = fig.add_subplot(grid[2, 1], sharex=ax_s)
    ax_t.step(moves, data["actions"][:, 1], where="mid", color="tab:brown", lw=1.2, marker=".", gid="translate")
    lo, hi = robot.translate_range
    ax_t.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    ax_t.set_ylabel("translate (m)")
    ax_t.set_xlabel("step")
    for a in (ax_s, ax_r, ax_t):
        a.grid(True, alpha=0.3)
    for a in (ax_s, ax_r):
        a.tick_params(labelbottom=False)
    _save(fig, save)
    return fig


# --- everything at once ------------------------------------------------------------------------
def plot_run(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    compare_with: Iterable[str | Path] = (),
    *,
    scenario: int = 0,
    scenarios: Any = "unseen",
    log: Callable[[str], Any] | None = print,
) -> list[Path]:
    """Write every figure that applies to ``run_dir`` as PNG into ``out_dir`` (default
    ``run_dir/plots``) and return their paths:

    ``pareto_front.png`` (runs with two or more objectives), ``convergence.png`` (with the
    ``compare_with`` runs on the same axes), ``niche_sizes.png``,
    ``performance_vs_complexity.png`` and ``trajectory.png`` (when ``model.zip`` is there
    and its env is a navigation env). What is skipped is reported through ``log``
    (``None``: silent).
    """
    say = log or (lambda message: None)
    run_dir = Path(run_dir)
    records = load_generations(run_dir)
    others = [Path(p) for p in compare_with]
    for other in others:
        load_generations(other)   # fail before drawing anything
    out = Path(out_dir) if out_dir is not None else run_dir / PLOTS_DIR
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def emit(name: str, draw: Callable[[], "Figure"]) -> None:
        path = out / name
        fig = draw()
        _save(fig, path)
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
    model_path = run_dir / MODEL_FILE
    if not model_path.is_file():
        say(f"skipped trajectory.png: no {MODEL_FILE} in {str(run_dir)!r}")
    else:
        model, _ = _load_model(model_path)
        try:
            if is_navigation_env_id(model.env_id):
                emit("trajectory.png", lambda: plot_trajectory(model, scenario=scenario, scenarios=scenarios))
            else:
                say(f"skipped trajectory.png: {model.env_id or 'the env'} is not a navigation env")
        finally:
            model.close()
    return written


def _compare_labels(paths: Sequence[Path]) -> list[str]:
    labels = [p.resolve().name for p in paths]
    if len(set(labels)) < len(labels):
        labels = [f"{p.resolve().parent.name}/{p.resolve().name}" for p in paths]
    if len(set(labels)) < len(labels):
        labels = [f"{label} ({k})" for k, label in enumerate(labels)]
    return labels


# --- command line ----------------------------------------------------------------------------------
def add_plot_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``mentor plot RUN_DIR [--compare OTHER_RUN ...] [--out DIR]``; sets
    ``func=run_plot`` as the parser's default."""
    parser.add_argument("run_dir", help="run directory (holds generations.jsonl, and model.zip for the trajectory)")
    parser.add_argument("--compare", nargs="+", default=[], metavar="OTHER_RUN",
                        help="other run directories drawn beside it in the convergence plot")
    parser.add_argument("--out", default=None, help=f"folder for the PNG files (default RUN_DIR/{PLOTS_DIR})")
    parser.add_argument("--scenario", type=int, default=0, help="scenario index of the trajectory (default 0)")
    parser.add_argument("--scenarios", default="unseen", help="suite of the trajectory: unseen (default) or train")
    parser.set_defaults(func=run_plot)
    return parser


def run_plot(args: argparse.Namespace) -> int:
    """``mentor plot``: write the figures, print their paths; 2 on bad input."""
    import sys

    try:
        paths = plot_run(args.run_dir, out_dir=args.out, compare_with=args.compare or (),
                         scenario=args.scenario, scenarios=args.scenarios,
                         log=lambda message: print(message, file=sys.stderr))
    except (FileNotFoundError, ValueError) as error:
        print(f"mentor plot: error: {error}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0
