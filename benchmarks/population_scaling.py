"""Generation time by part against population size, on the Swarm-robot's native vector
env and on LunarLander-v3: how each part's cost grows with the work.

For each env and population size P: a MENTOR run of ``--generations`` generations, every
genome running ``--episodes`` episodes (no extra episodes for the top genomes, so the
work is P x episodes), with ``--workers`` processes. The Swarm-robot runs the method's
first stage (objectives performance and experience gain, non-dominated sorting); the
lander selects on its return. The parts of a generation (its last generation's, where
the networks have grown), in wall-clock seconds:

* ``simulation``: inside the envs (process-seconds over the processes);
* ``forward``: the batched forward pass with the observation and action adapters;
* ``evaluation rest``: the rest of the evaluation (compiling the population, the loop's
  bookkeeping, waiting for the slowest process);
* ``objectives``: computing the objectives (the experience gain's MSTs);
* ``selection and variation``: ranks, niching, selection, crossover and mutation.

Each part's growth exponent from the previous P (``log(t2 / t1) / log(P2 / P1)``: 1 is
linear) is printed beside it, and ``--plot`` draws the parts against P (log-log).

    OPENBLAS_NUM_THREADS=1 python benchmarks/population_scaling.py \
        [--populations 100 1000 10000] [--envs swarm lander] [--workers 2] [--plot scaling.png]

A check that it runs (seconds)::

    python benchmarks/population_scaling.py --populations 8 16 --generations 1 --envs lander
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from mentor_trainer import MENTOR

ENVS: dict[str, dict[str, Any]] = {
    "swarm": {"env": "mentor/SwarmNavigation-v0", "objectives": ["performance", "experience"], "schedule": "dual"},
    "lander": {"env": "LunarLander-v3", "objectives": ["return"], "schedule": "single"},
}
PARTS = ("simulation", "forward", "evaluation rest", "objectives", "selection and variation")


def generation_parts(stats: dict[str, Any]) -> dict[str, float]:
    """Wall seconds of each of :data:`PARTS` in one generation's ``history`` row."""
    split = stats["evaluation_split"]
    processes = max(split["processes"], 1.0)
    simulation = split["env"] / processes
    forward = split["forward"] / processes
    time_split = stats["time_split"]
    objectives = sum(v for k, v in time_split.items() if k.startswith("objective_"))
    return {
        "simulation": simulation,
        "forward": forward,
        "evaluation rest": max(stats["eval_seconds"] - simulation - forward, 0.0),
        "objectives": objectives,
        "selection and variation": time_split["niching_selection_variation"],
    }


def measure(name: str, population: int, episodes: int, generations: int, workers: int) -> dict[str, Any]:
    """One run; the parts of its last generation and its totals."""
    setting = ENVS[name]
    with tempfile.TemporaryDirectory() as folder:
        model = MENTOR(setting["env"], objectives=setting["objectives"], schedule=setting["schedule"],
                       population_size=population, episodes_per_genome=episodes, top_extra_episodes=0,
                       validation_champions=0, n_workers=workers, seed=0, run_dir=Path(folder) / "run")
        try:
            model.learn(n_generations=generations)
        finally:
            model.close()
    last = model.history[-1]
    parts = generation_parts(last)
    return {"env": name, "population": population, "episodes": population * episodes, "env steps": last["env_steps"],
            "generation s": last["generation_seconds"], "env share": last["evaluation_split"]["env_share"], **parts}


def growth(rows: list[dict[str, Any]], row: dict[str, Any], part: str) -> float | None:
    """``part``'s growth exponent from the previous population of the same env."""
    earlier = [r for r in rows if r["env"] == row["env"] and r["population"] < row["population"]]
    if not earlier:
        return None
    prev = earlier[-1]
    if prev[part] <= 0 or row[part] <= 0:
        return None
    return math.log(row[part] / prev[part]) / math.log(row["population"] / prev["population"])


def format_table(rows: list[dict[str, Any]]) -> str:
    head = ["env", "P", "env steps", "generation s", "env share",
            *[f"{p} s (share, growth)" for p in PARTS]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [row["env"], str(row["population"]), str(row["env steps"]), f"{row['generation s']:.2f}",
                 f"{row['env share']:.2f}"]
        for part in PARTS:
            exponent = growth(rows, row, part)
            share = row[part] / max(row["generation s"], 1e-12)
            cells.append(f"{row[part]:.3f} ({share:.0%}" + ("" if exponent is None else f", {exponent:.2f}") + ")")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """The parts against P, one panel per env, log-log; written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["env"] for r in rows))
    figure, axes = plt.subplots(1, len(names), figsize=(5.5 * len(names), 4.2), squeeze=False)
    for ax, name in zip(axes[0], names):
        mine = [r for r in rows if r["env"] == name]
        sizes = [r["population"] for r in mine]
        for part in (*PARTS, "generation s"):
            values = [max(r[part], 1e-6) for r in mine]
            ax.plot(sizes, values, marker="o", label="whole generation" if part == "generation s" else part,
                    linestyle="--" if part == "generation s" else "-")
        low, high = min(sizes), max(sizes)
        ref = max(r["generation s"] for r in mine if r["population"] == low)
        ax.plot([low, high], [ref, ref * high / low], color="grey", linewidth=0.8, linestyle=":", label="linear")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("population size")
        ax.set_ylabel("seconds per generation")
        ax.set_title(ENVS[name]["env"])
        ax.legend(fontsize=7)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial.png")
    figure.savefig(partial, dpi=110, metadata={"Software": None})
    plt.close(figure)
    os.replace(partial, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--populations", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--envs", nargs="+", choices=sorted(ENVS), default=["swarm", "lander"])
    parser.add_argument("--episodes", type=int, default=1, help="episodes per genome")
    parser.add_argument("--generations", type=int, default=2, help="the last one is measured")
    parser.add_argument("--workers", type=int, default=2, help="evaluation processes")
    parser.add_argument("--plot", default=None, help="write the figure to this PNG file")
    args = parser.parse_args(argv)
    for name in ("episodes", "generations", "workers"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    if any(p < 2 for p in args.populations):
        parser.error(f"--populations must all be >= 2, got {args.populations}")
    rows = []
    for name in args.envs:
        for population in sorted(args.populations):
            rows.append(measure(name, population, args.episodes, args.generations, args.workers))
            print(f"measured {name} P={population}: {rows[-1]['generation s']:.2f} s", flush=True)
    print(f"\n{args.workers} evaluation processes, {os.cpu_count()} cores; the last of {args.generations} generations\n")
    print(format_table(rows))
    if args.plot:
        plot(rows, Path(args.plot))
        print(f"\nfigure: {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
