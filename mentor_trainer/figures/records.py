"""Reading what a run wrote to its run directory (see :mod:`mentor_trainer.run.directory`):
the generation records of ``generations.jsonl``, one generation of them, the objectives
they name, and where a dual run's stage 2 starts.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mentor_trainer.run.directory import GENERATIONS_FILE, MODEL_FILE

__all__ = ["GENERATIONS_FILE", "MODEL_FILE", "load_generations", "read_records", "select_generation", "require",
           "objective_index", "source_name", "stage_switch_position"]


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


def read_records(source: Any) -> list[dict]:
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


def source_name(source: Any) -> str:
    return Path(source).name or str(source) if isinstance(source, (str, Path)) else "run"


def select_generation(records: list[dict], generation: int) -> dict:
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


def require(record: dict, *keys: str) -> None:
    missing = [k for k in keys if k not in record]
    if missing:
        raise ValueError(
            f"generation {record.get('generation')} record lacks {', '.join(missing)} "
            f"(written by an older MENTOR?)"
        )


def objective_index(names: Sequence[str], objective: int | str) -> int:
    if isinstance(objective, str):
        if objective not in names:
            raise ValueError(f"objective {objective!r} is not one of the run's objectives {list(names)}")
        return list(names).index(objective)
    index = int(objective)
    if not -len(names) <= index < len(names):
        raise ValueError(f"objective index {index} is out of range for the run's objectives {list(names)}")
    return index % len(names)


def stage_switch_position(records: list[dict], x: np.ndarray, by_timesteps: bool) -> float | None:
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
