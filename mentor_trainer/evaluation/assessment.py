"""Replay a trained policy on seeded episodes: the one evaluation rule for every model.

Any object with SB3's ``predict(obs, deterministic=True)`` is evaluated the same way
(MENTOR, PPO, SAC, ...): episode ``i`` from ``reset(seed=seeds[i])``, all running
episodes stepped together with one batched ``predict`` call per step. An env with a native
vector env that runs with autoreset disabled
(:func:`mentor_envs.catalog.has_native_vector_env`: the navigation and energy tasks) runs
the episodes as its sub-envs, sub-env ``i`` seeded with ``seeds[i]``: the same episodes,
step for step, as one single env per episode, which every other env runs. The default
seeds, ``FRESH_SEED_BASE + i``, are never drawn by training (training draws its seeds
from ``[0, 2**31 - 1)`` with the run's generator, so a clash has probability of order
1e-7 per episode).

:func:`assess` is the report the command line, the examples and the benchmarks print:
fresh seeds for a Gymnasium task, every scenario of each named suite for an env with
suites (:func:`mentor_envs.catalog.report_suites`); for a navigation env with how its
episodes ended (:func:`outcome_counts`: success, collision, time-out), for an env with a
constraint with the share of episodes that held it.
:func:`parse_env_kwargs` reads the env keyword arguments those front ends accept as JSON.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from mentor_envs.catalog import has_native_vector_env, report_info_keys, report_suites, suite_size
from mentor_trainer.evaluation.episodes import make_native_vector_env

FRESH_SEED_BASE = 2_000_000_000

#: How a navigation episode can end, in the order :func:`outcome_counts` reports them:
#: the goal reached, a collision with an obstacle or wall, or the time limit (or the
#: registered step limit) used up first.
OUTCOMES = ("success", "collision", "time_out")

#: Env keywords that :func:`evaluate_seeded` leaves to single envs: ``gymnasium.make``'s own
#: (its wrappers and checker, which ``make_vec`` would hand to the vector env's constructor)
#: and ``render_mode`` (a window per episode).
SINGLE_ENV_KEYWORDS = ("max_episode_steps", "disable_env_checker", "render_mode")


def fresh_seeds(n_episodes: int, offset: int = 0) -> np.ndarray:
    """``n_episodes`` evaluation seeds that training never uses."""
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    return FRESH_SEED_BASE + offset + np.arange(n_episodes, dtype=np.int64)


@dataclass
class Assessment:
    """Per-episode outcome of :func:`evaluate_seeded`."""

    seeds: np.ndarray
    returns: np.ndarray
    lengths: np.ndarray
    info: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def mean_return(self) -> float:
        return float(self.returns.mean())

    @property
    def std_return(self) -> float:
        return float(self.returns.std())

    def summary(self) -> dict[str, float]:
        out = {
            "episodes": float(len(self.returns)),
            "mean_return": self.mean_return,
            "std_return": self.std_return,
            "mean_length": float(self.lengths.mean()),
        }
        for key, values in self.info.items():
            finite = values[np.isfinite(values)]
            if len(finite):
                out[f"mean_{key}"] = float(finite.mean())
        return out


def evaluate_seeded(
    model: Any,
    env: str | gym.envs.registration.EnvSpec,
    seeds: Sequence[int] | np.ndarray,
    *,
    env_kwargs: dict[str, Any] | None = None,
    scenarios: Sequence[int] | None = None,
    info_keys: Sequence[str] = ("is_success",),
) -> Assessment:
    """Run ``model.predict`` on one episode per seed (and scenario, for suites).

    :param model: anything with SB3's ``predict(observation, deterministic=True)``
        accepting a batch of observations.
    :param env: env id or spec; made with ``gymnasium.make_vec(env, num_envs=len(seeds),
        vectorization_mode="vector_entry_point", autoreset_mode=AutoresetMode.DISABLED,
        **env_kwargs)`` where :func:`~mentor_envs.catalog.has_native_vector_env` says it can
        and ``env_kwargs`` holds none of :data:`SINGLE_ENV_KEYWORDS`, else one
        ``gymnasium.make(env, **env_kwargs)`` per episode; the results are the same.
    :param scenarios: scenario index per episode (``reset(options={"scenario": i})``).
    :param info_keys: final-info values to collect (NaN where absent).
    :raises TypeError: (or the env's own error) for env keywords the env does not take.
    """
    seeds = np.asarray(seeds, dtype=np.int64)
    n = len(seeds)
    if n == 0:
        raise ValueError("seeds must not be empty")
    if scenarios is not None and len(scenarios) != n:
        raise ValueError(f"scenarios must have one entry per seed ({n}), got {len(scenarios)}")
    env_kwargs = dict(env_kwargs or {})
    if has_native_vector_env(env) and not any(key in env_kwargs for key in SINGLE_ENV_KEYWORDS):
        return _replay_on_vector_env(model, env, seeds, env_kwargs, scenarios, info_keys)
    envs = [gym.make(env, **env_kwargs) for _ in range(n)]
    try:
        check_model_fits(model, env, envs[0].observation_space)
        observations = []
        for i, e in enumerate(envs):
            options = None if scenarios is None else {"scenario": int(scenarios[i])}
            obs, _ = e.reset(seed=int(seeds[i]), options=options)
            observations.append(obs)
        obs_batch = np.stack(observations)
        returns = np.zeros(n)
        lengths = np.zeros(n, dtype=np.int64)
        info_values = {k: np.full(n, np.nan) for k in info_keys}
        active = np.ones(n, dtype=bool)
        while active.any():
            running = np.flatnonzero(active)
            actions, _ = model.predict(obs_batch[running], deterministic=True)
            for k, i in enumerate(running):
                obs, reward, terminated, truncated, info = envs[i].step(actions[k])
                obs_batch[i] = obs
                returns[i] += float(reward)
                lengths[i] += 1
                if terminated or truncated:
                    active[i] = False
                    for key in info_keys:
                        if key in info:
                            info_values[key][i] = float(info[key])
        return Assessment(seeds, returns, lengths, info_values)
    finally:
        for e in envs:
            e.close()


def check_model_fits(model: Any, env: Any, space: Any) -> None:
    """A ``ValueError`` when ``model`` was trained for other observations than ``env``'s
    ``space`` gives (another version of the env, or another env): ``model.observation_space``
    (SB3's and MENTOR's models have it) against ``space``. A model without one is not checked."""
    own = getattr(model, "observation_space", None)
    shape, theirs = getattr(own, "shape", None), getattr(space, "shape", None)
    if shape is None or theirs is None or tuple(shape) == tuple(theirs):
        return
    trained = getattr(model, "env_id", None)
    env_id = getattr(env, "id", env)
    raise ValueError(f"the model was trained on {trained or 'an env'} with observations of shape {tuple(shape)}; "
                     f"{env_id} gives {tuple(theirs)}. A model of one env version cannot run on another: evaluate it "
                     f"on {trained or 'the env it was trained on'}, or train one for {env_id}")


def _replay_on_vector_env(model: Any, env: str | gym.envs.registration.EnvSpec, seeds: np.ndarray,
                          env_kwargs: dict[str, Any], scenarios: Sequence[int] | None,
                          info_keys: Sequence[str]) -> Assessment:
    """:func:`evaluate_seeded`'s episodes as the sub-envs of one native vector env."""
    n = len(seeds)
    venv = make_native_vector_env(env, n, env_kwargs)
    try:
        check_model_fits(model, env, venv.single_observation_space)
        options = None if scenarios is None else {"scenario": np.asarray(scenarios, dtype=np.int64)}
        # A list of seeds, not one: sub-env i then draws what a single env seeded with
        # seeds[i] draws (mentor_envs.catalog), whatever the other seeds are.
        obs, _ = venv.reset(seed=[int(s) for s in seeds], options=options)
        returns = np.zeros(n)
        lengths = np.zeros(n, dtype=np.int64)
        info_values = {k: np.full(n, np.nan) for k in info_keys}
        active = np.ones(n, dtype=bool)
        actions = None
        while active.any():
            running = np.flatnonzero(active)
            predicted, _ = model.predict(obs[running], deterministic=True)
            predicted = np.asarray(predicted)
            if actions is None:
                actions = np.zeros((n, *predicted.shape[1:]), dtype=predicted.dtype)
            actions[running] = predicted  # the frozen sub-envs of ended episodes ignore their rows
            obs, rewards, terminated, truncated, info = venv.step(actions)
            returns[running] += np.asarray(rewards, dtype=np.float64)[running]
            lengths[running] += 1
            finished = running[np.asarray(terminated | truncated)[running]]
            for key in info_keys:
                if key in info:
                    has = finished[np.asarray(info.get(f"_{key}", np.ones(n, dtype=bool)))[finished]]
                    info_values[key][has] = np.asarray(info[key], dtype=np.float64)[has]
            active[finished] = False
        return Assessment(seeds, returns, lengths, info_values)
    finally:
        venv.close()


def episode_outcome(final_info: dict[str, Any]) -> str:
    """Which of :data:`OUTCOMES` a navigation episode's final ``info`` reports (the rule
    of :func:`outcome_counts`, for one episode)."""
    if final_info.get("is_success"):
        return "success"
    if final_info.get("collision"):
        return "collision"
    return "time_out"


def outcome_counts(result: Assessment) -> dict[str, int]:
    """How many episodes of ``result`` ended in each of :data:`OUTCOMES`.

    An episode whose final ``info`` says ``is_success`` succeeded; else one whose final
    ``info`` says ``collision`` collided; every other episode ran out of time (the
    navigation envs truncate at their time limit). The counts sum to the episodes.

    :raises ValueError: when ``result`` lacks the ``is_success`` or ``collision`` info
        (evaluate with ``info_keys=("is_success", "collision", ...)``).
    """
    missing = [key for key in ("is_success", "collision") if key not in result.info]
    if missing:
        raise ValueError(f"result must hold the final info {missing} (evaluate_seeded's info_keys)")
    success = result.info["is_success"] == 1.0
    collision = ~success & (result.info["collision"] == 1.0)
    time_out = ~success & ~collision
    return {"success": int(success.sum()), "collision": int(collision.sum()), "time_out": int(time_out.sum())}


def parse_env_kwargs(text: str | None, argument: str = "--env-kwargs") -> dict[str, Any]:
    """A JSON object of keyword arguments from the command line (``None`` or ``""``: none).

    Navigation envs take pairs as JSON lists: ``'{"rotate_range": [-1.5708, 1.5708]}'``.

    :raises ValueError: naming ``argument`` when the text is not a JSON object.
    """
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        example = '{"sensor_noise": 0.01}'
        raise ValueError(f"{argument} must be a JSON object such as '{example}', got {text!r} ({error})") from None
    if not isinstance(value, dict):
        raise ValueError(f"{argument} must be a JSON object of keyword arguments, got {text!r}")
    return value


def _rounded(result: Assessment) -> dict[str, float]:
    return {k: round(v, 3) for k, v in result.summary().items() if k != "mean_collision"}


def assess(
    model: Any, env_id: str, env_kwargs: dict[str, Any] | None, episodes: int, suites: Sequence[Any] | None = None
) -> dict[str, Any]:
    """Replay ``model`` on fresh seeds, or, for an env with suites, on every scenario of each suite.

    :param model: anything with SB3's ``predict``; ``env_kwargs=None`` takes the model's
        own (``model.env_kwargs``) without its suite.
    :param episodes: fresh seeds for an env without suites (ignored for the others).
    :param suites: for an env with suites, the suites to replay, built-in names
        (``"train"``, ``"unseen"``, ...) or suite objects; ``None``: the env's
        :func:`~mentor_envs.catalog.report_suites`.
    :returns: for a Gymnasium task, :meth:`Assessment.summary` (rounded to 3 decimals);
        for an env with suites, one such summary per suite (keyed by the suite's name);
        a navigation env's each with ``outcomes`` (episodes per outcome,
        :func:`outcome_counts`) and ``outcome_shares`` (the same as shares of the suite's
        episodes); an env reporting ``constraint_violation`` each with
        ``constraint_held`` (the share of episodes whose violation was 0).
    """
    if env_kwargs is None:
        env_kwargs = {k: v for k, v in getattr(model, "env_kwargs", {}).items() if k != "scenarios"}

    own_suites = report_suites(env_id)
    if not own_suites:
        result = evaluate_seeded(model, env_id, fresh_seeds(episodes), env_kwargs=env_kwargs)
        return _rounded(result)
    info_keys = report_info_keys(env_id)
    report = {}
    for suite in own_suites if suites is None else suites:
        kwargs = {**env_kwargs, "scenarios": suite}
        n = suite_size(env_id, **kwargs)
        result = evaluate_seeded(
            model,
            env_id,
            fresh_seeds(n),
            env_kwargs=kwargs,
            scenarios=list(range(n)),
            info_keys=info_keys,
        )
        name = suite if isinstance(suite, str) else suite.name
        report[name] = _rounded(result)
        if "collision" in info_keys:
            counts = outcome_counts(result)
            report[name]["outcomes"] = counts
            report[name]["outcome_shares"] = {k: round(v / n, 3) for k, v in counts.items()}
        if "constraint_violation" in info_keys:
            report[name]["constraint_held"] = round(float(np.mean(result.info["constraint_violation"] == 0)), 3)
    return report
