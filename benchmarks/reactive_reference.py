"""A hand-written reactive controller for the UGV: how far its sensors alone can take it.

Not a learner and not a baseline of the comparison: a reference row that answers "is the
task solvable from these observations by a policy without memory?" before one asks how
well evolution or RL solves it. The rule, per move, from the observation only (the
eight sensor distances and the goal's bearing ``b`` and distance ``d`` from the signal
and its gradients):

* the free distance ahead, to the left and to the right is the nearer reading of the
  pair of sensors on that edge (their beams fan 30 degrees either side of its normal);
* among those three directions (the rotations 0 and +-pi/2 the pairs are centred on),
  pick the one with the most progress toward the goal, ``cos(direction - b) * t``, where
  ``t = min(free - margin, longest, d)`` is how far the robot can go that way and keep
  ``margin`` metres clear, and go there;
* when the goal is off to one side (``|b| > 0.3`` rad) and no direction gains half a
  full move, turn toward it instead, with the shortest translation.

It never moves into space its sensors did not measure, except the 0.1 m minimum after a
turn toward the goal. With the default ``--longest 1.0`` every action lies inside both
the thesis's ranges and the tuned presets' narrower ones (rotation +-pi/2, translation
0.1-1.0 m); it runs on the thesis's env, whose ranges admit up to 2.0 m. The
Swarm-robot has no such rule here: its three sensors face 0 and +-45 degrees from the
front edge and do not cover the space straight ahead of its corners, and the same rule
over those three directions collides on most scenarios.

    python benchmarks/reactive_reference.py
    python benchmarks/reactive_reference.py --margin 0.3 --longest 1.5
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401
from mentor_envs.robots import UGV

SUITES = ("train", "validation", "unseen", "unseen-large")
#: Sensor index pairs on the front, left and right edges (docs/navigation.md, sensor order).
_FACING = {0.0: (0, 1), np.pi / 2: (2, 3), -np.pi / 2: (6, 7)}


def reactive_action(obs: np.ndarray, margin: float, longest: float) -> np.ndarray:
    """The rule above for one UGV observation (11 or 15 values)."""
    n = UGV.n_sensors
    sensors, signal, cos_b, sin_b = obs[:n], obs[n], obs[n + 1], obs[n + 2]
    bearing = float(np.arctan2(sin_b, cos_b))
    distance = 1.0 / max(float(signal), 1e-6)
    shortest = UGV.translate_range[0]
    best = None
    for direction, (i, j) in _FACING.items():
        step = min(min(sensors[i], sensors[j]) - margin, longest, distance)
        if step < shortest:
            continue
        gain = np.cos(direction - bearing) * step
        if best is None or gain > best[0]:
            best = (gain, direction, step)
    if abs(bearing) > 0.3 and (best is None or best[0] < 0.5 * min(longest, distance)):
        return np.array([np.clip(bearing, -np.pi / 2, np.pi / 2), shortest], dtype=np.float32)
    if best is None:  # boxed in on three sides: turn left, the shortest step
        return np.array([np.pi / 2, shortest], dtype=np.float32)
    return np.array([best[1], best[2]], dtype=np.float32)


def run_suite(suite: str, margin: float, longest: float) -> dict[str, float]:
    env = gym.make("mentor/UGVNavigation-v0", scenarios=suite, include_pose=False)
    outcomes = {"success": 0, "collision": 0, "timeout": 0}
    performance = []
    for k in range(len(env.unwrapped.scenarios)):
        obs, _ = env.reset(options={"scenario": k})
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(reactive_action(obs, margin, longest))
            done = terminated or truncated
        outcomes["success" if info["is_success"] else "collision" if info["collision"] else "timeout"] += 1
        performance.append(info["performance"])
    env.close()
    n = sum(outcomes.values())
    return {"scenarios": n, **{k: v / n for k, v in outcomes.items()}, "performance": float(np.mean(performance))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--margin", type=float, default=0.4, help="clearance kept ahead, m")
    parser.add_argument("--longest", type=float, default=1.0, help="longest translation, m")
    args = parser.parse_args()
    print(f"UGV, reactive rule (margin {args.margin} m, longest move {args.longest} m), every scenario once")
    print("| suite | scenarios | success | collision | timeout | mean f |")
    print("|---|---|---|---|---|---|")
    for suite in SUITES:
        r = run_suite(suite, args.margin, args.longest)
        print(f"| {suite} | {r['scenarios']} | {r['success']:.2f} | {r['collision']:.2f} | {r['timeout']:.2f} "
              f"| {r['performance']:.3f} |")


if __name__ == "__main__":
    main()
