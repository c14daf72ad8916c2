"""MENTOR: the trainer, with Stable-Baselines3's names and meanings.

One generation (see DESIGN.md)::

    compile_population -> run episodes (all genomes, fresh common seeds; then the top
    genomes' extra episodes) -> objectives F [P, K] -> niches -> log, callbacks ->
    elitism + per-niche tournament + crossover + mutation -> next population

The loop lives in :meth:`MENTOR.learn`; the pieces are pure functions in their modules.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, ConvertCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.utils import configure_logger

from mentor_trainer.config import MENTORConfig
from mentor_trainer.presets import PRESET_ENV_KWARGS, make_config, resolve_preset
from mentor_trainer.evaluation import EpisodeResults, Runner, make_runner
from mentor_trainer.genome import ACTIVATION_IDS, Genome, GenomeLayout, InnovationRegistry, initial_genome
from mentor_trainer.network import BatchedNetwork, compile_population, complexity
from mentor_trainer.niching import (
    NicheState,
    assign_niches,
    niche_sizes,
    offspring_quotas,
    update_niche_state,
)
from mentor_trainer.objectives import GenerationRecord, Objective, resolve_objectives
from mentor_trainer.refinement import WeightSearch
from mentor_trainer.selection import (
    elite_indices,
    multi_objective_scores,
    non_dominated_ranks,
    rank_proportionate_select,
    tournament_select,
)
from mentor_trainer.spaces import ActionAdapter, IOSettings, ObservationAdapter
from mentor_trainer.validation import ChampionArchive, pick_champion, validation_generator
from mentor_trainer.variation import crossover, mutate

_SEED_LIMIT = 2**31 - 1
#: Generations between the figures (Pareto front, niche sizes) logged to TensorBoard.
FIGURE_INTERVAL = 10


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

    def to_dict(self) -> dict[str, Any]:
        data = dict(self.__dict__)
        data["niche_sizes"] = {str(k): v for k, v in self.niche_sizes.items()}
        return data


class MENTOR:
    """Multi-criteria Evolution of Neural Topologies, SB3-style.

    :param env: a Gymnasium env id or an env instance (made by ``gymnasium.make`` to run
        on several processes; an instance without a spec runs in this process).
    :param preset: a named parameter set of :data:`mentor_trainer.presets.PRESETS`
        (e.g. ``"thesis-lunarlander"``), or ``"thesis"`` for the thesis preset of the env;
        keyword hyperparameters override it.
    :param objectives: objective names or objects (see :mod:`mentor_trainer.objectives`);
        the first one is the performance objective.
    :param schedule: ``"single"``: the first objective only, tournament selection.
        ``"dual"`` (SPEC 8): stage 1 selects on all objectives (non-dominated rank and
        crowding feeding the tournament) for ``stage1_fraction`` of the budget; the best
        ``stage2_seed_fraction`` of its final population seed stage 2, which selects on
        the first objective by rank-proportionate selection. Both schedules run the
        same episodes per generation, so equal budgets mean equal evaluations.
    :param seed: seeds every random draw of the run (``None``: a fresh random seed).
    :param env_kwargs: keyword arguments for ``gymnasium.make`` of the env id (a preset
        may imply some, see :data:`mentor_trainer.presets.PRESET_ENV_KWARGS`).
    :param tensorboard_log: folder for TensorBoard logs (``None``: none).
    :param verbose: 0 silent, 1 a table per generation (SB3's stdout logger).
    :param run_dir: folder for ``generations.jsonl`` (every genome's objectives, Pareto
        ranks, niches and complexity, one line per generation); ``None``: not written.
    :param hyperparameters: any field of :class:`mentor_trainer.config.MENTORConfig`.
    """

    def __init__(
        self,
        env: str | gym.Env,
        *,
        preset: str | None = None,
        objectives: Any = None,
        schedule: str = "single",
        seed: int | None = None,
        env_kwargs: dict[str, Any] | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        run_dir: str | Path | None = None,
        _setup_population: bool = True,
        **hyperparameters: Any,
    ) -> None:
        env_name = env if isinstance(env, str) else getattr(getattr(env, "spec", None), "id", None)
        preset = resolve_preset(preset, env_name)
        self.config: MENTORConfig = make_config(preset, **hyperparameters)
        self.preset = preset
        if schedule not in ("single", "dual"):
            raise ValueError(f"schedule must be 'single' or 'dual', got {schedule!r}")
        self.schedule = schedule
        self.objectives: list[Objective] = resolve_objectives(objectives)
        if schedule == "dual" and len(self.objectives) < 2:
            raise ValueError(
                "objectives: schedule='dual' needs at least two objectives (e.g. ['performance', 'experience'])"
            )
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
        self.seed = int(np.random.SeedSequence().entropy % _SEED_LIMIT) if seed is None else int(seed)
        if not isinstance(verbose, int) or verbose < 0:
            raise ValueError(f"verbose must be a non-negative integer, got {verbose!r}")
        self.verbose = verbose
        self.tensorboard_log = tensorboard_log
        self.env_kwargs = dict(env_kwargs or {})
        if preset in PRESET_ENV_KWARGS:
            if isinstance(env, str):
                self.env_kwargs = {**PRESET_ENV_KWARGS[preset], **self.env_kwargs}
            else:
                warnings.warn(
                    f"preset {preset!r} implies the env kwargs {PRESET_ENV_KWARGS[preset]}, which apply only when env "
                    "is an id: the env instance given is used as it is",
                    UserWarning,
                    stacklevel=2,
                )
        self.env_id: str | None = env_name
        self._env_source = env

        self._scenario_count, self.n_sensors, self._sensor_entries = _probe_env(env, self.env_kwargs)
        self._runner: Runner = make_runner(env, self.env_kwargs, self.config.n_workers, self._io_settings())
        self.observation_adapter: ObservationAdapter = self._runner.observation_adapter
        self.action_adapter: ActionAdapter = self._runner.action_adapter
        self.observation_space = self.observation_adapter.space
        self.action_space = self.action_adapter.space
        self.layout = GenomeLayout(self.observation_adapter.n_inputs, self.action_adapter.n_outputs)
        try:
            self._validation_env_kwargs, self._validation_count = self._check_suite_option(
                "validation_scenarios", env_name, restoring=not _setup_population)
            self._refinement_env_kwargs, self._refinement_count = self._check_suite_option(
                "refinement_scenarios", env_name, restoring=not _setup_population)
        except ValueError:
            self._runner.close()  # its worker processes may already run
            raise
        for objective in self.objectives:
            if hasattr(objective, "setup"):
                objective.setup(self)

        self.rng = np.random.default_rng(self.seed)
        self.registry = InnovationRegistry(self.layout.first_hidden_id)
        self.population: list[Genome] = []
        self.niche_state = NicheState(threshold=self.config.compatibility_threshold, representatives={})
        self.generation = 0
        self.num_timesteps = 0
        self.history: list[dict[str, Any]] = []
        self.best_genome: Genome | None = None
        self.best_fitness: float = -np.inf
        self.champions = ChampionArchive(self.config.validation_champions)
        self.validation_timesteps = 0
        self.validation: dict[str, Any] | None = None
        #: What the last weight refinement did (``refinement_fraction`` > 0), or None.
        self.refinement: dict[str, Any] | None = None
        self._next_key = 0
        self._best_network: BatchedNetwork | None = None
        self._logger: Logger | None = None
        self._vec_env: Any = None
        self.stage = 1
        self._switch: dict[str, float | None] | None = None
        # Training seconds (the generations' own time) over every learn call; see learn.
        self._train_seconds = 0.0
        self._generation_started = time.perf_counter()
        self._last_generation: dict[str, np.ndarray] = {}
        self.run_dir = None if run_dir is None else Path(run_dir)
        if _setup_population:
            self._init_population()

    # --- population ------------------------------------------------------------------
    @property
    def output_activation(self) -> int:
        return ACTIVATION_IDS["linear"]

    def _new_key(self) -> int:
        key = self._next_key
        self._next_key += 1
        return key

    def _init_population(self) -> None:
        cfg = self.config
        hidden_ids: list[int] = []
        if cfg.initial_topology == "prescribed":
            hidden_ids = [self.registry.reserve_node() for _ in range(self.layout.prescribed_hidden_size(cfg.hidden_alpha))]
        self.population = [
            initial_genome(
                self._new_key(),
                self.layout,
                self.registry,
                hidden_ids,
                self.rng,
                hidden_activation=ACTIVATION_IDS[cfg.hidden_activation],
                output_activation=self.output_activation,
                weight_init_std=cfg.weight_init_std,
            )
            for _ in range(cfg.population_size)
        ]

    # --- SB3 surface -----------------------------------------------------------------
    @property
    def logger(self) -> Logger:
        if self._logger is None:
            self._logger = configure_logger(self.verbose, None, "MENTOR", True)
        return self._logger

    def set_logger(self, logger: Logger) -> None:
        self._logger = logger

    def get_env(self) -> Any:
        """The env wrapped as an SB3 ``VecEnv`` (one sub-env), for evaluation and callbacks."""
        if self._vec_env is None:
            from stable_baselines3.common.monitor import Monitor
            from stable_baselines3.common.vec_env import DummyVecEnv

            source = self._env_source
            if isinstance(source, gym.Env):
                self._vec_env = DummyVecEnv([lambda: Monitor(source)])
            else:
                self._vec_env = DummyVecEnv([lambda: Monitor(gym.make(source, **self.env_kwargs))])
        return self._vec_env

    def get_vec_normalize_env(self) -> None:
        """SB3 callbacks ask for it; MENTOR never normalises observations."""
        return None

    def set_random_seed(self, seed: int) -> None:
        """Re-seed the run's generator (as SB3's ``set_random_seed``)."""
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """The best genome's action for one observation or a batch (SB3's signature).

        Networks are deterministic, so ``deterministic`` changes nothing; ``state`` and
        ``episode_start`` are accepted for compatibility and ignored (feed-forward).
        """
        network = self._policy_network()
        obs = np.asarray(observation)
        space_shape = self.observation_adapter.raw_shape
        single = obs.shape == space_shape
        batch = obs.reshape(1, *space_shape) if single else obs
        if batch.shape[1:] != space_shape:
            raise ValueError(
                f"observation must have shape {space_shape} or (n, *{space_shape}), got {tuple(obs.shape)}"
            )
        rows = network.select(np.zeros(len(batch), dtype=np.int64))
        actions = self.action_adapter(rows.forward(self.observation_adapter(batch)))
        return (actions[0] if single else actions), None

    def _policy_network(self) -> BatchedNetwork:
        if self._best_network is None:
            genome = self.best_genome if self.best_genome is not None else (self.population[0] if self.population else None)
            if genome is None:
                raise ValueError("the model has no genome to predict with")
            self._best_network = compile_population([genome], self.layout, max_nodes=self.config.max_nodes)
        return self._best_network

    # --- training --------------------------------------------------------------------
    def learn(
        self,
        total_timesteps: int | None = None,
        callback: BaseCallback | list[BaseCallback] | Callable | None = None,
        log_interval: int = 1,
        tb_log_name: str = "MENTOR",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
        *,
        n_generations: int | None = None,
        max_seconds: float | None = None,
    ) -> MENTOR:
        """Evolve until ``total_timesteps`` env steps, ``n_generations`` generations or
        ``max_seconds`` seconds of training, whichever comes first (at least one is needed).

        Training seconds are the generations' own time (evaluation, objectives, niching,
        selection, variation; callbacks and logging excluded), checked after each
        generation, so a run stops at the end of its first generation past the limit. The
        dual stage's switch comes at ``stage1_fraction`` of the first budget to run out:
        with a time budget, after ``stage1_fraction * max_seconds`` training seconds.

        With ``reset_num_timesteps=False`` (resuming a loaded checkpoint) the step budget
        counts from the model's current ``num_timesteps``, as in SB3; ``n_generations``
        and ``max_seconds`` always count this call's generations and seconds. A
        callback's ``on_step`` fires once per generation; returning ``False`` stops
        training. With ``validation_champions`` > 0 training ends with the validation
        pick (:mod:`mentor_trainer.validation`), before the callbacks' ``on_training_end``.
        """
        if total_timesteps is None and n_generations is None and max_seconds is None:
            raise ValueError("learn needs total_timesteps, n_generations or max_seconds")
        if max_seconds is not None and (
            isinstance(max_seconds, bool) or not isinstance(max_seconds, (int, float, np.integer, np.floating))
            or not (np.isfinite(max_seconds) and max_seconds > 0)
        ):
            raise ValueError(f"max_seconds must be a positive number of seconds, got {max_seconds!r}")
        if total_timesteps is not None and (not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 1):
            raise ValueError(f"total_timesteps must be a positive integer, got {total_timesteps!r}")
        if n_generations is not None and (not isinstance(n_generations, (int, np.integer)) or n_generations < 1):
            raise ValueError(f"n_generations must be a positive integer, got {n_generations!r}")
        if not isinstance(log_interval, int) or log_interval < 1:
            raise ValueError(f"log_interval must be a positive integer, got {log_interval!r}")
        if reset_num_timesteps:
            self.num_timesteps = 0
        target = None if total_timesteps is None else self.num_timesteps + int(total_timesteps)
        if self._logger is None or self.tensorboard_log is not None:
            self._logger = configure_logger(self.verbose, self.tensorboard_log, tb_log_name, reset_num_timesteps)
        # With weight refinement the generations get the other (1 - refinement_fraction)
        # of every budget, and the dual stage's switch is planned on their share.
        share = 1.0 - self.config.refinement_fraction
        ga_generations = None if n_generations is None else max(1, round(share * n_generations))
        ga_steps = None if total_timesteps is None else int(share * total_timesteps)
        ga_seconds = None if max_seconds is None else share * float(max_seconds)
        self._plan_schedule(ga_steps, ga_generations, ga_seconds, reset_num_timesteps)
        callback = self._init_callback(callback)
        callback.on_training_start(
            {"total_timesteps": total_timesteps, "n_generations": n_generations}, {}
        )
        # The bar counts the generations' share; a refinement gets a bar of its own.
        bar = _progress_bar(progress_bar, None if ga_steps is None else self.num_timesteps + ga_steps,
                            ga_generations, self.num_timesteps)
        start_steps = self.num_timesteps
        start_seconds = self._train_seconds
        generations_done = 0
        stopped = False
        try:
            while True:
                if ga_steps is not None and self.num_timesteps - start_steps >= ga_steps:
                    break
                if ga_generations is not None and generations_done >= ga_generations:
                    break
                if ga_seconds is not None and self._train_seconds - start_seconds >= ga_seconds:
                    break
                callback.on_rollout_start()
                stats = self._run_generation()
                generations_done += 1
                if stats.generation % log_interval == 0:
                    self._log(stats)
                callback.update_locals({"stats": stats, "generation": stats.generation})
                callback.on_rollout_end()
                if bar is not None:
                    bar.update(1 if target is None else min(self.num_timesteps - start_steps, bar.total) - bar.n)
                    bar.set_postfix(best=f"{stats.objectives[self.objectives[0].name]['best']:.1f}")
                if not callback.on_step():
                    stopped = True
                    break
        finally:
            if bar is not None:
                bar.close()
        if len(self.champions) > 0:  # empty unless validation_champions > 0
            self._validation_pick()
        if self.config.refinement_fraction > 0 and not stopped and generations_done > 0:
            steps_per_generation = (self.num_timesteps - start_steps) / generations_done
            step_budget = [] if n_generations is None else [
                int(round((n_generations - ga_generations) * steps_per_generation))]
            if total_timesteps is not None:
                step_budget.append(int(total_timesteps) - (self.num_timesteps - start_steps))
            self._refine(
                min(step_budget) if step_budget else None,
                None if max_seconds is None else start_seconds + float(max_seconds),
                progress_bar,
            )
        callback.on_training_end()
        return self

    def _init_callback(self, callback: Any) -> BaseCallback:
        if isinstance(callback, list):
            callback = CallbackList(callback)
        if callback is None:
            callback = CallbackList([])
        if not isinstance(callback, BaseCallback):
            callback = ConvertCallback(callback)
        callback.init_callback(self)  # type: ignore[arg-type]
        return callback

    # --- one generation ----------------------------------------------------------------
    def _run_generation(self) -> GenerationStats:
        with _one_torch_thread():
            return self._run_generation_single_threaded()

    def _run_generation_single_threaded(self) -> GenerationStats:
        started = time.perf_counter()
        self._generation_started = started
        cfg = self.config
        population = self.population
        n = len(population)
        stage = self.stage
        network = compile_population(population, self.layout, max_nodes=cfg.max_nodes)

        record = self._evaluate(network, n)
        eval_seconds = time.perf_counter() - started
        objective_seconds = {}
        columns = []
        for objective in self.objectives:
            t0 = time.perf_counter()
            columns.append(np.asarray(objective(record), dtype=np.float64))
            objective_seconds[objective.name] = time.perf_counter() - t0
        fitness = np.stack(columns, axis=1)
        if not np.all(np.isfinite(fitness)):
            raise ValueError("an objective returned NaN or inf; objectives must be finite")
        # Single stage and dual stage 2 select on the performance objective alone; dual
        # stage 1 on all objectives (non-dominated rank, then crowding).
        multi = self.schedule == "dual" and stage == 1
        scores = multi_objective_scores(fitness if multi else fitness[:, :1])
        ranks = non_dominated_ranks(fitness)
        self.num_timesteps += int(record.lengths.sum())

        # The best genome is chosen among the most-evaluated ones (the top group), whose
        # mean is the least noisy estimate.
        most = record.episodes_per_genome == record.episodes_per_genome.max()
        candidates = np.flatnonzero(most)
        best = int(candidates[np.argmax(fitness[candidates, 0])])
        self.best_genome = population[best].copy()
        self.best_fitness = float(fitness[best, 0])
        self._best_network = None

        t0 = time.perf_counter()
        niche_of = assign_niches(population, self.niche_state, self._distance_kwargs())
        sizes = niche_sizes(niche_of)
        complexities = np.array([complexity(g, self.layout, self.output_activation) for g in population])
        objectives_summary = {
            o.name: {
                "best": float(fitness[best, k]) if k == 0 else float(fitness[:, k].max()),
                "mean": float(fitness[:, k].mean()),
                "median": float(np.median(fitness[:, k])),
            }
            for k, o in enumerate(self.objectives)
        }
        self.generation += 1
        # The archive keeps the best of the top group (best first; ``best`` is its first).
        ranked = candidates[np.argsort(-fitness[candidates, 0], kind="stable")]
        self.champions.add(self.generation, [population[i] for i in ranked[: cfg.validation_per_generation]])
        switching = self._stage_switch_due()
        if switching:
            self.population = self._seed_stage2(population, scores, fitness[:, 0], niche_of)
            self.stage = 2
        else:
            selection = cfg.stage2_selection if (self.schedule == "dual" and stage == 2) else "tournament"
            self.population = self._reproduce(population, scores, niche_of, selection)
        self.niche_state = update_niche_state(self.niche_state, population, niche_of, scores, cfg.target_niches)
        variation_seconds = time.perf_counter() - t0
        elapsed = time.perf_counter() - started
        self._train_seconds += elapsed
        stats = GenerationStats(
            generation=self.generation,
            num_timesteps=int(self.num_timesteps),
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
        )
        self.history.append(stats.to_dict())
        self._last_generation = {
            "fitness": fitness,
            "ranks": ranks,
            "niche_of": niche_of,
            "complexity": complexities,
            "keys": np.array([g.key for g in population]),
            "episodes": record.episodes_per_genome,
        }
        if self.run_dir is not None:
            self._append_generation_record(stats)
        return stats

    def _append_generation_record(self, stats: GenerationStats) -> None:
        """One JSON line per generation in ``run_dir/generations.jsonl`` (every genome)."""
        last = self._last_generation
        line = {
            **stats.to_dict(),
            "schedule": self.schedule,
            "stage1_generations": None if self._switch is None else self._switch.get("generation"),
            "objective_names": [o.name for o in self.objectives],
            "genome_keys": last["keys"].tolist(),
            "genome_objectives": last["fitness"].tolist(),
            "genome_ranks": last["ranks"].tolist(),
            "pareto_front": np.flatnonzero(last["ranks"] == 0).tolist(),
            "genome_niches": last["niche_of"].tolist(),
            "genome_complexity": last["complexity"].tolist(),
            "genome_episodes": last["episodes"].tolist(),
            "wall_time": time.time(),
        }
        self.run_dir.mkdir(parents=True, exist_ok=True)
        with open(self.run_dir / "generations.jsonl", "a", encoding="utf-8") as handle:
            handle.write(json.dumps(line) + "\n")

    def _distance_kwargs(self) -> dict[str, float]:
        cfg = self.config
        return {
            "excess_coefficient": cfg.compatibility_excess_coefficient,
            "disjoint_coefficient": cfg.compatibility_disjoint_coefficient,
            "weight_coefficient": cfg.compatibility_weight_coefficient,
        }

    def _episode_plan(
        self, n_episodes: int, exclude: np.ndarray | None = None, rng: np.random.Generator | None = None,
        scenario_count: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Fresh seeds (and scenarios, for envs with a suite), common to all genomes.

        Scenarios are drawn without replacement, first from those not in ``exclude``
        (the top genomes' extra episodes go to scenarios they have not run yet), and
        with replacement only once the suite is used up. ``rng``: the generator to draw
        from (the run's by default); ``scenario_count``: the size of the suite drawn from
        (the training suite's by default).
        """
        rng = self.rng if rng is None else rng
        count = self._scenario_count if scenario_count is None else scenario_count
        seeds = rng.integers(0, _SEED_LIMIT, size=n_episodes)
        scenarios = None
        if count:
            pool = np.arange(count)
            if exclude is not None:
                pool = np.setdiff1d(pool, exclude)
            if n_episodes <= len(pool):
                scenarios = rng.choice(pool, size=n_episodes, replace=False)
            else:
                extra = rng.choice(count, size=n_episodes - len(pool), replace=True)
                scenarios = np.concatenate([rng.permutation(pool), extra])
        return seeds, scenarios

    def _evaluate(self, network: BatchedNetwork, n: int) -> GenerationRecord:
        """SPEC 6: every genome runs ``episodes_per_genome`` episodes; the best
        ``top_fraction`` run ``top_extra_episodes`` more; fitness is the mean of all."""
        cfg = self.config
        info_keys = sorted({k for o in self.objectives for k in o.info_keys})
        record_transitions = any(o.needs_transitions for o in self.objectives)
        seeds, scenarios = self._episode_plan(cfg.episodes_per_genome)
        genome_index, first = self._run_common_episodes(
            network, np.arange(n), seeds, scenarios, info_keys, record_transitions
        )
        record = GenerationRecord(
            n,
            genome_index,
            first.returns,
            first.lengths,
            first.info,
            transitions=first.transitions,
            phase=np.zeros(len(genome_index), dtype=np.int64),
            rng=self.rng,
        )
        n_top = int(np.ceil(cfg.top_fraction * n)) if cfg.top_extra_episodes > 0 else 0
        if n_top > 0:
            # The top group is chosen by the performance objective alone: the others may
            # be costly (experience gain) and only the first one decides the best genome.
            provisional = self.objectives[0](record)
            top = np.sort(elite_indices(multi_objective_scores(provisional[:, None]), n_top))
            extra = cfg.top_extra_episodes
            seeds2, scenarios2 = self._episode_plan(extra, exclude=scenarios)
            index2, second = self._run_common_episodes(
                network, top, seeds2, scenarios2, info_keys, record_transitions
            )
            record = GenerationRecord(
                n,
                np.concatenate([genome_index, index2]),
                np.concatenate([first.returns, second.returns]),
                np.concatenate([first.lengths, second.lengths]),
                {k: np.concatenate([first.info[k], second.info[k]]) for k in info_keys},
                transitions=None if not record_transitions else [*first.transitions, *second.transitions],
                phase=np.concatenate([record.phase, np.ones(len(index2), dtype=np.int64)]),
                rng=self.rng,
            )
        return record

    def _run_common_episodes(
        self,
        network: BatchedNetwork,
        rows: np.ndarray,
        seeds: np.ndarray,
        scenarios: np.ndarray | None,
        info_keys: list[str],
        record_transitions: bool,
        runner: Runner | None = None,
    ) -> tuple[np.ndarray, EpisodeResults]:
        """Every network row of ``rows`` runs the same episodes (``seeds``, ``scenarios``)
        on ``runner`` (the training one by default); returns the row of every episode and
        the runner's results."""
        genome_index = np.repeat(rows, len(seeds))
        result = (self._runner if runner is None else runner).run(
            network,
            genome_index,
            np.tile(seeds, len(rows)),
            None if scenarios is None else np.tile(scenarios, len(rows)),
            info_keys=info_keys,
            record_transitions=record_transitions,
        )
        return genome_index, result

    def _check_suite_option(self, option: str, env_name: str | None, restoring: bool) -> tuple[dict[str, Any] | None, int | None]:
        """The env kwargs of the env that ``option`` (``validation_scenarios`` or
        ``refinement_scenarios``) names a suite of, and the size of that suite (``None,
        None``: the training env), checked at construction, before training starts. A
        model loaded with an env that cannot make the suite (only to ``predict``, say)
        gets a warning instead, and a later pick or refinement runs on the training suite."""
        name = getattr(self.config, option)
        if name is None:
            return None, None
        spec = getattr(self._env_source, "spec", None)
        try:
            if env_name is None or not self._scenario_count or not (isinstance(self._env_source, str) or spec):
                raise ValueError(
                    f"{option} needs an env given by id (or made by gymnasium.make) whose envs take a "
                    f"scenario suite (the navigation envs), got env={self._env_source!r}"
                )
            # An instance is made again from its spec's id and kwargs, on the other suite.
            base = {} if isinstance(self._env_source, str) else dict(spec.kwargs)
            kwargs = {**base, **self.env_kwargs, "scenarios": name}
            try:
                count = _probe_env(env_name, kwargs)[0]
            except ValueError as error:
                raise ValueError(f"{option}: {error}") from error
        except ValueError as error:
            if not restoring:
                raise
            use = "a validation pick" if option == "validation_scenarios" else "a refinement"
            warnings.warn(f"{error}; {use} of this model runs on the training suite", UserWarning, stacklevel=3)
            return None, None
        return kwargs, count

    def _suite_runner(self, env_kwargs: dict[str, Any] | None) -> Runner:
        """The runner on the env of ``env_kwargs`` (from :meth:`_check_suite_option`;
        ``None``: the training runner itself)."""
        if env_kwargs is None:
            return self._runner
        return make_runner(self.env_id, env_kwargs, self.config.n_workers, self._io_settings())

    def _io_settings(self) -> IOSettings:
        """How every runner of this model maps observations and actions."""
        cfg = self.config
        if cfg.sensor_encoding == "proximity" and not self.n_sensors:
            raise ValueError(
                "sensor_encoding='proximity' needs an env whose robot has distance sensors (the navigation envs), "
                f"got env={self._env_source!r}; use sensor_encoding='distance'"
            )
        return IOSettings(cfg.observation_scaling, cfg.action_squashing, cfg.sensor_encoding, self._sensor_entries)

    def _validation_pick(self) -> None:
        """Replay the archived champions on common episodes of their own and make the
        best of them ``best_genome`` (see :mod:`mentor_trainer.validation`)."""
        archive = self.champions
        n_episodes = self.config.validation_episodes
        means, steps = self._validation_means(archive.genomes)
        chosen = pick_champion(means)
        self.best_genome = archive.genomes[chosen].copy()
        self.best_fitness = float(means[chosen])
        self._best_network = None
        self.validation_timesteps += steps
        self.validation = {
            "after_generation": self.generation,
            "episodes_per_champion": n_episodes,
            "champion_generations": list(archive.generations),
            "means": means.tolist(),
            "picked_generation": archive.generations[chosen],
            "picked_index": chosen,
            "scenarios": self.config.validation_scenarios if self._validation_env_kwargs is not None else None,
            "env_steps": steps,
        }
        logger = self.logger
        logger.record("validation/picked_mean", float(means[chosen]))
        logger.record("validation/last_champion_mean", float(means[archive.last_best_index]))
        logger.record("validation/picked_generation", archive.generations[chosen])
        logger.record("validation/env_steps", self.validation_timesteps)
        logger.dump(step=self.num_timesteps)

    def _validation_means(self, genomes: list[Genome]) -> tuple[np.ndarray, int]:
        """The performance objective of every genome over the same validation episodes
        (those of the current generation: a second pick after the refinement replays the
        episodes of the first), and the env steps that took."""
        k = len(genomes)
        rng = validation_generator(self.seed, self.generation)
        seeds, scenarios = self._episode_plan(self.config.validation_episodes, rng=rng,
                                              scenario_count=self._validation_count)
        objective = self.objectives[0]
        runner = None
        try:
            runner = self._suite_runner(self._validation_env_kwargs)
            with _one_torch_thread():
                network = compile_population(genomes, self.layout, max_nodes=self.config.max_nodes)
                genome_index, result = self._run_common_episodes(
                    network, np.arange(k), seeds, scenarios, sorted(objective.info_keys), objective.needs_transitions,
                    runner=runner,
                )
                record = GenerationRecord(
                    k, genome_index, result.returns, result.lengths, result.info,
                    transitions=result.transitions, phase=np.zeros(len(genome_index), dtype=np.int64), rng=rng,
                )
                means = np.asarray(objective(record), dtype=np.float64)
        finally:
            if runner is not None and runner is not self._runner:
                runner.close()
        return means, int(result.lengths.sum())

    # --- weight refinement (not in the thesis; mentor_trainer.refinement) -----------------
    def _refine(self, step_budget: int | None, seconds_until: float | None, progress_bar: bool = False) -> None:
        """CMA-ES on the weights of ``best_genome`` until ``step_budget`` env steps or
        the training seconds reach ``seconds_until`` (the first; at least one iteration),
        then the validation pick among its candidates, or without a pick the best
        candidate evaluated (the start included)."""
        bar = None
        if progress_bar:
            from tqdm.auto import tqdm

            bar = tqdm(total=step_budget, unit="step", desc="MENTOR refinement")
        try:
            self._refine_until(step_budget, seconds_until, bar)
        finally:
            if bar is not None:
                bar.close()

    def _refine_until(self, step_budget: int | None, seconds_until: float | None, bar: Any) -> None:
        cfg = self.config
        start = self.best_genome.copy()
        search = WeightSearch(start, cfg.refinement_sigma, cfg.refinement_popsize, self.rng, cfg.weight_limit)
        # The suite the candidates run on: refinement_scenarios' or the training one.
        runner = self._suite_runner(self._refinement_env_kwargs)
        count = self._scenario_count if self._refinement_env_kwargs is None else self._refinement_count
        # Every candidate runs the whole suite once (a deterministic ranking), or
        # refinement_episodes scenarios drawn afresh every iteration, or, without a suite,
        # as many common fresh episodes as the best genomes got.
        n_episodes = cfg.refinement_episodes or count or cfg.episodes_per_genome + cfg.top_extra_episodes
        used_steps = 0
        started = time.perf_counter()
        start_fitness = None
        history = []
        try:
            while True:
                t0 = time.perf_counter()
                seeds, scenarios = self._episode_plan(n_episodes, scenario_count=count)
                if count and cfg.refinement_episodes is None:
                    scenarios = np.arange(count)
                fitness, steps = self._refinement_iteration(search, start if start_fitness is None else None,
                                                            seeds, scenarios, runner)
                if start_fitness is None:
                    start_fitness, fitness = float(fitness[-1]), fitness[:-1]
                search.tell(fitness)
                used_steps += steps
                self.num_timesteps += steps
                elapsed = time.perf_counter() - t0
                self._train_seconds += elapsed
                history.append({"iteration": search.iterations, "best": float(fitness.max()),
                                "mean": float(fitness.mean()), "step_size": search.step_size, "env_steps": steps})
                self._log_refinement(search, fitness, bar, steps, step_budget)
                # Stop before an iteration that would overrun the budget by more than half.
                if step_budget is not None and used_steps + 0.5 * steps >= step_budget:
                    break
                if seconds_until is not None and self._train_seconds + 0.5 * elapsed >= seconds_until:
                    break
        finally:
            if runner is not self._runner:
                runner.close()

        labelled = search.candidates()
        labels = [label for label, _ in labelled]
        picked_means = None
        final_mean = labels.index(f"mean@{search.iterations}")
        if len(self.champions) > 0:
            picked_means, steps = self._validation_means([search.genome(x, key=start.key) for _, x in labelled])
            self.validation_timesteps += steps
            chosen = final_mean if cfg.refinement_result == "mean" else pick_champion(picked_means)
            self.best_fitness = float(picked_means[chosen])
        elif cfg.refinement_result == "mean":
            chosen = final_mean
            self.best_fitness = float("nan")  # the mean itself is never evaluated without a pick
        else:
            chosen = 0 if start_fitness >= search.best_fitness else labels.index("best")
            self.best_fitness = max(start_fitness, search.best_fitness)
        self.best_genome = search.genome(labelled[chosen][1], key=start.key if chosen == 0 else self._new_key())
        self._best_network = None
        self.refinement = {
            "after_generation": self.generation,
            "iterations": search.iterations,
            "popsize": cfg.refinement_popsize,
            "n_weights": search.n_weights,
            "episodes_per_candidate": int(n_episodes),
            "scenarios": cfg.refinement_scenarios if self._refinement_env_kwargs is not None else None,
            "env_steps": used_steps,
            "seconds": time.perf_counter() - started,
            "start_fitness": start_fitness,
            "best_fitness": search.best_fitness,
            "candidates": labels,
            "validation_means": None if picked_means is None else picked_means.tolist(),
            "picked": labelled[chosen][0],
            "history": history,
        }
        if self.run_dir is not None:
            # Written whole, then renamed: a reader never sees half a file.
            self.run_dir.mkdir(parents=True, exist_ok=True)
            partial = self.run_dir / ".refinement.json.tmp"
            partial.write_text(json.dumps(self.refinement, indent=1), encoding="utf-8")
            os.replace(partial, self.run_dir / "refinement.json")

    def _refinement_iteration(self, search: WeightSearch, start: Genome | None, seeds: np.ndarray,
                              scenarios: np.ndarray | None, runner: Runner) -> tuple[np.ndarray, int]:
        """Every candidate of one CMA-ES iteration (and ``start`` after them, when given)
        on the same episodes; their fitness and the env steps they took."""
        cfg = self.config
        objective = self.objectives[0]
        genomes = [search.genome(x, key=i) for i, x in enumerate(search.ask())]
        if start is not None:
            genomes.append(start.copy(len(genomes)))
        with _one_torch_thread():
            network = compile_population(genomes, self.layout, max_nodes=cfg.max_nodes)
            genome_index, result = self._run_common_episodes(
                network, np.arange(len(genomes)), seeds, scenarios, sorted(objective.info_keys),
                objective.needs_transitions, runner=runner)
        record = GenerationRecord(
            len(genomes), genome_index, result.returns, result.lengths, result.info,
            transitions=result.transitions, phase=np.zeros(len(genome_index), dtype=np.int64), rng=self.rng,
        )
        return np.asarray(objective(record), dtype=np.float64), int(result.lengths.sum())

    def _log_refinement(self, search: WeightSearch, fitness: np.ndarray, bar: Any, steps: int,
                        step_budget: int | None) -> None:
        logger = self.logger
        logger.record("refinement/best", float(fitness.max()))
        logger.record("refinement/mean", float(fitness.mean()))
        logger.record("refinement/step_size", search.step_size)
        logger.record("refinement/iteration", search.iterations)
        logger.record("time/total_timesteps", self.num_timesteps)
        logger.dump(step=self.num_timesteps)
        if bar is not None:
            bar.update(steps if step_budget is None else min(steps, step_budget - bar.n))
            bar.set_postfix(best=f"{search.best_fitness:.3f}")

    def _reproduce(
        self, population: list[Genome], scores: np.ndarray, niche_of: np.ndarray, selection: str = "tournament"
    ) -> list[Genome]:
        """Elitism, then per-niche quotas filled by selection, crossover and mutation.

        ``selection``: ``"tournament"`` or ``"rank_proportionate"`` (dual stage 2).
        """
        cfg = self.config
        rng = self.rng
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
                    children.append(self._child(population, scores, a, b))
                else:
                    children.append(self._child(population, scores, a, None))
        return children

    def _child(self, population: list[Genome], scores: np.ndarray, a: int, b: int | None) -> Genome:
        """A crossover of ``a`` and ``b`` (or a copy of ``a``), mutated."""
        cfg = self.config
        if b is None:
            child = population[a].copy(self._new_key())
        else:
            better, other = (a, b) if scores[a] >= scores[b] else (b, a)
            child = crossover(self.rng, population[better], population[other], self._new_key(), cfg.disable_inherit_prob)
        mutate(self.rng, child, self.registry, cfg)
        return child

    # --- dual-stage schedule (SPEC 8) -----------------------------------------------------
    def _plan_schedule(
        self, total_timesteps: int | None, n_generations: int | None, max_seconds: float | None, reset: bool
    ) -> None:
        """Fix when dual stage 1 ends: after ``stage1_fraction`` of this call's budget
        (of each of its generations, env steps and seconds; the first reached switches).

        The switch point is kept across ``learn(..., reset_num_timesteps=False)`` calls
        (resuming a checkpoint), so a resumed run switches where the unbroken run does.
        """
        if self.schedule != "dual" or self.stage != 1:
            return
        if self._switch is not None and not reset:
            return
        fraction = self.config.stage1_fraction
        self._switch = {
            "generation": None if n_generations is None else self.generation + max(1, round(fraction * n_generations)),
            "timesteps": None if total_timesteps is None else self.num_timesteps + int(fraction * total_timesteps),
            "seconds": None if max_seconds is None else self._train_seconds + fraction * float(max_seconds),
        }

    def _stage_switch_due(self) -> bool:
        if self.schedule != "dual" or self.stage != 1 or self._switch is None:
            return False
        generation, timesteps, seconds = self._switch["generation"], self._switch["timesteps"], self._switch.get("seconds")
        # Seconds so far include this generation's, up to the moment of the check.
        trained = self._train_seconds + (time.perf_counter() - self._generation_started)
        return (
            (generation is not None and self.generation >= generation)
            or (timesteps is not None and self.num_timesteps >= timesteps)
            or (seconds is not None and trained >= seconds)
        )

    def _seed_stage2(
        self, population: list[Genome], scores: np.ndarray, performance: np.ndarray, niche_of: np.ndarray
    ) -> list[Genome]:
        """Stage 2's first population: the best ``stage2_seed_fraction`` of stage 1's final
        population by stage 1's order (Pareto rank, then crowding) pass unchanged; the
        rest are their children, parents drawn by rank-proportionate selection on
        performance, as in stage 2 itself."""
        cfg = self.config
        n_seed = max(1, int(round(cfg.stage2_seed_fraction * len(population))))
        seeds = elite_indices(scores, n_seed)
        children = [population[i].copy() for i in seeds]
        performance_scores = multi_objective_scores(performance[:, None])
        n_children = cfg.population_size - len(children)
        first = rank_proportionate_select(self.rng, performance_scores, n_children, candidates=seeds)
        second = rank_proportionate_select(self.rng, performance_scores, n_children, candidates=seeds)
        cross = self.rng.random(n_children) < cfg.crossover_prob
        for k in range(n_children):
            partner = int(second[k]) if cross[k] else None
            children.append(self._child(population, performance_scores, int(first[k]), partner))
        return children

    def _log(self, stats: GenerationStats) -> None:
        logger = self.logger
        logger.record("rollout/ep_rew_mean", stats.ep_rew_mean)
        logger.record("rollout/ep_len_mean", stats.ep_len_mean)
        for name, summary in stats.objectives.items():
            for key, value in summary.items():
                logger.record(f"objectives/{key}_{name}", value)
        logger.record("niches/count", stats.n_niches)
        logger.record("niches/largest_share", stats.largest_niche_share)
        logger.record("population/mean_complexity", stats.mean_complexity)
        logger.record("population/mean_nodes", stats.mean_nodes)
        logger.record("population/mean_connections", stats.mean_connections)
        logger.record("time/generation", stats.generation)
        logger.record("time/evaluations", stats.episodes)
        logger.record("time/fps", int(stats.steps_per_second))
        logger.record("time/generation_seconds", stats.generation_seconds)
        logger.record("time/total_timesteps", stats.num_timesteps, exclude="tensorboard")
        if self.tensorboard_log is not None and (stats.generation % FIGURE_INTERVAL == 0 or stats.generation == 1):
            self._log_figures(logger)
        logger.dump(step=stats.num_timesteps)

    def _log_figures(self, logger: Logger) -> None:
        """Pareto front and niche sizes as TensorBoard images (every FIGURE_INTERVAL gens)."""
        from stable_baselines3.common.logger import Figure

        from mentor_trainer.plotting import figure_niches, figure_pareto

        skip = ("stdout", "log", "json", "csv")
        last = self._last_generation
        if last["fitness"].shape[1] >= 2:
            figure = figure_pareto(last["fitness"], last["ranks"], names=[o.name for o in self.objectives])
            logger.record("objectives/pareto_front", Figure(figure, close=True), exclude=skip)
        sizes = [{int(k): v for k, v in h["niche_sizes"].items()} for h in self.history]
        logger.record("niches/sizes", Figure(figure_niches(sizes), close=True), exclude=skip)

    def _schedule_state(self) -> dict[str, Any]:
        """Schedule bookkeeping that a checkpoint must carry."""
        # The training seconds go with the switch planned on them, so that a resumed run
        # with a time budget switches after the same total seconds of training.
        return {"stage": self.stage, "switch": self._switch, "train_seconds": self._train_seconds}

    def _restore_schedule_state(self, state: dict[str, Any]) -> None:
        self.stage = int(state.get("stage", 1))
        self._switch = state.get("switch")
        self._train_seconds = float(state.get("train_seconds", 0.0))

    # --- files -----------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the whole run state (model and checkpoint in one versioned zip, no
        pickle) to ``path`` (``.zip`` added when missing), atomically."""
        from mentor_trainer.serialization import save_model

        return save_model(self, path)

    @classmethod
    def load(cls, path: str | Path, env: str | gym.Env | None = None, **kwargs: Any) -> MENTOR:
        """Load a model or checkpoint written by :meth:`save`.

        :param env: the env to continue training on (``None``: rebuilt from the saved
            env id); its spaces must match the saved ones.
        :param kwargs: ``tensorboard_log``, ``verbose`` or ``n_workers`` for the loaded run;
            ``objectives`` when the model was trained with custom objective objects.
        """
        from mentor_trainer.serialization import load_model

        return load_model(cls, path, env, **kwargs)

    def close(self) -> None:
        """Stop worker processes and close envs."""
        self._runner.close()
        if self._vec_env is not None:
            self._vec_env.close()
            self._vec_env = None

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self._runner.close()
        except Exception:
            pass


@contextmanager
def _one_torch_thread() -> Iterator[None]:
    """Torch on one thread, the caller's setting restored after.

    The tensors of a generation are small: torch's intra-op threads only add
    synchronisation, and on a busy machine their spin-waits slowed generations by 10x or
    more.
    """
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


def _probe_env(env: Any, env_kwargs: dict[str, Any]) -> tuple[int, int | None, int]:
    """(number of scenarios of the env's suite or 0, its robot's sensor count or None,
    how many leading observation entries are sensor readings: the current ones and any
    the env remembers, ``sensor_memory``)."""
    if isinstance(env, str):
        if env.startswith("mentor/"):
            import mentor_envs  # noqa: F401  (registers the project's envs)
        try:
            probe = gym.make(env, disable_env_checker=True, **env_kwargs)
        except gym.error.Error as error:
            raise ValueError(f"env: unknown Gymnasium env id {env!r} ({error})") from error
        unwrapped = probe.unwrapped
        probe.close()
    else:
        unwrapped = env.unwrapped
    suite = getattr(unwrapped, "scenarios", None)
    robot = getattr(unwrapped, "robot", None)
    try:
        count = len(suite) if suite is not None else 0
    except TypeError:
        count = 0
    n_sensors = getattr(robot, "n_sensors", None)
    return count, n_sensors, int(getattr(unwrapped, "sensor_entries", None) or n_sensors or 0)


def _progress_bar(enabled: bool, target: int | None, n_generations: int | None, start: int) -> Any:
    if not enabled:
        return None
    from tqdm.auto import tqdm

    if target is not None:
        return tqdm(total=target - start, unit="step", desc="MENTOR")
    return tqdm(total=n_generations, unit="gen", desc="MENTOR")
