"""Robots as data: body, sensor mounts, action ranges and speeds.

A :class:`RobotSpec` is everything the simulator needs to know about a robot. Two are
built in, after the thesis (``docs/method.md``):

* :data:`UGV`, a small indoor ground vehicle with eight ultrasonic proximity sensors in
  pairs 0.075 m apart on its four edges.
* :data:`SWARM_ROBOT`, the laboratory's 8 cm x 6 cm swarm robot with three proximity
  sensors on its front edge.

The body frame has ``+x`` along the heading (forward) and ``+y`` to the robot's left;
the pose ``(x, y, heading)`` is the body centre in the arena frame.

Values the thesis does not give are chosen to be realistic and are documented on the
constants (speeds of comparable platforms, sensor ranges of common parts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["RobotSpec", "UGV", "SWARM_ROBOT", "get_robot"]


@dataclass(frozen=True)
class RobotSpec:
    """A rectangular differential-drive robot that moves by rotate-then-translate.

    :param name: short identifier (``"ugv"``, ``"swarm_robot"``). The built-in scenario
        suites are drawn from a seed mixed with it, and their sizes are looked up by it
        (mentor_envs/layouts.py): a variant of a built-in robot that should meet the same
        suites (other sensors, say) keeps its name (``dataclasses.replace`` without
        ``name``).
    :param length: body length along the heading, m.
    :param width: body width, m.
    :param sensor_mounts: ``(x, y)`` of each sensor in the body frame, m (on the body edge).
    :param sensor_directions: direction of each sensor's ray in the body frame, rad.
    :param sensor_range: maximum reading of a proximity sensor, m (readings are clipped to it).
    :param rotate_range: ``(low, high)`` of the rotation action, rad.
    :param translate_range: ``(low, high)`` of the translation action, m.
    :param linear_speed: translation speed, m/s; a move of ``d`` metres takes ``d / linear_speed`` s.
    :param angular_speed: rotation speed, rad/s; a turn of ``a`` rad takes ``|a| / angular_speed`` s.
    :param goal_radius: the episode succeeds when the body centre comes this close to the goal, m.
    :param arena_size: side of the square training arena, m.
    :param unseen_arena_size: side of the square unseen-test arena, m.
    :param start_goal_distance: ``(low, high)`` range of start-goal distances in the suites, m.
    :param obstacle_size: ``(low, high)`` side lengths of the rectangular obstacles in the
        training layouts, m.
    :param min_gap: the smallest free gap the layout generator leaves between obstacles and
        between obstacles and walls, m (wide enough for the robot to pass).
    :param beam_width: full opening angle of each sensor's beam, rad; 0 is a single ray.
    :param beam_rays: rays spread evenly across a beam, from edge to edge (1 when
        ``beam_width`` is 0); a reading is the nearest of its rays' hits.
    """

    name: str
    length: float
    width: float
    sensor_mounts: tuple[tuple[float, float], ...]
    sensor_directions: tuple[float, ...]
    sensor_range: float
    rotate_range: tuple[float, float]
    translate_range: tuple[float, float]
    linear_speed: float
    angular_speed: float
    goal_radius: float
    arena_size: float
    unseen_arena_size: float
    start_goal_distance: tuple[float, float]
    obstacle_size: tuple[float, float]
    min_gap: float
    beam_width: float = 0.0
    beam_rays: int = 1
    _mounts: np.ndarray = field(init=False, repr=False, compare=False)
    _directions: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.sensor_mounts) != len(self.sensor_directions):
            raise ValueError(
                "sensor_mounts and sensor_directions must have the same length, got "
                f"{len(self.sensor_mounts)} and {len(self.sensor_directions)}"
            )
        if len(self.sensor_mounts) == 0:
            raise ValueError("sensor_mounts must hold at least one sensor")
        for arg in ("length", "width", "sensor_range", "linear_speed", "angular_speed",
                    "goal_radius", "arena_size", "unseen_arena_size", "min_gap"):
            value = getattr(self, arg)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{arg} must be a positive finite number, got {value!r}")
        for arg in ("rotate_range", "translate_range", "start_goal_distance", "obstacle_size"):
            low, high = getattr(self, arg)
            if not low < high:
                raise ValueError(f"{arg} must be (low, high) with low < high, got {(low, high)!r}")
        if self.translate_range[0] <= 0:
            raise ValueError(f"translate_range must be positive, got {self.translate_range!r}")
        if not (np.isfinite(self.beam_width) and 0.0 <= self.beam_width < math.pi):
            raise ValueError(f"beam_width must be an angle in [0, pi) rad, got {self.beam_width!r}")
        if not isinstance(self.beam_rays, (int, np.integer)) or self.beam_rays < 1:
            raise ValueError(f"beam_rays must be a positive integer, got {self.beam_rays!r}")
        if (self.beam_width > 0.0) != (self.beam_rays > 1):
            raise ValueError(
                f"beam_rays must be >= 2 for a beam (beam_width > 0) and 1 for a single ray, "
                f"got beam_width={self.beam_width!r}, beam_rays={self.beam_rays!r}"
            )
        object.__setattr__(self, "_mounts", np.asarray(self.sensor_mounts, dtype=np.float64))
        object.__setattr__(self, "_directions", np.asarray(self.sensor_directions, dtype=np.float64))

    @property
    def n_sensors(self) -> int:
        """Number of proximity sensors (the first entries of every observation)."""
        return len(self.sensor_mounts)

    @property
    def mounts(self) -> np.ndarray:
        """Sensor mounts as a read-only ``(n_sensors, 2)`` array, body frame, m."""
        return self._mounts

    @property
    def directions(self) -> np.ndarray:
        """Sensor directions as an ``(n_sensors,)`` array, body frame, rad."""
        return self._directions

    @property
    def ray_offsets(self) -> np.ndarray:
        """Angles of a beam's rays from the sensor's direction, ``(beam_rays,)``, rad."""
        half = 0.5 * self.beam_width
        return np.linspace(-half, half, self.beam_rays) if self.beam_rays > 1 else np.zeros(1)

    @property
    def ray_mounts(self) -> np.ndarray:
        """Mount of every ray, sensor by sensor (``beam_rays`` rows per sensor), ``(S * beam_rays, 2)``."""
        return np.repeat(self._mounts, self.beam_rays, axis=0)

    @property
    def ray_directions(self) -> np.ndarray:
        """Direction of every ray in the body frame, in the order of :attr:`ray_mounts`, rad."""
        return (self._directions[:, None] + self.ray_offsets[None, :]).reshape(-1)

    @property
    def min_move_time(self) -> float:
        """Shortest simulated duration of a move (no rotation, shortest translation), s."""
        return self.translate_range[0] / self.linear_speed

    @property
    def circumradius(self) -> float:
        """Radius of the circle around the body centre that holds the body at any heading, m."""
        return 0.5 * math.hypot(self.length, self.width)


def _edge_pairs(length: float, width: float, spacing: float, splay: float):
    """Eight sensors, two per edge ``spacing`` apart, counter-clockwise from the front;
    each faces ``splay`` rad away from its edge's normal, toward its own end of the edge."""
    a, b, h = 0.5 * length, 0.5 * width, 0.5 * spacing
    mounts = (
        (a, h), (a, -h),        # front edge, facing forward (front-left turned left)
        (h, b), (-h, b),        # left edge, facing left (left-front turned forward)
        (-a, -h), (-a, h),      # rear edge, facing backward (rear-right turned right)
        (-h, -b), (h, -b),      # right edge, facing right (right-rear turned backward)
    )
    half_pi, s = 0.5 * math.pi, splay
    directions = (s, -s, half_pi - s, half_pi + s, math.pi + s, math.pi - s, -half_pi - s, -half_pi + s)
    return mounts, directions


#: Full opening angle of the UGV's beams, rad (below).
_UGV_BEAM = math.radians(30.0)
_UGV_MOUNTS, _UGV_DIRECTIONS = _edge_pairs(length=0.40, width=0.30, spacing=0.075, splay=0.5 * _UGV_BEAM)

#: The thesis's indoor UGV. Body 0.40 m x 0.30 m (a TurtleBot-sized platform); ultrasonic
#: sensors (HC-SR04 class parts read 0.02-4 m) clipped at 4 m; 0.5 m/s and pi/2 rad/s
#: (well inside what such platforms do: TurtleBot 2 0.7 m/s, Pioneer 3-DX 1.2 m/s);
#: goal radius 1 m as in the thesis. Translation 0.1-2 m per move (thesis).
#: Ultrasonic sensors see a cone, not a line (an HC-SR04 is specified for a 15 degree
#: measuring angle either side, about 30 degrees in all): each reading is the nearest of 5
#: rays across a 30 degree beam. Why it matters: the two front rays are 0.075 m apart on
#: a 0.30 m wide body, so single rays miss obstacles ahead of the body's sides, and
#: controllers, evolved or written by hand, drove into them (docs/results.md).
#: The thesis places the pairs 0.075 m apart on each edge and gives no directions. Each
#: sensor faces half a beam width (15 degrees) away from its edge's normal, toward its
#: own end of the edge, as sonar rings fan theirs out, so a pair's two beams cover one
#: 60 degree fan. Why: with both facing along the normal, the front beams reach the
#: body's sides only well ahead of it and the side beams reach past the front edge only
#: far out, so an obstacle corner close in front of either front corner is invisible,
#: and that is where most collisions on the unseen suites were (docs/results.md).
#: Fanned out, the beams reach the body's sides and the space beyond its front corners
#: much closer in.
UGV = RobotSpec(
    name="ugv",
    length=0.40,
    width=0.30,
    sensor_mounts=_UGV_MOUNTS,
    sensor_directions=_UGV_DIRECTIONS,
    sensor_range=4.0,
    rotate_range=(-math.pi, math.pi),
    translate_range=(0.1, 2.0),
    linear_speed=0.5,
    angular_speed=0.5 * math.pi,
    goal_radius=1.0,
    arena_size=12.0,
    unseen_arena_size=12.0,
    start_goal_distance=(4.0, 9.0),
    obstacle_size=(0.4, 1.6),
    min_gap=0.5,
    beam_width=_UGV_BEAM,
    beam_rays=5,
)

#: The thesis's swarm robot: 8 cm x 6 cm, three proximity sensors on the front edge
#: (centre and both corners, facing -45, 0 and +45 degrees) read up to 0.5 m;
#: 0.1 m/s and pi rad/s (an e-puck-sized robot does 0.13 m/s and about 4.8 rad/s).
#: Translation 0.01-0.08 m per move (the thesis's "0.01cm to 0.08cm" is read as metres, as
#: in the body size). Training arena 5 m, unseen 4 m. The goal radius is the UGV's 1 m
#: scaled by the arena ratio 5/12 and rounded: 0.4 m; start-goal distances and obstacle
#: sizes scale the same way. Infrared proximity sensors emit a cone too (an e-puck's
#: cover about 30 degrees each): each reading is the nearest of 3 rays over 30 degrees,
#: so the three sensors see -60..+60 degrees instead of three lines 45 degrees apart, which
#: generalised better to the unseen layouts (docs/results.md). The thesis gives no
#: directions for the three sensors; corner sensors at +-45 degrees did better than at
#: +-30 degrees (beams that meet, -45..45) on the unseen suites (docs/results.md).
SWARM_ROBOT = RobotSpec(
    name="swarm_robot",
    length=0.08,
    width=0.06,
    sensor_mounts=((0.04, 0.03), (0.04, 0.0), (0.04, -0.03)),
    sensor_directions=(0.25 * math.pi, 0.0, -0.25 * math.pi),
    sensor_range=0.5,
    rotate_range=(-math.pi, math.pi),
    translate_range=(0.01, 0.08),
    linear_speed=0.1,
    angular_speed=math.pi,
    goal_radius=0.4,
    arena_size=5.0,
    unseen_arena_size=4.0,
    start_goal_distance=(1.5, 3.5),
    obstacle_size=(0.2, 0.8),
    min_gap=0.15,
    beam_width=math.radians(30.0),
    beam_rays=3,
)

_ROBOTS = {"ugv": UGV, "swarm_robot": SWARM_ROBOT, "swarm": SWARM_ROBOT}


def get_robot(robot: RobotSpec | str) -> RobotSpec:
    """Return ``robot`` itself or the built-in robot of that name (``"ugv"``, ``"swarm_robot"``)."""
    if isinstance(robot, RobotSpec):
        return robot
    if isinstance(robot, str) and robot.lower() in _ROBOTS:
        return _ROBOTS[robot.lower()]
    raise ValueError(f"robot must be a RobotSpec or one of {sorted(_ROBOTS)}, got {robot!r}")


def with_action_ranges(
    robot: RobotSpec,
    rotate_range: tuple[float, float] | None = None,
    translate_range: tuple[float, float] | None = None,
) -> RobotSpec:
    """``robot`` with other action ranges (``None`` keeps the robot's own).

    Narrower moves than the thesis's (rotation +-pi, translation up to 2.0 m / 0.08 m)
    help evolved controllers generalise (the tuned presets' +-pi/2 and half the longest
    translation: docs/results.md). Layouts and suites do not depend on the
    action ranges, so the built-in suites stay the same.
    """
    changes = {}
    for name, value in (("rotate_range", rotate_range), ("translate_range", translate_range)):
        if value is None:
            continue
        try:
            low, high = (float(v) for v in value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a pair (low, high) of numbers, got {value!r}") from None
        if not (np.isfinite(low) and np.isfinite(high)):
            raise ValueError(f"{name} must be finite, got {value!r}")
        changes[name] = (low, high)
    return replace(robot, **changes) if changes else robot
