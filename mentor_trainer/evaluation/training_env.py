"""The env a model trains on, opened once at construction (:func:`open_training_env`):
what the trainer learns about it (the size of its scenario suite, its robot's sensors),
how observations and actions are mapped for the networks, the runner that plays its
episodes, and the held-out suites the validation pick and the weight refinement may run
on (docs/architecture.md).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from mentor_trainer.config import MENTORConfig
from mentor_trainer.evaluation.ray_backend import require_ray
from mentor_trainer.evaluation.runners import AnyRunner, open_runner, ray_settings
from mentor_trainer.evaluation.scoring import Evaluator, Suite
from mentor_trainer.evaluation.spaces import IOSettings
from mentor_trainer.evaluation.workers import resolve_spec
from mentor_trainer.method.genome import GenomeLayout
from mentor_trainer.presets import Preset


@dataclass(frozen=True)
class EnvFacts:
    """:param scenario_count: the number of scenarios of the env's suite (0: none).
    :param n_sensors: its robot's distance-sensor count (``None``: no robot).
    :param sensor_entries: how many leading observation entries are sensor readings
        (the current ones and any the env remembers, ``sensor_memory``)."""

    scenario_count: int
    n_sensors: int | None
    sensor_entries: int


def probe_env(env: str | gym.Env, env_kwargs: dict[str, Any]) -> EnvFacts:
    """The :class:`EnvFacts` of an env id (made once with ``env_kwargs``) or instance.

    :raises ValueError: for an env id Gymnasium does not know.
    """
    # Imported here: a model of a Gymnasium task never imports the project's envs.
    from mentor_envs.catalog import env_suite_size

    if isinstance(env, str):
        spec, kwargs = resolve_spec(env, env_kwargs)
        probe = gym.make(spec, disable_env_checker=True, **kwargs)
        unwrapped = probe.unwrapped
        probe.close()
    else:
        unwrapped = env.unwrapped
    n_sensors = getattr(getattr(unwrapped, "robot", None), "n_sensors", None)
    return EnvFacts(env_suite_size(unwrapped), n_sensors,
                    int(getattr(unwrapped, "sensor_entries", None) or n_sensors or 0))


def io_settings(config: MENTORConfig, facts: EnvFacts, env: Any) -> IOSettings:
    """How every runner of a model maps observations and actions.

    :raises ValueError: ``sensor_encoding="proximity"`` on an env without distance sensors.
    """
    if config.sensor_encoding == "proximity" and not facts.n_sensors:
        raise ValueError(
            "sensor_encoding='proximity' needs an env whose robot has distance sensors (the navigation envs), "
            f"got env={env!r}; use sensor_encoding='distance'"
        )
    return IOSettings(config.observation_scaling, config.action_squashing, config.sensor_encoding,
                      facts.sensor_entries)


def held_out_suite(
    option: str,
    name: str | None,
    env: Any,
    env_id: str | None,
    env_kwargs: dict[str, Any],
    training: Suite,
    restoring: bool,
) -> Suite:
    """The suite that ``option`` (``validation_scenarios`` or ``refinement_scenarios``,
    set to ``name``) names, with its env kwargs and size; ``training`` when ``name`` is
    ``None``. Checked at construction, before training starts.

    :param env: the env given to the model (an id or an instance).
    :param restoring: a model being loaded: an env that cannot make the suite (given
        only to ``predict``, say) gets a warning instead of the error, and a later pick
        or refinement runs on the training suite.
    :raises ValueError: the env cannot make the suite.
    """
    if name is None:
        return training
    from mentor_envs.catalog import suite_size

    spec = getattr(env, "spec", None)
    try:
        if env_id is None or not training.scenario_count or not (isinstance(env, str) or spec):
            raise ValueError(
                f"{option} needs an env given by id (or made by gymnasium.make) whose envs take a "
                f"scenario suite (the navigation envs), got env={env!r}"
            )
        # An instance is made again from its spec's id and kwargs, on the other suite.
        base = {} if isinstance(env, str) else dict(spec.kwargs)
        kwargs = {**base, **env_kwargs, "scenarios": name}
        try:
            count = suite_size(env_id, **kwargs)
        except (ValueError, gym.error.Error) as error:
            raise ValueError(f"{option}: {error}") from error
    except ValueError as error:
        if not restoring:
            raise
        use = "a validation pick" if option == "validation_scenarios" else "a refinement"
        warnings.warn(f"{error}; {use} of this model runs on the training suite", UserWarning, stacklevel=3)
        return training
    return Suite(kwargs, count, name)


def preset_env_kwargs(preset: Preset, env: str | gym.Env, env_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """``env_kwargs`` over those the preset implies (an env id only: an instance is used
    as it is, with a warning when the preset implies kwargs)."""
    env_kwargs = dict(env_kwargs or {})
    if preset.env_kwargs is None:
        return env_kwargs
    if isinstance(env, str):
        return {**preset.env_kwargs, **env_kwargs}
    warnings.warn(
        f"preset {preset.name!r} implies the env kwargs {preset.env_kwargs}, which apply only when env "
        "is an id: the env instance given is used as it is",
        UserWarning,
        stacklevel=3,
    )
    return env_kwargs


@dataclass(frozen=True)
class TrainingEnv:
    """A model's env, opened: what it is, its runner (workers already started), the
    :class:`~mentor_trainer.evaluation.scoring.Evaluator` on it and the suites episodes run on."""

    facts: EnvFacts
    runner: AnyRunner
    layout: GenomeLayout
    evaluator: Evaluator
    training_suite: Suite
    validation_suite: Suite
    refinement_suite: Suite


def open_training_env(env: str | gym.Env, env_id: str | None, env_kwargs: dict[str, Any], config: MENTORConfig,
                      restoring: bool) -> TrainingEnv:
    """Probe ``env``, start its runner and check the suites the config names (see
    :func:`held_out_suite` for ``restoring``).

    :raises ValueError: an unknown env, a setting the env cannot take, or a suite it
        cannot make; no worker process is left running then.
    """
    facts = probe_env(env, env_kwargs)
    io = io_settings(config, facts, env)
    # Off the CPU the forward pass runs in this process (MENTORConfig.device).
    workers = 0 if config.n_workers is None and config.device != "cpu" else config.n_workers
    ray = ray_settings(config)
    if ray is not None and not restoring:
        require_ray()  # a new model says at once that Ray is missing; a loaded one when it runs episodes
    runner = open_runner(env, env_kwargs, workers, io, ray)
    layout = GenomeLayout(runner.observation_adapter.n_inputs, runner.action_adapter.n_outputs)
    training = Suite(None, facts.scenario_count)
    try:
        validation, refinement = (
            held_out_suite(option, getattr(config, option), env, env_id, env_kwargs, training, restoring)
            for option in ("validation_scenarios", "refinement_scenarios"))
    except ValueError:
        runner.close()  # its worker processes may already run
        raise
    evaluator = Evaluator(layout, config.max_nodes, runner, env_id, workers, io, config.device, ray)
    return TrainingEnv(facts, runner, layout, evaluator, training, validation, refinement)
