"""Throw-away probe of the twenty-sixth session (docs/results.md): how much of the space a
Swarm-robot's move sweeps its beams saw before the move.

For corner sensors facing +-ANGLE degrees (the built-in robot: 45), and each turn of a
move (the tuned preset's moves: a turn of at most 90 degrees either way, then the longest
translation, 0.04 m), samples the points that the body covers during the translation,
ahead of its front edge as it stood before the move (what the move can run into: the
simulator does not sweep the turn itself), and counts the share that lies inside some
sensor's beam (the sector of its 30 degrees, up to the 0.5 m range) as the sensors stood
before the move. Prints, per angle, the share over turns of 0, 15, 25, 35, 45 and 60
degrees (the table is symmetric) and its mean over turns up to 60 degrees.
Usage: python coverage.py 45 30 15
"""
import math
import sys

import numpy as np

from mentor_envs.robots import SWARM_ROBOT

A, B = 0.5 * SWARM_ROBOT.length, 0.5 * SWARM_ROBOT.width
HALF_BEAM = 0.5 * SWARM_ROBOT.beam_width
GRID = 0.0005


def inside_body(px: np.ndarray, py: np.ndarray, x: float, y: float, heading: float) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    u = c * (px - x) + s * (py - y)
    v = -s * (px - x) + c * (py - y)
    return (np.abs(u) <= A) & (np.abs(v) <= B)


def seen(px: np.ndarray, py: np.ndarray, directions: tuple[float, ...]) -> np.ndarray:
    out = np.zeros(px.shape, dtype=bool)
    for (mx, my), d in zip(SWARM_ROBOT.sensor_mounts, directions):
        dx, dy = px - mx, py - my
        bearing = np.arctan2(dy, dx) - d
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        out |= (np.abs(bearing) <= HALF_BEAM) & (np.hypot(dx, dy) <= SWARM_ROBOT.sensor_range)
    return out


def share_seen(turn_deg: float, angle_deg: float, translate: float = 0.04) -> float:
    a = math.radians(angle_deg)
    directions = (a, 0.0, -a)
    h = math.radians(turn_deg)
    xs = np.arange(-0.1, 0.15, GRID)
    px, py = np.meshgrid(xs, xs)
    # The simulator turns in place, then translates along the new heading.
    swept = np.zeros(px.shape, dtype=bool)
    for t in np.linspace(0.0, translate, 17):
        swept |= inside_body(px, py, t * math.cos(h), t * math.sin(h), h)
    new = swept & ~inside_body(px, py, 0.0, 0.0, 0.0) & (px > A)
    return float(seen(px[new], py[new], directions).mean())


def main() -> None:
    angles = [float(a) for a in sys.argv[1:]] or [45.0, 30.0]
    turns = [0, 15, 25, 35, 45, 60]
    print("| corner sensors | " + " | ".join(f"turn {t}" for t in turns) + " | mean over -60..60 |")
    print("|---" * (len(turns) + 2) + "|")
    for angle in angles:
        shares = [share_seen(t, angle) for t in turns]
        mean = np.mean([share_seen(t, angle) for t in range(-60, 61, 5)])
        print(f"| +-{angle:g} deg | " + " | ".join(f"{s:.2f}" for s in shares) + f" | {mean:.2f} |")


if __name__ == "__main__":
    main()
