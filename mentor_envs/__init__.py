"""MENTOR's Gymnasium environments; importing this module registers them.

* ``mentor/UGVNavigation-v0``: the indoor UGV (8 sensors, 12 m arena).
* ``mentor/SwarmNavigation-v0``: the 8 cm x 6 cm Swarm-robot (3 sensors, 5 m arena).

Both have an ``entry_point`` (:class:`NavigationEnv`) and a ``vector_entry_point``
(:class:`NavigationVectorEnv`, built by ``gymnasium.make_vec(id, num_envs=N)``).
See ``docs/navigation.md``.

* ``mentor/SolarExploration-v1``: the energy-autonomy task, a solar-powered UGV exploring
  a campus over a day while keeping its battery above a threshold (single env
  :class:`mentor_envs.solar.env.SolarExplorationEnv`, native vector env
  :class:`mentor_envs.solar.vector_env.SolarExplorationVectorEnv`; ``docs/solar.md``);
  ``mentor/SolarExplorationMO-v1``, the same with MO-Gymnasium's vector reward;
  ``mentor/SolarExploration-v0``, the first version, kept for its models.
"""

from __future__ import annotations

import math

from gymnasium.envs.registration import register, registry

from mentor_envs.layouts import Layout, Scenario, ScenarioSuite, generate_layout, sample_start_goal
from mentor_envs.navigation import NavigationEnv
from mentor_envs.navigation_vector import NavigationVectorEnv
from mentor_envs.robots import SWARM_ROBOT, UGV, RobotSpec, get_robot
from mentor_envs.simulation import TIME_LIMIT

__all__ = [
    "RobotSpec", "UGV", "SWARM_ROBOT", "get_robot",
    "Layout", "Scenario", "ScenarioSuite", "generate_layout", "sample_start_goal",
    "NavigationEnv", "NavigationVectorEnv", "ENV_IDS",
]

ENV_IDS = {"mentor/UGVNavigation-v0": UGV, "mentor/SwarmNavigation-v0": SWARM_ROBOT}


def _backstop_steps(robot: RobotSpec) -> int:
    # Every move that does not end the episode lasts at least min_move_time, so the 50 s
    # limit ends an episode within TIME_LIMIT / min_move_time moves; twice that is a
    # backstop that never cuts an episode the time limit would not.
    return 2 * math.ceil(TIME_LIMIT / robot.min_move_time)


for _env_id, _robot in ENV_IDS.items():
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point="mentor_envs.navigation:NavigationEnv",
            vector_entry_point="mentor_envs.navigation_vector:NavigationVectorEnv",
            max_episode_steps=_backstop_steps(_robot),
            kwargs={"robot": _robot.name},
        )

# The energy-autonomy task (docs/solar.md); its own clock truncates an episode. v0 stays
# registered unchanged so that its models and results replay; new work uses v1.
_SOLAR = {
    "mentor/SolarExploration-v1": ("SolarExplorationEnv", "SolarExplorationVectorEnv"),
    "mentor/SolarExplorationMO-v1": ("SolarExplorationMOEnv", "SolarExplorationMOVectorEnv"),
    "mentor/SolarExploration-v0": ("SolarExplorationV0Env", "SolarExplorationV0VectorEnv"),
}
for _env_id, (_single, _vector) in _SOLAR.items():
    if _env_id not in registry:
        # Gymnasium's passive checker expects a scalar reward; the MO variant's is a vector
        # (MO-Gymnasium's own make turns the checker off the same way).
        register(id=_env_id, entry_point=f"mentor_envs.solar.env:{_single}",
                 vector_entry_point=f"mentor_envs.solar.vector_env:{_vector}", disable_env_checker="MO" in _env_id)
