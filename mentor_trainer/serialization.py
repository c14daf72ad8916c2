"""Versioned MENTOR files: one zip for models and checkpoints, no pickle.

Layout of the zip:

* ``mentor.json``: ``format`` (``"mentor-model"``), ``format_version``, the config, the
  env id and spaces, the schedule and objectives, counters, the innovation registry,
  the niche state, the generator state and the history.
* ``arrays.npz``: the genomes (population, best genome, niche representatives, the
  validation pick's champion archive) as
  concatenated gene arrays with per-genome offsets; read with ``allow_pickle=False``.

Loading a file never executes code from it: JSON and plain numeric arrays only. A
truncated, foreign or newer file raises ``ValueError`` saying what is wrong. Files are
written to a temporary name in the target folder and renamed, so an interrupted save
never leaves a half-written file in place of a good one.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.genome import Genome, GenomeLayout, InnovationRegistry
from mentor_trainer.niching import NicheState

if TYPE_CHECKING:  # pragma: no cover
    from mentor_trainer.algorithm import MENTOR

FORMAT = "mentor-model"
FORMAT_VERSION = 1
_GENE_FIELDS = (
    "node_id",
    "node_kind",
    "node_activation",
    "conn_innovation",
    "conn_in",
    "conn_out",
    "conn_weight",
    "conn_enabled",
)


def _pack_genomes(prefix: str, genomes: list[Genome], arrays: dict[str, np.ndarray]) -> None:
    parts = [g.to_arrays() for g in genomes]
    arrays[f"{prefix}/keys"] = np.array([g.key for g in genomes], dtype=np.int64)
    arrays[f"{prefix}/node_counts"] = np.array([len(p["node_id"]) for p in parts], dtype=np.int64)
    arrays[f"{prefix}/conn_counts"] = np.array([len(p["conn_innovation"]) for p in parts], dtype=np.int64)
    for field in _GENE_FIELDS:
        values = [p[field] for p in parts]
        arrays[f"{prefix}/{field}"] = np.concatenate(values) if values else np.zeros(0)


def _unpack_genomes(prefix: str, arrays: Any) -> list[Genome]:
    keys = arrays[f"{prefix}/keys"]
    node_counts = arrays[f"{prefix}/node_counts"]
    conn_counts = arrays[f"{prefix}/conn_counts"]
    fields = {f: arrays[f"{prefix}/{f}"] for f in _GENE_FIELDS}
    if len(node_counts) != len(keys) or len(conn_counts) != len(keys):
        raise ValueError(f"corrupt MENTOR file: '{prefix}' has inconsistent genome counts")
    for f in _GENE_FIELDS:
        expected = node_counts.sum() if f.startswith("node") else conn_counts.sum()
        if len(fields[f]) != expected:
            raise ValueError(f"corrupt MENTOR file: '{prefix}/{f}' has {len(fields[f])} entries, expected {expected}")
    genomes = []
    node_end = np.cumsum(node_counts)
    conn_end = np.cumsum(conn_counts)
    for i, key in enumerate(keys):
        n0, n1 = node_end[i] - node_counts[i], node_end[i]
        c0, c1 = conn_end[i] - conn_counts[i], conn_end[i]
        part = {f: (fields[f][n0:n1] if f.startswith("node") else fields[f][c0:c1]) for f in _GENE_FIELDS}
        genomes.append(Genome.from_arrays(int(key), part))
    return genomes


def _space_to_json(space: gym.Space) -> dict[str, Any]:
    if isinstance(space, gym.spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, gym.spaces.Box):
        return {
            "type": "Box",
            "shape": list(space.shape),
            "low": space.low.reshape(-1).tolist(),
            "high": space.high.reshape(-1).tolist(),
            "dtype": str(space.dtype),
        }
    raise ValueError(f"cannot save a model for space {space}")


def _space_from_json(data: dict[str, Any]) -> gym.Space:
    if data["type"] == "Discrete":
        return gym.spaces.Discrete(int(data["n"]), start=int(data["start"]))
    if data["type"] == "Box":
        shape = tuple(data["shape"])
        dtype = np.dtype(data["dtype"])
        low = np.array(data["low"], dtype=dtype).reshape(shape)
        high = np.array(data["high"], dtype=dtype).reshape(shape)
        return gym.spaces.Box(low, high, shape=shape, dtype=dtype)
    raise ValueError(f"corrupt MENTOR file: unknown space type {data['type']!r}")


def _json_default(value: Any) -> Any:
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _jsonable_kwargs(kwargs: dict[str, Any]) -> dict[str, Any] | None:
    try:
        json.dumps(kwargs, default=_json_default)
    except TypeError:
        return None
    return kwargs


def save_model(model: MENTOR, path: str | Path) -> Path:
    """Write ``model`` to ``path`` (``.zip`` appended when there is no suffix)."""
    path = Path(path)
    if path.suffix == "":
        path = path.with_suffix(".zip")
    arrays: dict[str, np.ndarray] = {}
    _pack_genomes("population", model.population, arrays)
    _pack_genomes("best", [model.best_genome] if model.best_genome is not None else [], arrays)
    niche_ids = sorted(model.niche_state.representatives)
    _pack_genomes("niches", [model.niche_state.representatives[i] for i in niche_ids], arrays)
    _pack_genomes("champions", model.champions.genomes, arrays)
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "mentor_version": _package_version(),
        "config": model.config.to_dict(),
        "preset": model.preset,
        "schedule": model.schedule,
        "schedule_state": model._schedule_state(),
        "objectives": [o.name for o in model.objectives],
        "seed": model.seed,
        "env": {
            "id": model.env_id,
            "kwargs": _jsonable_kwargs(model.env_kwargs),
            "observation_space": _space_to_json(model.observation_space),
            "action_space": _space_to_json(model.action_space),
        },
        "layout": {"n_inputs": model.layout.n_inputs, "n_outputs": model.layout.n_outputs},
        "generation": model.generation,
        "num_timesteps": int(model.num_timesteps),
        "next_key": model._next_key,
        "best_fitness": None if not np.isfinite(model.best_fitness) else model.best_fitness,
        "registry": model.registry.state_dict(),
        "niches": {
            "threshold": model.niche_state.threshold,
            "next_niche_id": model.niche_state.next_niche_id,
            "ids": niche_ids,
        },
        "rng_state": model.rng.bit_generator.state,
        "champion_generations": model.champions.generations,
        "validation": model.validation,
        "validation_timesteps": int(model.validation_timesteps),
        "refinement": model.refinement,
        "history": model.history,
    }
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle, zipfile.ZipFile(handle, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("mentor.json", json.dumps(payload, default=_json_default))
            archive.writestr("arrays.npz", buffer.getvalue())
        os.replace(tmp_name, path)
    except BaseException:
        if os.path.exists(tmp_name):
            os.unlink(tmp_name)
        raise
    return path


def read_payload(path: str | Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The JSON payload and arrays of a MENTOR file, validated.

    :raises FileNotFoundError: no file at ``path`` (nor ``path.zip``).
    :raises ValueError: not a MENTOR file, truncated, or written by a newer version.
    """
    path = Path(path)
    if not path.exists() and path.suffix == "" and path.with_suffix(".zip").exists():
        path = path.with_suffix(".zip")
    if not path.exists():
        raise FileNotFoundError(f"no MENTOR file at {path}")
    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
            if "mentor.json" not in names or "arrays.npz" not in names:
                raise ValueError(f"{path} is not a MENTOR model file (it lacks mentor.json / arrays.npz)")
            payload = json.loads(archive.read("mentor.json"))
            raw_arrays = archive.read("arrays.npz")
    except zipfile.BadZipFile as error:
        raise ValueError(f"{path} is not a MENTOR model file or is truncated ({error})") from error
    except (zipfile.LargeZipFile, EOFError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{path} is a damaged MENTOR model file ({error})") from error
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a MENTOR model file (format {payload.get('format')!r})")
    version = payload.get("format_version")
    if not isinstance(version, int) or version < 1:
        raise ValueError(f"{path}: invalid format_version {version!r}")
    if version > FORMAT_VERSION:
        raise ValueError(
            f"{path} was written by a newer MENTOR (file format {version}); this version reads format "
            f"{FORMAT_VERSION} and older: upgrade mentor"
        )
    try:
        with np.load(io.BytesIO(raw_arrays), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"{path} has damaged or non-numeric arrays ({error})") from error
    return payload, arrays


def load_model(cls: type[MENTOR], path: str | Path, env: Any = None, **kwargs: Any) -> MENTOR:
    """Rebuild a :class:`MENTOR` from a file written by :func:`save_model`."""
    payload, arrays = read_payload(path)
    try:
        return _restore(cls, payload, arrays, env, kwargs)
    except KeyError as error:
        raise ValueError(f"{path} is an incomplete MENTOR model file (missing {error})") from error


def _restore(cls: type[MENTOR], payload: dict[str, Any], arrays: dict[str, np.ndarray], env: Any, kwargs: dict) -> MENTOR:
    allowed = {"tensorboard_log", "verbose", "n_workers", "objectives"}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(f"MENTOR.load: unknown arguments {unknown}; allowed: {sorted(allowed)}")
    config_data = dict(payload["config"])
    if "n_workers" in kwargs:
        config_data["n_workers"] = kwargs.pop("n_workers")
    config = MENTORConfig.from_dict(config_data)
    env_info = payload["env"]
    env_kwargs = env_info.get("kwargs") or {}
    if env is None:
        if env_info.get("id") is None:
            raise ValueError("this model was trained on an env without an id: pass env= to MENTOR.load")
        env = env_info["id"]
    objectives = kwargs.pop("objectives", None)
    if objectives is None:
        if not _objectives_are_builtin(payload["objectives"]):
            raise ValueError(
                f"this model was trained with custom objectives {payload['objectives']}: pass objectives= to MENTOR.load"
            )
        objectives = payload["objectives"]
    model = cls(
        env,
        objectives=objectives,
        schedule=payload["schedule"],
        seed=payload["seed"],
        env_kwargs=env_kwargs if isinstance(env, str) else None,
        _setup_population=False,
        **config.to_dict(),
        **kwargs,
    )
    model.preset = payload.get("preset")
    saved_obs = _space_from_json(env_info["observation_space"])
    saved_act = _space_from_json(env_info["action_space"])
    if not _same_space(saved_obs, model.observation_space) or not _same_space(saved_act, model.action_space):
        model.close()
        raise ValueError(
            f"env: its spaces ({model.observation_space}, {model.action_space}) differ from the saved model's "
            f"({saved_obs}, {saved_act})"
        )
    layout = GenomeLayout(int(payload["layout"]["n_inputs"]), int(payload["layout"]["n_outputs"]))
    if layout != model.layout:
        raise ValueError(f"corrupt MENTOR file: layout {layout} does not match the env's {model.layout}")
    model.population = _unpack_genomes("population", arrays)
    best = _unpack_genomes("best", arrays)
    model.best_genome = best[0] if best else None
    representatives = _unpack_genomes("niches", arrays)
    niches = payload["niches"]
    if len(niches["ids"]) != len(representatives):
        raise ValueError("corrupt MENTOR file: niche ids and representatives differ in number")
    model.niche_state = NicheState(
        threshold=float(niches["threshold"]),
        representatives={int(i): g for i, g in zip(niches["ids"], representatives, strict=True)},
        next_niche_id=int(niches["next_niche_id"]),
    )
    model.registry = InnovationRegistry.from_state_dict(payload["registry"])
    model.generation = int(payload["generation"])
    model.num_timesteps = int(payload["num_timesteps"])
    model._next_key = int(payload["next_key"])
    model.best_fitness = -np.inf if payload["best_fitness"] is None else float(payload["best_fitness"])
    model.rng.bit_generator.state = payload["rng_state"]
    model.history = list(payload["history"])
    model._restore_schedule_state(payload.get("schedule_state") or {})
    # Files written before the validation pick existed have no archive: it starts empty.
    if "champions/keys" in arrays:
        model.champions.genomes = _unpack_genomes("champions", arrays)
        model.champions.generations = [int(g) for g in payload["champion_generations"]]
        if len(model.champions.generations) != len(model.champions.genomes):
            raise ValueError("corrupt MENTOR file: champion generations and genomes differ in number")
    model.validation = payload.get("validation")
    model.validation_timesteps = int(payload.get("validation_timesteps", 0))
    model.refinement = payload.get("refinement")
    for genome in [*model.population, *model.champions.genomes, *([model.best_genome] if model.best_genome else [])]:
        genome.topological_order()  # raises ValueError on a cyclic (corrupt) genome
    return model


def _objectives_are_builtin(names: list[str]) -> bool:
    from mentor_trainer.objectives import BUILTIN_OBJECTIVES

    return all(name in BUILTIN_OBJECTIVES for name in names)


def _same_space(a: gym.Space, b: gym.Space) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, gym.spaces.Discrete):
        return a.n == b.n and a.start == b.start
    return a.shape == b.shape and np.allclose(a.low, b.low, equal_nan=True) and np.allclose(a.high, b.high, equal_nan=True)


def _package_version() -> str:
    try:
        from importlib.metadata import version

        return version("mentor-neuroevolution")
    except Exception:  # pragma: no cover - running from a source tree
        return "unknown"
