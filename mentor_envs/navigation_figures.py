"""A trained policy driven through one navigation scenario: the rollout
(:func:`record_trajectory`) and its figure (:func:`plot_trajectory`): the path on the
layout with the robot's body and sensor rays, and the readings and actions per step.

The navigation envs name this module as their ``policy_figures``
(:func:`mentor_envs.catalog.policy_figures`): ``mentor plot`` draws
:func:`draw_policy_figures` for a run on one of them.

A *model* here is anything with ``predict(obs, deterministic=True)``, ``env_id`` and
``env_kwargs``, as a trained ``mentor_trainer.MENTOR`` has (``MENTOR.load(path)`` opens a
saved one).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mentor_envs.figure_files import new_figure, save_figure

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

TRAJECTORY_FILE = "trajectory.png"


def _navigation_env(model: Any, scenarios: Any) -> Any:
    import gymnasium as gym

    import mentor_envs  # noqa: F401

    if model.env_id is None:
        raise ValueError("the model has no env id (trained on an env instance without a spec); cannot rebuild its env")
    kwargs = {**dict(model.env_kwargs or {}), "scenarios": scenarios}
    try:
        env = gym.make(model.env_id, disable_env_checker=True, **kwargs)
    except TypeError as error:
        raise ValueError(f"{model.env_id} is not a navigation env (it takes no scenarios: {error})") from None
    unwrapped = env.unwrapped
    if not all(hasattr(unwrapped, a) for a in ("pose", "robot", "scenarios")):
        env.close()
        raise ValueError(f"{model.env_id} is not a navigation env (no pose, robot and scenarios)")
    return env


def record_trajectory(model: Any, scenario: int = 0, scenarios: Any = "unseen") -> dict[str, Any]:
    """Run the model's best network through one scenario of a navigation env.

    :param model: a trained model (module docstring).
    :param scenario: index in the suite.
    :param scenarios: ``"unseen"``, ``"train"`` or a ``ScenarioSuite``.
    :returns: ``poses`` ``[T+1, 3]`` (x, y, heading after reset and after each step),
        ``sensors`` ``[T+1, S]`` (the first ``S`` observation entries, at the same times),
        ``actions`` ``[T, 2]`` (rotate, translate as applied: clipped to the action space),
        ``rewards`` ``[T]``, ``info`` (the last step's), ``scenario`` (the ``Scenario``),
        ``robot`` (the ``RobotSpec``), ``env_id``, ``suite`` (its name).
    """
    env = _navigation_env(model, scenarios)
    try:
        unwrapped = env.unwrapped
        n = len(unwrapped.scenarios)
        if not isinstance(scenario, (int, np.integer)) or not 0 <= int(scenario) < n:
            raise ValueError(f"scenario {scenario!r} is out of range: the suite {unwrapped.scenarios.name!r} "
                             f"has {n} scenarios (0..{n - 1})")
        robot = unwrapped.robot
        s = robot.n_sensors
        low, high = env.action_space.low, env.action_space.high
        obs, _ = env.reset(options={"scenario": int(scenario)})
        poses, sensors, actions, rewards = [unwrapped.pose], [np.asarray(obs[:s])], [], []
        info: dict = {}
        while True:
            action, _ = model.predict(obs, deterministic=True)
            action = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), low, high)
            obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
            poses.append(unwrapped.pose)
            sensors.append(np.asarray(obs[:s]))
            actions.append(action)
            rewards.append(reward)
            if terminated or truncated:
                break
        return {
            "poses": np.asarray(poses, dtype=np.float64),
            "sensors": np.asarray(sensors, dtype=np.float64),
            "actions": np.asarray(actions, dtype=np.float64).reshape(-1, 2),
            "rewards": np.asarray(rewards, dtype=np.float64),
            "info": dict(info),
            "scenario": unwrapped.scenarios[int(scenario)],
            "scenario_index": int(scenario),
            "robot": robot,
            "env_id": model.env_id,
            "suite": getattr(unwrapped.scenarios, "name", str(scenarios)),
        }
    finally:
        env.close()


def _body_corners(robot: Any, pose: Sequence[float]) -> np.ndarray:
    x, y, h = pose
    hl, hw = 0.5 * robot.length, 0.5 * robot.width
    local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
    c, s = math.cos(h), math.sin(h)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def _outcome(info: dict) -> str:
    if info.get("is_success"):
        return "reached the goal"
    if info.get("collision"):
        return "collided"
    return "time ran out"


def plot_trajectory(
    model: Any, scenario: int = 0, scenarios: Any = "unseen", save: str | Path | None = None
) -> Figure:
    """The best network driven through one navigation scenario: (left) the path on the
    layout (arena walls, obstacles, start pose, goal and goal radius, the body at the
    start and the end, the sensor rays at the end); (right) the sensor readings, the
    rotate action and the translate action per step.

    :param model: a trained model (module docstring).
    :param scenario: index in the suite; ``scenarios``: ``"unseen"`` (default), ``"train"``
        or a ``ScenarioSuite``.
    :raises ValueError: the model's env is not a navigation env, or no such scenario.
    """
    from matplotlib.patches import Circle, Polygon, Rectangle

    data = record_trajectory(model, scenario, scenarios)
    robot, sc, poses = data["robot"], data["scenario"], data["poses"]
    layout = sc.layout
    w, h = layout.arena_size
    fig = new_figure(figsize=(12.0, 5.6))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.0, 1.15))
    ax = fig.add_subplot(grid[:, 0])
    ax.add_patch(Rectangle((0, 0), w, h, fill=False, edgecolor="black", lw=2.0, gid="arena"))
    for x0, y0, x1, y1 in layout.obstacles:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="0.45", edgecolor="0.2", lw=0.6, gid="obstacle"))
    ax.add_patch(Circle(sc.goal, robot.goal_radius, facecolor="tab:green", alpha=0.18, edgecolor="tab:green",
                        ls="--", gid="goal_radius"))
    ax.plot(*sc.goal, marker="*", ms=14, color="tab:green", ls="none", label="goal", gid="goal")
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", lw=1.5, marker=".", ms=4, label=f"path ({len(poses) - 1} moves)",
            gid="path")
    ax.plot(*sc.start[:2], marker="o", ms=8, color="tab:blue", ls="none", label="start", gid="start")
    arrow = 2.5 * max(robot.length, 0.02 * max(w, h))
    ax.annotate("", xy=(sc.start[0] + arrow * math.cos(sc.start[2]), sc.start[1] + arrow * math.sin(sc.start[2])),
                xytext=sc.start[:2], arrowprops={"arrowstyle": "->", "color": "tab:blue", "lw": 1.2})
    ax.add_patch(Polygon(_body_corners(robot, poses[0]), closed=True, facecolor="tab:blue", alpha=0.5, gid="body_start"))
    outcome = _outcome(data["info"])
    end_colour = {"reached the goal": "tab:green", "collided": "tab:red"}.get(outcome, "tab:orange")
    ax.add_patch(Polygon(_body_corners(robot, poses[-1]), closed=True, facecolor=end_colour, alpha=0.8, gid="body_end"))
    # The rays of the last reading, from each mount along its direction, as long as the reading.
    xe, ye, he = poses[-1]
    c, s = math.cos(he), math.sin(he)
    for (mx, my), direction, reading in zip(robot.sensor_mounts, robot.sensor_directions, data["sensors"][-1]):
        px, py = xe + c * mx - s * my, ye + s * mx + c * my
        free = reading >= robot.sensor_range
        ax.plot([px, px + reading * math.cos(he + direction)], [py, py + reading * math.sin(he + direction)],
                color="tab:purple", lw=0.8, alpha=0.5 if free else 0.9, ls=":" if free else "-", gid="ray")
    ax.plot(xe, ye, color=end_colour, marker="X", ms=9, mec="black", mew=0.6, ls="none",
            label=f"end: {outcome}", gid="end")
    ax.plot([], [], color="tab:purple", lw=0.8, label="sensor rays at the end")
    ax.set_xlim(-0.02 * w, 1.02 * w)
    ax.set_ylim(-0.02 * h, 1.02 * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    perf = data["info"].get("performance")
    ax.set_title(f"{data['env_id']}, {data['suite']} scenario {data['scenario_index']}"
                 + (f"\nperformance {perf:.3f}, final distance {data['info'].get('final_distance', float('nan')):.2f} m"
                    if perf is not None else ""), fontsize="medium")
    ax.legend(loc="upper left", fontsize="x-small", framealpha=0.85)

    steps = np.arange(len(poses))
    ax_s = fig.add_subplot(grid[0, 1])
    for k in range(data["sensors"].shape[1]):
        ax_s.plot(steps, data["sensors"][:, k], lw=1.2, label=f"sensor {k}", gid=f"sensor:{k}")
    ax_s.axhline(robot.sensor_range, color="0.5", lw=0.8, ls=":")
    ax_s.set_ylim(-0.03 * robot.sensor_range, 1.35 * robot.sensor_range)   # room for the legend above the range
    ax_s.set_ylabel("reading (m)")
    ax_s.set_title("sensor readings and actions per step", fontsize="medium")
    ax_s.legend(loc="upper right", fontsize="x-small", ncol=min(4, data["sensors"].shape[1]))
    moves = np.arange(1, len(poses))
    ax_r = fig.add_subplot(grid[1, 1], sharex=ax_s)
    # Markers keep a one-move episode visible (a step line of one point draws nothing).
    ax_r.step(moves, data["actions"][:, 0], where="mid", color="tab:red", lw=1.2, marker=".", gid="rotate")
    ax_r.axhline(0.0, color="0.5", lw=0.6)
    ax_r.set_ylim(robot.rotate_range[0] * 1.05, robot.rotate_range[1] * 1.05)
    ax_r.set_ylabel("rotate (rad)")
    ax_t = fig.add_subplot(grid[2, 1], sharex=ax_s)
    ax_t.step(moves, data["actions"][:, 1], where="mid", color="tab:brown", lw=1.2, marker=".", gid="translate")
    lo, hi = robot.translate_range
    ax_t.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    ax_t.set_ylabel("translate (m)")
    ax_t.set_xlabel("step")
    for a in (ax_s, ax_r, ax_t):
        a.grid(True, alpha=0.3)
    for a in (ax_s, ax_r):
        a.tick_params(labelbottom=False)
    save_figure(fig, save)
    return fig


def check_figure_options(*, scenario: Any = 0, scenarios: Any = "unseen", frame_hour: Any = 12.0) -> None:
    """Nothing to check before drawing: a bad scenario is refused when it is driven
    (``frame_hour`` is the energy task's and does not apply here)."""


def draw_policy_figures(model: Any, out_dir: str | Path, *, scenario: int = 0, scenarios: Any = "unseen",
                        frame_hour: float = 12.0) -> list[Path]:
    """``trajectory.png`` in ``out_dir``: :func:`plot_trajectory` of scenario ``scenario``
    of ``scenarios``; returns its path. ``frame_hour`` does not apply."""
    path = Path(out_dir) / TRAJECTORY_FILE
    plot_trajectory(model, scenario=scenario, scenarios=scenarios, save=path)
    return [path]
