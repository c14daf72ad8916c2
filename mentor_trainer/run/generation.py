"""One generation of MENTOR (docs/method.md, one generation; docs/architecture.md)::

    compile the population -> run episodes (every genome on the same fresh episodes,
    then the top genomes' extra episodes) -> objectives F [P, K] -> niches ->
    elitism + per-niche selection + crossover + mutation -> the next population

:func:`run_generation` does all of it for the state it is given and returns what
changed; the model keeps the state between generations.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.evaluation.network import complexity
from mentor_trainer.evaluation.scoring import Evaluator, episode_plan, merge_records, one_torch_thread
from mentor_trainer.method.genome import Genome
from mentor_trainer.method.niching import NicheState, assign_niches, niche_sizes, update_niche_state
from mentor_trainer.method.objectives import GenerationRecord, Objective, total_violation
from mentor_trainer.method.reproduction import OUTPUT_ACTIVATION, Breeding, reproduce, seed_stage2
from mentor_trainer.method.selection import elite_indices, multi_objective_scores, non_dominated_ranks, ranking
from mentor_trainer.run.schedule import StageSchedule


@dataclass
class GenerationStats:
    """What one generation measured (also one row of ``model.history``)."""

    generation: int
    num_timesteps: int
    episodes: int
    env_steps: int
    objectives: dict[str, dict[str, float]]
    n_niches: int
    largest_niche_share: float
    niche_sizes: dict[int, int]
    mean_complexity: float
    mean_nodes: float
    mean_connections: float
    best_key: int
    ep_rew_mean: float
    ep_len_mean: float
    eval_seconds: float
    generation_seconds: float
    steps_per_second: float
    stage: int
    time_split: dict[str, float]
    #: Per constraint its mean violation, and ``feasible_share``; empty without constraints.
    constraints: dict[str, float] = field(default_factory=dict)
    #: The evaluation's process-seconds by part (``env``, ``forward``, ``bookkeeping``,
    #: ``idle``: see :class:`mentor_trainer.evaluation.episodes.EvaluationTiming`), ``env_share``
    #: (the share of the evaluating processes' time spent inside the env), ``wall`` (the
    #: runs' wall-clock seconds) and ``processes``.
    evaluation_split: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        data = dict(self.__dict__)
        data["niche_sizes"] = {str(k): v for k, v in self.niche_sizes.items()}
        if not data["constraints"]:
            del data["constraints"]
        return data


@dataclass(frozen=True)
class GenomeMeasures:
    """Every genome's measures in one generation, aligned with its population."""

    keys: np.ndarray
    fitness: np.ndarray  # [P, K] objectives
    ranks: np.ndarray  # non-dominated rank (constrained domination with constraints), 0 = the front
    niche_of: np.ndarray
    complexity: np.ndarray
    episodes: np.ndarray
    violation: np.ndarray | None = None  # [P] total constraint violation; None without constraints


@dataclass(frozen=True)
class GenerationSetup:
    """What a generation reads and never changes."""

    config: MENTORConfig
    objectives: list[Objective]
    evaluator: Evaluator
    scenario_count: int
    constraints: tuple[Objective, ...] = ()

    @property
    def measured(self) -> list[Objective]:
        """The objectives and the constraints: what the episodes must collect."""
        return [*self.objectives, *self.constraints]


@dataclass(frozen=True)
class GenerationResult:
    """What a generation changed, for the run state to take on
    (:meth:`mentor_trainer.run.state.RunState.apply_generation`): the next population and
    niche state, the counters, the generation's best genome (a copy) and its first
    objective, the measures, the genomes the validation archive keeps, whether stage 2
    starts, and the generation's training seconds."""

    population: list[Genome]
    niche_state: NicheState
    stats: GenerationStats
    best_genome: Genome
    best_fitness: float
    measures: GenomeMeasures
    champions: list[Genome]
    stage2_starts: bool
    seconds: float


def evaluate_population(setup: GenerationSetup, network: Any, n: int, rng: np.random.Generator) -> GenerationRecord:
    """Every genome runs ``episodes_per_genome`` common episodes; the best
    ``top_fraction`` by the first objective run ``top_extra_episodes`` more, on
    scenarios the common episodes did not use (docs/method.md, evaluation)."""
    cfg = setup.config
    seeds, scenarios = episode_plan(rng, cfg.episodes_per_genome, setup.scenario_count)
    record = setup.evaluator.run(network, np.arange(n), seeds, scenarios, setup.measured, rng)
    n_top = int(np.ceil(cfg.top_fraction * n)) if cfg.top_extra_episodes > 0 else 0
    if n_top > 0:
        # The top group is chosen by the performance objective alone (feasible genomes
        # first, with constraints): the others may be costly (experience gain) and only
        # the first one decides the best genome.
        provisional = setup.objectives[0](record)
        violation = total_violation(list(setup.constraints), record)
        top = np.sort(elite_indices(multi_objective_scores(provisional[:, None], violation), n_top))
        seeds2, scenarios2 = episode_plan(rng, cfg.top_extra_episodes, setup.scenario_count, exclude=scenarios)
        extra = setup.evaluator.run(network, top, seeds2, scenarios2, setup.measured, rng, phase=1)
        record = merge_records(record, extra)
    return record


class RunProgress(Protocol):
    """What a generation reads of the run (a :class:`~mentor_trainer.run.state.RunState`)."""

    population: list[Genome]
    niche_state: NicheState
    stages: StageSchedule
    generation: int
    num_timesteps: int


def run_generation(setup: GenerationSetup, breeding: Breeding, run: RunProgress) -> GenerationResult:
    """The next generation of ``run`` (read, never written: the result says what changed).

    Draws from ``breeding``'s generator and numbers new genes in its registry.
    """
    with one_torch_thread():
        return _run_generation(setup, breeding, run)


def _run_generation(setup: GenerationSetup, breeding: Breeding, run: RunProgress) -> GenerationResult:
    started = time.perf_counter()
    cfg = setup.config
    population, niche_state, schedule = run.population, run.niche_state, run.stages
    generation, num_timesteps = run.generation, run.num_timesteps
    n = len(population)
    stage = schedule.stage
    network = setup.evaluator.compile(population)

    record = evaluate_population(setup, network, n, breeding.rng)
    eval_seconds = time.perf_counter() - started
    objective_seconds = {}
    columns = []
    for objective in setup.objectives:
        t0 = time.perf_counter()
        columns.append(np.asarray(objective(record), dtype=np.float64))
        objective_seconds[objective.name] = time.perf_counter() - t0
    t0 = time.perf_counter()  # selection (the ranks and scores), niching and variation
    fitness = np.stack(columns, axis=1)
    if not np.all(np.isfinite(fitness)):
        raise ValueError("an objective returned NaN or inf; objectives must be finite")
    violation = total_violation(list(setup.constraints), record)
    # Single stage and dual stage 2 select on the performance objective alone; dual
    # stage 1 on all objectives (non-dominated rank, then crowding). Constraints order
    # feasible genomes before infeasible ones in both (Deb's constrained domination).
    scores = multi_objective_scores(fitness if schedule.multi_objective else fitness[:, :1], violation)
    ranks = non_dominated_ranks(fitness, violation)
    num_timesteps += int(record.lengths.sum())

    # The best genome is chosen among the most-evaluated ones (the top group), whose
    # mean is the least noisy estimate; with constraints, a feasible one if there is one.
    most = record.episodes_per_genome == record.episodes_per_genome.max()
    candidates = np.flatnonzero(most)
    ranked = candidates[ranking(fitness[candidates, :1], None if violation is None else violation[candidates])]
    best = int(ranked[0])

    niche_of = assign_niches(population, niche_state, {
        "excess_coefficient": cfg.compatibility_excess_coefficient,
        "disjoint_coefficient": cfg.compatibility_disjoint_coefficient,
        "weight_coefficient": cfg.compatibility_weight_coefficient,
    })
    sizes = niche_sizes(niche_of)
    complexities = np.array([complexity(g, setup.evaluator.layout, OUTPUT_ACTIVATION) for g in population])
    objectives_summary = {
        o.name: {
            "best": float(fitness[best, k]) if k == 0 else float(fitness[:, k].max()),
            "mean": float(fitness[:, k].mean()),
            "median": float(np.median(fitness[:, k])),
        }
        for k, o in enumerate(setup.objectives)
    }
    generation += 1
    # Seconds so far include this generation's, up to the moment of the check.
    trained = schedule.train_seconds + (time.perf_counter() - started)
    stage2_starts = schedule.switch_due(generation, num_timesteps, trained)
    if stage2_starts:
        next_population = seed_stage2(breeding, population, scores, fitness[:, 0])
    else:
        next_population = reproduce(breeding, population, scores, niche_of, schedule.selection(cfg.stage2_selection))
    next_niche_state = update_niche_state(niche_state, population, niche_of, scores, cfg.target_niches)
    variation_seconds = time.perf_counter() - t0
    elapsed = time.perf_counter() - started
    stats = GenerationStats(
        generation=generation,
        num_timesteps=int(num_timesteps),
        episodes=int(len(record.genome_index)),
        env_steps=int(record.lengths.sum()),
        objectives=objectives_summary,
        n_niches=len(sizes),
        largest_niche_share=max(sizes.values()) / n,
        niche_sizes=sizes,
        mean_complexity=float(complexities.mean()),
        mean_nodes=float(np.mean([len(g.nodes) for g in population])),
        mean_connections=float(np.mean([g.num_enabled_connections for g in population])),
        best_key=int(population[best].key),
        ep_rew_mean=float(record.returns.mean()),
        ep_len_mean=float(record.lengths.mean()),
        eval_seconds=eval_seconds,
        generation_seconds=elapsed,
        steps_per_second=float(record.lengths.sum() / max(eval_seconds, 1e-9)),
        stage=stage,
        time_split={
            "simulation_and_forward": eval_seconds,
            **{f"objective_{k}": v for k, v in objective_seconds.items()},
            "niching_selection_variation": variation_seconds,
        },
        constraints=_constraint_summary(setup, record, violation),
        evaluation_split={} if record.timing is None else {**record.timing.split(), "env_share": record.timing.env_share,
                                                            "wall": record.timing.wall,
                                                            "processes": float(record.timing.processes)},
    )
    measures = GenomeMeasures(
        keys=np.array([g.key for g in population]),
        fitness=fitness,
        ranks=ranks,
        niche_of=niche_of,
        complexity=complexities,
        episodes=record.episodes_per_genome,
        violation=violation,
    )
    # The archive keeps the best of the top group (best first; ``best`` is its first).
    champions = [population[i] for i in ranked[: cfg.validation_per_generation]]
    return GenerationResult(next_population, next_niche_state, stats, population[best].copy(),
                            float(fitness[best, 0]), measures, champions, stage2_starts, elapsed)


def _constraint_summary(setup: GenerationSetup, record: GenerationRecord, violation: np.ndarray | None) -> dict[str, float]:
    if violation is None:
        return {}
    summary = {f"{c.name}_mean": float(np.mean(c(record))) for c in setup.constraints}
    summary["feasible_share"] = float(np.mean(violation == 0))
    return summary
