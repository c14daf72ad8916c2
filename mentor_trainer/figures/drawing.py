"""The drawings of a run's figures, from plain arrays: numpy and matplotlib only.

:func:`figure_pareto` and :func:`figure_niches` are what the trainer logs to TensorBoard
(``stable_baselines3.common.logger.Figure``); the run plots
(:mod:`mentor_trainer.figures.run_plots`) draw with the same functions.

Figures are made with :mod:`mentor_envs.figure_files` (an Agg canvas, no ``pyplot``), as
the envs' figures are; it and matplotlib are imported on first use, so that logging a
run loads no plotting until a figure is drawn.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

_AXIS_LABELS = {
    "performance": "performance F",
    "experience": "experience gain G",
    "return": "episode return",
    "tasks": "task completion",
    "map": "uncertainty reduction (share of U0)",
}


def axis_label(name: str) -> str:
    return _AXIS_LABELS.get(name, name)


def plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def integer_ticks(ax: Axes) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def draw_pareto(ax: Axes, fitness: np.ndarray, ranks: np.ndarray, names: Sequence[str], objectives=(0, 1)) -> None:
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
    ax.set_xlabel(axis_label(names[i]))
    ax.set_ylabel(axis_label(names[j]))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")


def non_dominated_mask(points: np.ndarray) -> np.ndarray:
    """``[n]`` bool: the rows of ``points`` ``[n, k]`` (maximised) that no other row
    dominates (``>=`` everywhere and ``>`` somewhere); equal rows do not dominate each other."""
    points = np.asarray(points, dtype=np.float64)
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    ge = (points[:, None, :] >= points[None, :, :]).all(axis=2)
    gt = (points[:, None, :] > points[None, :, :]).any(axis=2)
    dominated = (ge & gt).any(axis=0)   # column j: some row i dominates j
    return ~dominated


def draw_constrained_front(ax: Axes, fitness: np.ndarray, violation: np.ndarray, names: Sequence[str],
                           objectives=(0, 1)) -> None:
    """Objective ``i`` vs ``j`` of a constrained population: feasible genomes (violation 0)
    as blue dots, infeasible ones as crosses coloured by their violation, and the feasible
    genomes that no other feasible genome dominates in these two objectives ringed in red
    and connected. Artists carry the gids ``feasible``, ``infeasible`` and ``feasible_front``."""
    i, j = objectives
    violation = np.asarray(violation, dtype=np.float64)
    if violation.shape != (len(fitness),):
        raise ValueError(f"violation must be [P] = [{len(fitness)}], got shape {violation.shape}")
    x, y = fitness[:, i], fitness[:, j]
    feasible = violation <= 0.0
    infeasible = ~feasible
    dots = ax.scatter(x[feasible], y[feasible], s=30, color="tab:blue", alpha=0.8, edgecolors="none",
                      label=f"feasible ({int(feasible.sum())})", zorder=2)
    dots.set_gid("feasible")
    colour = {"c": violation[infeasible], "cmap": "autumn_r"} if infeasible.any() else {"color": "tab:orange"}
    crosses = ax.scatter(x[infeasible], y[infeasible], marker="x", s=34, linewidths=1.3,
                         label=f"infeasible ({int(infeasible.sum())})", zorder=2, **colour)
    crosses.set_gid("infeasible")
    if infeasible.any():
        crosses.set_clim(0.0, max(float(violation[infeasible].max()), 1e-12))
        cbar = ax.figure.colorbar(crosses, ax=ax)
        cbar.set_label("constraint violation of the infeasible")
    rows = np.flatnonzero(feasible)
    front = rows[non_dominated_mask(np.stack([x[rows], y[rows]], axis=1))] if len(rows) else rows
    order = front[np.lexsort((-y[front], x[front]))]
    ax.plot(x[order], y[order], color="tab:red", lw=1.2, zorder=3, label="_front_line", gid="front_line")
    ringed = ax.scatter(x[front], y[front], s=80, facecolors="none", edgecolors="tab:red", linewidths=1.5,
                        label=f"non-dominated feasible ({len(front)})" if len(front) else "no feasible genome",
                        zorder=4)
    ringed.set_gid("feasible_front")
    ax.set_xlabel(axis_label(names[i]))
    ax.set_ylabel(axis_label(names[j]))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")


def check_fitness(fitness: Any, ranks: Any) -> tuple[np.ndarray, np.ndarray]:
    fitness = np.asarray(fitness, dtype=np.float64)
    ranks = np.asarray(ranks)
    if fitness.ndim != 2 or fitness.shape[1] < 2:
        raise ValueError(f"fitness must be [P, K] with K >= 2 objectives, got shape {fitness.shape}")
    if ranks.shape != (len(fitness),):
        raise ValueError(f"ranks must be [P] = [{len(fitness)}], got shape {ranks.shape}")
    return fitness, ranks.astype(np.int64)


def figure_pareto(fitness: Any, ranks: Any, names: Sequence[str] | None = None, title: str | None = None,
                  violation: Any = None) -> Figure:
    """Objective 0 vs objective 1 of a population (``fitness`` ``[P, K]``, ``ranks`` ``[P]``,
    0 = Pareto front), for ``logger.record(key, Figure(fig, close=True))``; with
    ``violation`` (a constrained run's) feasible and infeasible genomes are told apart
    (:func:`draw_constrained_front`)."""
    fitness, ranks = check_fitness(fitness, ranks)
    names = list(names) if names is not None else [f"objective {k}" for k in range(fitness.shape[1])]
    from mentor_envs.figure_files import new_figure

    fig = new_figure()
    ax = fig.add_subplot()
    if violation is None:
        draw_pareto(ax, fitness, ranks, names)
    else:
        draw_constrained_front(ax, fitness, violation, names)
    if title:
        ax.set_title(title)
    return fig


def niche_matrix(history: Any) -> tuple[np.ndarray, list[str]]:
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


def draw_niches(ax: Axes, gens: np.ndarray, sizes: np.ndarray, relative: bool) -> None:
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
    integer_ticks(ax)
    ax.set_ylabel("share of the population" if relative else "genomes")
    if relative:
        ax.set_ylim(0, 1.03)
    ax.set_xlim(gens[0] - 0.5, gens[-1] + 0.5) if len(gens) == 1 else ax.set_xlim(gens[0], gens[-1])
    counts = present.sum(axis=1)
    ax.legend(loc="upper right", fontsize="small",
              title=f"{plural(sizes.shape[1], 'niche')} in all, {counts.min()}-{counts.max()} per generation",
              title_fontsize="small")
    ax.grid(True, alpha=0.3)


def figure_niches(niche_sizes_history: Any, relative: bool = True, generations: Sequence[int] | None = None) -> Figure:
    """Stacked niche sizes per generation from a list of ``{niche id: size}`` (one per
    generation) or a ``[G, N]`` array, for TensorBoard."""
    if len(niche_sizes_history) == 0:
        raise ValueError("niche_sizes_history is empty")
    sizes, _ = niche_matrix(niche_sizes_history)
    gens = np.arange(1, len(sizes) + 1) if generations is None else np.asarray(generations)
    if len(gens) != len(sizes):
        raise ValueError(f"generations: {len(gens)} given for {len(sizes)} rows of niche sizes")
    from mentor_envs.figure_files import new_figure

    fig = new_figure()
    draw_niches(fig.add_subplot(), gens, sizes, relative)
    return fig
