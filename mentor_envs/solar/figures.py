"""A trained model driven through one scenario-day of the energy-autonomy task
(``mentor/SolarExploration-v1`` and v0, ``docs/solar.md``): the rollout
(:func:`record_solar_day`), its day plot (:func:`plot_solar_day`: battery charge with the
threshold, irradiance, panel state and the two objectives over the day's clock) and one
rendered frame of it.

The energy task's envs name this module as their ``policy_figures``
(:func:`mentor_envs.catalog.policy_figures`): ``mentor plot`` draws
:func:`draw_policy_figures` for a run on one of them. A *model* is anything with
``predict(obs, deterministic=True)``, ``env_id`` and ``env_kwargs``, as a trained
``mentor_trainer.MENTOR`` has.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mentor_envs.figure_files import new_figure, save_figure, save_frame

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["record_solar_day", "plot_solar_day", "check_frame_hour", "draw_policy_figures", "DAY_SECONDS",
           "SOLAR_DAY_FILE", "SOLAR_FRAME_FILE"]

DAY_SECONDS = 86400.0
SOLAR_DAY_FILE = "solar_day.png"
SOLAR_FRAME_FILE = "solar_frame.png"


def _solar_env(model: Any, scenarios: Any) -> Any:
    import gymnasium as gym

    from mentor_envs.catalog import is_solar_env

    if model.env_id is None:
        raise ValueError("the model has no env id (trained on an env instance without a spec); cannot rebuild its env")
    if not is_solar_env(model.env_id):
        raise ValueError(f"{model.env_id} is not the energy-autonomy task (a SolarExplorationEnv)")
    kwargs = {**dict(model.env_kwargs or {}), "scenarios": scenarios, "render_mode": "rgb_array"}
    return gym.make(model.env_id, disable_env_checker=True, **kwargs)


def _term_offsets(env: Any) -> dict[str, int]:
    """Where each observation term of the env's layout starts."""
    from mentor_envs.solar.task import observation_terms, term_slices

    return {name: part.start for name, part in term_slices(observation_terms(env.params, env.robot)).items()}


def _frame_target(start_s: float, frame_hour: float) -> float:
    """The first clock (s since local midnight of the date) at ``frame_hour`` not before the start."""
    target = frame_hour * 3600.0
    return target + DAY_SECONDS * max(0, math.ceil((start_s - target) / DAY_SECONDS))


def check_frame_hour(frame_hour: Any) -> float:
    """``frame_hour`` as a float; ``ValueError`` unless it is a number of hours in [0, 24)."""
    ok = isinstance(frame_hour, (int, float, np.integer, np.floating)) and not isinstance(frame_hour, bool)
    if not (ok and math.isfinite(frame_hour) and 0.0 <= frame_hour < 24.0):
        raise ValueError(f"frame_hour must be a number of hours in [0, 24), got {frame_hour!r}")
    return float(frame_hour)


def record_solar_day(model: Any, scenario: int = 0, scenarios: Any = "unseen",
                     frame_hour: float = 12.0) -> dict[str, Any]:
    """Run the model's best network (deterministic actions) through one scenario-day of
    the energy-autonomy task, a whole episode: the day's steps (720 by default), fewer
    when the battery empties. One ``rgb_array`` frame is rendered, at the first step
    whose local clock reaches ``frame_hour`` (or at the episode's end if it never does).

    :param model: a trained model (module docstring).
    :param scenario: index in the suite.
    :param scenarios: ``"unseen"`` (default), ``"train"`` or a ``CampusSuite``.
    :param frame_hour: local time of the rendered frame, hours in [0, 24).
    :returns: per time point (after reset and after each step, ``[T+1]``): ``clock_h``
        (local hours since midnight of the scenario's date), ``charge_wh``,
        ``irradiance`` (actual on the panel plane at the robot, W/m^2), ``measured``
        (the robot's noisy measurement of it, W/m^2; 0 with the sun down),
        ``clear_sky`` (clear-sky irradiance on the open panel, W/m^2), ``panel``
        (0 folded .. 1 open), ``task_completion``, ``uncertainty_reduction``; per step
        ``[T]``: ``actions`` ``[T, 3]`` (clipped), ``rewards``; and ``steps`` (T),
        ``terminated`` (the battery emptied), ``info`` (the last step's), ``frame``
        (uint8 ``(H, W, 3)``), ``frame_clock_h``, ``capacity_wh``, ``threshold_wh``,
        ``episode_steps`` (of a whole episode), ``scenario`` (the ``CampusScenario``),
        ``scenario_index``, ``suite`` (its name) and ``env_id``.
    :raises ValueError: the model's env is not the energy-autonomy task, no such
        scenario, or ``frame_hour`` out of range.
    """
    frame_hour = check_frame_hour(frame_hour)
    env = _solar_env(model, scenarios)
    try:
        return _roll_out(model, env, scenario, scenarios, frame_hour)
    finally:
        env.close()


def _roll_out(model: Any, env: Any, scenario: int, scenarios: Any, frame_hour: float) -> dict[str, Any]:
    unwrapped = env.unwrapped
    n = len(unwrapped.scenarios)
    if not isinstance(scenario, (int, np.integer)) or not 0 <= int(scenario) < n:
        raise ValueError(f"scenario {scenario!r} is out of range: the suite {unwrapped.scenarios.name!r} "
                         f"has {n} scenarios (0..{n - 1})")
    at = _term_offsets(unwrapped)
    low, high = env.action_space.low, env.action_space.high
    keys = ("clock_s", "charge_wh", "irradiance", "panel", "task_completion", "uncertainty_reduction")
    obs, info = env.reset(options={"scenario": int(scenario)})
    rows = {k: [float(info[k])] for k in keys}
    measured, clear = [float(obs[at["irradiance"]])], [float(obs[at["clear_sky"]])]
    target = _frame_target(info["clock_s"], frame_hour)
    frame, frame_clock = (env.render(), info["clock_s"]) if info["clock_s"] >= target else (None, None)
    actions, rewards = [], []
    terminated = truncated = False
    while not (terminated or truncated):
        action, _ = model.predict(obs, deterministic=True)
        action = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), low, high)
        obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
        for k in keys:
            rows[k].append(float(info[k]))
        measured.append(float(obs[at["irradiance"]]))
        clear.append(float(obs[at["clear_sky"]]))
        actions.append(action)
        rewards.append(float(reward))
        if frame is None and (info["clock_s"] >= target or terminated or truncated):
            frame, frame_clock = env.render(), info["clock_s"]
    from mentor_envs.solar.task import IRRADIANCE_SCALE

    battery = unwrapped.params.battery
    return {
        "clock_h": np.asarray(rows["clock_s"]) / 3600.0,
        "charge_wh": np.asarray(rows["charge_wh"]),
        "irradiance": np.asarray(rows["irradiance"]),
        "measured": np.asarray(measured) * IRRADIANCE_SCALE,
        "clear_sky": np.asarray(clear) * IRRADIANCE_SCALE,
        "panel": np.asarray(rows["panel"]),
        "task_completion": np.asarray(rows["task_completion"]),
        "uncertainty_reduction": np.asarray(rows["uncertainty_reduction"]),
        "actions": np.asarray(actions, dtype=np.float64).reshape(-1, 3),
        "rewards": np.asarray(rewards),
        "steps": len(actions),
        "terminated": bool(terminated),
        "info": dict(info),
        "frame": np.asarray(frame, dtype=np.uint8),
        "frame_clock_h": float(frame_clock) / 3600.0,
        "capacity_wh": float(battery.capacity_wh),
        "threshold_wh": float(battery.threshold_wh),
        "episode_steps": int(unwrapped.episode_steps),
        "scenario": unwrapped.scenarios[int(scenario)],
        "scenario_index": int(scenario),
        "suite": getattr(unwrapped.scenarios, "name", str(scenarios)),
        "env_id": model.env_id,
    }


def _clock_label(hours: float, _position: Any = None) -> str:
    """``HH:MM`` of a local clock in hours, ``+Nd`` past the date's midnight."""
    # Floored as the frame's clock is (a hair up keeps whole-hour ticks on their hour).
    day, minute = divmod(math.floor(hours * 60.0 + 1e-6), 1440)
    return f"{minute // 60:02d}:{minute % 60:02d}" + (f" +{day}d" if day else "")


def plot_solar_day(data: dict[str, Any], save: str | Path | None = None) -> Figure:
    """The day plot of a :func:`record_solar_day` rollout, four panels over the local
    clock: battery charge (Wh) with the threshold (dashed) and the time under it shaded;
    the irradiance on the panel plane: clear-sky (open panel), actual at the robot and
    the robot's measurements; the panel state (0 folded .. 1 open); task completion and
    uncertainty reduction. A dotted line marks the rendered frame's time.
    """
    from matplotlib.ticker import FuncFormatter, MultipleLocator

    t = data["clock_h"]
    fig = new_figure(figsize=(10.0, 8.4))
    axes = fig.subplots(4, 1, sharex=True, gridspec_kw={"height_ratios": (1.3, 1.1, 0.6, 0.9)})
    ax_b, ax_i, ax_p, ax_o = axes
    charge, threshold, capacity = data["charge_wh"], data["threshold_wh"], data["capacity_wh"]
    ax_b.plot(t, charge, color="tab:green", lw=1.6, label="battery charge", gid="charge")
    ax_b.axhline(threshold, color="tab:red", ls="--", lw=1.2, label=f"threshold {threshold:g} Wh", gid="threshold")
    ax_b.fill_between(t, charge, threshold, where=charge < threshold, color="tab:red", alpha=0.25,
                      label="under the threshold")
    if data["terminated"]:
        ax_b.plot(t[-1], charge[-1], marker="X", ms=10, color="black", ls="none", label="battery empty", gid="empty")
    ax_b.set_ylim(0.0, capacity * 1.04)
    ax_b.set_ylabel("charge (Wh)")
    ax_b.legend(loc="lower left", fontsize="x-small", ncol=2)

    ax_i.plot(t, data["clear_sky"], color="0.45", ls="--", lw=1.1, label="clear-sky (open panel)", gid="clear_sky")
    ax_i.plot(t, data["irradiance"], color="tab:orange", lw=1.3, label="actual at the robot", gid="irradiance")
    ax_i.plot(t, data["measured"], color="tab:purple", marker=".", ms=2.2, ls="none", alpha=0.6,
              label="measured", gid="measured")
    ax_i.set_ylim(bottom=0.0)
    ax_i.set_ylabel("irradiance (W/m²)")
    ax_i.legend(loc="upper right", fontsize="x-small")

    ax_p.fill_between(t, data["panel"], step="post", color="gold", alpha=0.7, gid="panel")
    ax_p.step(t, data["panel"], where="post", color="darkgoldenrod", lw=1.0)
    ax_p.set_ylim(-0.05, 1.1)
    ax_p.set_yticks([0.0, 1.0], ["folded", "open"])
    ax_p.set_ylabel("panel")

    ax_o.plot(t, data["task_completion"], color="tab:blue", lw=1.5, label="task completion", gid="task_completion")
    ax_o.set_ylim(-0.02, 1.02)
    ax_o.set_ylabel("task completion", color="tab:blue")
    ax_u = ax_o.twinx()
    ax_u.plot(t, data["uncertainty_reduction"], color="tab:brown", lw=1.5, label="uncertainty reduction",
              gid="uncertainty_reduction")
    ax_u.set_ylim(bottom=0.0)
    ax_u.set_ylabel("uncertainty reduction", color="tab:brown")
    ax_o.set_xlabel(f"local time on {data['scenario'].date} (h)")
    ax_o.xaxis.set_major_locator(MultipleLocator(3.0))
    ax_o.xaxis.set_major_formatter(FuncFormatter(_clock_label))
    ax_o.set_xlim(t[0], max(t[-1], t[0] + 1e-6))
    for ax in axes:
        ax.axvline(data["frame_clock_h"], color="0.3", ls=":", lw=1.0, gid="frame_time")
        ax.grid(True, alpha=0.3)
    info = data["info"]
    held = info.get("constraint_violation", 0.0) <= 0.0
    fig.suptitle(
        f"{data['env_id']}, {data['suite']} scenario-day {data['scenario_index']}: {data['steps']} steps"
        + (" (battery empty)" if data["terminated"] else "")
        + f"\nconstraint {'held' if held else 'violated'} (min {info.get('min_charge_wh', float('nan')):.1f} Wh), "
        f"task completion {info.get('task_completion', float('nan')):.2f}, "
        f"uncertainty reduction {info.get('uncertainty_reduction', float('nan')):.2f}; "
        f"dotted: the rendered frame ({_clock_label(data['frame_clock_h'])})",
        fontsize="medium")
    save_figure(fig, save)
    return fig


def check_figure_options(*, scenario: Any = 0, scenarios: Any = "unseen", frame_hour: Any = 12.0) -> None:
    """Refuse a ``frame_hour`` out of [0, 24) before anything is drawn (``ValueError``)."""
    check_frame_hour(frame_hour)


def draw_policy_figures(model: Any, out_dir: str | Path, *, scenario: int = 0, scenarios: Any = "unseen",
                        frame_hour: float = 12.0) -> list[Path]:
    """``solar_day.png`` (:func:`plot_solar_day` of scenario ``scenario`` of ``scenarios``)
    and ``solar_frame.png`` (the episode rendered at local time ``frame_hour``) in
    ``out_dir``; returns their paths."""
    out = Path(out_dir)
    day = record_solar_day(model, scenario=scenario, scenarios=scenarios, frame_hour=frame_hour)
    plot_solar_day(day, save=out / SOLAR_DAY_FILE)
    return [out / SOLAR_DAY_FILE, save_frame(day["frame"], out / SOLAR_FRAME_FILE)]
