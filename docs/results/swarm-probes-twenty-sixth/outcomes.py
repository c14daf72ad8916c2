"""Throw-away probe of the twenty-sixth session (docs/results.md): how the Swarm-robot's policies fail.

Loads the ``model.zip`` of each run directory written by ``benchmarks/generalization.py
--out DIR`` (``DIR/swarm-SCHEDULE-seedS``), replays every scenario of the unseen suites
once with the preset's moves, and prints per suite the episodes that reached the goal,
collided or ran out of time, where on the body the collisions touched (the perimeter point
nearest an obstacle or wall at the stop: front edge, within 6 mm of a front corner, side,
rear, or an arena wall), and per scenario of the 10-pair suite how many of the runs given
reached its goal. The colliding moves are binned by the size of their turn: within the
centre beam (<= 15 degrees), between the built-in robot's beams (16-29), within a corner
beam (30-60) or beyond every beam (> 60).

Usage: python outcomes.py /tmp/base/swarm-single-seed* -- /tmp/base/swarm-dual-seed*
(groups separated by ``--``; each group is summed over its runs).
"""
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401
from mentor_trainer import MENTOR
from mentor_trainer.config import PRESET_ENV_KWARGS

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "refinement-probes-twenty-fourth"))
from collisions import nearest_perimeter_point, perimeter  # noqa: E402

ENV = "mentor/SwarmNavigation-v0"
SUITES = {"unseen": 10, "unseen-large": 50}
PLACES = ("front", "corner", "side", "rear", "wall")
A, B = 0.04, 0.03  # the Swarm-robot's half length and half width (m)
PERIMETER = perimeter(A, B)


def contact(env) -> str:
    """Where on the body the stopped robot touches: the perimeter point nearest an obstacle or wall."""
    (bx, by), wall = nearest_perimeter_point(env, PERIMETER)
    if wall:
        return "wall"
    if (bx >= A - 1e-9 and abs(by) >= B - 0.006) or (abs(by) >= B - 1e-9 and bx >= A - 0.006):
        return "corner"
    if bx >= A - 1e-9:
        return "front"
    return "side" if abs(by) >= B - 1e-9 and bx > -A + 1e-9 else "rear"


def outcomes(run_dir: str) -> dict[str, np.ndarray]:
    """Per suite, an (episodes, 3 + 5 + 4) array: success, collision, time-out, the
    collision's place (one-hot), the colliding move's turn (deg) and translation (mm), then
    the episode's moves and its mean translation (um)."""
    model = MENTOR.load(f"{run_dir}/model.zip")
    out = {}
    for suite, n in SUITES.items():
        env = gym.make(ENV, **dict(PRESET_ENV_KWARGS["tuned-swarm"], scenarios=suite))
        rows = np.zeros((n, 3 + len(PLACES) + 4), dtype=int)
        low, high = env.action_space.low, env.action_space.high
        for i in range(n):
            obs, _ = env.reset(seed=i, options={"scenario": i})
            moves, travel = 0, 0.0
            while True:
                action, _ = model.predict(obs, deterministic=True)
                turn, translate = np.clip(action, low, high)
                moves, travel = moves + 1, travel + float(translate)
                obs, _, terminated, truncated, info = env.step(action)
                if terminated or truncated:
                    break
            if info["is_success"]:
                rows[i, 0] = 1
            elif info["collision"]:
                rows[i, 1] = 1
                rows[i, 3 + PLACES.index(contact(env))] = 1
                rows[i, -4:-2] = round(math.degrees(turn)), round(1000 * translate)
            else:
                rows[i, 2] = 1
            rows[i, -2:] = moves, round(1e6 * travel / moves)
        env.close()
        out[suite] = rows
    return out


def main() -> None:
    groups: list[list[str]] = [[]]
    for arg in sys.argv[1:]:
        if arg == "--":
            groups.append([])
        else:
            groups[-1].append(arg)
    for group in groups:
        rows = [outcomes(d) for d in group]
        print(f"{len(group)} runs: {group[0]} ...")
        for suite in SUITES:
            every = np.concatenate([r[suite] for r in rows])
            s, c, t = every[:, :3].sum(axis=0)
            places = ", ".join(f"{p} {v}" for p, v in zip(PLACES, every[:, 3:3 + len(PLACES)].sum(axis=0)))
            won = every[every[:, 0] == 1]
            places += (f"; successful episodes: median {np.median(won[:, -2]):.0f} moves,"
                       f" mean translation {np.mean(won[:, -1]) / 1000:.1f} mm" if len(won) else "")
            hits = every[every[:, 1] == 1]
            turns = np.abs(hits[:, -4])
            places += (f"; colliding moves' |turn| median {np.median(turns):.0f} deg"
                       f" (<=15: {np.sum(turns <= 15)}, 16-29: {np.sum((turns > 15) & (turns < 30))},"
                       f" 30-60: {np.sum((turns >= 30) & (turns <= 60))}, >60: {np.sum(turns > 60)}),"
                       f" translation median {np.median(hits[:, -3]):.0f} mm" if len(hits) else "")
            print(f"  {suite:13s} success / collision / time-out: {s} / {c} / {t}; collisions at: {places}")
        per_pair = sum(r["unseen"][:, 0].astype(int) for r in rows)
        print("  unseen, successes per pair:", " ".join(str(int(v)) for v in per_pair))


if __name__ == "__main__":
    main()
