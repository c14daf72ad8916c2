"""Throw-away probe of the twenty-fourth session (docs/results.md): where the UGV's collisions happen.

Per seed: `tuned-ugv` dual stage (or single), trained as benchmarks/generalization.py
trains it (the preset's 75 generations: 50 genetic, then the refinement); the model is
saved beside the rows (``--models DIR``, loaded instead of trained when it is there). Then
every scenario of the train, unseen and unseen-large suites is replayed one move at a
time, and each collision is classified by the move that caused it:

* ``blind``: the move's turn left the heading outside every sensor's beam (the beams are
  30 degrees wide around 0 and +-90 degrees, so a turn of 15-75 degrees either way).
* ``seen``: the heading was inside a beam and that beam's pair read less than the
  requested translation before the turn: the robot drove into what it had measured.
  (A side pair measures from the side edge, which after a quarter turn lies 0.05 m
  behind the new front edge; the test does not correct for that.)
* ``clipped``: the heading was inside a beam that read farther than the translation: the
  body's side or corner met an obstacle the beam did not cover; ``turned_in`` counts those
  where the body already touched it after the turn (no travel before the contact: the
  simulator does not sweep turns, so a turn that swings a corner into an obstacle ends
  the episode at the translation's start).

Each collision's contact is located on the body at the pose it stopped in (the perimeter
point nearest an obstacle or wall): ``contact_front`` on the front edge between its
corners, ``contact_corner`` within 2 cm of a front corner, ``contact_side`` on a side
edge behind that, ``contact_rear`` elsewhere; ``contact_wall`` when it is an arena wall;
``corner_turned_toward`` counts the front-corner contacts whose move turned toward that
corner's side.

The row also holds, per suite, how many of all moves were blind turns, and the medians of
the colliding moves' turn, translation, distance to the goal, move index and nearest
reading before the move (``hit_nearest``: the minimum of the eight sensors).
Usage: python collisions.py --models /tmp/coll dual 1 3

``--sac RUN_DIR...``: the same replay of SAC policies saved by ``python -m baselines.sac
... --out RUN_DIR`` (their ``model.zip``) on `tuned-ugv`'s moves, one row each.
Usage: python collisions.py --sac /tmp/sac0 /tmp/sac1

Every run here is on the UGV as it was in the twenty-fourth session, each sensor facing
along its edge's normal (``FACING_UGV``); since the twenty-fifth session the built-in
UGV's pairs fan out 15 degrees either side (mentor_envs/robots.py). A SAC model to replay
must have been trained on that robot too."""
import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import mentor_envs  # noqa: F401
from mentor_envs.robots import UGV
from mentor_trainer import MENTOR

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]
OBJECTIVES = {"single": ["performance"], "dual": ["performance", "experience"]}
#: The UGV of the twenty-fourth session: every sensor along its edge's normal.
FACING_UGV = dataclasses.replace(UGV, sensor_directions=(0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, math.pi, math.pi,
                                                         -0.5 * math.pi, -0.5 * math.pi))
HALF_BEAM = 0.5 * FACING_UGV.beam_width
# The UGV's sensor pairs by the body direction they face: 0 front, +90 left, -90 right
# (a turn is at most a quarter, so the rear pair never faces the new heading).
PAIRS = {d: np.flatnonzero(np.isclose(FACING_UGV.directions, d)) for d in (0.0, 0.5 * math.pi, -0.5 * math.pi)}


def classify(turn: float, translate: float, readings: np.ndarray) -> str:
    """Which kind of collision a move of ``turn`` rad then ``translate`` m was, from the
    readings (m) before it."""
    for direction, pair in PAIRS.items():
        if abs(turn - direction) <= HALF_BEAM:
            return "seen" if readings[pair].min() < translate else "clipped"
    return "blind"


def perimeter(a: float, b: float, n: int = 81) -> np.ndarray:
    """Points along a body's edges (half length ``a``, half width ``b``), ``(4 n, 2)``, body frame."""
    t = np.linspace(-1.0, 1.0, n)
    return np.concatenate([np.stack([np.full_like(t, a), b * t], 1), np.stack([np.full_like(t, -a), b * t], 1),
                           np.stack([a * t, np.full_like(t, b)], 1), np.stack([a * t, np.full_like(t, -b)], 1)])


A, B = 0.5 * UGV.length, 0.5 * UGV.width
PERIMETER = perimeter(A, B)


def nearest_perimeter_point(env, perimeter: np.ndarray) -> tuple[np.ndarray, bool]:
    """The body-frame point of ``perimeter`` (rows of x, y) nearest an obstacle or wall at
    the env's pose, and whether what it is nearest is an arena wall."""
    x, y, h = env.unwrapped.pose
    c, s = math.cos(h), math.sin(h)
    px = x + c * perimeter[:, 0] - s * perimeter[:, 1]
    py = y + s * perimeter[:, 0] + c * perimeter[:, 1]
    scenario = env.unwrapped.scenarios[env.unwrapped.scenario_index]
    w, hgt = scenario.layout.arena_size
    gaps = [px, w - px, py, hgt - py]  # the walls
    for xmin, ymin, xmax, ymax in scenario.layout.obstacles:
        gx = np.maximum(np.maximum(xmin - px, px - xmax), 0.0)
        gy = np.maximum(np.maximum(ymin - py, py - ymax), 0.0)
        gaps.append(np.hypot(gx, gy))
    gaps = np.array(gaps)
    return perimeter[int(np.argmin(gaps.min(axis=0)))], int(np.argmin(gaps.min(axis=1))) < 4


def contact(env) -> tuple[str, float]:
    """Where on the body the robot touches (the perimeter point nearest an obstacle or
    wall), and that point's side: its body-frame y (+ left)."""
    (bx, by), wall = nearest_perimeter_point(env, PERIMETER)
    if wall:
        return "contact_wall", by
    if bx >= A - 1e-9:
        return ("contact_corner" if abs(by) >= B - 0.02 else "contact_front"), by
    if abs(by) >= B - 1e-9 and bx >= A - 0.02:
        return "contact_corner", by
    return ("contact_side" if abs(by) >= B - 1e-9 and bx > -A + 1e-9 else "contact_rear"), by


def replay(model, suite: str, kwargs: dict) -> dict:
    """Every scenario of ``suite`` with ``model.predict`` (deterministic), in envs made with ``kwargs``."""
    env = gym.make(ENV, scenarios=suite, **{**kwargs, "robot": FACING_UGV})
    low, high = env.action_space.low.astype(np.float64), env.action_space.high.astype(np.float64)
    n_sensors = env.unwrapped.robot.n_sensors
    counts = dict.fromkeys(("success", "time limit", "blind", "seen", "clipped", "turned_in", "contact_front",
                            "contact_corner", "contact_side", "contact_rear", "contact_wall", "corner_turned_toward"), 0)
    moves = blind_moves = 0
    hits = []  # (turn deg, translate m, distance to goal m, move index, nearest reading m)
    for i in range(len(env.unwrapped.scenarios)):
        obs, _ = env.reset(seed=i, options={"scenario": i})
        for step in range(10_000):
            action, _ = model.predict(obs, deterministic=True)
            turn, translate = np.clip(np.asarray(action, dtype=np.float64), low, high)
            readings = obs[:n_sensors].astype(np.float64)
            moves += 1
            kind = classify(turn, translate, readings)
            blind_moves += kind == "blind"
            before = env.unwrapped.pose
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        if info["is_success"]:
            counts["success"] += 1
        elif info["collision"]:
            counts[kind] += 1
            where, side = contact(env)
            counts[where] += 1
            # A turn toward the touching corner's side swung it in; away from it, it did not.
            counts["corner_turned_toward"] += int(where == "contact_corner" and turn * side > 0)
            after = env.unwrapped.pose
            counts["turned_in"] += int(kind == "clipped" and math.hypot(after[0] - before[0], after[1] - before[1]) < 1e-9)
            hits.append((math.degrees(abs(turn)), translate, info["final_distance"], step + 1, readings.min()))
        else:
            counts["time limit"] += 1
    env.close()
    h = np.array(hits) if hits else np.zeros((0, 5))
    med = lambda k: round(float(np.median(h[:, k])), 2) if len(h) else None  # noqa: E731
    return {**counts, "blind_share_of_moves": round(blind_moves / moves, 3), "moves": moves,
            "hit_turn_deg": med(0), "hit_translate": med(1), "hit_goal_distance": med(2), "hit_move": med(3), "hit_nearest": med(4)}


def main(schedule: str, seed: int, models: Path) -> None:
    torch.set_num_threads(1)
    path = models / f"ugv-{schedule}-{seed}.zip"
    row = {"schedule": schedule, "seed": seed}
    if path.exists():
        model = MENTOR.load(path)
    else:
        model = MENTOR(ENV, preset="tuned-ugv", schedule=schedule, objectives=OBJECTIVES[schedule], seed=seed,
                       n_workers=1, env_kwargs={"robot": FACING_UGV})
        t0 = time.perf_counter()
        model.learn(n_generations=75)
        row["train_seconds"] = round(time.perf_counter() - t0, 1)
        models.mkdir(parents=True, exist_ok=True)
        model.save(path)
    # A model saved with a RobotSpec in its env kwargs keeps none (they are not JSON): the preset's.
    from mentor_trainer.config import PRESET_ENV_KWARGS

    kwargs = {k: v for k, v in (model.env_kwargs or PRESET_ENV_KWARGS["tuned-ugv"]).items() if k != "scenarios"}
    for suite in SUITES:
        row[suite] = replay(model, suite, kwargs)
    print(json.dumps(row), flush=True)


def main_sac(run_dir: Path) -> None:
    from stable_baselines3 import SAC

    from mentor_trainer.config import PRESET_ENV_KWARGS

    torch.set_num_threads(1)
    model = SAC.load(run_dir / "model.zip", device="cpu")
    row = {"algo": "sac", "run": str(run_dir)}
    for suite in SUITES:
        row[suite] = replay(model, suite, PRESET_ENV_KWARGS["tuned-ugv"])
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", type=Path, help="folder of the trained MENTOR models")
    parser.add_argument("--sac", type=Path, nargs="+", default=[], help="SAC run directories instead")
    parser.add_argument("schedule", nargs="?", choices=sorted(OBJECTIVES))
    parser.add_argument("seeds", type=int, nargs="*")
    args = parser.parse_args()
    if args.sac:
        for run_dir in args.sac:
            main_sac(run_dir)
    elif args.models is None or args.schedule is None or not args.seeds:
        parser.error("give --models DIR SCHEDULE SEEDS..., or --sac RUN_DIR...")
    for s in args.seeds:
        main(args.schedule, s, args.models)
