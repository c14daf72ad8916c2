"""Observation encodings for the SB3 baselines that MENTOR's trainer also offers.

:class:`ProximityExtractor` is SB3's ``FlattenExtractor`` with a navigation robot's
sensor readings (the first ``n_sensors`` observation entries) mapped as MENTOR's
``sensor_encoding="proximity"`` maps them (:mod:`mentor_trainer.evaluation.spaces`), so that a
comparison can give every algorithm the same network inputs. It lives inside the policy:
training, ``predict`` and the saved model all apply it. A hyperparameter entry selects it
with ``sensor_encoding: proximity`` (``baselines/sb3_run.py``).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from mentor_trainer.evaluation.spaces import SENSOR_ENCODINGS, proximity, proximity_lengths


class ProximityExtractor(BaseFeaturesExtractor):
    """Flattened observations, the first ``n_sensors`` entries as proximities.

    :param observation_space: a Box whose first ``n_sensors`` entries are distances with
        finite positive upper bounds (the sensor ranges).
    :param n_sensors: how many leading entries are sensor readings.
    """

    def __init__(self, observation_space: gym.spaces.Box, n_sensors: int) -> None:
        super().__init__(observation_space, features_dim=int(np.prod(observation_space.shape)))
        self.n_sensors = int(n_sensors)
        self.register_buffer("lengths", torch.as_tensor(proximity_lengths(observation_space, n_sensors)))

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        flat = observations.flatten(1)
        n = self.n_sensors
        return torch.cat([proximity(flat[:, :n], self.lengths), flat[:, n:]], dim=1)


def sensor_count(env_id: str, env_kwargs: dict) -> int:
    """How many leading observation entries are sensor readings (0 for an env without
    sensors): the robot's sensors, times ``1 + sensor_memory`` with remembered readings."""
    env = gym.make(env_id, disable_env_checker=True, **env_kwargs)
    try:
        unwrapped = env.unwrapped
        robot = getattr(unwrapped, "robot", None)
        return int(getattr(unwrapped, "sensor_entries", None) or getattr(robot, "n_sensors", 0) or 0)
    finally:
        env.close()


def apply_sensor_encoding(encoding: str, env_id: str, env_kwargs: dict, hyperparameters: dict) -> None:
    """Put the extractor for ``encoding`` into ``hyperparameters["policy_kwargs"]``.

    :raises ValueError: for an unknown encoding, or ``"proximity"`` on an env without sensors.
    """
    if encoding not in SENSOR_ENCODINGS:
        raise ValueError(f"sensor_encoding must be one of {SENSOR_ENCODINGS}, got {encoding!r}")
    if encoding == "distance":
        return
    n_sensors = sensor_count(env_id, env_kwargs)
    if n_sensors < 1:
        raise ValueError(f"sensor_encoding='proximity' needs an env whose robot has sensors, got {env_id!r}")
    policy_kwargs = dict(hyperparameters.get("policy_kwargs") or {})
    policy_kwargs["features_extractor_class"] = ProximityExtractor
    policy_kwargs["features_extractor_kwargs"] = {"n_sensors": n_sensors}
    hyperparameters["policy_kwargs"] = policy_kwargs
