"""Objectives: what a generation's episodes are scored on (all maximised).

An objective turns everything measured in one generation (a :class:`GenerationRecord`)
into one value per genome. The protocol is small so users can add their own::

    class Survival:
        name = "survival"
        info_keys = ()              # final-info keys the evaluator must collect
        needs_transitions = False   # whether it needs (obs, action, next_obs) per step

        def __call__(self, record: GenerationRecord) -> np.ndarray:   # shape [P]
            return record.per_genome_mean(record.lengths)

Built in: ``"return"`` (:class:`EpisodeReturn`, the mean episode return, thesis eqs. 3.2-3.3),
``"performance"`` (:class:`NavigationPerformance`, the thesis's ``f_i`` averaged over the
scenarios, thesis eqs. 4.1-4.2), ``"experience"`` (:class:`ExperienceGain`, thesis eqs. 4.3-4.6),
and the energy-autonomy task's ``"tasks"`` and ``"map"`` (:class:`TaskCompletion`,
:class:`MapUncertaintyReduction`, the two terms of thesis eq. 4.7). :class:`InfoMean` makes
an objective of any final-info value, :class:`InfoConstraint` a constraint of one.
Each is described in docs/method.md, "Objectives".

An objective may also define ``setup(model)``; MENTOR calls it once at construction
(before training), so an objective can read the env's spaces or robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass
class GenerationRecord:
    """All episodes run in one generation, concatenated.

    :param n_genomes: population size P.
    :param genome_index: genome of every episode ``[E]``.
    :param returns: episode returns ``[E]``.
    :param lengths: episode lengths in env steps ``[E]``.
    :param info: final-info values per requested key ``[E]`` (NaN where missing).
    :param transitions: per episode, the ``[T, 2 * obs_dim + act_dim]`` array of
        ``(observation, action, next observation)`` rows (only when an objective asked
        for them), see :class:`mentor_trainer.evaluation.episodes.EpisodeResults`.
    :param phase: per episode, 0 for the episodes every genome ran, 1 for the top
        genomes' extra episodes.
    :param rng: the run's generator, for objectives that sub-sample.
    :param timing: where the evaluation's seconds went
        (:class:`mentor_trainer.evaluation.episodes.EvaluationTiming`), when it was measured.
    """

    n_genomes: int
    genome_index: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)
    transitions: list[np.ndarray] | None = None
    phase: np.ndarray | None = None
    rng: np.random.Generator | None = None
    timing: Any = None

    def per_genome_mean(self, values: np.ndarray) -> np.ndarray:
        """Mean of a per-episode quantity over each genome's episodes (thesis eq. 3.3)."""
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


class NavigationPerformance:
    """The thesis's performance ``F = mean_i f_i`` (thesis eqs. 4.1-4.2) over the genome's scenarios.

    Reads ``info["performance"]`` at each episode's end (the navigation envs report it).
    """

    name = "performance"
    info_keys: tuple[str, ...] = ("performance",)
    needs_transitions = False

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        values = record.info["performance"]
        if np.isnan(values).any():
            raise ValueError(
                "objective 'performance' needs info['performance'] at every episode end: use it with the "
                "mentor/ navigation envs (or an env that reports it)"
            )
        return record.per_genome_mean(values)


class ExperienceGain:
    """Experience gain (thesis eqs. 4.3-4.6): length of the minimum spanning tree of the genome's
    experience points ``[U(t), A(t), U(t+1)]`` over all its scenarios.

    * ``U`` are the sensor readings: the first ``robot.n_sensors`` observation entries
      for the navigation envs (``setup`` reads the robot; with ``sensor_memory`` the
      remembered readings that follow them are left out, so the measure is the same
      with or without memory), the whole observation for other envs. Each coordinate is
      divided by the width of its space bounds (where
      finite), so that metres, radians and translation ranges weigh alike. With the
      model's ``sensor_encoding="proximity"`` the readings enter as the network sees
      them, proximities (width 2): situations near obstacles, where the network's
      inputs differ most, count as far apart as they are for the network.
    * Only the episodes every genome ran (phase 0) count: the top genomes' extra
      episodes would give them more points, and an MST over more points is longer.
    * The union is de-duplicated, then capped at ``max_points`` by uniform sub-sampling
      (the run's generator): the exact MST costs O(n^2) per genome, and the cap keeps
      a generation's MSTs a small share of its time (``benchmarks/generalization.py``
      prints the split). Every genome is capped alike, so gains stay comparable.
    """

    name = "experience"
    info_keys: tuple[str, ...] = ()
    needs_transitions = True

    def __init__(self, max_points: int = 400) -> None:
        if not isinstance(max_points, int) or max_points < 2:
            raise ValueError(f"max_points must be an integer >= 2, got {max_points!r}")
        self.max_points = max_points
        self._columns: np.ndarray | None = None
        self._scale: np.ndarray | None = None
        self._proximity: Any = None  # the model's ObservationAdapter when it encodes proximities
        self._n_sensors = 0
        self._device: Any = "cpu"

    def setup(self, model: object) -> None:
        obs_space = model.observation_space  # type: ignore[attr-defined]
        act_space = model.action_space  # type: ignore[attr-defined]
        obs_dim = int(np.prod(obs_space.shape))
        act_dim = int(np.prod(act_space.shape)) if act_space.shape else 1
        n_sensors = getattr(model, "n_sensors", None) or obs_dim
        sensors = np.arange(n_sensors)
        self._n_sensors = n_sensors
        self._columns = np.concatenate([sensors, obs_dim + np.arange(act_dim), obs_dim + act_dim + sensors])
        self._scale = np.concatenate(
            [_bound_widths(obs_space)[:n_sensors], _bound_widths(act_space), _bound_widths(obs_space)[:n_sensors]]
        )
        self._device = getattr(model, "device", "cpu")
        adapter = getattr(model, "observation_adapter", None)
        self._proximity = adapter if adapter is not None and adapter.proximity_sensors >= n_sensors else None
        if self._proximity is not None:
            # The readings as the network sees them: proximities in (-1, 1], width 2.
            self._scale[:n_sensors] = self._scale[-n_sensors:] = 2.0

    def points(self, record: GenerationRecord, genome: int) -> np.ndarray:
        """The genome's experience points (before de-duplication and capping)."""
        return self._all_points(record, np.array([genome]))[0]

    def _all_points(self, record: GenerationRecord, genomes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The experience points of ``genomes`` (default: all), one genome after another
        (each in episode order), and the genome of each point."""
        if record.transitions is None:
            raise ValueError("objective 'experience' needs the transitions of the generation")
        episodes = np.arange(len(record.genome_index))
        if record.phase is not None:
            episodes = episodes[record.phase[episodes] == 0]
        if genomes is not None:
            episodes = episodes[np.isin(record.genome_index[episodes], genomes)]
        episodes = episodes[np.argsort(record.genome_index[episodes], kind="stable")]
        parts = [record.transitions[e] for e in episodes if len(record.transitions[e])]
        if not parts:
            return np.zeros((0, len(self._columns))), np.zeros(0, dtype=np.int64)
        owners = np.repeat(record.genome_index[episodes], [len(record.transitions[e]) for e in episodes])
        points = np.concatenate(parts)[:, self._columns]
        if self._proximity is not None:
            n = self._n_sensors
            points[:, :n] = self._proximity.encode_proximity(points[:, :n])
            points[:, -n:] = self._proximity.encode_proximity(points[:, -n:])
        return points / self._scale, owners

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        from mentor_trainer.method.experience import batched_mst_lengths, cap_points, distinct_point_sets

        if self._columns is None:
            raise ValueError("ExperienceGain.setup(model) must run before it is used")
        rng = record.rng if record.rng is not None else np.random.default_rng(0)
        # One de-duplication for the whole generation; the cap then draws genome by genome.
        distinct = distinct_point_sets(*self._all_points(record), record.n_genomes)
        point_sets = [cap_points(rng, points, self.max_points) for points in distinct]
        return batched_mst_lengths(point_sets, self._device, distinct=True)


def _bound_widths(space: object) -> np.ndarray:
    low = np.asarray(getattr(space, "low", [0.0]), dtype=np.float64).reshape(-1)
    high = np.asarray(getattr(space, "high", [1.0]), dtype=np.float64).reshape(-1)
    width = high - low
    return np.where(np.isfinite(width) & (width > 0), width, 1.0)


class TaskCompletion:
    """The energy-autonomy task's task completion, ``info["task_completion"]`` in [0, 1]
    (``mentor/SolarExploration-v1``), averaged over the genome's scenario-days."""

    name = "tasks"
    info_keys: tuple[str, ...] = ("task_completion",)
    needs_transitions = False

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        return InfoMean("task_completion", self.name)(record)


class MapUncertaintyReduction:
    """The energy-autonomy task's reduction of the solar-map belief's uncertainty,
    ``info["uncertainty_reduction"]`` (a share of the initial uncertainty), averaged over
    the genome's scenario-days."""

    name = "map"
    info_keys: tuple[str, ...] = ("uncertainty_reduction",)
    needs_transitions = False

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        return InfoMean("uncertainty_reduction", self.name)(record)


BUILTIN_OBJECTIVES: dict[str, type] = {
    "return": EpisodeReturn,
    "performance": NavigationPerformance,
    "experience": ExperienceGain,
    "tasks": TaskCompletion,
    "map": MapUncertaintyReduction,
}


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


class InfoMean:
    """Mean of a value an env reports in each episode's final ``info``, over the genome's
    episodes: the objective for any env that measures its own score (an energy task's
    task completion, say).

    :param key: the final-info key.
    :param name: the objective's name (default: ``key``).
    """

    needs_transitions = False

    def __init__(self, key: str, name: str | None = None) -> None:
        if not isinstance(key, str) or not key:
            raise ValueError(f"key must be a non-empty string naming a final-info value, got {key!r}")
        self.key = key
        self.name = key if name is None else name
        self.info_keys: tuple[str, ...] = (key,)

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        values = record.info[self.key]
        if np.isnan(values).any():
            raise ValueError(f"objective {self.name!r} needs info[{self.key!r}] at every episode end")
        return record.per_genome_mean(values)


class InfoConstraint:
    """A constraint an env reports in each episode's final ``info``: the value is the
    episode's violation, ``>= 0`` (0: the constraint held). A genome's violation is the
    mean over its episodes, so a genome is feasible only when every episode held the
    constraint (docs/trainer.md, "Constraints").

    :param key: the final-info key (the navigation-free envs of this project report
        ``"constraint_violation"``).
    """

    needs_transitions = False

    def __init__(self, key: str) -> None:
        if not isinstance(key, str) or not key:
            raise ValueError(f"constraints: a constraint must be a non-empty final-info key, got {key!r}")
        self.name = key
        self.info_keys: tuple[str, ...] = (key,)

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        values = record.info[self.name]
        if np.isnan(values).any():
            raise ValueError(f"constraint {self.name!r} needs info[{self.name!r}] at every episode end")
        if (values < 0).any():
            raise ValueError(f"constraint {self.name!r}: info[{self.name!r}] is a violation and must be >= 0")
        return record.per_genome_mean(values)


def resolve_constraints(constraints: object) -> list[Objective]:
    """Constraint objects from final-info keys and/or objects that follow the
    :class:`Objective` protocol (their value is a per-genome violation ``>= 0``).

    :raises ValueError: for an item that is neither, or repeated names.
    """
    if constraints is None:
        return []
    if isinstance(constraints, (str, Objective)):
        constraints = [constraints]
    resolved: list[Objective] = []
    for item in constraints:  # type: ignore[union-attr]
        if isinstance(item, str):
            resolved.append(InfoConstraint(item))
        elif isinstance(item, Objective):
            resolved.append(item)
        else:
            raise ValueError(f"constraints: {item!r} is neither a final-info key nor an object with name, info_keys, "
                             "needs_transitions and __call__(record)")
    names = [c.name for c in resolved]
    if len(set(names)) != len(names):
        raise ValueError(f"constraints: names must be unique, got {names}")
    return resolved


def total_violation(constraints: list[Objective], record: GenerationRecord) -> np.ndarray | None:
    """Every genome's total violation (the sum over ``constraints``), or ``None`` without constraints."""
    if not constraints:
        return None
    total = np.zeros(record.n_genomes)
    for constraint in constraints:
        values = np.asarray(constraint(record), dtype=np.float64)
        if values.shape != (record.n_genomes,) or not np.all(np.isfinite(values)) or (values < 0).any():
            raise ValueError(f"constraint {constraint.name!r} must give one finite violation >= 0 per genome")
        total += values
    return total
