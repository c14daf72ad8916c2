"""How network inputs and outputs map to Gymnasium spaces.

* Observations: a ``Box`` is flattened to float32 (network inputs in order); a
  ``Discrete`` observation is one-hot encoded. With ``scaling="bounds"`` every Box
  entry with finite bounds is mapped linearly from ``[low, high]`` to ``[-1, 1]``
  (entries with an infinite or empty bound pass unchanged), so that inputs measured in
  different units (metres of sensor range, a signal up to 25) start on equal footing
  for the same weight mutation power.
* Actions: ``Discrete(n)``: n output neurons, the action is the argmax. ``Box``: one
  output per action dimension, squashed into the bounds by
  ``low + (tanh(y) + 1) / 2 * (high - low)`` (``squashing="tanh"``, the default),
  clipped to them (``squashing="clip"``: the raw output inside the bounds, as SB3 does
  for PPO's actions and EvoTorch for its linear policies) or mapped linearly onto them
  from ``[-1, 1]`` and clipped outside (``squashing="linear"``:
  ``low + (clip(y, -1, 1) + 1) / 2 * (high - low)``, the map SB3 uses to rescale SAC's
  actions; an output of 0 is the middle of the range, as with tanh, but the bounds are
  reached exactly); a dimension with an infinite bound gets the raw output in every case.
* Sensor readings: with ``sensor_encoding="proximity"`` the first ``n_sensors`` entries
  (a navigation robot's distance readings, ``0 .. range`` metres) become proximities
  ``2 exp(-d / c) - 1`` with ``c = range / 8`` (UGV 0.5 m, Swarm-robot 6.25 cm), in
  ``(-1, 1]``: 1 at contact, 0 at ``c ln 2``, -1 at the range. A linear map gives the
  near field, where a collision is decided, a small share of the input range (0.2 and
  0.4 m differ by 0.1 of 2 on the UGV's 4 m sensors, 0.44 under the proximity map); the
  other entries keep ``scaling``. Results on both robots: ``docs/results.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from gymnasium import spaces

#: Values of ``observation_scaling``.
OBSERVATION_SCALINGS = ("none", "bounds")
#: Values of ``action_squashing``.
ACTION_SQUASHINGS = ("tanh", "clip", "linear")
#: Values of ``sensor_encoding``.
SENSOR_ENCODINGS = ("distance", "proximity")
#: The proximity map's length ``c``, as a share of a sensor's range.
PROXIMITY_LENGTH = 1.0 / 8.0
#: Floating-point operations of the proximity map per sensor, for policy-size counts: an
#: exponential (counted as a sigmoid is, 12) and a multiply-add.
PROXIMITY_FLOPS = 14


def proximity(readings, lengths):
    """``2 exp(-d / c) - 1`` of distance readings ``d`` (negatives count as 0), numpy or torch."""
    if isinstance(readings, torch.Tensor):
        return 2.0 * torch.exp(-readings.clamp_min(0.0) / lengths) - 1.0
    return 2.0 * np.exp(-np.maximum(readings, 0.0) / lengths) - 1.0


def proximity_lengths(space: spaces.Space, n_sensors: int) -> np.ndarray:
    """The proximity map's length ``c`` of each of the first ``n_sensors`` entries of
    ``space`` (float32), or a ``ValueError`` naming ``sensor_encoding``."""
    if not isinstance(space, spaces.Box) or not isinstance(n_sensors, (int, np.integer)) or n_sensors < 1:
        raise ValueError(
            "sensor_encoding='proximity' needs an env whose robot has distance sensors (the navigation envs: "
            f"a Box observation starting with the readings), got observation space {space} and "
            f"{n_sensors!r} sensors; use sensor_encoding='distance'"
        )
    high = space.high.reshape(-1)[:n_sensors].astype(np.float64)
    if not np.all(np.isfinite(high) & (high > 0)):
        raise ValueError(f"sensor_encoding='proximity' needs finite positive sensor ranges, got upper bounds {high}")
    return (high * PROXIMITY_LENGTH).astype(np.float32)


class ObservationAdapter:
    """Batched env observations -> network inputs ``[B, n_inputs]`` (float32).

    :param scaling: ``"none"`` or ``"bounds"`` (see the module docstring).
    :param sensor_encoding: ``"distance"`` or ``"proximity"`` (see the module docstring).
    :param n_sensors: how many leading observation entries are sensor distances (used
        by ``"proximity"``, which needs at least one, each with a finite positive upper bound).
    """

    def __init__(self, space: spaces.Space, scaling: str = "none", sensor_encoding: str = "distance",
                 n_sensors: int = 0) -> None:
        if scaling not in OBSERVATION_SCALINGS:
            raise ValueError(f"observation_scaling must be one of {OBSERVATION_SCALINGS}, got {scaling!r}")
        if sensor_encoding not in SENSOR_ENCODINGS:
            raise ValueError(f"sensor_encoding must be one of {SENSOR_ENCODINGS}, got {sensor_encoding!r}")
        self.scaling = scaling
        self.sensor_encoding = sensor_encoding
        self._offset = self._scale = None
        self._proximity: tuple[int, np.ndarray] | None = None
        if isinstance(space, spaces.Box):
            self.n_inputs = int(np.prod(space.shape))
            self.raw_shape = tuple(space.shape)
            self._discrete = 0
            if scaling == "bounds":
                low = space.low.reshape(-1).astype(np.float64)
                high = space.high.reshape(-1).astype(np.float64)
                finite = np.isfinite(low) & np.isfinite(high) & (high > low)
                span = np.where(finite, high - low, 2.0)
                # x -> (x - low) / (high - low) * 2 - 1, as x * scale + offset.
                self._scale = np.where(finite, 2.0 / span, 1.0).astype(np.float32)
                self._offset = np.where(finite, -2.0 * low / span - 1.0, 0.0).astype(np.float32)
        elif isinstance(space, spaces.Discrete):
            self.n_inputs = int(space.n)
            self.raw_shape = ()
            self._discrete = int(space.n)
            self._start = int(space.start)
        else:
            raise ValueError(
                f"observation space {space} is not supported: MENTOR needs a Box or a Discrete observation space"
            )
        if sensor_encoding == "proximity":
            self._proximity = (int(n_sensors), proximity_lengths(space, n_sensors))
        self.space = space

    @property
    def proximity_sensors(self) -> int:
        """How many leading entries the proximity map encodes (0 without it)."""
        return 0 if self._proximity is None else self._proximity[0]

    def encode_proximity(self, readings: np.ndarray) -> np.ndarray:
        """The proximity map of ``readings`` ``[n, k]`` (distances, m): the first ``k <=
        proximity_sensors`` sensor entries."""
        if self._proximity is None:
            raise ValueError("this adapter has no proximity encoding (sensor_encoding='distance')")
        return proximity(readings, self._proximity[1][: readings.shape[-1]])

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        obs = np.asarray(observations)
        if self._discrete:
            one_hot = np.zeros((obs.shape[0], self._discrete), dtype=np.float32)
            one_hot[np.arange(obs.shape[0]), obs.astype(np.int64).reshape(-1) - self._start] = 1.0
            return one_hot
        flat = obs.reshape(obs.shape[0], self.n_inputs).astype(np.float32, copy=False)
        inputs = flat * self._scale + self._offset if self._scale is not None else flat
        if self._proximity is not None:
            n = self._proximity[0]
            if inputs is flat:
                inputs = flat.copy()  # never write into the caller's observations
            inputs[:, :n] = self.encode_proximity(flat[:, :n])
        return inputs


class ActionAdapter:
    """Network outputs ``[B, n_outputs]`` -> a batch of env actions.

    :param squashing: ``"tanh"``, ``"clip"`` or ``"linear"`` (see the module docstring; Box only).
    """

    def __init__(self, space: spaces.Space, squashing: str = "tanh") -> None:
        if squashing not in ACTION_SQUASHINGS:
            raise ValueError(f"action_squashing must be one of {ACTION_SQUASHINGS}, got {squashing!r}")
        self.squashing = squashing
        self.space = space
        if isinstance(space, spaces.Discrete):
            self.n_outputs = int(space.n)
            self._start = int(space.start)
            self.discrete = True
        elif isinstance(space, spaces.Box):
            self.n_outputs = int(np.prod(space.shape))
            self.discrete = False
            low = space.low.reshape(-1).astype(np.float64)
            high = space.high.reshape(-1).astype(np.float64)
            self._bounded = np.isfinite(low) & np.isfinite(high)
            self._low = torch.as_tensor(np.where(self._bounded, low, 0.0), dtype=torch.float32)
            self._span = torch.as_tensor(np.where(self._bounded, high - low, 0.0), dtype=torch.float32)
            # The bound itself, not low + span: float32 rounding could put that one ulp outside.
            self._high = torch.as_tensor(np.where(self._bounded, high, 0.0), dtype=torch.float32)
            self._bounded_t = torch.as_tensor(self._bounded)
            self._shape = tuple(space.shape)
            self._dtype = space.dtype
        else:
            raise ValueError(f"action space {space} is not supported: MENTOR needs a Box or a Discrete action space")

    def __call__(self, outputs: torch.Tensor) -> np.ndarray:
        if self.discrete:
            # torch.argmax picks the first maximum, so ties are deterministic.
            return (torch.argmax(outputs, dim=1) + self._start).numpy()
        if self.squashing == "clip":
            squashed = torch.clamp(outputs, self._low, self._high)
        else:
            unit = torch.clamp(outputs, -1.0, 1.0) if self.squashing == "linear" else torch.tanh(outputs)
            # low + span can round one float32 ulp past high: clamp to the bounds themselves.
            squashed = torch.clamp(self._low + (unit + 1.0) * 0.5 * self._span, self._low, self._high)
        actions = torch.where(self._bounded_t, squashed, outputs)
        return actions.numpy().astype(self._dtype, copy=False).reshape(-1, *self._shape)


@dataclass(frozen=True)
class IOSettings:
    """How an env's observations become network inputs and outputs become actions: the
    two adapter settings every evaluation backend (and its workers) builds adapters from."""

    observation_scaling: str = "none"
    action_squashing: str = "tanh"
    sensor_encoding: str = "distance"
    n_sensors: int = 0

    def adapters(
        self, observation_space: spaces.Space, action_space: spaces.Space
    ) -> tuple[ObservationAdapter, ActionAdapter]:
        return (ObservationAdapter(observation_space, self.observation_scaling, self.sensor_encoding, self.n_sensors),
                ActionAdapter(action_space, self.action_squashing))
