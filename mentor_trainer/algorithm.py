"""MENTOR: the trainer, with Stable-Baselines3's names and meanings.

One generation (see DESIGN.md)::

    compile_population -> run episodes (all genomes, fresh common seeds; then the top
    genomes' extra episodes) -> objectives F [P, K] -> niches -> log, callbacks ->
    elitism + per-niche tournament + crossover + mutation -> next population

The loop lives in :meth:`MENTOR.learn`; the pieces are pure functions in their modules.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, ConvertCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.utils import configure_logger

from mentor_trainer.config import MENTORConfig, make_config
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
from mentor_trainer.selection import elite_indices, multi_objective_scores, rank_proportionate_select, tournament_select
from mentor_trainer.spaces import ActionAdapter, ObservationAdapter
from mentor_trainer.variation import crossover, mutate

_SEED_LIMIT = 2**31 - 1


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

    def to_dict(self) -> dict[str, Any]:
        data = dict(self.__dict__)
        data["niche_sizes"] = {str(k): v for k, v in self.niche_sizes.items()}
        return data


class MENTOR:
    """Multi-criteria Evolution of Neural Topologies, SB3-style.

    :param env: a Gymnasium env id or an env instance (made by ``gymnasium.make`` to run
        on several processes; an instance without a spec runs in this process).
    :param preset: a named parameter set of :data:`mentor_trainer.config.PRESETS`
        (e.g. ``"thesis-lunarlander"``); keyword hyperparameters override it.
    :param objectives: objective names or objects (see :mod:`mentor_trainer.objectives`);
        the first one is the performance objective.
    :param schedule: ``"single"``: the first objective only, tournament selection.
    :param seed: seeds every random draw of the run (``None``: a fresh random seed).
    :param env_kwargs: keyword arguments for ``gymnasium.make`` of the env id.
    :param tensorboard_log: folder for TensorBoard logs (``None``: none).
    :param verbose: 0 silent, 1 a table per generation (SB3's stdout logger).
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
        _setup_population: bool = True,
        **hyperparameters: Any,
    ) -> None:
        self.config: MENTORConfig = make_config(preset, **hyperparameters)
        self.preset = preset
        if schedule not in ("single",):
            raise ValueError(f"schedule must be 'single', got {schedule!r}")
        self.schedule = schedule
        self.objectives: list[Objective] = resolve_objectives(objectives)
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
        self.seed = int(np.random.SeedSequence().entropy % _SEED_LIMIT) if seed is None else int(seed)
        if not isinstance(verbose, int) or verbose < 0:
            raise ValueError(f"verbose must be a non-negative integer, got {verbose!r}")
        self.verbose = verbose
        self.tensorboard_log = tensorboard_log
        self.env_kwargs = dict(env_kwargs or {})
        self.env_id: str | None = env if isinstance(env, str) else getattr(getattr(env, "spec", None), "id", None)
        self._env_source = env

        self._runner: Runner = make_runner(env, self.env_kwargs, self.config.n_workers)
        self.observation_adapter: ObservationAdapter = self._runner.observation_adapter
        self.action_adapter: ActionAdapter = self._runner.action_adapter
        self.observation_space = self.observation_adapter.space
        self.action_space = self.action_adapter.space
        self.layout = GenomeLayout(self.observation_adapter.n_inputs, self.action_adapter.n_outputs)
        self._scenario_count = _scenario_count(env, self.env_kwargs)

        self.rng = np.random.default_rng(self.seed)
        self.registry = InnovationRegistry(self.layout.first_hidden_id)
        self.population: list[Genome] = []
        self.niche_state = NicheState(threshold=self.config.compatibility_threshold, representatives={})
        self.generation = 0
        self.num_timesteps = 0
        self.history: list[dict[str, Any]] = []
        self.best_genome: Genome | None = None
        self.best_fitness: float = -np.inf
        self._next_key = 0
        self._best_network: BatchedNetwork | None = None
        self._logger: Logger | None = None
        self._vec_env: Any = None
        self._total_timesteps_target = 0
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
    ) -> MENTOR:
        """Evolve until ``total_timesteps`` env steps or ``n_generations`` generations.

        With ``reset_num_timesteps=False`` (resuming a loaded checkpoint) the step budget
        counts from the model's current ``num_timesteps``, as in SB3; ``n_generations``
        always counts generations run by this call. A callback's ``on_step`` fires once
        per generation; returning ``False`` stops training.
        """
        if total_timesteps is None and n_generations is None:
            raise ValueError("learn needs total_timesteps or n_generations")
        if total_timesteps is not None and (not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 1):
            raise ValueError(f"total_timesteps must be a positive integer, got {total_timesteps!r}")
        if n_generations is not None and (not isinstance(n_generations, (int, np.integer)) or n_generations < 1):
            raise ValueError(f"n_generations must be a positive integer, got {n_generations!r}")
        if not isinstance(log_interval, int) or log_interval < 1:
            raise ValueError(f"log_interval must be a positive integer, got {log_interval!r}")
        if reset_num_timesteps:
            self.num_timesteps = 0
        target = None if total_timesteps is None else self.num_timesteps + int(total_timesteps)
        self._total_timesteps_target = target or 0
        if self._logger is None or self.tensorboard_log is not None:
            self._logger = configure_logger(self.verbose, self.tensorboard_log, tb_log_name, reset_num_timesteps)
        callback = self._init_callback(callback)
        callback.on_training_start(
            {"total_timesteps": total_timesteps, "n_generations": n_generations}, {}
        )
        bar = _progress_bar(progress_bar, target, n_generations, self.num_timesteps)
        start_steps = self.num_timesteps
        generations_done = 0
        try:
            while True:
                if target is not None and self.num_timesteps >= target:
                    break
                if n_generations is not None and generations_done >= n_generations:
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
                    break
        finally:
            if bar is not None:
                bar.close()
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
        started = time.perf_counter()
        cfg = self.config
        population = self.population
        n = len(population)
        network = compile_population(population, self.layout, max_nodes=cfg.max_nodes)

        record, results = self._evaluate(network, n)
        eval_seconds = time.perf_counter() - started
        fitness = np.stack([objective(record) for objective in self.objectives], axis=1)
        scores = multi_objective_scores(fitness)
        self.num_timesteps += record.lengths.sum().item()

        # The best genome is chosen among the most-evaluated ones (the top group), whose
        # mean is the least noisy estimate.
        most = record.episodes_per_genome == record.episodes_per_genome.max()
        candidates = np.flatnonzero(most)
        best = int(candidates[np.argmax(fitness[candidates, 0])])
        self.best_genome = population[best].copy()
        self.best_fitness = float(fitness[best, 0])
        self._best_network = None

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
        self.population = self._reproduce(population, scores, niche_of)
        self.niche_state = update_niche_state(self.niche_state, population, niche_of, scores, cfg.target_niches)
        self.generation += 1
        elapsed = time.perf_counter() - started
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
            stage=1,
        )
        self.history.append(stats.to_dict())
        return stats

    def _distance_kwargs(self) -> dict[str, float]:
        cfg = self.config
        return {
            "excess_coefficient": cfg.compatibility_excess_coefficient,
            "disjoint_coefficient": cfg.compatibility_disjoint_coefficient,
            "weight_coefficient": cfg.compatibility_weight_coefficient,
        }

    def _episode_plan(self, n_episodes: int) -> tuple[np.ndarray, np.ndarray | None]:
        """Fresh seeds (and scenarios, for envs with a suite), common to all genomes."""
        seeds = self.rng.integers(0, _SEED_LIMIT, size=n_episodes)
        scenarios = None
        if self._scenario_count:
            replace = n_episodes > self._scenario_count
            scenarios = self.rng.choice(self._scenario_count, size=n_episodes, replace=replace)
        return seeds, scenarios

    def _evaluate(self, network: BatchedNetwork, n: int) -> tuple[GenerationRecord, EpisodeResults]:
        """SPEC 6: every genome runs ``episodes_per_genome`` episodes; the best
        ``top_fraction`` run ``top_extra_episodes`` more; fitness is the mean of all."""
        cfg = self.config
        info_keys = sorted({k for o in self.objectives for k in o.info_keys})
        s = cfg.episodes_per_genome
        seeds, scenarios = self._episode_plan(s)
        genome_index = np.repeat(np.arange(n), s)
        first = self._runner.run(
            network, genome_index, np.tile(seeds, n), None if scenarios is None else np.tile(scenarios, n), info_keys=info_keys
        )
        record = GenerationRecord(n, genome_index, first.returns, first.lengths, first.info)
        n_top = int(np.ceil(cfg.top_fraction * n)) if cfg.top_extra_episodes > 0 else 0
        if n_top > 0:
            provisional = np.stack([o(record) for o in self.objectives], axis=1)
            top = np.sort(elite_indices(multi_objective_scores(provisional), n_top))
            extra = cfg.top_extra_episodes
            seeds2, scenarios2 = self._episode_plan(extra)
            index2 = np.repeat(top, extra)
            second = self._runner.run(
                network,
                index2,
                np.tile(seeds2, n_top),
                None if scenarios2 is None else np.tile(scenarios2, n_top),
                info_keys=info_keys,
            )
            record = GenerationRecord(
                n,
                np.concatenate([genome_index, index2]),
                np.concatenate([first.returns, second.returns]),
                np.concatenate([first.lengths, second.lengths]),
                {k: np.concatenate([first.info[k], second.info[k]]) for k in info_keys},
            )
        return record, first

    def _reproduce(self, population: list[Genome], scores: np.ndarray, niche_of: np.ndarray) -> list[Genome]:
        """Elitism, then per-niche quotas filled by tournament, crossover and mutation."""
        cfg = self.config
        rng = self.rng
        children: list[Genome] = [population[i].copy() for i in elite_indices(scores, cfg.n_elite)]
        quotas = offspring_quotas(niche_of, scores, cfg.population_size - len(children))
        everyone = np.arange(len(population))
        for niche_id, quota in quotas.items():
            if quota == 0:
                continue
            members = np.flatnonzero(niche_of == niche_id)
            first = tournament_select(rng, scores, quota, cfg.tournament_size, candidates=members)
            cross = rng.random(quota) < cfg.crossover_prob
            outside = rng.random(quota) < cfg.interniche_mating_prob
            second_local = tournament_select(rng, scores, quota, cfg.tournament_size, candidates=members)
            second_any = tournament_select(rng, scores, quota, cfg.tournament_size, candidates=everyone)
            for k in range(quota):
                a = int(first[k])
                if cross[k]:
                    b = int(second_any[k] if outside[k] else second_local[k])
                    better, other = (a, b) if scores[a] >= scores[b] else (b, a)
                    child = crossover(rng, population[better], population[other], self._new_key(), cfg.disable_inherit_prob)
                else:
                    child = population[a].copy(self._new_key())
                mutate(rng, child, self.registry, cfg)
                children.append(child)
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
        logger.dump(step=stats.num_timesteps)

    def _schedule_state(self) -> dict[str, Any]:
        """Schedule bookkeeping that a checkpoint must carry (none for "single")."""
        return {}

    def _restore_schedule_state(self, state: dict[str, Any]) -> None:
        return None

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


def _scenario_count(env: Any, env_kwargs: dict[str, Any]) -> int:
    """Number of scenarios of an env with a scenario suite (0 for ordinary envs)."""
    try:
        if isinstance(env, str):
            probe = gym.make(env, disable_env_checker=True, **env_kwargs)
            suite = getattr(probe.unwrapped, "scenarios", None)
            probe.close()
        else:
            suite = getattr(env.unwrapped, "scenarios", None)
        return len(suite) if suite is not None else 0
    except TypeError:
        return 0


def _progress_bar(enabled: bool, target: int | None, n_generations: int | None, start: int) -> Any:
    if not enabled:
        return None
    from tqdm.auto import tqdm

    if target is not None:
        return tqdm(total=target - start, unit="step", desc="MENTOR")
    return tqdm(total=n_generations, unit="gen", desc="MENTOR")
