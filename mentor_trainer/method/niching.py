"""Compatibility distance, niche assignment and offspring quotas (docs/method.md, "Niching").

How niches feed selection, which the thesis leaves open, is decided here:

* **Assignment.** Each genome joins the niche whose representative (carried over from
  the previous generation) is closest, if that distance is below the threshold; else it
  founds a new niche. The threshold is adapted every generation toward
  ``target_niches`` (multiplicative steps of 10%), so niche counts stay meaningful
  whatever the scale of the weights.
* **Quotas (explicit fitness sharing).** Every genome gets a scale-free score, its
  normalised rank in the population (worst 0, best 1). A niche's share of the
  offspring is proportional to the *mean* score of its members, so a big niche cannot
  take over by size alone; counts are rounded by largest remainder to sum exactly.
* **Mating.** Parents are chosen by tournament inside the niche (another niche for the
  second parent with a small probability) by the trainer's reproduction step, see
  docs/method.md, "Niching".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mentor_trainer.method.genome import Genome


def compatibility_distance(
    a: Genome,
    b: Genome,
    *,
    excess_coefficient: float = 1.0,
    disjoint_coefficient: float = 1.0,
    weight_coefficient: float = 0.5,
) -> float:
    """``delta = c1 * E / N + c2 * D / N + c3 * W`` (thesis eq. 2.1).

    ``E``: excess genes (innovations beyond the other genome's largest), ``D``: disjoint
    genes, ``W``: mean absolute weight difference of matching genes, ``N``: the
    connection-gene count of the larger genome (at least 1).
    """
    ka, kb = a.connections.keys(), b.connections.keys()
    matching = ka & kb
    if not ka and not kb:
        return 0.0
    max_a = max(ka, default=-1)
    max_b = max(kb, default=-1)
    cutoff = min(max_a, max_b)
    non_matching = (ka | kb) - matching
    excess = sum(1 for i in non_matching if i > cutoff)
    disjoint = len(non_matching) - excess
    n = max(len(ka), len(kb), 1)
    if matching:
        ca, cb = a.connections, b.connections
        weight_diff = sum(abs(ca[i].weight - cb[i].weight) for i in matching) / len(matching)
    else:
        weight_diff = 0.0
    return excess_coefficient * excess / n + disjoint_coefficient * disjoint / n + weight_coefficient * weight_diff


@dataclass
class NicheState:
    """Niche bookkeeping carried across generations (run state, saved in checkpoints).

    :param threshold: the current niche radius (compatibility distance).
    :param representatives: niche id -> a copy of the genome new genomes are compared to.
    :param next_niche_id: the id the next new niche gets.
    """

    threshold: float
    representatives: dict[int, Genome]
    next_niche_id: int = 0


def assign_niches(
    genomes: list[Genome],
    state: NicheState,
    distance_kwargs: dict[str, float],
) -> np.ndarray:
    """The niche id of every genome (array aligned with ``genomes``); updates nothing.

    New niches get ids from ``state.next_niche_id`` upward, in population order; the
    caller commits them with :func:`update_niche_state`.
    """
    niche_of = np.empty(len(genomes), dtype=np.int64)
    representatives = dict(sorted(state.representatives.items()))
    next_id = state.next_niche_id
    for i, genome in enumerate(genomes):
        best_id, best_distance = -1, np.inf
        for niche_id, representative in representatives.items():
            d = compatibility_distance(genome, representative, **distance_kwargs)
            if d < best_distance:
                best_id, best_distance = niche_id, d
        if best_distance < state.threshold:
            niche_of[i] = best_id
        else:
            niche_of[i] = next_id
            representatives[next_id] = genome
            next_id += 1
    return niche_of


def update_niche_state(
    state: NicheState,
    genomes: list[Genome],
    niche_of: np.ndarray,
    scores: np.ndarray,
    target_niches: int,
) -> NicheState:
    """Next generation's niche state: the best member of each non-empty niche becomes
    its representative, empty niches disappear, the threshold moves toward the target."""
    representatives: dict[int, Genome] = {}
    for niche_id in np.unique(niche_of):
        members = np.flatnonzero(niche_of == niche_id)
        best = members[np.argmax(scores[members])]
        representatives[int(niche_id)] = genomes[int(best)].copy()
    threshold = state.threshold
    n_niches = len(representatives)
    if target_niches > 0:
        if n_niches < target_niches:
            threshold *= 0.9
        elif n_niches > target_niches:
            threshold *= 1.1
    next_id = max(state.next_niche_id, int(niche_of.max(initial=-1)) + 1)
    return NicheState(threshold=threshold, representatives=representatives, next_niche_id=next_id)


def niche_sizes(niche_of: np.ndarray) -> dict[int, int]:
    """Members per niche id, sorted by id."""
    ids, counts = np.unique(niche_of, return_counts=True)
    return {int(i): int(c) for i, c in zip(ids, counts, strict=True)}


def offspring_quotas(niche_of: np.ndarray, scores: np.ndarray, n_offspring: int) -> dict[int, int]:
    """Children per niche by explicit fitness sharing; the counts sum to ``n_offspring``.

    ``scores``: higher is better, any scale (converted to normalised ranks here).
    """
    n = len(scores)
    if n_offspring < 0:
        raise ValueError(f"n_offspring must be >= 0, got {n_offspring}")
    order = np.argsort(np.argsort(scores, kind="stable"), kind="stable")
    normalised = order / max(n - 1, 1)
    ids = np.unique(niche_of)
    # A small floor keeps a niche of only the worst genome from a share of exactly 0.
    shares = np.array([normalised[niche_of == i].mean() for i in ids]) + 1e-3
    raw = shares / shares.sum() * n_offspring
    counts = np.floor(raw).astype(np.int64)
    remainder = n_offspring - int(counts.sum())
    if remainder > 0:
        # Largest remainder first; ties broken by niche id (stable sort) for determinism.
        extra = np.argsort(-(raw - counts), kind="stable")[:remainder]
        counts[extra] += 1
    return {int(i): int(c) for i, c in zip(ids, counts, strict=True)}
