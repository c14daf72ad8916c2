"""MENTOR: the trainer, with Stable-Baselines3's names and meanings.

The model holds the run's state and its public surface (``learn``, ``predict``,
``save``, ``load``, ...); the work is done by the modules it calls (docs/architecture.md):
:mod:`~mentor_trainer.run.generation` (one generation), :mod:`~mentor_trainer.run.schedule` (the
budget and the dual-stage switch), :mod:`~mentor_trainer.run.validation` (the final pick),
:mod:`~mentor_trainer.run.refinement` (weight refinement), :mod:`~mentor_trainer.run.directory`
(``run_dir`` files), :mod:`~mentor_trainer.run.reports` (the logger) and
:mod:`~mentor_trainer.serialization` (files, from :meth:`MENTOR.get_state`).
"""

from __future__ import annotations

import copy
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, ConvertCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.utils import configure_logger

from mentor_trainer.config import MENTORConfig
from mentor_trainer.evaluation.network import BatchedNetwork
from mentor_trainer.evaluation.scoring import one_torch_thread
from mentor_trainer.evaluation.spaces import ActionAdapter, ObservationAdapter
from mentor_trainer.evaluation.training_env import open_training_env, preset_env_kwargs
from mentor_trainer.evaluation.workers import WorkerLost
from mentor_trainer.export import PolicyModule, export_policy, policy_module
from mentor_trainer.method.genome import Genome, GenomeLayout
from mentor_trainer.method.objectives import InfoConstraint, Objective, resolve_constraints, resolve_objectives
from mentor_trainer.method.reproduction import Breeding, initial_population
from mentor_trainer.presets import get_preset
from mentor_trainer.run.directory import append_generation, write_refinement
from mentor_trainer.run.generation import GenerationSetup, GenerationStats, run_generation
from mentor_trainer.run.refinement import RefinementSetup, refine
from mentor_trainer.run.reports import GenerationProgress, RefinementProgress, log_generation, log_validation
from mentor_trainer.run.schedule import Budget, check_schedule
from mentor_trainer.run.state import RunField, RunState, rebuild_arguments, resolve_seed
from mentor_trainer.run.validation import ValidationSetup, validation_means, validation_pick
from mentor_trainer.serialization import read_state, same_space, save_state

__all__ = ["MENTOR", "GenerationStats"]


class MENTOR:
    """Multi-criteria Evolution of Neural Topologies, SB3-style.

    :param env: a Gymnasium env id or an env instance (made by ``gymnasium.make`` to run
        on several processes; an instance without a spec runs in this process).
    :param preset: a named parameter set (:func:`mentor_trainer.presets.get_preset`)
        (e.g. ``"thesis-lunarlander"``), or a family, ``"thesis"`` or ``"tuned"``, for that
        family's preset of the env; keyword hyperparameters override it.
    :param objectives: objective names or objects (see :mod:`mentor_trainer.method.objectives`);
        the first one is the performance objective. ``None``: the preset's, else ``"return"``.
    :param constraints: final-info keys (or constraint objects) whose value is an
        episode's constraint violation, ``>= 0`` (0: held). Selection then uses Deb's
        constrained domination: feasible genomes before infeasible ones, which are ranked
        by their total violation (docs/trainer.md, "Constraints").
    :param schedule: ``"single"``: the first objective only, tournament selection.
        ``"dual"``: stage 1 selects on all objectives for ``stage1_fraction`` of the
        budget, stage 2 on the first one (see :mod:`mentor_trainer.run.schedule`).
        ``"multi"``: all objectives for the whole run. ``None``: the preset's, else
        ``"single"``. All three run the same episodes per generation: equal budgets,
        equal evaluations.
    :param seed: seeds every random draw of the run (``None``: a fresh random seed).
    :param env_kwargs: keyword arguments for ``gymnasium.make`` of the env id (a preset
        may imply some: its record's ``env_kwargs``, :func:`mentor_trainer.presets.get_preset`).
    :param tensorboard_log: folder for TensorBoard logs (``None``: none).
    :param verbose: 0 silent, 1 a table per generation (SB3's stdout logger).
    :param run_dir: folder for ``generations.jsonl`` (every genome's objectives, Pareto
        ranks, niches and complexity, one line per generation); ``None``: not written.
    :param hyperparameters: any field of :class:`mentor_trainer.config.MENTORConfig`;
        among them where the episodes run: ``backend="local"`` (this machine's processes,
        ``n_workers``) or ``backend="ray"`` (Ray actors, docs/cluster.md) with
        ``ray_address`` (``None``: a Ray of this machine's cores, started when none is
        initialised; ``"auto"`` or ``"host:port"``: join a cluster), ``ray_actors``
        (``None``: one per CPU of the cluster) and ``ray_shard_episodes``.
    """

    def __init__(
        self,
        env: str | gym.Env,
        *,
        preset: str | None = None,
        objectives: Any = None,
        constraints: Any = None,
        schedule: str | None = None,
        seed: int | None = None,
        env_kwargs: dict[str, Any] | None = None,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        run_dir: str | Path | None = None,
        _setup_population: bool = True,
        **hyperparameters: Any,
    ) -> None:
        env_name = env if isinstance(env, str) else getattr(getattr(env, "spec", None), "id", None)
        record = get_preset(preset, env_name)
        self.preset = None if preset is None else record.name
        self.config: MENTORConfig = MENTORConfig.from_dict({**record.hyperparameters, **hyperparameters})
        # A preset may say what it optimises, under which constraints and on which
        # schedule; the arguments win.
        schedule = (record.schedule or "single") if schedule is None else schedule
        check_schedule(schedule)
        self.schedule = schedule
        self.objectives: list[Objective] = resolve_objectives(record.objectives if objectives is None else objectives)
        check_schedule(schedule, len(self.objectives))
        self.constraints: list[Objective] = resolve_constraints(
            record.constraints if constraints is None else constraints)
        if self.constraints and self.config.refinement_fraction > 0:
            raise ValueError("refinement_fraction must be 0 with constraints: the weight refinement scores the first "
                             "objective alone")
        self.seed = resolve_seed(seed)
        if not isinstance(verbose, int) or verbose < 0:
            raise ValueError(f"verbose must be a non-negative integer, got {verbose!r}")
        self.verbose = verbose
        self.tensorboard_log = tensorboard_log
        self.env_kwargs = preset_env_kwargs(record, env, env_kwargs)
        self.env_id: str | None = env_name
        self._env_source = env
        self._env = open_training_env(env, env_name, self.env_kwargs, self.config, restoring=not _setup_population)
        self.n_sensors = self._env.facts.n_sensors
        self.observation_adapter: ObservationAdapter = self._env.runner.observation_adapter
        self.action_adapter: ActionAdapter = self._env.runner.action_adapter
        self.observation_space = self.observation_adapter.space
        self.action_space = self.action_adapter.space
        self.layout = self._env.layout
        self._run = RunState.start(self.config, self.seed, self.layout, schedule)
        # The policy's genome and its network, compiled on first use; a new genome compiles anew.
        self._best_network: tuple[Genome, BatchedNetwork] | None = None
        self._logger: Logger | None = None
        self._custom_logger = False  # set_logger's: learn keeps it (SB3's rule)
        self._learn_start = (time.time_ns(), 0)  # wall clock and steps at learn's start, for time/fps
        self._vec_env: Any = None
        self.run_dir = None if run_dir is None else Path(run_dir)
        # Last, so that an objective's setup sees the whole model (before the first draw
        # of the initial population, as ever: the run's random stream is unchanged).
        for objective in self.objectives:
            if hasattr(objective, "setup"):
                objective.setup(self)
        if _setup_population:
            self.population = initial_population(self._breeding(), self.layout)

    # --- state -----------------------------------------------------------------------
    # The run state lives in ``self._run`` (a RunState); these read and write it there.
    rng = RunField()
    registry = RunField()
    population = RunField()
    niche_state = RunField()
    generation = RunField()
    num_timesteps = RunField()
    history = RunField()
    best_fitness = RunField()
    champions = RunField()
    validation_timesteps = RunField()
    validation = RunField()
    #: What the last weight refinement did (``refinement_fraction`` > 0), or None.
    refinement = RunField()

    @property
    def best_genome(self) -> Genome | None:
        """The policy's genome (``predict`` runs it); setting it replaces the policy."""
        return self._run.best_genome

    @best_genome.setter
    def best_genome(self, genome: Genome | None) -> None:
        self._run.best_genome = genome

    @property
    def stage(self) -> int:
        """The dual schedule's stage, 1 or 2 (the single schedule stays in 1)."""
        return self._run.stages.stage

    @property
    def device(self) -> torch.device:
        """Where the batched forward pass and the experience MSTs run (``device=``)."""
        return torch.device(self.config.device)

    def _breeding(self) -> Breeding:
        return Breeding(self.config, self.rng, self.registry, self._run.keys)

    # --- SB3 surface -----------------------------------------------------------------
    @property
    def logger(self) -> Logger:
        if self._logger is None:
            self._logger = configure_logger(self.verbose, None, "MENTOR", True)
        return self._logger

    def set_logger(self, logger: Logger) -> None:
        """Log to ``logger`` from now on: ``learn`` keeps it, whatever ``tensorboard_log``
        says, as SB3's ``set_logger`` does."""
        self._logger = logger
        self._custom_logger = True

    @property
    def runner(self) -> Any:
        """The backend that runs this model's training episodes: a ``VectorEnvRunner`` (in
        this process), a ``ShardedRunner`` (worker processes) or a ``RayRunner`` (Ray
        actors), as ``n_workers``, ``backend`` and the env chose (read-only)."""
        return self._env.runner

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
        genome = self.best_genome if self.best_genome is not None else (self.population or [None])[0]
        if genome is None:
            raise ValueError("the model has no genome to predict with")
        if self._best_network is None or self._best_network[0] is not genome:
            self._best_network = (genome, self._env.evaluator.compile([genome]))
        obs = np.asarray(observation)
        space_shape = self.observation_adapter.raw_shape
        single = obs.shape == space_shape
        batch = obs.reshape(1, *space_shape) if single else obs
        if batch.shape[1:] != space_shape:
            raise ValueError(
                f"observation must have shape {space_shape} or (n, *{space_shape}), got {tuple(obs.shape)}"
            )
        rows = self._best_network[1].select(np.zeros(len(batch), dtype=np.int64))
        with one_torch_thread():  # small batches: threads only add synchronisation
            actions = self.action_adapter(rows.forward(self.observation_adapter(batch)))
        return (actions[0] if single else actions), None

    def policy_module(self) -> PolicyModule:
        """The best genome's policy as a plain ``torch.nn.Module``, observation encoding and
        action post-processing included: float32 observations ``[B, obs_dim]`` in, the
        actions :meth:`predict` returns out (docs/export.md).

        :raises ValueError: the model has no best genome yet.
        """
        return policy_module(self)

    def export(self, path: str | Path, format: str = "onnx") -> Path:
        """Write :meth:`policy_module` to ``path`` as ``"onnx"`` (input ``"observation"``,
        output ``"action"``, dynamic batch) or ``"pt2"`` (``torch.export``), atomically
        (:func:`mentor_trainer.export.export_policy`; docs/export.md).

        :raises ValueError: an unknown ``format``, a folder that does not exist, no best genome.
        """
        return export_policy(self, path, format)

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
        With weight refinement (``refinement_fraction`` > 0) the generations get the
        other share of every budget and the switch is planned on their share.

        With ``reset_num_timesteps=False`` (resuming a loaded checkpoint) the step budget
        counts from the model's current ``num_timesteps``, as in SB3; ``n_generations``
        and ``max_seconds`` always count this call's generations and seconds. A
        callback's ``on_step`` fires once per generation; returning ``False`` stops
        training. With ``validation_champions`` > 0 training ends with the validation
        pick (:mod:`mentor_trainer.run.validation`), before the callbacks' ``on_training_end``.
        """
        budget = Budget.split(total_timesteps, n_generations, max_seconds, self.config.refinement_fraction)
        if not isinstance(log_interval, int) or log_interval < 1:
            raise ValueError(f"log_interval must be a positive integer, got {log_interval!r}")
        if reset_num_timesteps:
            self.num_timesteps = 0
        if not self._custom_logger and (self._logger is None or self.tensorboard_log is not None):
            self._logger = configure_logger(self.verbose, self.tensorboard_log, tb_log_name, reset_num_timesteps)
        self._run.stages.plan(self.generation, self.num_timesteps, budget, reset_num_timesteps)
        # What every generation of this call reads and never changes.
        self._generation_setup = GenerationSetup(self.config, self.objectives, self._env.evaluator,
                                                 self._env.training_suite.scenario_count, tuple(self.constraints))
        callback = self._init_callback(callback)
        callback.on_training_start({"total_timesteps": total_timesteps, "n_generations": n_generations}, {})
        start_steps, start_seconds = self.num_timesteps, self._run.stages.train_seconds
        # SB3's time/fps: this call's env steps over its wall time (its own clock, as SB3's).
        self._learn_start = (time.time_ns(), self.num_timesteps)
        generations_done = 0
        stopped = False
        # The bar counts the generations' share; a refinement gets a bar of its own.
        with GenerationProgress(progress_bar, budget.generation_steps, budget.generations) as bar:
            while not budget.generations_spent(self.num_timesteps - start_steps, generations_done,
                                               self._run.stages.train_seconds - start_seconds):
                callback.on_rollout_start()
                stats = self._run_generation(log=(self.generation + 1) % log_interval == 0)
                generations_done += 1
                callback.update_locals({"stats": stats, "generation": stats.generation})
                callback.on_rollout_end()
                bar(self.num_timesteps - start_steps, stats.objectives[self.objectives[0].name]["best"])
                if not callback.on_step():
                    stopped = True
                    break
        if len(self.champions) > 0:  # empty unless validation_champions > 0
            self._validation_pick()
        if self.config.refinement_fraction > 0 and not stopped and generations_done > 0:
            self._refine(budget.refinement_steps(self.num_timesteps - start_steps, generations_done),
                         budget.deadline(start_seconds), progress_bar)
        callback.on_training_end()
        return self

    def _init_callback(self, callback: Any) -> BaseCallback:
        if callback is None or isinstance(callback, list):
            callback = CallbackList(callback or [])
        elif not isinstance(callback, BaseCallback):
            callback = ConvertCallback(callback)
        callback.init_callback(self)  # type: ignore[arg-type]
        return callback

    def _run_generation(self, log: bool) -> GenerationStats:
        """One generation (:func:`mentor_trainer.run.generation.run_generation`), its state
        kept, its line written to ``run_dir`` and, when ``log``, logged."""
        rng_state = self.rng.bit_generator.state
        try:
            result = run_generation(self._generation_setup, self._breeding(), self._run)
        except WorkerLost as error:
            # The episodes run before anything else changes: with the generator's draws
            # undone, the model is exactly as it was after the last generation.
            self.rng.bit_generator.state = rng_state
            raise WorkerLost(error.worker, f"{error}, in generation {self.generation + 1}. The model is as it was after "
                             f"generation {self.generation}: model.save(path), then MENTOR.load(path).learn(..., "
                             "reset_num_timesteps=False) goes on with the run") from error
        self._run.apply_generation(result)
        stats = result.stats
        names = [o.name for o in self.objectives]
        if self.run_dir is not None:
            switch = self._run.stages.switch
            append_generation(self.run_dir, stats.to_dict(), schedule=self.schedule,
                              stage1_generations=None if switch is None else switch.get("generation"),
                              objective_names=names, **vars(result.measures))
        if log:
            started_ns, started_steps = self._learn_start
            elapsed = max((time.time_ns() - started_ns) / 1e9, sys.float_info.epsilon)
            log_generation(self.logger, stats, result.measures, names, self.history,
                           figures=self.tensorboard_log is not None, fps=int((self.num_timesteps - started_steps) / elapsed))
        return stats

    def _validation(self) -> ValidationSetup:
        return ValidationSetup(self._env.evaluator, self.objectives[0], self.seed, self.config.validation_episodes,
                               self._env.validation_suite, tuple(self.constraints))

    def _validation_pick(self) -> None:
        """The archived champion with the best validation mean becomes ``best_genome``."""
        archive = self.champions
        chosen, means, report = validation_pick(self._validation(), archive, self.generation)
        self._run.apply_validation(chosen, means, report)
        log_validation(self.logger, means, chosen, archive.generations[chosen], archive.last_best_index,
                       self.validation_timesteps, self.num_timesteps)

    def _refine(self, step_budget: int | None, seconds_until: float | None, progress_bar: bool) -> None:
        """Weight refinement of ``best_genome`` (:func:`mentor_trainer.run.refinement.refine`)."""
        setup = RefinementSetup(self.config, self.objectives[0], self._env.evaluator, self._env.refinement_suite,
                                self.rng, self._run.keys,
                                partial(validation_means, self._validation(), generation=self.generation)
                                if len(self.champions) > 0 else None)
        with RefinementProgress(self.logger, progress_bar, step_budget) as progress:
            result = refine(setup, self.best_genome, self.generation, self.num_timesteps,
                            self._run.stages.train_seconds, step_budget, seconds_until, progress)
        self._run.apply_refinement(result)
        if self.run_dir is not None:
            write_refinement(self.run_dir, self.refinement)

    # --- state and files -------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """The whole run state as a plain dict of copies (the keys are listed in
        :func:`mentor_trainer.serialization.read_state`): what :meth:`save` writes and
        :meth:`from_state` rebuilds a model from."""
        return {
            "config": self.config.to_dict(),
            "preset": self.preset,
            "schedule": self.schedule,
            "objectives": [o.name for o in self.objectives],
            "constraints": [{"name": c.name, "info_key": c.name if isinstance(c, InfoConstraint) else None}
                            for c in self.constraints],
            "seed": self.seed,
            "env": copy.deepcopy({"id": self.env_id, "kwargs": self.env_kwargs,
                                  "observation_space": self.observation_space, "action_space": self.action_space}),
            "layout": {"n_inputs": self.layout.n_inputs, "n_outputs": self.layout.n_outputs},
            **self._run.state_dict(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Take on the run state of :meth:`get_state` (of a model with the same spaces
        and layout); the genomes in ``state`` become this model's own.

        :raises ValueError: the spaces or the layout differ.
        """
        saved_obs, saved_act = state["env"]["observation_space"], state["env"]["action_space"]
        if not same_space(saved_obs, self.observation_space) or not same_space(saved_act, self.action_space):
            raise ValueError(f"env: its spaces ({self.observation_space}, {self.action_space}) differ from the "
                             f"saved model's ({saved_obs}, {saved_act})")
        layout = GenomeLayout(int(state["layout"]["n_inputs"]), int(state["layout"]["n_outputs"]))
        if layout != self.layout:
            raise ValueError(f"corrupt MENTOR file: layout {layout} does not match the env's {self.layout}")
        self._run.load_state_dict(state)

    @classmethod
    def from_state(cls, state: dict[str, Any], env: str | gym.Env | None = None, **kwargs: Any) -> MENTOR:
        """A model rebuilt from :meth:`get_state`'s dict (or a file's,
        :func:`mentor_trainer.serialization.read_state`); ``env`` and ``kwargs`` as in
        :meth:`load`."""
        model = cls(**rebuild_arguments(state, env, kwargs), _setup_population=False)
        model.preset = state["preset"]
        try:
            model.set_state(state)
        except ValueError:
            model.close()
            raise
        return model

    def save(self, path: str | Path) -> Path:
        """Write the whole run state (model and checkpoint in one versioned zip, no
        pickle) to ``path`` (``.zip`` added when missing), atomically."""
        return save_state(self.get_state(), path)

    @classmethod
    def load(cls, path: str | Path, env: str | gym.Env | None = None, **kwargs: Any) -> MENTOR:
        """Load a model or checkpoint written by :meth:`save`.

        :param env: the env to continue training on (``None``: rebuilt from the saved
            env id); its spaces must match the saved ones.
        :param kwargs: ``tensorboard_log``, ``verbose`` or ``n_workers`` for the loaded run;
            ``objectives`` when the model was trained with custom objective objects.
        """
        return cls.from_state(read_state(path), env, **kwargs)

    def close(self) -> None:
        """Stop worker processes (or Ray actors) and close envs; a Ray the model started
        is shut down (one the user initialised never is)."""
        self._env.runner.close()
        if self._vec_env is not None:
            self._vec_env.close()
            self._vec_env = None

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self._env.runner.close()
        except Exception:
            pass
