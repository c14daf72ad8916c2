"""What kind of env an id names, asked once for the whole project.

The trainer, the baselines, the command line and the benchmarks all need to know whether
an env id is one of the navigation envs (or the energy-autonomy task, whose runs are
plotted their own way), how many scenarios a suite holds, and on which
suites and final-info values a trained policy is reported; they ask here rather than each
probing the env their own way. An env class states the last two as the class attributes
``report_suites`` (the training suite first, then the held-out ones) and
``report_info_keys``; an env without them has no suites to report. It may also name the
module that draws a policy trained on it (``policy_figures``, :func:`policy_figures`) and
what ``mentor train`` optimises on it by default (``training_objectives``,
:func:`training_objectives`), so that a new env brings its figures and defaults without
any change to the trainer.

A vector env class (a ``vector_entry_point``) states which autoreset modes it runs in as
``metadata["autoreset_modes"]``; listing ``AutoresetMode.DISABLED`` there is this
project's promise that (:func:`has_native_vector_env`):

* ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point",
  autoreset_mode=AutoresetMode.DISABLED, **env_kwargs)`` builds it with the single env's
  keyword arguments;
* a sub-env whose episode ended is frozen (never stepped, its reward 0 and its flags as
  they ended) until reset through ``options={"reset_mask": mask}``;
* ``reset(seed=[s_0, ..., s_N-1], options={"scenario": scenarios})`` (the options when the
  env has suites) gives sub-env ``i`` the episode a single env gives from
  ``reset(seed=s_i, options={"scenario": scenarios[i]})``, step for step, with the same
  values in ``info`` (Gymnasium's dict of arrays with ``"_"`` masks).
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import gymnasium as gym
from gymnasium.vector import AutoresetMode


def _entry_class(env_id: str | None) -> type | None:
    """The class this project registered ``env_id`` with, or ``None`` (not registered, not ours)."""
    if env_id is None:
        return None
    if env_id.startswith("mentor/"):
        import mentor_envs  # noqa: F401  (registers the project's envs)
    spec = gym.envs.registration.registry.get(env_id)
    if spec is None:
        return None
    entry = spec.entry_point
    if isinstance(entry, str):
        module, _, name = entry.partition(":")
        if not module.startswith("mentor_envs"):
            return None
        entry = getattr(importlib.import_module(module), name, None)
    return entry if isinstance(entry, type) else None


def has_native_vector_env(env: str | gym.envs.registration.EnvSpec | None) -> bool:
    """Whether ``env`` (an id or a spec) is registered with a ``vector_entry_point`` whose class
    lists ``AutoresetMode.DISABLED`` in ``metadata["autoreset_modes"]`` (module docstring).

    The navigation and energy tasks' vector envs do; Gymnasium's ``CartPoleVectorEnv``
    (autoreset only) and envs without a vector entry point do not, nor does an id that is
    not registered or ``None``. Nothing is built: an env keyword the vector env refuses
    is an error of its own when it is made.
    """
    if env is None:
        return False
    if isinstance(env, str):
        if env.startswith("mentor/"):
            import mentor_envs  # noqa: F401  (registers the project's envs)
        env = gym.envs.registration.registry.get(env)
        if env is None:
            return False
    entry = env.vector_entry_point
    if entry is None:
        return False
    if isinstance(entry, str):
        entry = gym.envs.registration.load_env_creator(entry)
    modes = getattr(entry, "metadata", {}).get("autoreset_modes", ())
    return AutoresetMode.DISABLED in tuple(modes)


def is_navigation_env(env_id: str | None) -> bool:
    """Whether ``env_id`` is registered with a :class:`mentor_envs.NavigationEnv` entry point.

    An id that is not registered, or ``None``, is not a navigation env.
    """
    from mentor_envs.navigation import NavigationEnv

    entry = _entry_class(env_id)
    return entry is not None and issubclass(entry, NavigationEnv)


def is_solar_env(env_id: str | None) -> bool:
    """Whether ``env_id`` is registered with a :class:`mentor_envs.solar.env.SolarExplorationEnv`
    entry point (the energy-autonomy task).

    An id that is not registered, or ``None``, is not a solar env.
    """
    from mentor_envs.solar.env import SolarExplorationEnv

    entry = _entry_class(env_id)
    return entry is not None and issubclass(entry, SolarExplorationEnv)


def report_suites(env_id: str | None) -> tuple[str, ...]:
    """The built-in suites a policy trained on ``env_id`` is reported on, the training
    suite first; ``()`` for an env without suites (it is reported on fresh seeds)."""
    return tuple(getattr(_entry_class(env_id), "report_suites", ()))


def report_info_keys(env_id: str | None) -> tuple[str, ...]:
    """The final-info values a report of ``env_id``'s episodes collects."""
    return tuple(getattr(_entry_class(env_id), "report_info_keys", ("is_success",)))


def policy_figures(env_id: str | None) -> ModuleType | None:
    """The module that draws a policy trained on ``env_id`` (the env class's
    ``policy_figures``, imported), or ``None`` when the env draws none.

    Such a module has ``check_figure_options(*, scenario, scenarios, frame_hour)``, which
    refuses bad options before anything is drawn, and ``draw_policy_figures(model, out_dir,
    *, scenario, scenarios, frame_hour) -> list[Path]``, which writes the figures (``model``:
    anything with ``predict``, ``env_id`` and ``env_kwargs``).
    """
    name = getattr(_entry_class(env_id), "policy_figures", None)
    return None if name is None else importlib.import_module(name)


def training_objectives(env_id: str | None, schedule: str) -> list[str] | None:
    """The objectives ``mentor train`` optimises on ``env_id`` on ``schedule`` when none are
    given (the env class's ``training_objectives``), or ``None``: the preset's."""
    table = getattr(_entry_class(env_id), "training_objectives", None)
    return None if table is None or schedule not in table else list(table[schedule])


def env_suite_size(env: Any) -> int:
    """The number of scenarios of an env instance's suite; 0 for an env without suites."""
    suite = getattr(getattr(env, "unwrapped", env), "scenarios", None)
    if suite is None:
        return 0
    try:
        return len(suite)
    except TypeError:
        return 0


def suite_size(env_id: str, **env_kwargs: Any) -> int:
    """The number of scenarios ``gymnasium.make(env_id, **env_kwargs)`` cycles through.

    Pass ``scenarios="unseen"`` (or any suite the env accepts) to size that suite; an env
    without suites (any Gymnasium task) gives 0.
    """
    if env_id.startswith("mentor/"):
        import mentor_envs  # noqa: F401  (registers the project's envs)
    env = gym.make(env_id, disable_env_checker=True, **env_kwargs)
    try:
        return env_suite_size(env)
    finally:
        env.close()
