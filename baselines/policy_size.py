"""The policy-size rule: parameters and FLOPs of one forward pass, one rule for every algorithm."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch

from baselines.features import ProximityExtractor
from mentor_trainer.evaluation.spaces import PROXIMITY_FLOPS
from mentor_trainer.method.genome import ACTIVATION_FLOPS

_TORCH_ACTIVATION_NAMES = {torch.nn.Tanh: "tanh", torch.nn.ReLU: "relu", torch.nn.Sigmoid: "sigmoid"}


def policy_size(model: Any) -> tuple[int, int]:
    """``(parameters, FLOPs)`` of the network that turns one observation into an action.

    One rule for every algorithm (the thesis's cost counts, ``docs/method.md``):

    * a weight (bias included) costs 2 FLOPs (multiply and add) and counts as 1 parameter;
    * an activation costs :data:`mentor_trainer.method.genome.ACTIVATION_FLOPS` per unit
      (tanh and sigmoid 12, ReLU 1, linear 0);
    * an output squashing by tanh into the action bounds (MENTOR on ``Box`` actions
      with ``action_squashing="tanh"``, SAC) costs 12 per action dimension; clipping
      and argmax cost nothing.

    A hand-written controller without a network (it defines ``policy_size()``, as
    :class:`baselines.solar_reference.SolarReferenceController` does) reports its own
    figures: no parameters and no FLOPs, since the rule counts networks' FLOPs only.

    MENTOR: the best genome (parameters = enabled connections, FLOPs =
    :func:`mentor_trainer.evaluation.network.forward_flops` + the squashing). SB3: only the modules
    that ``policy.predict(obs, deterministic=True)`` runs (PPO: feature extractor, policy
    MLP, action head, not the value network; SAC: the actor, not the critics).
    """
    if callable(getattr(model, "policy_size", None)):
        parameters, flops = model.policy_size()
        return int(parameters), int(flops)
    if hasattr(model, "best_genome"):
        return _mentor_size(model)
    return _sb3_size(model.policy)


def _mentor_size(model: Any) -> tuple[int, int]:
    from mentor_trainer.evaluation.network import forward_flops

    genome = model.best_genome if model.best_genome is not None else model.population[0]
    squash = 0
    if isinstance(model.action_space, gym.spaces.Box):
        # Comparisons (the clip) are not counted; tanh costs its activation cost, the
        # linear map a multiply and an add per action dimension.
        per_dimension = {"tanh": ACTIVATION_FLOPS["tanh"], "clip": 0, "linear": 2}[model.config.action_squashing]
        squash = per_dimension * int(np.prod(model.action_space.shape))
    # The proximity map of the sensor readings cannot be folded into the weights: counted.
    encode = PROXIMITY_FLOPS * model.observation_adapter.proximity_sensors
    return int(genome.num_enabled_connections), int(forward_flops(genome)) + squash + encode


def _sb3_size(policy: torch.nn.Module) -> tuple[int, int]:
    used: list[tuple[torch.nn.Module, torch.Tensor]] = []
    leaves = [m for m in policy.modules() if not list(m.children())]
    hooks = [m.register_forward_hook(lambda mod, _inp, out: used.append((mod, out))) for m in leaves]
    try:
        obs = policy.observation_space.sample()
        obs_tensor, _ = policy.obs_to_tensor(obs)
        with torch.no_grad():
            actions = policy._predict(obs_tensor, deterministic=True)
    finally:
        for hook in hooks:
            hook.remove()
    params: dict[int, torch.nn.Parameter] = {}
    flops = 0
    for module, out in used:
        for p in module.parameters(recurse=False):
            params[id(p)] = p
        if isinstance(module, torch.nn.Linear):
            flops += 2 * sum(p.numel() for p in module.parameters(recurse=False))
        elif isinstance(module, ProximityExtractor):
            flops += PROXIMITY_FLOPS * module.n_sensors
        else:
            name = _TORCH_ACTIVATION_NAMES.get(type(module))
            if name is not None:
                flops += ACTIVATION_FLOPS[name] * out.numel()
    if getattr(policy, "squash_output", False):  # SAC's tanh is a function, not a module
        flops += ACTIVATION_FLOPS["tanh"] * actions.numel()
    return int(sum(p.numel() for p in params.values())), int(flops)
