"""What a run changes as it trains, in one object (:class:`RunState`), and the plain dict
a checkpoint carries (a model's ``get_state()``: its settings and this state; written by
:mod:`mentor_trainer.serialization`; docs/architecture.md).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.evaluation.scoring import SEED_LIMIT
from mentor_trainer.method.genome import Genome, GenomeLayout, InnovationRegistry
from mentor_trainer.method.niching import NicheState
from mentor_trainer.method.objectives import BUILTIN_OBJECTIVES
from mentor_trainer.method.reproduction import GenomeKeys
from mentor_trainer.run.generation import GenerationResult
from mentor_trainer.run.refinement import RefinementResult
from mentor_trainer.run.schedule import StageSchedule
from mentor_trainer.run.validation import ChampionArchive

#: What loading a model may set for the loaded run.
#: The run settings among them (config fields of this machine's, not of the model's).
RUN_SETTINGS = ("backend", "device", "n_workers", "ray_actors", "ray_address", "ray_shard_episodes")
LOAD_ARGUMENTS = ("constraints", "objectives", "tensorboard_log", "verbose", *RUN_SETTINGS)


def resolve_seed(seed: Any) -> int:
    """``seed`` checked, or a fresh random one for ``None``.

    :raises ValueError: not a non-negative integer.
    """
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    return int(np.random.SeedSequence().entropy % SEED_LIMIT) if seed is None else int(seed)


class RunField:
    """An attribute of a model kept in the model's :class:`RunState` (``model._run``)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, model: Any, owner: type | None = None) -> Any:
        return self if model is None else getattr(model._run, self.name)

    def __set__(self, model: Any, value: Any) -> None:
        setattr(model._run, self.name, value)


@dataclass
class RunState:
    """Everything a run changes as it trains; a checkpoint restores all of it.

    :param rng: the run's generator: every draw of evolution and refinement.
    :param registry: innovation numbers and hidden-node ids.
    :param niche_state: niche representatives and radius.
    :param champions: the validation pick's archive.
    :param stages: the schedule's stage, switch and training seconds.
    :param keys: the next genome key.
    :param best_genome: the policy's genome (the model's property of that name guards
        its compiled network).
    """

    rng: np.random.Generator
    registry: InnovationRegistry
    niche_state: NicheState
    champions: ChampionArchive
    stages: StageSchedule
    keys: GenomeKeys = field(default_factory=GenomeKeys)
    population: list[Genome] = field(default_factory=list)
    generation: int = 0
    num_timesteps: int = 0
    history: list[dict[str, Any]] = field(default_factory=list)
    best_genome: Genome | None = None
    best_fitness: float = -np.inf
    validation: dict[str, Any] | None = None
    validation_timesteps: int = 0
    refinement: dict[str, Any] | None = None

    @classmethod
    def start(cls, config: MENTORConfig, seed: int, layout: GenomeLayout, schedule: str) -> RunState:
        """The state before the first generation (no population yet)."""
        return cls(
            rng=np.random.default_rng(seed),
            registry=InnovationRegistry(layout.first_hidden_id),
            niche_state=NicheState(threshold=config.compatibility_threshold, representatives={}),
            champions=ChampionArchive(config.validation_champions),
            stages=StageSchedule(schedule == "dual", config.stage1_fraction, all_objectives=schedule == "multi"),
        )

    # The one writer of what a run changes: a generation, the validation pick and the
    # weight refinement each hand their result here.
    def apply_generation(self, result: GenerationResult) -> None:
        """Take on a generation: the next population and niche state, the counters, the
        best genome, its line of history, the archived champions and the schedule's
        seconds and stage."""
        self.population, self.niche_state = result.population, result.niche_state
        self.generation, self.num_timesteps = result.stats.generation, result.stats.num_timesteps
        self.best_genome, self.best_fitness = result.best_genome, result.best_fitness
        self.history.append(result.stats.to_dict())
        self.champions.add(self.generation, result.champions)
        self.stages.advance(result.seconds, result.stage2_starts)

    def apply_validation(self, chosen: int, means: np.ndarray, report: dict[str, Any]) -> None:
        """Take on the validation pick: archived champion ``chosen`` becomes the best genome."""
        self.best_genome = self.champions.genomes[chosen].copy()
        self.best_fitness = float(means[chosen])
        self.validation_timesteps += report["env_steps"]
        self.validation = report

    def apply_refinement(self, result: RefinementResult) -> None:
        """Take on the weight refinement: its genome, steps and seconds, and its report."""
        self.num_timesteps, self.stages.train_seconds = result.num_timesteps, result.train_seconds
        self.validation_timesteps += result.validation_steps
        self.best_genome, self.best_fitness = result.genome, result.fitness
        self.refinement = result.report

    def state_dict(self) -> dict[str, Any]:
        """This state as plain values, copied (keys as in
        :func:`mentor_trainer.serialization.read_state`)."""
        niches = self.niche_state
        return copy.deepcopy({
            "schedule_state": self.stages.state_dict(),
            "generation": self.generation,
            "num_timesteps": int(self.num_timesteps),
            "next_key": self.keys.next,
            "best_fitness": self.best_fitness,
            "registry": self.registry.state_dict(),
            "niches": {"threshold": niches.threshold, "next_niche_id": niches.next_niche_id,
                       "representatives": dict(sorted(niches.representatives.items()))},
            "rng_state": self.rng.bit_generator.state,
            "population": self.population,
            "best_genome": self.best_genome,
            "champions": {"generations": self.champions.generations, "genomes": self.champions.genomes},
            "validation": self.validation,
            "validation_timesteps": int(self.validation_timesteps),
            "refinement": self.refinement,
            "history": self.history,
        })

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Take on :meth:`state_dict`'s values; the genomes in ``state`` become this state's."""
        niches = state["niches"]
        self.population = list(state["population"])
        self.best_genome = state["best_genome"]
        self.niche_state = NicheState(threshold=float(niches["threshold"]),
                                      representatives=dict(niches["representatives"]),
                                      next_niche_id=int(niches["next_niche_id"]))
        self.registry = InnovationRegistry.from_state_dict(state["registry"])
        self.generation = int(state["generation"])
        self.num_timesteps = int(state["num_timesteps"])
        self.keys.next = int(state["next_key"])
        self.best_fitness = float(state["best_fitness"])
        self.rng.bit_generator.state = state["rng_state"]
        self.history = list(state["history"])
        self.stages.load_state_dict(state["schedule_state"])
        self.champions.genomes = list(state["champions"]["genomes"])
        self.champions.generations = [int(g) for g in state["champions"]["generations"]]
        self.validation = state["validation"]
        self.validation_timesteps = int(state["validation_timesteps"])
        self.refinement = state["refinement"]


def rebuild_arguments(state: dict[str, Any], env: Any, options: dict[str, Any]) -> dict[str, Any]:
    """The model constructor's arguments that rebuild the model of ``state``
    (``env`` first among them) on ``env`` (``None``: the saved env id), with the load
    ``options`` (any of :data:`LOAD_ARGUMENTS`).

    :raises ValueError: an unknown option, a model without an env id and no ``env``, or
        custom objectives or constraints not passed again.
    """
    unknown = sorted(set(options) - set(LOAD_ARGUMENTS))
    if unknown:
        raise ValueError(f"MENTOR.load: unknown arguments {unknown}; allowed: {sorted(LOAD_ARGUMENTS)}")
    options = dict(options)
    config_data = dict(state["config"])
    # The device is this machine's, not the model's: a model trained on a GPU loads anywhere.
    config_data["device"] = "cpu"
    for name in RUN_SETTINGS:
        if name in options:
            config_data[name] = options.pop(name)
    saved_env = state["env"]
    if env is None:
        if saved_env["id"] is None:
            raise ValueError("this model was trained on an env without an id: pass env= to MENTOR.load")
        env = saved_env["id"]
    objectives = options.pop("objectives", None)
    if objectives is None:
        if not all(name in BUILTIN_OBJECTIVES for name in state["objectives"]):
            raise ValueError(
                f"this model was trained with custom objectives {state['objectives']}: pass objectives= to MENTOR.load"
            )
        objectives = state["objectives"]
    constraints = options.pop("constraints", None)
    if constraints is None:
        saved = state.get("constraints", [])
        if any(c.get("info_key") is None for c in saved):
            raise ValueError(f"this model was trained with custom constraints {[c['name'] for c in saved]}: "
                             "pass constraints= to MENTOR.load")
        constraints = [c["info_key"] for c in saved]
    return {
        "env": env,
        "objectives": objectives,
        "constraints": constraints,
        "schedule": state["schedule"],
        "seed": state["seed"],
        "env_kwargs": saved_env["kwargs"] if isinstance(env, str) else None,
        **MENTORConfig.from_dict(config_data).to_dict(),
        **options,
    }
