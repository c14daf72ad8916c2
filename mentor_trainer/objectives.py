"""Objectives: what a generation's episodes are scored on (all maximised).

An objective turns everything measured in one generation (a :class:`GenerationRecord`)
into one value per genome. The protocol is small so users can add their own::

    class Survival:
        name = "survival"
        info_keys = ()              # final-info keys the evaluator must collect
        needs_transitions = False   # whether it needs (obs, action, next_obs) per step

        def __call__(self, record: GenerationRecord) -> np.ndarray:   # shape [P]
            return record.per_genome_mean(record.lengths)

Built in: ``"return"`` (:class:`EpisodeReturn`, the mean episode return, SPEC 6).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass
class GenerationRecord:
    """All episodes run in one generation, concatenated.

    :param n_genomes: population size P.
    :param genome_index: genome of every episode ``[E]``.
    :param returns: episode returns ``[E]``.
    :param lengths: episode lengths in env steps ``[E]``.
    :param info: final-info values per requested key ``[E]`` (NaN where missing).
    :param transitions: per genome, the list of ``[T, d]`` arrays of transition
        features gathered (only when an objective asked for them).
    """

    n_genomes: int
    genome_index: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)
    transitions: list[list[np.ndarray]] | None = None

    def per_genome_mean(self, values: np.ndarray) -> np.ndarray:
        """Mean of a per-episode quantity over each genome's episodes (SPEC 6)."""
        sums = np.bincount(self.genome_index, weights=values, minlength=self.n_genomes)
        counts = np.bincount(self.genome_index, minlength=self.n_genomes)
        return sums / np.maximum(counts, 1)

    @property
    def episodes_per_genome(self) -> np.ndarray:
        return np.bincount(self.genome_index, minlength=self.n_genomes)


@runtime_checkable
class Objective(Protocol):
    """What an objective provides (see the module docstring)."""

    name: str
    info_keys: tuple[str, ...]
    needs_transitions: bool

    def __call__(self, record: GenerationRecord) -> np.ndarray: ...


class EpisodeReturn:
    """Mean episode return over the genome's episodes (any env)."""

    name = "return"
    info_keys: tuple[str, ...] = ()
    needs_transitions = False

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        return record.per_genome_mean(record.returns)


BUILTIN_OBJECTIVES: dict[str, type] = {"return": EpisodeReturn}


def resolve_objectives(objectives: object) -> list[Objective]:
    """Objective objects from names and/or objects.

    :raises ValueError: for an unknown name, an empty list or an object that does not
        follow the :class:`Objective` protocol.
    """
    if objectives is None:
        objectives = ["return"]
    if isinstance(objectives, (str, Objective)):
        objectives = [objectives]
    resolved: list[Objective] = []
    for item in objectives:  # type: ignore[union-attr]
        if isinstance(item, str):
            if item not in BUILTIN_OBJECTIVES:
                raise ValueError(f"objectives: unknown objective {item!r}; built in: {sorted(BUILTIN_OBJECTIVES)}")
            resolved.append(BUILTIN_OBJECTIVES[item]())
        elif isinstance(item, Objective):
            resolved.append(item)
        else:
            raise ValueError(
                f"objectives: {item!r} is neither a built-in name {sorted(BUILTIN_OBJECTIVES)} nor an object with "
                "name, info_keys, needs_transitions and __call__(record)"
            )
    if not resolved:
        raise ValueError("objectives must name at least one objective")
    names = [o.name for o in resolved]
    if len(set(names)) != len(names):
        raise ValueError(f"objectives: names must be unique, got {names}")
    return resolved
