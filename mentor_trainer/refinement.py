"""Weight refinement: CMA-ES on the weights of one genome, after the generations.

Not in the thesis. Measured here (docs/results.md, issue-4 section, sixteenth session):
on the UGV the genetic search's fit stops at 0.8 train success at any setting probed,
while CMA-ES started from the evolved policy's weights lifts it within some thirty
iterations. ``MENTOR(refinement_fraction=...)`` spends that share of ``learn``'s budget
on it (see :meth:`mentor_trainer.MENTOR.learn`); the topology stays the start genome's,
only the weights of its enabled connections move.

The search is pycma's ``CMAEvolutionStrategy`` (the reference implementation), with its
normal samples drawn from the run's own generator so that a seed reproduces a run and
numpy's global random state is never touched. Candidates are ranked on common episodes
(every scenario of a suite once, or the same fresh seeds for all); what the run keeps
is a short list of candidates for the validation pick: the start, the distribution's
mean every :data:`SNAPSHOT_EVERY` iterations and at the end, and the best candidate
evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cma
import numpy as np

from mentor_trainer.genome import Genome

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
