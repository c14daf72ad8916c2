"""The navigation task for N robots in lockstep, one array simulator for all of them."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mentor_envs.actions import checked_actions
from mentor_envs.layouts import ScenarioSuite
from mentor_envs.navigation import NavigationEnv, check_sensor_noise, check_time_limit, scenario_option
from mentor_envs.rendering import NavigationRenderer, RendererOwner
from mentor_envs.robots import RobotSpec, get_robot, with_action_ranges
from mentor_envs.simulation import TIME_LIMIT, BatchSimulator, action_space, check_sensor_memory, observation_space, resolve_suite
from mentor_envs.vector_args import AUTORESET_MODES, checked_reset_mask, checked_vector_args

__all__ = ["NavigationVectorEnv"]

END_KEYS = ("performance", "final_distance", "time_used", "collision")


class NavigationVectorEnv(RendererOwner, VectorEnv):
    """``num_envs`` copies of :class:`NavigationEnv` simulated as one batch.

    Sub-env ``i`` computes exactly what a :class:`NavigationEnv` on the same scenario
    computes (same floats, same flags, same ``info``); the spaces, rewards, episode end
    and ``info`` keys are those documented there. ``info`` follows Gymnasium's
    dict-of-arrays convention: ``info[key]`` is an ``(N,)`` array and ``info["_" + key]``
    marks the sub-envs it holds for. ``is_success`` is set for every sub-env that moved;
    ``performance``, ``final_distance``, ``time_used`` and ``collision`` for those whose
    episode ended on this step.

    ``reset(seed=None, options=None)`` seeds:

    * an int ``s``: one generator, seeded with ``s``, draws the scenarios and the sensor
      noise of all sub-envs (what training runs; the draws of a sub-env depend on the others).
    * a list of ``N`` ints: sub-env ``i`` gets its own generator, seeded with ``seed[i]``,
      and draws exactly what a :class:`NavigationEnv` reset with ``seed=seed[i]`` draws
      (its scenario, unless given, and its noise), as Gymnasium's ``SyncVectorEnv`` would.
    * ``None``: the generators go on (one, or one per sub-env, as last seeded).

    ``reset`` options:

    * ``"scenario"``: ``(N,)`` integer array, sub-env ``i`` runs scenario ``scenario[i]``
      of the suite; without it scenarios are drawn from the generators seeded above.
    * ``"reset_mask"``: ``(N,)`` bool array, reset only these sub-envs (the others keep
      their state and return their current observation).

    Autoreset modes:

    * ``NEXT_STEP`` (default, Gymnasium's): the step after an episode ends resets that
      sub-env to a scenario drawn from its generator, ignoring its action (reward 0, flags
      False).
    * ``DISABLED``: a sub-env whose episode ended is frozen, not simulated at all, until
      reset through ``reset_mask``: its action is ignored, its reward is 0, its
      ``terminated`` / ``truncated`` stay as they ended and its observation is unchanged.
      Only the active robots are simulated, so frozen ones cost nothing.

    :param num_envs: number of sub-envs ``N``.
    :param robot: ``"ugv"``, ``"swarm_robot"`` or a :class:`RobotSpec` (set by the id).
    :param rotate_range, translate_range: the actions' ranges instead of the robot's, as
        in :class:`~mentor_envs.navigation.NavigationEnv`.
    :param scenarios: a built-in suite's name (``"train"``, ``"train-large"``, ``"validation"``, ``"unseen"``,
        ``"unseen-large"``) or a :class:`ScenarioSuite`.
    :param sensor_noise: standard deviation (m) of Gaussian noise on each reading.
    :param include_pose: append the pose (4 values) to the observation.
    :param time_limit: simulated seconds per episode.
    :param max_episode_steps: a backstop on moves per episode (``make_vec`` passes the
        registered one); the time limit ends episodes long before it.
    :param autoreset_mode: ``AutoresetMode.NEXT_STEP`` or ``AutoresetMode.DISABLED``.
    :param render_mode: ``None`` or ``"rgb_array"`` (``render()`` returns a tuple with
        one frame per sub-env in ``render_envs``).
    :param render_envs: the sub-envs drawn by ``render()``, default the first.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": NavigationEnv.metadata["render_fps"],
                "autoreset_mode": AutoresetMode.NEXT_STEP, "autoreset_modes": AUTORESET_MODES}

    def __init__(
        self,
        num_envs: int = 1,
        robot: RobotSpec | str = "ugv",
        scenarios: ScenarioSuite | str = "train",
        sensor_noise: float = 0.0,
        include_pose: bool = True,
        time_limit: float = TIME_LIMIT,
        rotate_range: tuple[float, float] | None = None,
        translate_range: tuple[float, float] | None = None,
        sensor_memory: int = 0,
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        render_envs: tuple[int, ...] = (0,),
    ) -> None:
        mode = checked_vector_args(num_envs, autoreset_mode)
        if max_episode_steps is not None and (int(max_episode_steps) != max_episode_steps or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps must be a positive integer or None, got {max_episode_steps!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.robot = with_action_ranges(get_robot(robot), rotate_range, translate_range)
        self.scenarios = resolve_suite(scenarios, self.robot)
        self.sensor_noise = check_sensor_noise(sensor_noise)
        self.include_pose = bool(include_pose)
        self.time_limit = check_time_limit(time_limit)
        self.sensor_memory = check_sensor_memory(sensor_memory)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.render_envs = tuple(int(i) for i in render_envs)

        self.single_observation_space = observation_space(self.robot, self.include_pose, self.sensor_memory)
        self.single_action_space = action_space(self.robot)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

        n = self.num_envs
        self._sim = BatchSimulator(self.robot, self.scenarios, n, self.sensor_noise,
                                   self.include_pose, self.time_limit, self.sensor_memory)
        self._obs = np.zeros((n, self.single_observation_space.shape[0]), dtype=np.float32)
        self._terminated = np.zeros(n, dtype=bool)
        self._truncated = np.zeros(n, dtype=bool)
        self._ended = np.ones(n, dtype=bool)  # no episode running until reset
        self._steps = np.zeros(n, dtype=np.int64)
        self._rngs: list[np.random.Generator] | None = None  # one per sub-env once seeded with a list
        self._paths: dict[int, list[tuple[float, float]]] = {}
        self._renderer: NavigationRenderer | None = None

    @property
    def sensor_entries(self) -> int:
        """How many leading entries of a sub-env's observation are sensor distances."""
        return self.robot.n_sensors * (1 + self.sensor_memory)

    # -- reset -------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        n = self.num_envs
        if seed is None or isinstance(seed, int):
            super().reset(seed=seed)
            if seed is not None:
                self._rngs = None
        else:
            seeds = list(seed)
            if len(seeds) != n or not all(isinstance(s, (int, np.integer)) for s in seeds):
                raise ValueError(f"seed must be an int or a list of {n} ints, got {seed!r}")
            self._rngs = [seeding.np_random(int(s))[0] for s in seeds]
        options = options or {}
        mask = checked_reset_mask(options, n)
        if options.get("scenario") is not None:
            scenario = scenario_option(options["scenario"], len(self.scenarios), (n,))
        else:
            scenario = self._draw_scenarios(mask)
        self._reset_envs(mask, scenario)
        info = {"scenario": np.where(mask, self._sim.scenario, 0), "_scenario": mask.copy()}
        return self._obs.copy(), info

    def _draw_scenarios(self, mask: np.ndarray) -> np.ndarray:
        """Scenarios for the sub-envs of ``mask`` (``(N,)``; the others' entries are unused)."""
        if self._rngs is None:
            return self.np_random.integers(len(self.scenarios), size=self.num_envs)
        scenario = np.zeros(self.num_envs, dtype=np.int64)
        for i in np.flatnonzero(mask):  # each from its sub-env's generator, as a single env draws it
            scenario[i] = int(self._rngs[i].integers(len(self.scenarios)))
        return scenario

    def _observe(self, idx) -> np.ndarray:
        rng = self.np_random if self._rngs is None else [self._rngs[i] for i in np.arange(self.num_envs)[idx]]
        return self._sim.observe(idx, rng)

    def _reset_envs(self, mask: np.ndarray, scenario: np.ndarray) -> None:
        idx = slice(None) if mask.all() else np.flatnonzero(mask)
        if isinstance(idx, np.ndarray) and len(idx) == 0:
            return
        self._sim.reset(idx, scenario[idx])
        self._obs[idx] = self._observe(idx)
        self._terminated[idx] = False
        self._truncated[idx] = False
        self._ended[idx] = False
        self._steps[idx] = 0
        for i in self.render_envs if self.render_mode else ():
            if mask[i]:
                self._paths[i] = [(float(self._sim.x[i]), float(self._sim.y[i]))]

    # -- step --------------------------------------------------------------------------------
    def step(self, actions):
        n = self.num_envs
        actions = checked_actions(self.single_action_space, actions, n)
        rewards = np.zeros(n, dtype=np.float64)
        info: dict[str, Any] = {}
        if self.autoreset_mode == AutoresetMode.NEXT_STEP and self._ended.any():
            again = self._ended.copy()
            self._reset_envs(again, self._draw_scenarios(again))
            info["scenario"], info["_scenario"] = np.where(again, self._sim.scenario, 0), again
            active = ~again
        else:
            active = ~self._ended
        self._advance(active, actions, rewards, info)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            return self._obs.copy(), rewards, self._terminated & active, self._truncated & active, info
        return self._obs.copy(), rewards, self._terminated.copy(), self._truncated.copy(), info

    def _advance(self, active: np.ndarray, actions: np.ndarray, rewards: np.ndarray, info: dict) -> None:
        """Simulate the active sub-envs only (a slice when all are, so nothing is copied)."""
        n = self.num_envs
        idx = slice(None) if active.all() else np.flatnonzero(active)
        if not active.any():  # nothing to simulate; the info keys are there all the same
            for key in ("is_success",) + END_KEYS:
                info[key] = np.zeros(n, dtype=np.float64 if key in END_KEYS[:3] else bool)
                info["_" + key] = np.zeros(n, dtype=bool)
            return
        out = self._sim.step(idx, actions[idx])
        self._obs[idx] = self._observe(idx)
        rewards[idx] = out["reward"]
        self._steps[idx] += 1
        terminated = out["success"] | out["collision"]
        truncated = out["truncated"]
        if self.max_episode_steps is not None:
            truncated = truncated | (~terminated & (self._steps[idx] >= self.max_episode_steps))
        self._terminated[idx], self._truncated[idx] = terminated, truncated
        ended = np.zeros(n, dtype=bool)
        ended[idx] = terminated | truncated
        self._ended |= ended
        success = np.zeros(n, dtype=bool)
        success[idx] = out["success"]
        info["is_success"], info["_is_success"] = success, active.copy()
        values = {"performance": out["performance"], "final_distance": out["distance"],
                  "time_used": out["time"], "collision": out["collision"]}
        for key in END_KEYS:
            full = np.zeros(n, dtype=values[key].dtype)
            full[idx] = values[key]
            info[key] = np.where(ended, full, np.zeros((), dtype=full.dtype))
            info["_" + key] = ended
        for i in self.render_envs if self.render_mode else ():
            if active[i] and i in self._paths:
                self._paths[i].append((float(self._sim.x[i]), float(self._sim.y[i])))

    # -- rendering ------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            return None
        renderer = self._renderer_for(NavigationRenderer)
        frames = []
        sim = self._sim
        for i in self.render_envs:
            scenario = self.scenarios[int(sim.scenario[i])]
            frames.append(renderer.draw(scenario.layout, self.robot,
                                        (sim.x[i], sim.y[i], sim.heading[i]), sim.readings[i],
                                        scenario.start, scenario.goal, self._paths.get(i, [])))
        return tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        self._close_renderer()
