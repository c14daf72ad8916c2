"""The comparison's tables and learning curves (:mod:`baselines.compare` writes them):
one row of metrics per run, the mean and std per algorithm, the Markdown table, the
curve rows and the curve plot."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

from baselines.common import RunResult
from mentor_envs.catalog import is_navigation_env, report_info_keys

__all__ = ["run_metrics", "summarize", "markdown_table", "metric_names", "write_csv", "curve_rows", "plot_curves"]


# --- tables -----------------------------------------------------------------------------------
def run_metrics(result: RunResult) -> dict[str, float]:
    """The numbers of one run that the table aggregates, by column name."""
    metrics: dict[str, float] = {}
    keys = report_info_keys(result.env_id)
    for name, suite in result.suites.items():
        metrics[f"success_{name}"] = suite.success_rate
        if is_navigation_env(result.env_id):
            metrics[f"performance_{name}"] = suite.mean_performance
        if "task_completion" in keys:
            metrics[f"task_completion_{name}"] = suite.task_completion
        if "constraint_violation" in keys:
            metrics[f"constraint_held_{name}"] = suite.constraint_held
        metrics[f"return_{name}"] = suite.mean_return
    metrics.update(
        env_steps=float(result.env_steps),
        wall_seconds=result.wall_seconds,
        parameters=float(result.parameters),
        flops=float(result.flops),
    )
    return metrics


def summarize(results: list[RunResult]) -> list[dict[str, Any]]:
    """One row per algorithm (in run order): mean and std over seeds of every metric."""
    rows = []
    for algo in dict.fromkeys(r.algo for r in results):
        runs = [run_metrics(r) for r in results if r.algo == algo]
        row: dict[str, Any] = {"algo": algo, "seeds": len(runs)}
        for key in runs[0]:
            values = np.array([m[key] for m in runs], dtype=float)
            row[f"{key}_mean"] = float(values.mean())
            row[f"{key}_std"] = float(values.std())
        notes = sorted({r.notes for r in results if r.algo == algo and r.notes})
        row["notes"] = "; ".join(notes)
        rows.append(row)
    return rows


_HEADERS = {
    "success": "success {}",
    "performance": "f {}",
    "task_completion": "task completion {}",
    "constraint_held": "constraint held {}",
    "return": "return {}",
    "env_steps": "env steps",
    "wall_seconds": "wall s",
    "parameters": "params",
    "flops": "FLOPs",
}


def _header(metric: str) -> str:
    for prefix, label in _HEADERS.items():
        if metric == prefix:
            return label
        if metric.startswith(prefix + "_"):
            return label.format(metric[len(prefix) + 1 :])
    return metric


def _cell(mean: float, std: float, metric: str) -> str:
    if metric in ("env_steps", "parameters", "flops"):
        return f"{mean:,.0f}" if std == 0 else f"{mean:,.0f} ± {std:,.0f}"
    digits = 1 if metric.startswith(("return", "wall")) else 2
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def metric_names(rows: list[dict[str, Any]]) -> list[str]:
    return [k[: -len("_mean")] for k in rows[0] if k.endswith("_mean")]


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The summary as a Markdown table, ``mean ± std`` over seeds."""
    metrics = metric_names(rows)
    lines = [
        "| algo | seeds | " + " | ".join(_header(m) for m in metrics) + " |",
        "|---|---|" + "---|" * len(metrics),
    ]
    for row in rows:
        cells = [_cell(row[f"{m}_mean"], row[f"{m}_std"], m) for m in metrics]
        lines.append(f"| {row['algo']} | {row['seeds']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


# --- learning curves --------------------------------------------------------------------------
def curve_rows(results: list[RunResult]) -> list[dict[str, Any]]:
    return [
        {"algo": r.algo, "seed": r.seed, "env_steps": steps, "mean_return": ret, "success_rate": success}
        for r in results
        for steps, ret, success in r.curve
    ]


def plot_curves(results: list[RunResult], path: Path, title: str) -> None:
    """Evaluation return vs env steps, every algorithm; mean over seeds and a ±std band.

    Seeds' points fall on different steps (MENTOR evaluates once per generation), so
    each curve is interpolated onto a common grid before averaging.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4.2))
    for algo in dict.fromkeys(r.algo for r in results):
        runs = [np.array(r.curve, dtype=float) for r in results if r.algo == algo]
        end = min(run[-1, 0] for run in runs)
        grid = np.linspace(0.0, end, 50)
        values = np.stack([np.interp(grid, run[:, 0], run[:, 1]) for run in runs])
        mean, std = values.mean(axis=0), values.std(axis=0)
        (line,) = axes.plot(grid, mean, label=f"{algo} ({len(runs)} seeds)")
        axes.fill_between(grid, mean - std, mean + std, color=line.get_color(), alpha=0.2)
    axes.set_xlabel("env steps")
    axes.set_ylabel("evaluation return (mean over episodes)")
    axes.set_title(title)
    axes.grid(alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
