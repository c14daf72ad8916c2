"""What the baselines' tests share: the env, tiny hyperparameter entries, narrowed moves,
a CSV reader and a spy on every evaluation. The fixtures built on them (``tiny_hyperparams``,
``fake_clock``) are in ``tests/conftest.py``."""

import csv
from pathlib import Path

import baselines.callbacks as callbacks
import baselines.suites as suites

ROOT = Path(__file__).resolve().parents[1]
UGV = "mentor/UGVNavigation-v0"

TINY = {
    "ppo": {
        UGV: dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1),
        "Pendulum-v1": dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1),
    },
    "sac": {
        UGV: dict(n_timesteps=128, policy="MlpPolicy", learning_starts=32, batch_size=16, train_freq=8,
                  policy_kwargs={"net_arch": [8, 8]}),
        "Pendulum-v1": dict(n_timesteps=128, policy="MlpPolicy", learning_starts=32, batch_size=16, train_freq=8,
                            policy_kwargs={"net_arch": [8, 8]}),
    },
    "mentor": {
        # The real entries' preset (it implies env kwargs, see test_every_algorithm_sees_the_same_observation).
        UGV: dict(preset="thesis-ugv", population_size=6, episodes_per_genome=1, top_extra_episodes=1, n_workers=0),
        "Pendulum-v1": dict(population_size=4, episodes_per_genome=1, top_extra_episodes=0, n_workers=0),
    },
}

NARROW = {"rotate_range": [-1.5, 1.5], "translate_range": [0.1, 0.5]}


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def patch_evaluate_seeded(monkeypatch, spy):
    """Send every evaluation of the baselines through ``spy``: the final suites
    (:mod:`baselines.suites`) and the learning-curve points (:mod:`baselines.callbacks`)."""
    for module in (suites, callbacks):
        monkeypatch.setattr(module, "evaluate_seeded", spy)
