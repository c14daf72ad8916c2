"""PPO-Lagrangian (stable-baselines3's PPO under a cost limit), to be read top to bottom (CleanRL style).

    python -m baselines.ppo_lag --env-id mentor/SolarExploration-v1 --seed 0 --total-timesteps 500000

The constrained-RL baseline of Safety-Gymnasium and OmniSafe (PPO-Lag; Ray, Achiam and
Amodei 2019, "Benchmarking Safe Exploration in Deep Reinforcement Learning"): maximise the
return subject to ``Jc <= cost_limit``, ``Jc`` the mean episode cost, the sum of the
per-step cost ``info["cost"]`` (the Safety-Gymnasium convention; an env without it is
refused with a ``ValueError``). It is SB3's PPO, unchanged, trained on the shaped reward

    (r - lambda * c) / (1 + lambda)

(OmniSafe's PPOLag normalisation), with the Lagrange multiplier ``lambda >= 0`` updated by
dual ascent after every rollout as OmniSafe's ``Lagrange`` does: one step of a torch
optimizer (Adam) on the loss ``-lambda * (Jc - cost_limit)``, ``Jc`` the mean cost of the
episodes that ended in that rollout, then ``lambda`` clamped to ``[0, upper bound]``.
``lambda`` grows while the episodes overspend and shrinks, down to 0, while they keep
under the limit.

The pieces, in the order the run uses them:

1. :class:`Lagrange`: the multiplier and its update;
2. :class:`CostShapedVecEnv`: an SB3 ``VecEnvWrapper`` that reads ``info["cost"]``,
   hands PPO the shaped reward and sums each episode's cost;
3. :class:`LagrangeCallback`: at the end of each rollout, updates ``lambda`` on the
   rollout's episode costs and logs ``train/lagrange_multiplier`` and ``rollout/ep_cost_mean``;
4. :func:`lagrangian_extension`: builds the three for :func:`baselines.sb3_run.train_sb3`
   from the ``hyperparams/ppo-lag.yml`` entry, whose Lagrangian keys
   (:data:`LAGRANGE_DEFAULTS`: OmniSafe's PPOLag defaults) sit beside PPO's.

The rest is :mod:`baselines.sb3_run`'s run, as for ``baselines/ppo.py``: logs in
``<out>/tensorboard/PPO-LAG_<n>/`` (``rollout/ep_rew_mean`` is the env's own return, not
the shaped one), ``<out>/model.zip`` (a plain SB3 PPO model), the final evaluation on the
train and unseen suites.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from baselines.common import RunResult, parse_args
from baselines.sb3_run import Args, RunAdditions, run_script, train_sb3

__all__ = [
    "Args", "COST_KEY", "LAGRANGE_DEFAULTS", "Lagrange", "CostShapedVecEnv", "LagrangeCallback",
    "check_reports_cost", "lagrangian_extension", "train", "main",
]

#: The ``info`` key of the per-step cost (Safety-Gymnasium's ``SafetyGymnasium2Gymnasium`` convention).
COST_KEY = "cost"

#: The Lagrangian settings of a ``ppo-lag.yml`` entry and their defaults: OmniSafe's PPOLag
#: (``omnisafe/configs/on-policy/PPOLag.yaml``, ``lagrange_cfgs``); no upper bound there either.
LAGRANGE_DEFAULTS: dict[str, Any] = {
    "cost_limit": 25.0,
    "lagrangian_multiplier_init": 0.001,
    "lambda_lr": 0.035,
    "lambda_optimizer": "Adam",
    "lagrangian_upper_bound": None,
}


# --- 1. the multiplier ------------------------------------------------------------------------
class Lagrange:
    """The Lagrange multiplier ``lambda`` of one cost constraint, updated by dual ascent.

    :param cost_limit: the largest allowed mean episode cost (``>= 0``).
    :param lagrangian_multiplier_init: ``lambda`` at the start (``>= 0``).
    :param lambda_lr: the optimizer's learning rate (``> 0``).
    :param lambda_optimizer: a ``torch.optim`` class name (OmniSafe: ``"Adam"``).
    :param lagrangian_upper_bound: ``lambda``'s largest value; ``None``: unbounded.
    :raises ValueError: for a setting out of range or an unknown optimizer.
    """

    def __init__(
        self,
        cost_limit: float = LAGRANGE_DEFAULTS["cost_limit"],
        lagrangian_multiplier_init: float = LAGRANGE_DEFAULTS["lagrangian_multiplier_init"],
        lambda_lr: float = LAGRANGE_DEFAULTS["lambda_lr"],
        lambda_optimizer: str = LAGRANGE_DEFAULTS["lambda_optimizer"],
        lagrangian_upper_bound: float | None = LAGRANGE_DEFAULTS["lagrangian_upper_bound"],
    ) -> None:
        checks = {
            "cost_limit": (cost_limit, math.isfinite(cost_limit) and cost_limit >= 0, ">= 0"),
            "lagrangian_multiplier_init": (lagrangian_multiplier_init,
                                           math.isfinite(lagrangian_multiplier_init) and lagrangian_multiplier_init >= 0,
                                           ">= 0"),
            "lambda_lr": (lambda_lr, math.isfinite(lambda_lr) and lambda_lr > 0, "> 0"),
        }
        if lagrangian_upper_bound is not None:
            checks["lagrangian_upper_bound"] = (lagrangian_upper_bound, lagrangian_upper_bound >= lagrangian_multiplier_init,
                                                ">= lagrangian_multiplier_init")
        for name, (value, ok, rule) in checks.items():
            if not ok:
                raise ValueError(f"{name} must be {rule}, got {value!r}")
        optimizer_class = getattr(torch.optim, str(lambda_optimizer), None)
        if not (isinstance(optimizer_class, type) and issubclass(optimizer_class, torch.optim.Optimizer)):
            raise ValueError(f"lambda_optimizer must name a torch.optim optimizer (e.g. 'Adam'), got {lambda_optimizer!r}")
        self.cost_limit = float(cost_limit)
        self.upper_bound = None if lagrangian_upper_bound is None else float(lagrangian_upper_bound)
        self.parameter = torch.nn.Parameter(torch.tensor(float(lagrangian_multiplier_init)))
        self.optimizer = optimizer_class([self.parameter], lr=float(lambda_lr))

    @property
    def value(self) -> float:
        """The current ``lambda``."""
        return float(self.parameter.item())

    def update(self, mean_episode_cost: float) -> float:
        """One dual-ascent step on ``mean_episode_cost`` (``Jc``); returns the new ``lambda``.

        The loss ``-lambda * (Jc - cost_limit)`` has the gradient ``cost_limit - Jc``: the
        step raises ``lambda`` when ``Jc`` is over the limit and lowers it when under.
        """
        self.optimizer.zero_grad()
        loss = -self.parameter * (float(mean_episode_cost) - self.cost_limit)
        loss.backward()
        self.optimizer.step()
        with torch.no_grad():
            self.parameter.clamp_(min=0.0, max=self.upper_bound)
        return self.value


# --- 2. the shaped reward ---------------------------------------------------------------------
def _cost(info: dict[str, Any], env_id: str) -> float:
    if COST_KEY not in info:
        raise ValueError(
            f"{env_id}: PPO-Lag needs a per-step cost in info[{COST_KEY!r}] (the Safety-Gymnasium convention); "
            f"this env's step info has no {COST_KEY!r} key (its keys: {sorted(info)})"
        )
    return float(info[COST_KEY])


class CostShapedVecEnv(VecEnvWrapper):
    """Hands the agent ``(r - lambda * c) / (1 + lambda)``, ``c = info["cost"]`` and
    ``lambda`` the multiplier's value at that step, and sums each episode's cost.

    Wrap it around the monitored env (``make_vec_env`` / ``VecMonitor``), so that the
    episode returns SB3 logs stay the env's own. Every sub-env must report
    ``info["cost"]`` on every step. The observations, dones and infos pass unchanged.

    :param venv: the training env.
    :param lagrange: the multiplier whose value shapes the reward.
    :param env_id: the env's id, named in the error for a missing cost.
    :raises ValueError: on a step whose info lacks ``"cost"``.
    """

    def __init__(self, venv: VecEnv, lagrange: Lagrange, env_id: str) -> None:
        super().__init__(venv)
        self.lagrange = lagrange
        self.env_id = env_id
        self._running = np.zeros(self.num_envs)
        self._finished: list[float] = []

    def reset(self) -> Any:
        self._running[:] = 0.0
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        costs = np.array([_cost(info, self.env_id) for info in infos])
        self._running += costs
        for i in np.flatnonzero(dones):
            self._finished.append(float(self._running[i]))
            self._running[i] = 0.0
        penalty = self.lagrange.value
        shaped = (np.asarray(rewards, dtype=np.float64) - penalty * costs) / (1.0 + penalty)
        return obs, shaped.astype(np.float32), dones, infos

    def pop_episode_costs(self) -> list[float]:
        """The costs of the episodes that ended since the last call, in the order they ended."""
        finished, self._finished = self._finished, []
        return finished


# --- 3. the update ----------------------------------------------------------------------------
class LagrangeCallback(BaseCallback):
    """At the end of each rollout, one :meth:`Lagrange.update` on the mean cost of the
    episodes that ended in it; a rollout in which none ended leaves ``lambda`` as it is.

    The new ``lambda`` shapes the next rollout's rewards (OmniSafe applies it to the
    advantages of the rollout it was computed on: here it acts one rollout later). Logs
    ``train/lagrange_multiplier`` every rollout and ``rollout/ep_cost_mean`` (the ``Jc``
    of the update) for every rollout in which an episode ended; ``history`` keeps
    ``(env steps, Jc, lambda after the update)`` per update.

    :param lagrange: the multiplier.
    :param env: the wrapper that collects the episode costs.
    """

    def __init__(self, lagrange: Lagrange, env: CostShapedVecEnv, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.lagrange = lagrange
        self.env = env
        self.history: list[tuple[int, float, float]] = []

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        costs = self.env.pop_episode_costs()
        if costs:
            mean_cost = float(np.mean(costs))
            self.lagrange.update(mean_cost)
            self.history.append((int(self.num_timesteps), mean_cost, self.lagrange.value))
            self.logger.record("rollout/ep_cost_mean", mean_cost)
        self.logger.record("train/lagrange_multiplier", self.lagrange.value)


# --- 4. the run -------------------------------------------------------------------------------
def check_reports_cost(env_id: str, env_kwargs: dict[str, Any] | None = None, seed: int = 0) -> None:
    """One step of a fresh ``gymnasium.make(env_id, **env_kwargs)`` (reset and action drawn
    with ``seed``): a ``ValueError`` naming the env and the key unless its info has ``"cost"``.

    Asked before training, so that an env without costs fails before anything trains.
    """
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        env.reset(seed=seed)
        env.action_space.seed(seed)
        _, _, _, _, info = env.step(env.action_space.sample())
        _cost(info, env_id)
    finally:
        env.close()


def lagrangian_extension(args: Args, env_kwargs: dict[str, Any], env: VecEnv, hyperparameters: dict[str, Any]) -> RunAdditions:
    """PPO-Lag's part of :func:`baselines.sb3_run.train_sb3` (a
    :data:`~baselines.sb3_run.RunExtension`): pops the :data:`LAGRANGE_DEFAULTS` keys from the
    entry's ``hyperparameters`` (missing ones take the defaults), checks that the env
    reports a cost, and returns the cost-shaped env and the :class:`LagrangeCallback`;
    the run's notes give the cost limit and the final ``lambda``."""
    settings = {key: hyperparameters.pop(key, default) for key, default in LAGRANGE_DEFAULTS.items()}
    lagrange = Lagrange(**settings)
    check_reports_cost(args.env_id, env_kwargs, args.seed)
    shaped = CostShapedVecEnv(env, lagrange, args.env_id)
    callback = LagrangeCallback(lagrange, shaped)

    def notes() -> str:
        return f"PPO-Lag: cost limit {lagrange.cost_limit:g} per episode, final lambda {lagrange.value:.3g}"

    return RunAdditions(env=shaped, callbacks=[callback], notes=notes)


def train(args: Args) -> RunResult:
    """Train PPO-Lag on ``args.env_id``, save it and evaluate it (see :mod:`baselines.sb3_run`).

    :raises ValueError: if the env reports no ``info["cost"]``, or for a bad setting.
    """
    return train_sb3("ppo-lag", args, extension=lagrangian_extension)


def main(argv: list[str] | None = None) -> int:
    return run_script(train, parse_args(Args, argv, description=__doc__.splitlines()[0]))


if __name__ == "__main__":
    raise SystemExit(main())
