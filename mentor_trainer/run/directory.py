"""What a run writes to its ``run_dir`` (``MENTOR(run_dir=...)``; read back by
:mod:`mentor_trainer.figures.records`):

* ``generations.jsonl``: one JSON object a generation, its statistics and every genome's
  key, objectives, non-dominated rank, niche, complexity and episode count (and, with
  constraints, its total violation).
* ``refinement.json``: the weight refinement's report, when the run has one.
* ``model.zip``: the model, when the user saves it there (the command line does).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

GENERATIONS_FILE = "generations.jsonl"
REFINEMENT_FILE = "refinement.json"
MODEL_FILE = "model.zip"


def append_generation(
    run_dir: Path,
    stats: dict[str, Any],
    *,
    schedule: str,
    stage1_generations: int | None,
    objective_names: Sequence[str],
    keys: np.ndarray,
    fitness: np.ndarray,
    ranks: np.ndarray,
    niche_of: np.ndarray,
    complexity: np.ndarray,
    episodes: np.ndarray,
    violation: np.ndarray | None = None,
) -> None:
    """Append one generation's line to ``run_dir/generations.jsonl``: ``stats`` (a
    ``GenerationStats.to_dict()``), the schedule, and the per-genome arrays (aligned
    with the generation's population; ``fitness`` ``[P, K]``; ``violation``, each
    genome's total constraint violation, written only for a run with constraints)."""
    line = {
        **stats,
        "schedule": schedule,
        "stage1_generations": stage1_generations,
        "objective_names": list(objective_names),
        "genome_keys": keys.tolist(),
        "genome_objectives": fitness.tolist(),
        "genome_ranks": ranks.tolist(),
        "pareto_front": np.flatnonzero(ranks == 0).tolist(),
        "genome_niches": niche_of.tolist(),
        "genome_complexity": complexity.tolist(),
        "genome_episodes": episodes.tolist(),
        "wall_time": time.time(),
    }
    if violation is not None:
        line["genome_violation"] = violation.tolist()
    run_dir.mkdir(parents=True, exist_ok=True)
    with open(run_dir / GENERATIONS_FILE, "a", encoding="utf-8") as handle:
        handle.write(json.dumps(line) + "\n")


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``: a
    reader never sees half a file, and an interrupted write leaves the old one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.tmp")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)
    return path


def write_json(path: str | Path, data: Any) -> Path:
    """``data`` as indented JSON at ``path``, written atomically (:func:`write_text_atomic`)."""
    return write_text_atomic(path, json.dumps(data, indent=1))


def write_refinement(run_dir: Path, report: dict[str, Any]) -> None:
    """Write ``run_dir/refinement.json`` whole, then rename: a reader never sees half a file."""
    write_json(run_dir / REFINEMENT_FILE, report)
