"""PPO, SAC and PPO-Lagrangian baselines on MENTOR's tasks, and the comparison harness.

* ``python -m baselines.ppo`` / ``python -m baselines.sac``: one run, CleanRL style.
* ``python -m baselines.ppo_lag``: PPO under an episode-cost limit (envs with ``info["cost"]``).
* ``python -m baselines.compare``: MENTOR vs PPO vs SAC at the same env-step budget,
  one table, one plot, one TensorBoard (see ``docs/baselines.md``).

Hyperparameters live in ``baselines/hyperparams/*.yml`` (RL-Zoo layout).
"""
