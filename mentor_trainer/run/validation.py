"""The validation pick: which genome a finished run hands to ``predict``.

During training the best genome of a generation is the best of its most-evaluated
group: the least noisy estimate within that generation, but still an estimate on the
episodes it was selected on, and its score on fresh episodes swings from one generation
to the next.

With ``validation_champions = K > 0`` the trainer keeps the best genomes of the last K
generations (a :class:`ChampionArchive`, saved in checkpoints; the best
``validation_per_generation`` of each generation's most-evaluated group, 1 by default).
When ``learn`` ends it replays every archived champion on ``validation_episodes``
episodes common to all of them, drawn by a generator of their own
(:func:`validation_generator`, from the run's seed and the generation count, never from
the run's generator), and the champion with the best mean first objective becomes
``best_genome`` (:func:`pick_champion`, :func:`validation_pick`).

On an env with a scenario suite the episodes are scenarios of that suite, so replaying
champions on the training suite only re-ranks them on what they were selected on. With
``validation_scenarios`` (the navigation envs' ``"validation"``: new layouts of the
training designs) the pick is model selection on held-out layouts, as a validation set
is in supervised learning; the unseen suites stay untouched for the final test.
docs/method.md describes the pick and docs/results.md what it measured.

Because the pick touches neither the run's generator nor the population, a run stopped
and resumed evolves exactly as an unbroken one and, given the same archive at the same
generation, picks the same genome. Validation steps are counted apart from training
steps (``MENTOR.validation_timesteps``), so ``num_timesteps`` stays the training budget.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mentor_trainer.evaluation.scoring import Evaluator, Suite, episode_plan
from mentor_trainer.method.genome import Genome
from mentor_trainer.method.objectives import Objective
from mentor_trainer.method.selection import ranking

#: Mixed into the validation generator's seed so that its stream never equals the run's.
_VALIDATION_STREAM = 0x56414C  # "VAL"


@dataclass
class ChampionArchive:
    """The champions of the last ``capacity`` generations, oldest generation first (within
    a generation, best first); ``generations[i]`` is the generation of ``genomes[i]``."""

    capacity: int
    generations: list[int] = field(default_factory=list)
    genomes: list[Genome] = field(default_factory=list)

    def add(self, generation: int, genome: Genome | list[Genome]) -> None:
        """Archive ``genome`` (or several, best first; copies are kept) as the champion(s)
        of ``generation``, and forget generations older than the last ``capacity``."""
        if self.capacity <= 0:
            return
        for g in [genome] if isinstance(genome, Genome) else genome:
            self.generations.append(int(generation))
            self.genomes.append(g.copy())
        keep = [i for i, gen in enumerate(self.generations) if gen > int(generation) - self.capacity]
        self.generations = [self.generations[i] for i in keep]
        self.genomes = [self.genomes[i] for i in keep]

    def __len__(self) -> int:
        return len(self.genomes)

    @property
    def last_best_index(self) -> int:
        """Index of the newest generation's best (its first archived genome)."""
        return self.generations.index(self.generations[-1])


def validation_generator(seed: int, generation: int) -> np.random.Generator:
    """The generator of the validation episodes after ``generation`` generations."""
    return np.random.default_rng([int(seed), int(generation), _VALIDATION_STREAM])


def pick_champion(means: np.ndarray, violation: np.ndarray | None = None) -> int:
    """Index of the champion :func:`mentor_trainer.method.selection.ranking` puts first:
    the best validation mean, among equal means the first archived (the oldest).

    With ``violation`` (each champion's total constraint violation on the validation
    episodes) the best feasible champion, or if none is feasible the least violating one.
    """
    means = np.asarray(means, dtype=np.float64)
    if means.ndim != 1 or len(means) == 0:
        raise ValueError("pick_champion needs one validation mean per champion")
    return int(ranking(means[:, None], violation)[0])


@dataclass(frozen=True)
class ValidationSetup:
    """What replaying genomes on validation episodes needs.

    :param evaluator: runs them.
    :param objective: what they are scored on (the first objective).
    :param seed: the run's seed, which the validation episodes are drawn from.
    :param n_episodes: episodes per genome (``validation_episodes``).
    :param suite: where they run (``validation_scenarios``' suite or the training one).
    """

    evaluator: Evaluator
    objective: Objective
    seed: int
    n_episodes: int
    suite: Suite
    constraints: tuple[Objective, ...] = ()


def validation_means(setup: ValidationSetup, genomes: list[Genome], generation: int) -> tuple[np.ndarray, int]:
    """The objective of every genome over the same validation episodes, drawn by
    :func:`validation_generator` from the seed and ``generation`` (a second pick in the
    same generation replays the episodes of the first), and the env steps that took."""
    means, _, steps = _replay(setup, genomes, generation)
    return means, steps


def _replay(setup: ValidationSetup, genomes: list[Genome], generation: int) -> tuple[np.ndarray, np.ndarray | None, int]:
    rng = validation_generator(setup.seed, generation)
    seeds, scenarios = episode_plan(rng, setup.n_episodes, setup.suite.scenario_count)
    with setup.evaluator.suite_runner(setup.suite) as runner:
        return setup.evaluator.score_constrained(genomes, setup.objective, setup.constraints, seeds, scenarios, rng,
                                                 runner=runner)


def validation_pick(setup: ValidationSetup, archive: ChampionArchive, generation: int
                    ) -> tuple[int, np.ndarray, dict[str, Any]]:
    """Replay the archived champions after ``generation`` generations
    (:func:`validation_means`) and pick the best (:func:`pick_champion`; with
    constraints, the best feasible one).

    :returns: the picked champion's index in ``archive``, every champion's mean, and
        the report the model keeps as ``model.validation``.
    """
    means, violation, steps = _replay(setup, archive.genomes, generation)
    chosen = pick_champion(means, violation)
    report = {
        "after_generation": generation,
        "episodes_per_champion": setup.n_episodes,
        "champion_generations": list(archive.generations),
        "means": means.tolist(),
        "picked_generation": archive.generations[chosen],
        "picked_index": chosen,
        "scenarios": setup.suite.name,
        "env_steps": steps,
    }
    if violation is not None:
        report["violations"] = violation.tolist()
    return chosen, means, report
