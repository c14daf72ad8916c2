"""MENTOR's named presets: the thesis's parameter tables and the tuned settings, as data.

One record each in ``presets.yaml`` next to this module, read by :func:`load_presets` when
this module is imported. :func:`get_preset` is the lookup: a name (or ``"thesis"`` /
``"tuned"`` with an env id) gives the validated :class:`Preset` record, a copy;
:func:`preset_records` gives all of them. :func:`make_config` turns a preset and
overrides into a :class:`~mentor_trainer.config.MENTORConfig`.

The module-level tables (:data:`PRESETS`, :data:`PRESET_ENV_KWARGS`,
:data:`PRESET_GENERATIONS`, ...) are read-only views of the same records, kept for
code written against them; new code asks :func:`get_preset`.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from mentor_trainer.config import MENTORConfig
from mentor_trainer.run.schedule import SCHEDULES

#: The file the presets are read from when this module is imported.
PRESETS_FILE = Path(__file__).with_name("presets.yaml")

#: ``preset="thesis"`` / ``preset="tuned"`` name the preset of that family made for the env.
PRESET_FAMILIES: tuple[str, ...] = ("thesis", "tuned")


@dataclass(frozen=True)
class Preset:
    """One record of a presets file (``presets.yaml`` describes the fields).

    ``env``, ``family``, ``env_kwargs``, ``generations``, ``quick_generations``,
    ``objectives``, ``constraints`` and ``schedule`` are None where the record has none;
    ``hyperparameters`` holds only the fields of :class:`MENTORConfig` it sets.
    """

    name: str
    description: str
    hyperparameters: dict[str, Any]
    env: str | None = None
    family: str | None = None
    env_kwargs: dict[str, Any] | None = None
    generations: int | None = None
    quick_generations: int | None = None
    objectives: tuple[str, ...] | None = None
    constraints: tuple[str, ...] | None = None
    schedule: str | None = None


_REQUIRED_FIELDS = ("description", "hyperparameters")
_RECORD_FIELDS = tuple(f.name for f in dataclasses.fields(Preset) if f.name != "name")
#: Per MENTORConfig field: (accepted types, what to call them in an error, None allowed).
_KINDS = {"int": ((int,), "an integer"), "float": ((int, float), "a number (with a decimal point, e.g. 1.0e-3)"),
          "str": ((str,), "a string"), "tuple[str, ...]": ((list,), "a list of strings")}
_HYPERPARAMETER_KINDS = {
    f.name: (*_KINDS[str(f.type).removesuffix(" | None")], str(f.type).endswith(" | None"))
    for f in dataclasses.fields(MENTORConfig)
}


def _checked_hyperparameter(where: str, name: str, value: Any) -> Any:
    """``value`` if its type fits field ``name`` (an integer for a float field becomes
    that float), else a ValueError naming ``where`` and the field."""
    types, wanted, optional = _HYPERPARAMETER_KINDS[name]
    if value is None and optional:
        return None
    if (isinstance(value, bool) or not isinstance(value, types)
            or (isinstance(value, list) and not all(isinstance(v, str) for v in value))):
        raise ValueError(f"{where}: hyperparameter {name!r} must be {wanted}{' or null' if optional else ''}, "
                         f"got {value!r}")
    return float(value) if float in types else value


def _checked_record(source: str, name: Any, record: Any) -> Preset:
    if not isinstance(name, str) or not name or name in PRESET_FAMILIES:
        raise ValueError(f"{source}: preset names must be non-empty strings other than {PRESET_FAMILIES}, "
                         f"got {name!r}")
    where = f"{source}: preset {name!r}"

    def refuse(field_name: str, allowed: str, value: Any) -> ValueError:
        return ValueError(f"{where}: field {field_name!r} must be {allowed}, got {value!r}")

    if not isinstance(record, dict):
        raise ValueError(f"{where} must be a mapping of the fields {list(_RECORD_FIELDS)}, got {record!r}")
    for key in record:
        if key not in _RECORD_FIELDS:
            raise ValueError(f"{where}: unknown field {key!r}; allowed: {list(_RECORD_FIELDS)}")
    for key in _REQUIRED_FIELDS:
        if key not in record:
            raise ValueError(f"{where}: missing field {key!r}")
    values = {key: record.get(key) for key in _RECORD_FIELDS}
    if not isinstance(values["description"], str) or not values["description"].strip():
        raise refuse("description", "a non-empty string", values["description"])
    if values["env"] is not None and (not isinstance(values["env"], str) or not values["env"]):
        raise refuse("env", "an env id", values["env"])
    if values["family"] is not None and (values["family"] not in PRESET_FAMILIES or values["env"] is None):
        raise refuse("family", f"one of {list(PRESET_FAMILIES)}, with the field 'env'", values["family"])
    for field_name in ("generations", "quick_generations"):
        count = values[field_name]
        if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 1):
            raise refuse(field_name, "an integer >= 1", count)
    for field_name in ("objectives", "constraints"):
        names = values[field_name]
        if names is not None:
            if not isinstance(names, list) or not all(isinstance(n, str) and n for n in names):
                raise refuse(field_name, "a list of names", names)
            values[field_name] = tuple(names)
    if values["schedule"] is not None and values["schedule"] not in SCHEDULES:
        raise refuse("schedule", f"one of {list(SCHEDULES)}", values["schedule"])
    env_kwargs = values["env_kwargs"]
    if env_kwargs is not None and (not isinstance(env_kwargs, dict)
                                   or not all(isinstance(k, str) and k for k in env_kwargs)):
        raise refuse("env_kwargs", "a mapping of argument names", env_kwargs)
    hyperparameters = values["hyperparameters"]
    if not isinstance(hyperparameters, dict):
        raise refuse("hyperparameters", "a mapping", hyperparameters)
    for key in hyperparameters:
        if key not in _HYPERPARAMETER_KINDS:
            raise ValueError(f"{where}: unknown hyperparameter {key!r}; allowed: {sorted(_HYPERPARAMETER_KINDS)}")
    hyperparameters = {key: _checked_hyperparameter(where, key, value) for key, value in hyperparameters.items()}
    try:
        MENTORConfig.from_dict(hyperparameters)
    except ValueError as error:
        raise ValueError(f"{where}: hyperparameter {error}") from None
    return Preset(**{**values, "name": name, "description": " ".join(values["description"].split()),
                     "hyperparameters": hyperparameters})


def load_presets(path: str | Path = PRESETS_FILE) -> dict[str, Preset]:
    """The presets of a YAML file (``presets.yaml`` describes its fields), by name, in file order.

    Read with ``yaml.safe_load`` (loading runs no code) and checked whole: an unknown field
    or hyperparameter, a value of the wrong type or one :class:`MENTORConfig` refuses, or two
    presets of one family for one env, is a ValueError naming the file, the preset and the
    field. The file must have a preset ``"default"`` (what ``preset=None`` means).
    """
    path = Path(path)
    with open(path, encoding="utf-8") as handle:
        data = yaml.safe_load(handle)
    if not isinstance(data, dict) or "default" not in data:
        raise ValueError(f"{path}: a presets file maps preset names, 'default' among them, to records")
    presets = {name: _checked_record(str(path), name, record) for name, record in data.items()}
    of_env: dict[tuple[str | None, str | None], str] = {}
    for preset in presets.values():
        key = (preset.family, preset.env)
        if preset.family is not None and of_env.setdefault(key, preset.name) != preset.name:
            raise ValueError(f"{path}: preset {preset.name!r}: field 'family': {of_env[key]!r} is already "
                             f"the {preset.family!r} preset of {preset.env!r}")
    return presets


class _ReadOnlyTable(Mapping[str, dict[str, Any]]):
    """A name -> dict table whose lookups return copies, so no caller can change it."""

    def __init__(self, entries: dict[str, dict[str, Any]]) -> None:
        self._entries = entries

    def __getitem__(self, name: str) -> dict[str, Any]:
        return copy.deepcopy(self._entries[name])

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return repr(self._entries)


_RECORDS: dict[str, Preset] = load_presets()

# Read-only views of the records, kept for code written against them (get_preset is the lookup).

#: Hyperparameters of every preset by name (the other fields keep the defaults). A
#: preset's generations are a budget, not a hyperparameter: :data:`PRESET_GENERATIONS`.
PRESETS: Mapping[str, dict[str, Any]] = _ReadOnlyTable({n: p.hyperparameters for n, p in _RECORDS.items()})
#: Env keyword arguments a preset implies when the env is given by id (user ``env_kwargs`` win).
PRESET_ENV_KWARGS: Mapping[str, dict[str, Any]] = _ReadOnlyTable(
    {n: p.env_kwargs for n, p in _RECORDS.items() if p.env_kwargs is not None})
#: A preset's generation budget for ``learn(n_generations=...)``, where it has one.
PRESET_GENERATIONS: Mapping[str, int] = MappingProxyType(
    {n: p.generations for n, p in _RECORDS.items() if p.generations is not None})
#: A shorter budget the command line runs by default (``mentor train`` without ``--full``).
PRESET_QUICK_GENERATIONS: Mapping[str, int] = MappingProxyType(
    {n: p.quick_generations for n, p in _RECORDS.items() if p.quick_generations is not None})
#: What a preset optimises, where it says (``MENTOR(objectives=None)`` takes them).
PRESET_OBJECTIVES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {n: p.objectives for n, p in _RECORDS.items() if p.objectives is not None})
#: The final-info constraints a preset trains under, where it has them.
PRESET_CONSTRAINTS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {n: p.constraints for n, p in _RECORDS.items() if p.constraints is not None})
#: The schedule a preset runs, where it names one (``MENTOR(schedule=None)`` takes it).
PRESET_SCHEDULES: Mapping[str, str] = MappingProxyType(
    {n: p.schedule for n, p in _RECORDS.items() if p.schedule is not None})
#: Why each preset is as it is.
PRESET_DESCRIPTIONS: Mapping[str, str] = MappingProxyType({n: p.description for n, p in _RECORDS.items()})
#: What ``preset="thesis"`` means for each env of the thesis.
THESIS_PRESET_OF_ENV: Mapping[str, str] = MappingProxyType(
    {p.env: n for n, p in _RECORDS.items() if p.family == "thesis"})
#: What ``preset="tuned"`` means for each env with tuned settings.
TUNED_PRESET_OF_ENV: Mapping[str, str] = MappingProxyType(
    {p.env: n for n, p in _RECORDS.items() if p.family == "tuned"})

_PRESET_FAMILIES = {"thesis": THESIS_PRESET_OF_ENV, "tuned": TUNED_PRESET_OF_ENV}


def get_preset(preset: str | None, env_id: str | None = None) -> Preset:
    """The record of ``preset`` (``None``: ``"default"``; ``"thesis"`` / ``"tuned"``: that
    family's preset of ``env_id``), a copy the caller may keep.

    :raises ValueError: an unknown name, or a family without a preset for ``env_id``.
    """
    name = resolve_preset(preset, env_id) or "default"
    if name not in _RECORDS:
        raise ValueError(f"preset must be one of {sorted(_RECORDS)}, 'thesis' or 'tuned', got {preset!r}")
    return copy.deepcopy(_RECORDS[name])


def preset_records() -> dict[str, Preset]:
    """Every preset's record by name, in file order (copies)."""
    return copy.deepcopy(_RECORDS)


def resolve_preset(preset: str | None, env_id: str | None) -> str | None:
    """``"thesis"`` / ``"tuned"`` become the thesis / tuned preset of ``env_id``; other
    names pass through."""
    if preset not in _PRESET_FAMILIES:
        return preset
    of_env = _PRESET_FAMILIES[preset]
    if env_id not in of_env:
        raise ValueError(
            f"preset {preset!r} is defined for {sorted(of_env)}, not for {env_id!r}; "
            f"name one of {sorted(PRESETS)}"
        )
    return of_env[env_id]


def make_config(preset: str | None = None, **overrides: Any) -> MENTORConfig:
    """The config of ``preset`` (a name of :data:`PRESETS`) with ``overrides`` applied."""
    return MENTORConfig.from_dict({**get_preset(preset).hyperparameters, **overrides})
