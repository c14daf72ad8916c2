"""Versioned MENTOR files: one zip for models and checkpoints, no pickle.

:func:`save_state` writes a model's state (the plain dict its ``get_state`` gives) and
:func:`read_state` reads it back, checked; the model rebuilds itself from it.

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
from typing import Any

import gymnasium as gym
import numpy as np

from mentor_trainer.method.genome import Genome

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


def save_state(state: dict[str, Any], path: str | Path) -> Path:
    """Write a model's ``state`` (see :func:`read_state` for its keys) to ``path``
    (``.zip`` appended when there is no suffix), atomically; returns the path written."""
    path = Path(path)
    if path.suffix == "":
        path = path.with_suffix(".zip")
    arrays: dict[str, np.ndarray] = {}
    niches = state["niches"]
    niche_ids = sorted(niches["representatives"])
    _pack_genomes("population", state["population"], arrays)
    _pack_genomes("best", [state["best_genome"]] if state["best_genome"] is not None else [], arrays)
    _pack_genomes("niches", [niches["representatives"][i] for i in niche_ids], arrays)
    _pack_genomes("champions", state["champions"]["genomes"], arrays)
    env = state["env"]
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "mentor_version": _package_version(),
        "config": state["config"],
        "preset": state["preset"],
        "schedule": state["schedule"],
        "schedule_state": state["schedule_state"],
        "objectives": state["objectives"],
        "constraints": state.get("constraints", []),
        "seed": state["seed"],
        "env": {
            "id": env["id"],
            "kwargs": _jsonable_kwargs(env["kwargs"]),
            "observation_space": _space_to_json(env["observation_space"]),
            "action_space": _space_to_json(env["action_space"]),
        },
        "layout": state["layout"],
        "generation": state["generation"],
        "num_timesteps": int(state["num_timesteps"]),
        "next_key": state["next_key"],
        "best_fitness": None if not np.isfinite(state["best_fitness"]) else state["best_fitness"],
        "registry": state["registry"],
        "niches": {"threshold": niches["threshold"], "next_niche_id": niches["next_niche_id"], "ids": niche_ids},
        "rng_state": state["rng_state"],
        "champion_generations": state["champions"]["generations"],
        "validation": state["validation"],
        "validation_timesteps": int(state["validation_timesteps"]),
        "refinement": state["refinement"],
        "history": state["history"],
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


def read_state(path: str | Path) -> dict[str, Any]:
    """The state a MENTOR file holds, checked: the dict :func:`save_state` writes.

    Keys: ``config`` (``MENTORConfig.to_dict()``), ``preset``, ``schedule``,
    ``schedule_state``, ``objectives`` (names), ``constraints`` (``name`` and, for a
    final-info constraint, ``info_key``), ``seed``, ``env`` (``id``, ``kwargs``,
    ``observation_space``, ``action_space`` as Gymnasium spaces), ``layout``
    (``n_inputs``, ``n_outputs``), ``generation``, ``num_timesteps``, ``next_key``,
    ``best_fitness`` (``-inf``: none yet), ``registry`` (the innovation registry's state
    dict), ``niches`` (``threshold``, ``next_niche_id``, ``representatives``: niche id ->
    genome), ``rng_state`` (the generator's bit-generator state), ``population``,
    ``best_genome`` (or ``None``), ``champions`` (``generations``, ``genomes``),
    ``validation``, ``validation_timesteps``, ``refinement`` and ``history``. Files
    written before some of them existed get their starting values.

    :raises FileNotFoundError: no file at ``path`` (nor ``path.zip``).
    :raises ValueError: not a MENTOR file, truncated, incomplete, corrupt, or written by
        a newer version.
    """
    payload, arrays = read_payload(path)
    try:
        return _state_from_payload(payload, arrays)
    except KeyError as error:
        raise ValueError(f"{path} is an incomplete MENTOR model file (missing {error})") from error


def _state_from_payload(payload: dict[str, Any], arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    env = payload["env"]
    niches = payload["niches"]
    representatives = _unpack_genomes("niches", arrays)
    if len(niches["ids"]) != len(representatives):
        raise ValueError("corrupt MENTOR file: niche ids and representatives differ in number")
    best = _unpack_genomes("best", arrays)
    # Files written before the validation pick existed have no archive: it starts empty.
    champions: dict[str, list] = {"generations": [], "genomes": []}
    if "champions/keys" in arrays:
        champions["genomes"] = _unpack_genomes("champions", arrays)
        champions["generations"] = [int(g) for g in payload["champion_generations"]]
        if len(champions["generations"]) != len(champions["genomes"]):
            raise ValueError("corrupt MENTOR file: champion generations and genomes differ in number")
    state = {
        "config": dict(payload["config"]),
        "preset": payload.get("preset"),
        "schedule": payload["schedule"],
        "schedule_state": payload.get("schedule_state") or {},
        "objectives": list(payload["objectives"]),
        "constraints": list(payload.get("constraints", [])),
        "seed": payload["seed"],
        "env": {
            "id": env.get("id"),
            "kwargs": env.get("kwargs") or {},
            "observation_space": _space_from_json(env["observation_space"]),
            "action_space": _space_from_json(env["action_space"]),
        },
        "layout": {"n_inputs": int(payload["layout"]["n_inputs"]), "n_outputs": int(payload["layout"]["n_outputs"])},
        "generation": int(payload["generation"]),
        "num_timesteps": int(payload["num_timesteps"]),
        "next_key": int(payload["next_key"]),
        "best_fitness": -np.inf if payload["best_fitness"] is None else float(payload["best_fitness"]),
        "registry": payload["registry"],
        "niches": {
            "threshold": float(niches["threshold"]),
            "next_niche_id": int(niches["next_niche_id"]),
            "representatives": {int(i): g for i, g in zip(niches["ids"], representatives, strict=True)},
        },
        "rng_state": payload["rng_state"],
        "population": _unpack_genomes("population", arrays),
        "best_genome": best[0] if best else None,
        "champions": champions,
        "validation": payload.get("validation"),
        "validation_timesteps": int(payload.get("validation_timesteps", 0)),
        "refinement": payload.get("refinement"),
        "history": list(payload["history"]),
    }
    for genome in [*state["population"], *champions["genomes"], *best]:
        genome.topological_order()  # raises ValueError on a cyclic (corrupt) genome
    return state


def same_space(a: gym.Space, b: gym.Space) -> bool:
    """Whether ``a`` and ``b`` are the same space (a saved model's and an env's)."""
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
