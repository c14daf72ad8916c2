"""Scoring genomes on common episodes: the one place that compiles genomes, runs them
on episodes shared by all of them and hands the outcome to the objectives.

A generation, the validation pick and the weight refinement all score this way
(docs/architecture.md): they draw a plan of fresh seeds (and scenarios, on an env with a
scenario suite) with :func:`episode_plan`, and every genome runs that same plan, so
their scores differ by the genomes alone.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from mentor_trainer.evaluation.network import BatchedNetwork, compile_population
from mentor_trainer.evaluation.ray_backend import RaySettings
from mentor_trainer.evaluation.runners import AnyRunner, open_runner
from mentor_trainer.evaluation.spaces import IOSettings
from mentor_trainer.method.genome import Genome, GenomeLayout
from mentor_trainer.method.objectives import GenerationRecord, Objective, total_violation

#: Episode seeds are drawn from ``[0, SEED_LIMIT)``.
SEED_LIMIT = 2**31 - 1

@contextmanager
def one_torch_thread() -> Iterator[None]:
    """Torch on one thread, the caller's setting restored after.

    The tensors of a generation are small: torch's intra-op threads only add
    synchronisation, and on a busy machine their spin-waits slow generations down
    many times over.
    """
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def episode_plan(
    rng: np.random.Generator, n_episodes: int, scenario_count: int, exclude: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """Fresh seeds, and scenarios of a suite of ``scenario_count`` (``None`` when 0), for
    ``n_episodes`` episodes common to all genomes.

    Scenarios are drawn without replacement, first from those not in ``exclude`` (the
    top genomes' extra episodes go to scenarios they have not run yet), and with
    replacement only once the suite is used up. Seeds are drawn first, then scenarios.
    """
    seeds = rng.integers(0, SEED_LIMIT, size=n_episodes)
    scenarios = None
    if scenario_count:
        pool = np.arange(scenario_count)
        if exclude is not None:
            pool = np.setdiff1d(pool, exclude)
        if n_episodes <= len(pool):
            scenarios = rng.choice(pool, size=n_episodes, replace=False)
        else:
            extra = rng.choice(scenario_count, size=n_episodes - len(pool), replace=True)
            scenarios = np.concatenate([rng.permutation(pool), extra])
    return seeds, scenarios


@dataclass(frozen=True)
class Suite:
    """Where a group of episodes runs.

    :param env_kwargs: the kwargs of the env of another suite (``None``: the training env
        itself, whose runner is reused).
    :param scenario_count: the number of scenarios its plans draw from (0: no suite).
    :param name: the suite's name when it is another suite than the training one.
    """

    env_kwargs: dict[str, Any] | None
    scenario_count: int
    name: str | None = None


def merge_records(first: GenerationRecord, second: GenerationRecord) -> GenerationRecord:
    """The episodes of ``first`` then those of ``second`` (the same genomes) as one record."""
    return GenerationRecord(
        first.n_genomes,
        np.concatenate([first.genome_index, second.genome_index]),
        np.concatenate([first.returns, second.returns]),
        np.concatenate([first.lengths, second.lengths]),
        {k: np.concatenate([first.info[k], second.info[k]]) for k in first.info},
        transitions=None if first.transitions is None else [*first.transitions, *second.transitions],
        phase=np.concatenate([first.phase, second.phase]),
        rng=first.rng,
        timing=None if first.timing is None or second.timing is None else first.timing + second.timing,
    )


@dataclass(frozen=True)
class Evaluator:
    """Compiles genomes and runs them on common episodes.

    :param layout: the genomes' input and output layout.
    :param max_nodes: the compiled networks' node limit (the config's ``max_nodes``).
    :param runner: the training env's runner.
    :param env_id: the env id another suite's env is made from.
    :param n_workers: worker processes of another suite's runner.
    :param io: how every runner maps observations and actions.
    :param device: the torch device of the compiled networks' forward pass.
    :param ray: another suite's runner runs on Ray actors with these settings (``None``:
        the local backend).
    """

    layout: GenomeLayout
    max_nodes: int
    runner: AnyRunner
    env_id: str | None = None
    n_workers: int | None = 0
    io: IOSettings = IOSettings()
    device: str = "cpu"
    ray: RaySettings | None = None

    def compile(self, genomes: Sequence[Genome]) -> BatchedNetwork:
        return compile_population(list(genomes), self.layout, max_nodes=self.max_nodes, device=self.device)

    def run(
        self,
        network: BatchedNetwork,
        rows: np.ndarray,
        seeds: np.ndarray,
        scenarios: np.ndarray | None,
        objectives: Sequence[Objective],
        rng: np.random.Generator,
        *,
        phase: int = 0,
        runner: AnyRunner | None = None,
    ) -> GenerationRecord:
        """Every network row of ``rows`` runs the episodes of the plan (``seeds``,
        ``scenarios``) on ``runner`` (the training one by default), collecting what
        ``objectives`` need; the record covers all of ``network``'s rows, ``phase`` marks
        its episodes and ``rng`` is what the objectives may sub-sample with."""
        info_keys = sorted({k for o in objectives for k in o.info_keys})
        genome_index = np.repeat(rows, len(seeds))
        result = (self.runner if runner is None else runner).run(
            network,
            genome_index,
            np.tile(seeds, len(rows)),
            None if scenarios is None else np.tile(scenarios, len(rows)),
            info_keys=info_keys,
            record_transitions=any(o.needs_transitions for o in objectives),
        )
        return GenerationRecord(
            network.batch_size, genome_index, result.returns, result.lengths, result.info,
            transitions=result.transitions, phase=np.full(len(genome_index), phase, dtype=np.int64), rng=rng,
            timing=result.timing,
        )

    def score(
        self,
        genomes: Sequence[Genome],
        objective: Objective,
        seeds: np.ndarray,
        scenarios: np.ndarray | None,
        rng: np.random.Generator,
        runner: AnyRunner | None = None,
    ) -> tuple[np.ndarray, int]:
        """``objective`` of every genome over the same episodes, and the env steps taken."""
        fitness, _, steps = self.score_constrained(genomes, objective, (), seeds, scenarios, rng, runner)
        return fitness, steps

    def score_constrained(
        self,
        genomes: Sequence[Genome],
        objective: Objective,
        constraints: Sequence[Objective],
        seeds: np.ndarray,
        scenarios: np.ndarray | None,
        rng: np.random.Generator,
        runner: AnyRunner | None = None,
    ) -> tuple[np.ndarray, np.ndarray | None, int]:
        """As :meth:`score`, with every genome's total violation of ``constraints`` over
        the same episodes (``None`` without constraints)."""
        with one_torch_thread():
            record = self.run(self.compile(genomes), np.arange(len(genomes)), seeds, scenarios,
                              [objective, *constraints], rng, runner=runner)
            fitness = np.asarray(objective(record), dtype=np.float64)
            violation = total_violation(list(constraints), record)
        return fitness, violation, int(record.lengths.sum())

    @contextmanager
    def suite_runner(self, suite: Suite) -> Iterator[AnyRunner]:
        """The runner on ``suite``'s env: the training runner, or one made for the
        suite and closed on leaving (also when an error leaves)."""
        if suite.env_kwargs is None:
            yield self.runner
            return
        runner = open_runner(self.env_id, suite.env_kwargs, self.n_workers, self.io, self.ray)
        try:
            yield runner
        finally:
            runner.close()
