"""Weight refinement: CMA-ES on the weights of one genome, after the generations.

Not in the thesis (docs/method.md, weight refinement; docs/results.md for what it
measured on the navigation tasks). ``MENTOR(refinement_fraction=...)`` spends that share
of ``learn``'s budget on it (see :meth:`mentor_trainer.MENTOR.learn`); the topology stays
the start genome's, only the weights of its enabled connections move.

The search (:class:`WeightSearch`) is pycma's ``CMAEvolutionStrategy`` (the reference
implementation), with its normal samples drawn from the run's own generator so that a
seed reproduces a run and numpy's global random state is never touched. Candidates are
ranked on common episodes (every scenario of a suite once, or the same fresh seeds for
all); what the run keeps is a short list of candidates for the validation pick: the
start, the distribution's mean every :data:`SNAPSHOT_EVERY` iterations and at the end,
and the best candidate evaluated. :func:`refine` runs the whole loop.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import cma
import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.evaluation.scoring import Evaluator, Suite, episode_plan
from mentor_trainer.method.genome import Genome
from mentor_trainer.method.objectives import Objective
from mentor_trainer.run.validation import pick_champion

#: The mean of the search distribution joins the pick's candidates every this many
#: iterations (and after the last).
SNAPSHOT_EVERY = 10


@dataclass
class WeightSearch:
    """CMA-ES over the enabled connection weights of ``start``.

    :param start: the genome whose topology is kept and whose weights are the start.
    :param sigma: the initial step size (the weights' scale is that of the mutations).
    :param popsize: candidates per iteration.
    :param rng: the generator every normal sample comes from.
    :param weight_limit: the genomes' weights are clipped to ``[-weight_limit,
        weight_limit]``, as mutation clips them.
    """

    start: Genome
    sigma: float
    popsize: int
    rng: np.random.Generator
    weight_limit: float
    iterations: int = 0
    best_fitness: float = -np.inf
    best_weights: np.ndarray | None = None
    snapshots: list[tuple[int, np.ndarray]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._keys = sorted(k for k, c in self.start.connections.items() if c.enabled)
        x0 = np.array([self.start.connections[k].weight for k in self._keys], dtype=np.float64)
        options = {
            "popsize": int(self.popsize),
            # Normal samples from the run's generator: pycma then never seeds or reads
            # numpy's global state (it does so only when randn is np.random.randn).
            "randn": lambda *shape: self.rng.standard_normal(shape),
            "seed": np.nan,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        if len(x0) < 2:
            raise ValueError("weight refinement needs a genome with at least two enabled connections (CMA-ES "
                             f"searches two dimensions or more), got {len(x0)}")
        self._es = cma.CMAEvolutionStrategy(x0, float(self.sigma), options)
        self._asked: list[np.ndarray] = []

    @property
    def n_weights(self) -> int:
        return len(self._keys)

    @property
    def step_size(self) -> float:
        """The search distribution's current overall step size (CMA-ES's sigma)."""
        return float(self._es.sigma)

    def genome(self, weights: np.ndarray, key: int) -> Genome:
        """The start genome with ``weights`` (clipped to the weight limit, as mutation
        clips) on its enabled connections."""
        genome = self.start.copy(key)
        clipped = np.clip(np.asarray(weights, dtype=np.float64), -self.weight_limit, self.weight_limit)
        for k, w in zip(self._keys, clipped):
            genome.connections[k].weight = float(w)
        return genome

    def ask(self) -> list[np.ndarray]:
        """This iteration's candidate weight vectors."""
        self._asked = [np.asarray(x, dtype=np.float64) for x in self._es.ask()]
        return self._asked

    def tell(self, fitness: np.ndarray) -> None:
        """The fitness (maximised) of the candidates of the last :meth:`ask`, in order."""
        fitness = np.asarray(fitness, dtype=np.float64)
        if fitness.shape != (len(self._asked),):
            raise ValueError(f"tell needs one fitness per asked candidate ({len(self._asked)}), got {fitness.shape}")
        self._es.tell(self._asked, (-fitness).tolist())
        best = int(np.argmax(fitness))
        if fitness[best] > self.best_fitness:
            self.best_fitness, self.best_weights = float(fitness[best]), self._asked[best].copy()
        self.iterations += 1
        if self.iterations % SNAPSHOT_EVERY == 0:
            self.snapshots.append((self.iterations, self.mean.copy()))

    @property
    def mean(self) -> np.ndarray:
        """The search distribution's mean: the current estimate of the best weights."""
        return np.asarray(self._es.mean, dtype=np.float64)

    def candidates(self) -> list[tuple[str, np.ndarray]]:
        """What the validation pick chooses among, each with a label: the start, the mean
        every :data:`SNAPSHOT_EVERY` iterations and after the last, the best evaluated."""
        out = [("start", np.array([self.start.connections[k].weight for k in self._keys]))]
        out += [(f"mean@{i}", x) for i, x in self.snapshots if i != self.iterations]
        if self.iterations > 0:
            out.append((f"mean@{self.iterations}", self.mean.copy()))
        if self.best_weights is not None:
            out.append(("best", self.best_weights.copy()))
        return out


@dataclass(frozen=True)
class RefinementSetup:
    """What a refinement reads.

    :param config: the hyperparameters (``refinement_*``, ``weight_limit``, episodes).
    :param objective: the objective candidates are ranked on (the first one).
    :param evaluator: runs the candidates.
    :param suite: where they run (``refinement_scenarios``' suite or the training one).
    :param rng: the run's generator (CMA-ES's samples and the episode plans).
    :param new_key: the key of a picked genome that is not the start.
    :param validate: the validation means of a list of genomes and the env steps they
        took (:func:`mentor_trainer.run.validation.validation_means`); ``None``: no pick.
    """

    config: MENTORConfig
    objective: Objective
    evaluator: Evaluator
    suite: Suite
    rng: np.random.Generator
    new_key: Callable[[], int]
    validate: Callable[[list[Genome]], tuple[np.ndarray, int]] | None = None


@dataclass(frozen=True)
class RefinementResult:
    """The refined policy and the counters after the refinement.

    :param report: what the model keeps as ``model.refinement``.
    """

    genome: Genome
    fitness: float
    report: dict[str, Any]
    num_timesteps: int
    train_seconds: float
    validation_steps: int


def refine(
    setup: RefinementSetup,
    start: Genome,
    generation: int,
    num_timesteps: int,
    train_seconds: float,
    step_budget: int | None,
    seconds_until: float | None,
    on_iteration: Callable[[WeightSearch, np.ndarray, int, int], None] | None = None,
) -> RefinementResult:
    """CMA-ES on the weights of ``start`` until ``step_budget`` env steps or the training
    seconds reach ``seconds_until`` (the first; at least one iteration), then the
    validation pick among its candidates, or without a pick the best candidate evaluated
    (the start included); ``refinement_result="mean"`` takes the final mean instead.

    :param generation: the generations run before (for the report).
    :param num_timesteps: env steps and ``train_seconds`` training seconds before; the
        result carries both on, the refinement's included.
    :param on_iteration: called after every iteration with the search, the candidates'
        fitness, the iteration's env steps and the env steps so far (to log).
    """
    cfg = setup.config
    start = start.copy()
    search = WeightSearch(start, cfg.refinement_sigma, cfg.refinement_popsize, setup.rng, cfg.weight_limit)
    count = setup.suite.scenario_count
    # Every candidate runs the whole suite once (a deterministic ranking), or
    # refinement_episodes scenarios drawn afresh every iteration, or, without a suite,
    # as many common fresh episodes as the best genomes got.
    n_episodes = cfg.refinement_episodes or count or cfg.episodes_per_genome + cfg.top_extra_episodes
    used_steps = 0
    started = time.perf_counter()
    start_fitness = None
    history = []
    with setup.evaluator.suite_runner(setup.suite) as runner:
        while True:
            t0 = time.perf_counter()
            seeds, scenarios = episode_plan(setup.rng, n_episodes, count)
            if count and cfg.refinement_episodes is None:
                scenarios = np.arange(count)
            # Every candidate of the iteration (and the start after them, the first time).
            genomes = [search.genome(x, key=i) for i, x in enumerate(search.ask())]
            if start_fitness is None:
                genomes.append(start.copy(len(genomes)))
            fitness, steps = setup.evaluator.score(genomes, setup.objective, seeds, scenarios, setup.rng, runner)
            if start_fitness is None:
                start_fitness, fitness = float(fitness[-1]), fitness[:-1]
            search.tell(fitness)
            used_steps += steps
            num_timesteps += steps
            elapsed = time.perf_counter() - t0
            train_seconds += elapsed
            history.append({"iteration": search.iterations, "best": float(fitness.max()),
                            "mean": float(fitness.mean()), "step_size": search.step_size, "env_steps": steps})
            if on_iteration is not None:
                on_iteration(search, fitness, steps, num_timesteps)
            # Stop before an iteration that would overrun the budget by more than half.
            if step_budget is not None and used_steps + 0.5 * steps >= step_budget:
                break
            if seconds_until is not None and train_seconds + 0.5 * elapsed >= seconds_until:
                break

    labelled = search.candidates()
    labels = [label for label, _ in labelled]
    picked_means = None
    validation_steps = 0
    final_mean = labels.index(f"mean@{search.iterations}")
    if setup.validate is not None:
        picked_means, validation_steps = setup.validate([search.genome(x, key=start.key) for _, x in labelled])
        chosen = final_mean if cfg.refinement_result == "mean" else pick_champion(picked_means)
        fitness_kept = float(picked_means[chosen])
    elif cfg.refinement_result == "mean":
        chosen = final_mean
        fitness_kept = float("nan")  # the mean itself is never evaluated without a pick
    else:
        chosen = 0 if start_fitness >= search.best_fitness else labels.index("best")
        fitness_kept = max(start_fitness, search.best_fitness)
    genome = search.genome(labelled[chosen][1], key=start.key if chosen == 0 else setup.new_key())
    report = {
        "after_generation": generation,
        "iterations": search.iterations,
        "popsize": cfg.refinement_popsize,
        "n_weights": search.n_weights,
        "episodes_per_candidate": int(n_episodes),
        "scenarios": setup.suite.name,
        "env_steps": used_steps,
        "seconds": time.perf_counter() - started,
        "start_fitness": start_fitness,
        "best_fitness": search.best_fitness,
        "candidates": labels,
        "validation_means": None if picked_means is None else picked_means.tolist(),
        "picked": labelled[chosen][0],
        "history": history,
    }
    return RefinementResult(genome, fitness_kept, report, num_timesteps, train_seconds, validation_steps)
