"""The seeded behaviour fingerprint: a few short seeded runs, each summed up as numbers and
hashed, against ``tests/data/fingerprint.json``.

A change that must not alter results (a refactor, a move) leaves every digest as it is. A
change meant to alter results regenerates the file, and its commit says which run moved
and why::

    python -m tests.fingerprint --write

``python -m tests.fingerprint`` alone prints the runs whose digest differs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

FINGERPRINT_FILE = Path(__file__).parent / "data" / "fingerprint.json"
# Floats are kept to this many significant digits before hashing, so that printing and
# reading them back cannot move a digest.
SIGNIFICANT_DIGITS = 10
# Fields of a generation's record that time the run rather than describe it.
TIMING_FIELDS = {"eval_seconds", "generation_seconds", "steps_per_second", "time_split", "evaluation_split",
                 "train_seconds", "seconds"}


def _canonical(value: Any) -> Any:
    """``value`` as plain JSON data: arrays as lists, floats to ``SIGNIFICANT_DIGITS`` (NaN
    and infinities as strings, which compare equal), timing fields left out."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))
                if str(k) not in TIMING_FIELDS}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, np.ndarray):
        return _canonical(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            return str(float(value))
        return float(f"{float(value):.{SIGNIFICANT_DIGITS}g}")
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot fingerprint a {type(value).__name__}")


def digest(summary: dict[str, Any]) -> str:
    """The SHA-256 of ``summary``'s canonical JSON."""
    text = json.dumps(_canonical(summary), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _probe_actions(model: Any, n: int = 8) -> Any:
    """The policy's deterministic actions on ``n`` observations drawn from a fixed seed."""
    space = model.observation_space
    space.seed(1234)
    observations = np.stack([space.sample() for _ in range(n)])
    actions, _ = model.predict(observations, deterministic=True)
    return actions


def _summary(model: Any) -> dict[str, Any]:
    return {
        "history": model.history,
        "num_timesteps": model.num_timesteps,
        "best_fitness": model.best_fitness,
        "best_genome": {k: v for k, v in model.best_genome.to_arrays().items()},
        "population": [g.to_arrays() for g in model.population],
        "actions": _probe_actions(model),
        "validation": model.validation,
        "refinement": model.refinement,
    }


def lunar_lander_in_worker_processes() -> dict[str, Any]:
    """LunarLander, the default objectives, episodes split over two worker processes."""
    from mentor_trainer import MENTOR

    model = MENTOR("LunarLander-v3", seed=7, population_size=16, episodes_per_genome=2, top_extra_episodes=2,
                   top_fraction=0.25, n_workers=2)
    model.learn(n_generations=4)
    summary = _summary(model)
    model.close()
    return summary


def ugv_dual_stage_with_refinement() -> dict[str, Any]:
    """The UGV navigation task: the dual schedule on two objectives, then a weight refinement."""
    import mentor_envs  # noqa: F401
    from mentor_trainer import MENTOR

    model = MENTOR("mentor/UGVNavigation-v0", preset="tuned-ugv", schedule="dual",
                   objectives=["performance", "experience"], seed=3, population_size=8, episodes_per_genome=2,
                   top_extra_episodes=2, validation_champions=0, n_workers=0, refinement_fraction=0.25,
                   refinement_popsize=3)
    model.learn(n_generations=6)
    summary = _summary(model)
    model.close()
    return summary


def swarm_validation_pick() -> dict[str, Any]:
    """The Swarm navigation task with the validation pick on the held-out layouts."""
    import mentor_envs  # noqa: F401
    from mentor_trainer import MENTOR

    model = MENTOR("mentor/SwarmNavigation-v0", seed=5, population_size=10, episodes_per_genome=2,
                   top_extra_episodes=2, top_fraction=0.2, n_workers=0, validation_champions=2,
                   validation_per_generation=2, validation_scenarios="validation", validation_episodes=4)
    model.learn(n_generations=4)
    summary = _summary(model)
    model.close()
    return summary


def save_load_resume() -> dict[str, Any]:
    """Pendulum: two generations, saved, loaded and resumed for two more."""
    from mentor_trainer import MENTOR

    settings = dict(population_size=12, episodes_per_genome=2, top_extra_episodes=2, top_fraction=0.25, n_workers=0)
    first = MENTOR("Pendulum-v1", seed=9, **settings)
    first.learn(n_generations=2)
    with tempfile.TemporaryDirectory() as folder:
        path = first.save(Path(folder) / "run.zip")
        first.close()
        resumed = MENTOR.load(path, env="Pendulum-v1")
    resumed.learn(n_generations=2, reset_num_timesteps=False)
    summary = _summary(resumed)
    resumed.close()
    return summary


RUNS: dict[str, Callable[[], dict[str, Any]]] = {
    "lunar-lander-worker-processes": lunar_lander_in_worker_processes,
    "ugv-dual-stage-refinement": ugv_dual_stage_with_refinement,
    "swarm-validation-pick": swarm_validation_pick,
    "pendulum-save-load-resume": save_load_resume,
}


def fingerprint(names: list[str] | None = None) -> dict[str, dict[str, Any]]:
    """Each named run (all by default) as ``{"digest": ..., "summary": ...}``."""
    result = {}
    for name in names or list(RUNS):
        summary = _canonical(RUNS[name]())
        result[name] = {"digest": digest(summary), "summary": summary}
    return result


def load() -> dict[str, dict[str, Any]]:
    """The committed fingerprint."""
    return json.loads(FINGERPRINT_FILE.read_text())


def write(result: dict[str, dict[str, Any]]) -> None:
    """Write the fingerprint file through a temporary file and a rename."""
    FINGERPRINT_FILE.parent.mkdir(parents=True, exist_ok=True)
    tmp = FINGERPRINT_FILE.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    tmp.replace(FINGERPRINT_FILE)


def first_difference(expected: Any, actual: Any, where: str = "") -> str | None:
    """The path of the first value where ``actual`` differs from ``expected``, or None."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        for key in sorted(set(expected) | set(actual)):
            if key not in expected or key not in actual:
                return f"{where}.{key} (present in only one)"
            found = first_difference(expected[key], actual[key], f"{where}.{key}")
            if found:
                return found
        return None
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return f"{where} (length {len(expected)} != {len(actual)})"
        for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
            found = first_difference(e, a, f"{where}[{i}]")
            if found:
                return found
        return None
    return None if expected == actual else f"{where}: {expected!r} != {actual!r}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="regenerate tests/data/fingerprint.json")
    parser.add_argument("runs", nargs="*", help=f"runs to compute (default: all): {', '.join(RUNS)}")
    args = parser.parse_args(argv)
    unknown = [name for name in args.runs if name not in RUNS]
    if unknown:
        parser.error(f"unknown runs {unknown}; the runs are {list(RUNS)}")
    result = fingerprint(args.runs or None)
    if args.write:
        stored = load() if FINGERPRINT_FILE.exists() else {}
        write({**stored, **result})
        print(f"wrote {FINGERPRINT_FILE}")
        return 0
    stored = load()
    differing = [name for name in result if stored.get(name, {}).get("digest") != result[name]["digest"]]
    for name in differing:
        print(f"{name}: {first_difference(stored.get(name, {}).get('summary'), result[name]['summary'])}")
    print("fingerprint unchanged" if not differing else f"{len(differing)} run(s) differ")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
