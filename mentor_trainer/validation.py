"""The validation pick: which genome a finished run hands to ``predict``.

During training the best genome of a generation is the best of its most-evaluated
group: the least noisy estimate within that generation, but still an estimate on the
episodes it was selected on. Its score on fresh episodes swings from one generation to
the next (Pendulum-v1, seed 0, 93 generations: the last generation's best scored -280.0
on 100 fresh seeds, the best of the last 12 generations -200.7; docs/results.md).

With ``validation_champions = K > 0`` the trainer keeps the best genomes of the last K
generations (a :class:`ChampionArchive`, saved in checkpoints; the best
``validation_per_generation`` of each generation's most-evaluated group, 1 by default).
When ``learn`` ends it replays every archived champion on ``validation_episodes``
episodes common to all of them, drawn by a generator of their own
(:func:`validation_generator`, from the run's seed and the generation count, never from
the run's generator), and the champion with the best mean first objective becomes
``best_genome`` (:func:`pick_champion`).

On an env with a scenario suite the episodes are scenarios of that suite, so replaying
champions on the training suite only re-ranks them on what they were selected on. With
``validation_scenarios`` (the navigation envs' ``"validation"``: new layouts of the
training designs) the pick is model selection on held-out layouts, as a validation set
is in supervised learning; the unseen suites stay untouched for the final test. With the
tuned navigation presets (5 seeds per robot and schedule, docs/results.md) the genome
picked this way scored higher on ``unseen-large`` than the last generation's best of the
same run on average in every cell: by 0.01-0.09 with tanh-squashed actions (12 runs of
20 higher, 7 lower), by 0.02-0.09 with the clipped actions the presets now use (10
higher, 6 lower).

Because the pick touches neither the run's generator nor the population, a run stopped
and resumed evolves exactly as an unbroken one and, given the same archive at the same
generation, picks the same genome. Validation steps are counted apart from training
steps (``MENTOR.validation_timesteps``), so ``num_timesteps`` stays the training budget.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mentor_trainer.genome import Genome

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


def pick_champion(means: np.ndarray) -> int:
    """Index of the best validation mean; among equal means the last archived champion."""
    means = np.asarray(means, dtype=np.float64)
    if means.ndim != 1 or len(means) == 0:
        raise ValueError("pick_champion needs one validation mean per champion")
    return int(len(means) - 1 - np.argmax(means[::-1]))
