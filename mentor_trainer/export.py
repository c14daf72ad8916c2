"""A model's policy as a plain ``torch.nn.Module`` and as an ONNX or ``.pt2`` file (docs/export.md).

:func:`policy_module` turns the best genome into a :class:`PolicyModule`: the network of
:func:`mentor_trainer.evaluation.network.compile_population` for that one genome, held as buffers
(the weights ``[M, M]``, a boolean mask per activation), statically unrolled to its
depth, together with the model's observation encoding and action post-processing
(:mod:`mentor_trainer.evaluation.spaces`). Its output is the action ``model.predict(obs)`` returns,
to float32 precision; there is no Python control flow that depends on the data, so
``torch.export`` and ONNX capture it whole.

* Input ``observation``: float32 ``[B, obs_dim]``, the env's observation flattened (a
  ``Discrete`` observation: ``[B, 1]``, its integer value).
* Output ``action``: a ``Box`` action space gives float32 ``[B, act_dim]`` (flattened,
  inside the bounds); a ``Discrete`` one gives the int64 action ``[B]``, the argmax of the
  outputs (the first of equal maxima, as ``predict``) plus the space's ``start``.

:func:`export_policy` writes that module as ONNX (``torch.onnx.export``'s dynamo exporter)
or as a ``torch.export`` program (``.pt2``), both with a dynamic batch dimension.
"""

from __future__ import annotations

import json
import logging
import os
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from gymnasium import spaces

from mentor_trainer.evaluation.network import compile_population
from mentor_trainer.evaluation.spaces import ActionAdapter, ObservationAdapter, proximity_lengths
from mentor_trainer.method.genome import ACTIVATION_IDS

#: Values of ``format`` of :func:`export_policy`.
EXPORT_FORMATS = ("onnx", "pt2")
#: The file suffix of each format.
FORMAT_SUFFIXES = {"onnx": ".onnx", "pt2": ".pt2"}
#: The exported graph's input and output names.
INPUT_NAME, OUTPUT_NAME = "observation", "action"
#: The ``.pt2`` extra file that holds :func:`policy_metadata` (JSON).
METADATA_FILE = "mentor.json"
#: The ONNX opset the files are written with.
ONNX_OPSET = 18

_INSTALL_HINT = 'exporting to ONNX needs the packages onnx and onnxscript: pip install -e ".[export]"'


def _activation(activation: int, z: torch.Tensor) -> torch.Tensor:
    """The activation ``activation`` (an id of :data:`mentor_trainer.method.genome.ACTIVATIONS`)
    of ``z``, written as :mod:`mentor_trainer.evaluation.network` evaluates it (sigmoid through tanh)."""
    if activation == ACTIVATION_IDS["sigmoid"]:
        return 0.5 * torch.tanh(0.5 * z) + 0.5
    if activation == ACTIVATION_IDS["tanh"]:
        return torch.tanh(z)
    if activation == ACTIVATION_IDS["relu"]:
        return torch.relu(z)
    if activation == ACTIVATION_IDS["sin"]:
        return torch.sin(z)
    if activation == ACTIVATION_IDS["gauss"]:
        return torch.exp(-z * z)
    if activation == ACTIVATION_IDS["abs"]:
        return torch.abs(z)
    if activation == ACTIVATION_IDS["step"]:
        return (z > 0).to(z.dtype)
    raise ValueError(f"activation id {activation} has no exported form")


class PolicyModule(torch.nn.Module):
    """One genome's policy: observation encoding, network and action post-processing.

    Built by :func:`policy_module`; everything it needs is a buffer, so it moves,
    saves and exports as any module. ``forward(observation)`` takes float32 ``[B,
    obs_dim]`` and returns the actions (see the module docstring).

    :ivar observation_dim: ``obs_dim``, the input's second dimension.
    :ivar discrete_action: whether the output is the int64 action of a ``Discrete`` space.
    :ivar depth: how many synchronous updates the network runs.
    """

    def __init__(self, weights: torch.Tensor, activation_masks: list[tuple[int, torch.Tensor]], depth: int,
                 n_inputs: int, outputs: range, observations: ObservationAdapter, actions: ActionAdapter) -> None:
        super().__init__()
        m = int(weights.shape[0])
        self.depth = int(depth)
        self.n_inputs = int(n_inputs)
        self.n_slots = m
        self.outputs = (int(outputs.start), int(outputs.stop))
        # h @ W^T: row-vector products, as BatchedNetwork.forward computes them.
        self.register_buffer("weights_t", weights.to(torch.float32).t().contiguous())
        bias = torch.zeros(m, dtype=torch.float32)
        bias[n_inputs] = 1.0
        self.register_buffer("bias_slot", bias)
        self.activations: list[int] = []
        for activation, mask in activation_masks:
            self.register_buffer(f"mask_{len(self.activations)}", mask.to(torch.bool).reshape(m))
            self.activations.append(int(activation))
        self._set_observation_encoding(observations)
        self._set_action_decoding(actions)

    # --- set-up from the model's adapters (mentor_trainer.evaluation.spaces) --------------------
    def _set_observation_encoding(self, adapter: ObservationAdapter) -> None:
        space = adapter.space
        self.discrete_observation = isinstance(space, spaces.Discrete)
        self.scaled = False
        self.proximity_sensors = adapter.proximity_sensors
        if self.discrete_observation:
            self.observation_dim = 1
            values = np.arange(int(space.n), dtype=np.float32) + np.float32(int(space.start))
            self.register_buffer("observation_values", torch.as_tensor(values))
            return
        self.observation_dim = adapter.n_inputs
        if adapter.scaling == "bounds":
            # The map of ObservationAdapter, computed alike: (x - low) / (high - low) * 2 - 1
            # as x * scale + offset, entries without finite bounds unchanged.
            low = space.low.reshape(-1).astype(np.float64)
            high = space.high.reshape(-1).astype(np.float64)
            finite = np.isfinite(low) & np.isfinite(high) & (high > low)
            span = np.where(finite, high - low, 2.0)
            self.scaled = True
            self.register_buffer("observation_scale", torch.as_tensor(np.where(finite, 2.0 / span, 1.0).astype(np.float32)))
            self.register_buffer("observation_offset",
                                 torch.as_tensor(np.where(finite, -2.0 * low / span - 1.0, 0.0).astype(np.float32)))
        if self.proximity_sensors:
            self.register_buffer("proximity_lengths", torch.as_tensor(proximity_lengths(space, self.proximity_sensors)))

    def _set_action_decoding(self, adapter: ActionAdapter) -> None:
        space = adapter.space
        self.discrete_action = bool(adapter.discrete)
        self.squashing = adapter.squashing
        if self.discrete_action:
            self.action_start = int(space.start)
            return
        low = space.low.reshape(-1).astype(np.float64)
        high = space.high.reshape(-1).astype(np.float64)
        bounded = np.isfinite(low) & np.isfinite(high)
        self.register_buffer("action_low", torch.as_tensor(np.where(bounded, low, 0.0), dtype=torch.float32))
        self.register_buffer("action_span", torch.as_tensor(np.where(bounded, high - low, 0.0), dtype=torch.float32))
        self.register_buffer("action_high", torch.as_tensor(np.where(bounded, high, 0.0), dtype=torch.float32))
        self.register_buffer("action_bounded", torch.as_tensor(bounded))

    # --- the computation ---------------------------------------------------------------
    def encode(self, observation: torch.Tensor) -> torch.Tensor:
        """Network inputs ``[B, n_inputs]`` of observations ``[B, obs_dim]`` (``ObservationAdapter``)."""
        if self.discrete_observation:
            return (observation.reshape(-1, 1) == self.observation_values).to(torch.float32)
        inputs = observation * self.observation_scale + self.observation_offset if self.scaled else observation
        if self.proximity_sensors:
            n = self.proximity_sensors
            readings = observation[:, :n]
            near = 2.0 * torch.exp(-readings.clamp_min(0.0) / self.proximity_lengths) - 1.0
            inputs = torch.cat([near, inputs[:, n:]], dim=1)
        return inputs

    def network(self, inputs: torch.Tensor) -> torch.Tensor:
        """Network outputs ``[B, n_outputs]`` (``BatchedNetwork.forward``, one genome)."""
        clamp = F.pad(inputs, (0, self.n_slots - self.n_inputs)) + self.bias_slot
        h = clamp
        for _ in range(self.depth):
            z = h @ self.weights_t
            activated = z
            for index, activation in enumerate(self.activations):
                activated = torch.where(getattr(self, f"mask_{index}"), _activation(activation, z), activated)
            h = activated + clamp
        return h[:, self.outputs[0]:self.outputs[1]]

    def decode(self, outputs: torch.Tensor) -> torch.Tensor:
        """Actions of network outputs (``ActionAdapter``): int64 ``[B]`` or float32 ``[B, act_dim]``."""
        if self.discrete_action:
            return torch.argmax(outputs, dim=1) + self.action_start
        low, high = self.action_low, self.action_high
        if self.squashing == "clip":
            squashed = torch.minimum(torch.maximum(outputs, low), high)
        else:
            unit = torch.clamp(outputs, -1.0, 1.0) if self.squashing == "linear" else torch.tanh(outputs)
            squashed = torch.minimum(torch.maximum(low + (unit + 1.0) * 0.5 * self.action_span, low), high)
        return torch.where(self.action_bounded, squashed, outputs)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.decode(self.network(self.encode(observation)))


def policy_module(model: Any) -> PolicyModule:
    """The model's best genome as a :class:`PolicyModule` (in eval mode, on the CPU).

    :raises ValueError: the model has no best genome yet (train it or load a trained one).
    """
    genome = getattr(model, "best_genome", None)
    if genome is None:
        raise ValueError("model has no best genome yet: train it (learn) or load a trained model before exporting")
    network = compile_population([genome], model.layout, max_nodes=model.config.max_nodes)
    module = PolicyModule(network.weights[0], [(a, mask[0]) for a, mask in network.activation_masks], network.depth,
                          model.layout.n_inputs, model.layout.output_ids, model.observation_adapter, model.action_adapter)
    return module.eval()


def _check_arguments(path: str | Path, format: str) -> Path:
    if format not in EXPORT_FORMATS:
        raise ValueError(f"format must be one of {EXPORT_FORMATS}, got {format!r}")
    path = Path(path)
    if path.name in ("", ".", "..") or path.is_dir():
        raise ValueError(f"path must name a file (e.g. policy{FORMAT_SUFFIXES[format]}), got the folder {str(path)!r}")
    if not path.parent.is_dir():
        raise ValueError(f"path must be in an existing folder, got {str(path)!r} (folder {str(path.parent)!r} does not exist)")
    return path


def _batch_dimension() -> dict[str, dict[int, Any]]:
    return {INPUT_NAME: {0: torch.export.Dim.DYNAMIC}}


def policy_metadata(model: Any, module: PolicyModule) -> dict[str, str]:
    """What the written file says about its policy (ONNX ``metadata_props``; ``.pt2``:
    the extra file ``mentor.json``): the env, its spaces and the IO settings."""
    observations, actions = model.observation_adapter, model.action_adapter
    return {
        "mentor.env_id": str(model.env_id),
        "mentor.observation_space": str(observations.space),
        "mentor.action_space": str(actions.space),
        "mentor.observation_scaling": observations.scaling,
        "mentor.sensor_encoding": observations.sensor_encoding,
        "mentor.proximity_sensors": str(observations.proximity_sensors),
        "mentor.action_squashing": actions.squashing,
        "mentor.depth": str(module.depth),
    }


def _write_onnx(module: PolicyModule, example: torch.Tensor, destination: str, metadata: dict[str, str]) -> None:
    try:
        import onnx  # noqa: F401
        import onnxscript  # noqa: F401
    except ImportError as error:
        raise ImportError(_INSTALL_HINT) from error
    # The exporter logs the optional operator sets it skips (torchvision's) and torch's own
    # deprecation notices: nothing a user of the exported file can act on.
    registration = logging.getLogger("torch.onnx._internal.exporter._registration")
    level = registration.level
    registration.setLevel(logging.ERROR)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=FutureWarning, module=r"(torch|copyreg)")
            program = torch.onnx.export(module, (example,), dynamo=True, input_names=[INPUT_NAME],
                                        output_names=[OUTPUT_NAME], dynamic_shapes=_batch_dimension(),
                                        opset_version=ONNX_OPSET, verbose=False)
    finally:
        registration.setLevel(level)
    program.model.metadata_props.update(metadata)
    program.save(destination, external_data=False)


def _write_pt2(module: PolicyModule, example: torch.Tensor, destination: str, metadata: dict[str, str]) -> None:
    program = torch.export.export(module, (example,), dynamic_shapes=_batch_dimension())
    torch.export.save(program, destination, extra_files={METADATA_FILE: json.dumps(metadata)})


def export_policy(model: Any, path: str | Path, format: str = "onnx") -> Path:
    """Write the model's policy (:func:`policy_module`) to ``path``, atomically (a temporary
    file in the same folder, then renamed), and return the path.

    :param format: ``"onnx"`` (load with onnxruntime) or ``"pt2"`` (load with
        ``torch.export.load``); input ``"observation"`` float32 ``[B, obs_dim]`` with a
        dynamic batch size, output ``"action"`` (see the module docstring).
    :raises ValueError: an unknown ``format``, a ``path`` whose folder does not exist, or
        a model without a best genome.
    :raises ImportError: ONNX without the ``export`` extra installed.
    """
    path = _check_arguments(path, format)
    module = policy_module(model)
    # Two rows: a batch of one would be specialised into the graph.
    example = torch.zeros(2, module.observation_dim, dtype=torch.float32)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{FORMAT_SUFFIXES[format]}")
    os.close(handle)
    try:
        (_write_onnx if format == "onnx" else _write_pt2)(module, example, temporary, policy_metadata(model, module))
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    return path
