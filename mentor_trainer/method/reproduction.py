"""The next population from this one: elitism, then per-niche offspring quotas filled by
parent selection, crossover and mutation (docs/method.md, selection and variation);
also the first population and dual stage 2's first population.

Every random draw comes from the :class:`Breeding`'s generator, in a fixed order, so a
seed reproduces a run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mentor_trainer.config import MENTORConfig
from mentor_trainer.method.genome import ACTIVATION_IDS, Genome, GenomeLayout, InnovationRegistry, initial_genome
from mentor_trainer.method.niching import offspring_quotas
from mentor_trainer.method.selection import elite_indices, multi_objective_scores, rank_proportionate_select, tournament_select
from mentor_trainer.method.variation import crossover, mutate

#: The activation of every output node: the action adapter maps the raw outputs.
OUTPUT_ACTIVATION = ACTIVATION_IDS["linear"]


@dataclass
class GenomeKeys:
    """The source of run-unique genome keys: each call gives the next one."""

    next: int = 0

    def __call__(self) -> int:
        key = self.next
        self.next += 1
        return key


@dataclass(frozen=True)
class Breeding:
    """What making genomes needs.

    :param config: the hyperparameters (rates, sizes, probabilities).
    :param rng: the run's generator.
    :param registry: the innovation registry new genes are numbered by.
    :param new_key: gives each new genome its key.
    """

    config: MENTORConfig
    rng: np.random.Generator
    registry: InnovationRegistry
    new_key: Callable[[], int]

    def child(self, population: list[Genome], scores: np.ndarray, a: int, b: int | None) -> Genome:
        """A crossover of ``a`` and ``b`` (the better-scored one as the fitter parent),
        or a copy of ``a`` when ``b`` is ``None``, mutated, under a new key."""
        if b is None:
            child = population[a].copy(self.new_key())
        else:
            better, other = (a, b) if scores[a] >= scores[b] else (b, a)
            child = crossover(self.rng, population[better], population[other], self.new_key(),
                              self.config.disable_inherit_prob)
        mutate(self.rng, child, self.registry, self.config)
        return child


def initial_population(breeding: Breeding, layout: GenomeLayout) -> list[Genome]:
    """``population_size`` genomes of the configured initial topology (``"prescribed"``:
    one shared hidden layer; ``"minimal"``: inputs wired to outputs) with random weights."""
    cfg = breeding.config
    hidden_ids: list[int] = []
    if cfg.initial_topology == "prescribed":
        hidden_ids = [breeding.registry.reserve_node() for _ in range(layout.prescribed_hidden_size(cfg.hidden_alpha))]
    return [
        initial_genome(
            breeding.new_key(),
            layout,
            breeding.registry,
            hidden_ids,
            breeding.rng,
            hidden_activation=ACTIVATION_IDS[cfg.hidden_activation],
            output_activation=OUTPUT_ACTIVATION,
            weight_init_std=cfg.weight_init_std,
        )
        for _ in range(cfg.population_size)
    ]


def reproduce(
    breeding: Breeding, population: list[Genome], scores: np.ndarray, niche_of: np.ndarray,
    selection: str = "tournament",
) -> list[Genome]:
    """The next population: the ``n_elite`` best (by ``scores``) unchanged, then each
    niche's quota of children (explicit fitness sharing), parents drawn within the niche
    (the second one from the whole population with ``interniche_mating_prob``).

    :param scores: higher is better, one per genome.
    :param niche_of: every genome's niche id.
    :param selection: ``"tournament"`` or ``"rank_proportionate"`` (dual stage 2).
    """
    cfg = breeding.config
    rng = breeding.rng
    children: list[Genome] = [population[i].copy() for i in elite_indices(scores, cfg.n_elite)]
    quotas = offspring_quotas(niche_of, scores, cfg.population_size - len(children))
    everyone = np.arange(len(population))

    def select(count: int, candidates: np.ndarray) -> np.ndarray:
        if selection == "rank_proportionate":
            return rank_proportionate_select(rng, scores, count, candidates=candidates)
        return tournament_select(rng, scores, count, cfg.tournament_size, candidates=candidates)

    for niche_id, quota in quotas.items():
        if quota == 0:
            continue
        members = np.flatnonzero(niche_of == niche_id)
        first = select(quota, members)
        cross = rng.random(quota) < cfg.crossover_prob
        outside = rng.random(quota) < cfg.interniche_mating_prob
        second_local = select(quota, members)
        second_any = select(quota, everyone)
        for k in range(quota):
            a = int(first[k])
            if cross[k]:
                b = int(second_any[k] if outside[k] else second_local[k])
                children.append(breeding.child(population, scores, a, b))
            else:
                children.append(breeding.child(population, scores, a, None))
    return children


def seed_stage2(breeding: Breeding, population: list[Genome], scores: np.ndarray, performance: np.ndarray) -> list[Genome]:
    """Dual stage 2's first population: the best ``stage2_seed_fraction`` of stage 1's
    final population by stage 1's ``scores`` (Pareto rank, then crowding) pass
    unchanged; the rest are their children, parents drawn by rank-proportionate
    selection on ``performance``, as in stage 2 itself."""
    cfg = breeding.config
    rng = breeding.rng
    n_seed = max(1, int(round(cfg.stage2_seed_fraction * len(population))))
    seeds = elite_indices(scores, n_seed)
    children = [population[i].copy() for i in seeds]
    performance_scores = multi_objective_scores(performance[:, None])
    n_children = cfg.population_size - len(children)
    first = rank_proportionate_select(rng, performance_scores, n_children, candidates=seeds)
    second = rank_proportionate_select(rng, performance_scores, n_children, candidates=seeds)
    cross = rng.random(n_children) < cfg.crossover_prob
    for k in range(n_children):
        partner = int(second[k]) if cross[k] else None
        children.append(breeding.child(population, performance_scores, int(first[k]), partner))
    return children
