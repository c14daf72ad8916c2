"""Throw-away probe of the twenty-fifth session (docs/results.md): `tuned-ugv` on a UGV
whose sensor pairs splay outward.

The UGV as it was before this session (every sensor along its edge's normal) with one
change: each edge's two sensors face half a beam width (15 degrees) away from that
edge's normal, outward (the thesis places the pairs, 0.075 m apart, and gives no
direction). The probe made this the built-in UGV (mentor_envs/robots.py), so
``SPLAYED_UGV`` now equals ``UGV`` (checked below) and the rows reproduce on it. The front pair's beams
then cover 0..30 degrees to each side from their mounts and reach the body's sides 0.19 m
ahead instead of 0.42 m; the side pairs' beams reach past the front edge 0.28 m out
instead of 0.61 m. Body, mounts, beams, moves and suites are the UGV's (the suites depend
on the body only).

Runs second_stream.py's main with that robot in the env kwargs: the genetic stage, then
N refinement streams of the first pick (a no-op variant, as the memory probe does).
Usage: python splayed.py dual 0 2 4 6 8"""
import dataclasses
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "refinement-probes-nineteenth"))

from second_stream import main  # noqa: E402

from mentor_envs.robots import UGV  # noqa: E402

SPLAY = 0.5 * UGV.beam_width


def splayed(robot, splay: float):
    """``robot`` with each pair's sensors turned ``splay`` rad apart from their edge's normal."""
    directions = []
    for (mx, my), d in zip(robot.sensor_mounts, robot.sensor_directions):
        # Outward along the edge: the side of the edge's midpoint the mount lies on.
        along = -mx * math.sin(d) + my * math.cos(d)
        directions.append(d + math.copysign(splay, along))
    return dataclasses.replace(robot, sensor_directions=tuple(directions))


#: The UGV of the sessions before: every sensor along its edge's normal.
FACING_UGV = dataclasses.replace(UGV, sensor_directions=(0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, math.pi, math.pi,
                                                         -0.5 * math.pi, -0.5 * math.pi))
SPLAYED_UGV = splayed(FACING_UGV, SPLAY)
assert all(math.isclose(math.remainder(a - b, 2 * math.pi), 0.0, abs_tol=1e-12)
           for a, b in zip(SPLAYED_UGV.sensor_directions, UGV.sensor_directions)), "the built-in UGV changed again"

if __name__ == "__main__":
    schedule, seeds = sys.argv[1], [int(s) for s in sys.argv[2:]]
    for seed in seeds:
        main(schedule, seed, {"robot": SPLAYED_UGV}, {"splay15": {"refinement_episodes": 80}}, 2)
