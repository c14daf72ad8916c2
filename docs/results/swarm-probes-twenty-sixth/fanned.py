"""Throw-away probe of the twenty-sixth session (docs/results.md): `tuned-swarm` on a
Swarm-robot whose corner sensors face another direction.

The built-in Swarm-robot's corner sensors face +-45 degrees; with beams 30 degrees wide
(3 rays) the three sensors see -60..-30, -15..15 and 30..60 degrees, and no ray looks
between 15 and 30 degrees either way. The thesis places the three sensors on the front
edge and gives no directions. Here the corner sensors face +-ANGLE degrees instead; body,
mounts, beams, moves and suites are unchanged (the suites depend on the body only).

Each run is benchmarks/generalization.py's ``run_one`` (the tuned preset, 50
generations, the same assessment), with the robot registered under a name so that the
env kwargs stay JSON. Prints one JSON row a run; ``--out DIR`` keeps the run directories.
Usage: python fanned.py --angle 30 --out /tmp/s30 dual 0 1 2
"""
import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))

from generalization import run_one  # noqa: E402

from mentor_envs import robots  # noqa: E402
from mentor_trainer.config import PRESET_ENV_KWARGS  # noqa: E402


def corner_robot(angle_deg: float) -> robots.RobotSpec:
    """The Swarm-robot with its corner sensors facing +-``angle_deg`` (left corner +).

    It keeps the name ``"swarm_robot"``: the built-in suites are drawn from a seed mixed
    with the robot's name (mentor_envs/layouts.py), so another name would be other suites."""
    a = math.radians(angle_deg)
    return dataclasses.replace(robots.SWARM_ROBOT, sensor_directions=(a, 0.0, -a))


def register(angle_deg: float) -> str:
    """Register the robot under a key of its own (its ``name`` stays the Swarm-robot's)."""
    key = f"swarm_robot_corners{angle_deg:g}"
    robots._ROBOTS[key] = corner_robot(angle_deg)  # a probe: the registry has no public hook
    return key


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--angle", type=float, required=True, help="corner sensors' direction, degrees")
    parser.add_argument("--out", type=Path)
    parser.add_argument("schedule", choices=["single", "dual"])
    parser.add_argument("seeds", type=int, nargs="+")
    args = parser.parse_args()
    torch.set_num_threads(1)
    name = register(args.angle)
    env_kwargs = dict(PRESET_ENV_KWARGS["tuned-swarm"], robot=name)
    for seed in args.seeds:
        row = run_one("swarm", args.schedule, seed, None, args.out, env_kwargs, "tuned", {"n_workers": 1})
        row["angle"] = args.angle
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
