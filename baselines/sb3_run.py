"""What the PPO, SAC and PPO-Lag scripts share: their arguments and the run, top to bottom.

``baselines/ppo.py``, ``baselines/sac.py`` and ``baselines/ppo_lag.py`` are the entry
points (``python -m baselines.ppo ...``); all call :func:`train_sb3`: hyperparameters
from the RL-Zoo-style ``hyperparams/<algo>.yml`` -> envs (navigation: the train suite)
-> model -> learn with a learning curve -> save ``<out>/model.zip`` -> evaluate on the
train and unseen suites with the one evaluation rule
(:func:`baselines.suites.evaluate_suites`). TensorBoard logs go to
``<out>/tensorboard/<PPO|SAC|PPO-LAG>_<n>/`` (MENTOR's layout and tags). A script that
changes the run (PPO-Lag: a cost-shaped reward and the multiplier's update) passes a
:data:`RunExtension`, which wraps the training env and adds callbacks.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv

from baselines.callbacks import HyperparameterTextCallback, training_callbacks
from baselines.common import (
    HYPERPARAMS_DIR,
    RunResult,
    configure_torch,
    finish_run,
    load_hyperparameters,
    print_result,
    rl_zoo_schedules,
)
from baselines.features import apply_sensor_encoding
from baselines.suites import check_train_suite, train_env_kwargs
from baselines.vec_env import has_native_vector_env, make_native_vec_env
from mentor_trainer.evaluation.assessment import parse_env_kwargs
from mentor_trainer.run.directory import write_json

#: The SB3 class each algorithm trains (``ppo-lag``: PPO on a cost-shaped reward, :mod:`baselines.ppo_lag`).
ALGORITHMS = {"ppo": PPO, "sac": SAC, "ppo-lag": PPO}


@dataclass
class Args:
    env_id: str = "mentor/UGVNavigation-v0"
    """Gymnasium env id (an entry of hyperparams/<algo>.yml)"""
    seed: int = 0
    """seed of the envs, the network initialisation and the sampling"""
    total_timesteps: int | None = None
    """env-step budget (default: the entry's n_timesteps)"""
    time_budget_seconds: float | None = None
    """also stop after this many seconds of training (learning-curve time excluded); default: no time limit"""
    out: str | None = None
    """run directory: model.zip, result.json, tensorboard/ (default: runs/<algo>)"""
    tensorboard_log: str | None = None
    """TensorBoard folder (default: <out>/tensorboard)"""
    tb_log_name: str | None = None
    """TensorBoard run name; logs go to <tensorboard_log>/<tb_log_name>_<n> (default: the algorithm, upper case)"""
    hyperparams: str = str(HYPERPARAMS_DIR)
    """folder with <algo>.yml"""
    eval_episodes: int = 50
    """final-evaluation episodes on benchmarks (navigation: one per suite scenario)"""
    train_eval_episodes: int | None = None
    """evaluate only the first N train-suite scenarios (default: all)"""
    curve_points: int = 10
    """learning-curve evaluations over the budget"""
    curve_episodes: int = 10
    """episodes per learning-curve point"""
    torch_threads: int = 1
    """torch threads (0: torch's default)"""
    env_kwargs: str | None = None
    """JSON keyword arguments of every env (training, curve, suites), e.g. '{"translate_range": [0.1, 1.0]}'"""
    train_suite: str = "train"
    """navigation: the suite to train on (train, train-large or validation); evaluation is on every suite alike"""
    verbose: int = 0
    """SB3 verbosity"""


@dataclass
class RunAdditions:
    """What a :data:`RunExtension` adds to :func:`train_sb3`'s run."""

    env: VecEnv
    """the env to train on (the training env, wrapped)"""
    callbacks: list[BaseCallback] = field(default_factory=list)
    """callbacks to learn with, after the hyperparameter table and before the learning curve"""
    notes: Callable[[], str] | None = None
    """asked after training: the run's notes (``RunResult.notes``)"""


#: ``extension(args, env_kwargs, env, hyperparameters) -> RunAdditions``: called by
#: :func:`train_sb3` once the training env ``env`` (made with ``env_kwargs``) exists and
#: before the model; it must pop its own keys from ``hyperparameters`` (the rest go to
#: the SB3 class) and may raise ``ValueError`` for an env it cannot train on.
RunExtension = Callable[[Args, dict[str, Any], VecEnv, dict[str, Any]], RunAdditions]


def run_script(train: Callable[[Args], RunResult], args: Args) -> int:
    """A script's ``main``: train, print the result, 0; a bad argument: its message, 2."""
    try:
        print_result(train(args))
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


def train_sb3(algo: str, args: Args, extension: RunExtension | None = None) -> RunResult:
    """Train ``algo`` (a key of :data:`ALGORITHMS`) as ``args`` say, save it, evaluate it on the suites.

    :param extension: what a script adds to the run (see :data:`RunExtension`); its
        hyperparameters are read from the same ``<algo>.yml`` entry.
    """
    algo_class = ALGORITHMS[algo]
    # Checked before anything is written.
    env_kwargs = parse_env_kwargs(args.env_kwargs)
    if "scenarios" in env_kwargs:
        raise ValueError("--env-kwargs must not set scenarios: training uses --train-suite, evaluation every suite")
    check_train_suite(args.env_id, args.train_suite)
    training_kwargs = train_env_kwargs(args.env_id, env_kwargs, args.train_suite)
    configure_torch(args.torch_threads)
    out = Path(args.out or f"runs/{algo}")
    out.mkdir(parents=True, exist_ok=True)

    # 1. Hyperparameters: the RL-Zoo-style entry of this env.
    hyperparameters = load_hyperparameters(algo, args.env_id, args.hyperparams)
    n_envs = int(hyperparameters.pop("n_envs", 1))
    policy = hyperparameters.pop("policy", "MlpPolicy")
    default_budget = int(hyperparameters.pop("n_timesteps"))
    budget = args.total_timesteps or default_budget
    # Not an SB3 argument: MENTOR's input encoding of the sensor readings, inside the policy.
    sensor_encoding = hyperparameters.pop("sensor_encoding", "distance")
    apply_sensor_encoding(sensor_encoding, args.env_id, training_kwargs, hyperparameters)

    # 2. Envs: n_envs copies of the training env (navigation: the train suite or --train-suite). Envs with
    # a native vector env (navigation) run as one batch, which trains faster (one simulator call per step).
    if has_native_vector_env(args.env_id):
        env = make_native_vec_env(args.env_id, n_envs, seed=args.seed, env_kwargs=training_kwargs)
    else:
        env = make_vec_env(args.env_id, n_envs=n_envs, seed=args.seed, env_kwargs=training_kwargs)
    # The table lists the extension's settings too, which it pops before the SB3 class sees the rest.
    settings = dict(hyperparameters)
    try:
        additions = extension(args, training_kwargs, env, hyperparameters) if extension else RunAdditions(env)
    except ValueError:
        env.close()
        raise
    env = additions.env

    # 3. The model.
    model = algo_class(
        policy,
        env,
        seed=args.seed,
        tensorboard_log=args.tensorboard_log or str(out / "tensorboard"),
        verbose=args.verbose,
        device="cpu",
        **rl_zoo_schedules(hyperparameters),
    )

    # 4. Learn until the step budget or, when set, the time budget, whichever comes
    # first, with a learning curve on fixed fresh seeds.
    table = HyperparameterTextCallback({**asdict(args), "n_envs": n_envs, "policy": policy,
                                        "sensor_encoding": sensor_encoding, **settings})
    curve, callbacks = training_callbacks(
        args.env_id, budget, args.time_budget_seconds, args.curve_points, args.curve_episodes, env_kwargs
    )
    started = time.perf_counter()
    model.learn(total_timesteps=budget, callback=[table, *additions.callbacks, *callbacks],
                tb_log_name=args.tb_log_name or algo.upper())
    wall_seconds = time.perf_counter() - started - curve.eval_seconds

    # 5. Save the final model.
    model_path = out / "model.zip"
    model.save(model_path)
    env.close()

    # 6. Evaluate the final policy on the train and unseen suites; print and write it.
    result = finish_run(
        algo,
        args.env_id,
        args.seed,
        model,
        wall_seconds=wall_seconds,
        curve=curve,
        model_path=model_path,
        eval_episodes=args.eval_episodes,
        train_eval_episodes=args.train_eval_episodes,
        env_kwargs=env_kwargs,
        notes=additions.notes() if additions.notes else "",
    )
    write_json(out / "result.json", result.to_dict())
    return result
