"""The solar exploration task for N robots in lockstep, one array simulator for all."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mentor_envs.actions import checked_actions
from mentor_envs.navigation import scenario_option
from mentor_envs.rendering import RendererOwner
from mentor_envs.solar.campus import CampusSuite
from mentor_envs.solar.env import RENDER_FPS, REWARD_COMPONENTS, V0_SUITES, V1_SUITES, draw_noise, make_params
from mentor_envs.solar.rendering import SolarRenderer
from mentor_envs.solar.robot import SOLAR_UGV
from mentor_envs.solar.simulation import SolarSimulator
from mentor_envs.solar.task import INFO_KEYS, V0_OPTIONS, action_space, resolve_campus_suite
from mentor_envs.vector_args import AUTORESET_MODES, checked_reset_mask, checked_vector_args

__all__ = ["SolarExplorationVectorEnv", "SolarExplorationV0VectorEnv", "SolarExplorationMOVectorEnv"]


class SolarExplorationVectorEnv(RendererOwner, VectorEnv):
    """``num_envs`` copies of :class:`~mentor_envs.solar.env.SolarExplorationEnv` as one batch.

    Sub-env ``i`` computes exactly what a single env computes when seeded as Gymnasium's
    ``SyncVectorEnv`` seeds its sub-envs: ``reset(seed=s)`` seeds sub-env ``i`` with
    ``s + i``, and each sub-env keeps its own generator for its scenario draws and its
    measurement noise. Spaces, rewards, episode end and ``info`` keys are the single
    env's; ``info`` is Gymnasium's dict of ``(N,)`` arrays, ``info["_" + key]`` marking the
    sub-envs that were simulated (or reset) on this call.

    ``reset`` options: ``"scenario"`` (``(N,)`` integer array) and ``"reset_mask"``
    (``(N,)`` bool array, reset only these sub-envs). Autoreset modes: ``NEXT_STEP``
    (default) and ``DISABLED`` (an ended sub-env is frozen and not simulated until reset
    through ``reset_mask``), as in the navigation vector env.

    :param num_envs: number of sub-envs ``N``.
    :param render_mode: ``None`` or ``"rgb_array"`` (``render()`` returns one frame per
        sub-env in ``render_envs``).
    :param render_envs: the sub-envs drawn, default the first.

    The other keyword arguments are the single env's.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS, "autoreset_mode": AutoresetMode.NEXT_STEP,
                "autoreset_modes": AUTORESET_MODES}
    #: The suite names ``scenarios`` accepts (the single env's).
    suite_names = V1_SUITES

    def __init__(self, num_envs: int = 1, scenarios: CampusSuite | str = "train", decision_s: float = 120.0,
                 episode_hours: float = 24.0, k_task: float = 1.0, k_map: float = 0.05,
                 success_completion: float = 0.5, task_cell_m: float = 2.0, task_done: float = 0.9,
                 belief_memory_s: float = 3600.0, battery=None, belief: dict | None = None,
                 steering: str = "target", target_terms: bool = True, pose_terms: bool = False,
                 belief_terms: bool = False, near_field_m: float = 20.0, turning_room: bool = True,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, render_mode: str | None = None,
                 render_envs: tuple[int, ...] = (0,), max_episode_steps: int | None = None) -> None:
        mode = checked_vector_args(num_envs, autoreset_mode)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if max_episode_steps is not None:
            raise ValueError("max_episode_steps must be None: the env's own clock ends episodes (episode_hours)")
        self.params = make_params(decision_s=decision_s, episode_hours=episode_hours, k_task=k_task, k_map=k_map,
                                  success_completion=success_completion, task_cell_m=task_cell_m,
                                  task_done=task_done, belief_memory_s=belief_memory_s, battery=battery,
                                  belief=belief, steering=steering, target_terms=target_terms,
                                  pose_terms=pose_terms, belief_terms=belief_terms, near_field_m=near_field_m,
                                  turning_room=turning_room)
        self.num_envs = int(num_envs)
        self.robot = SOLAR_UGV
        self.scenarios = resolve_campus_suite(scenarios, self.suite_names)
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.render_envs = tuple(int(i) for i in render_envs)
        n = self.num_envs
        self._sim = SolarSimulator(self.robot, self.scenarios, n, self.params)
        self.single_observation_space = self._sim.obs_space
        self.single_action_space = action_space(self.robot)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self._rngs: list[np.random.Generator] | None = None
        self._obs = np.zeros((n, self.single_observation_space.shape[0]), dtype=np.float32)
        self._terminated = np.zeros(n, dtype=bool)
        self._truncated = np.zeros(n, dtype=bool)
        self._ended = np.ones(n, dtype=bool)
        self._paths: dict[int, list[tuple[float, float]]] = {}
        self._renderer: SolarRenderer | None = None

    @property
    def episode_steps(self) -> int:
        return self._sim.n_steps

    # -- reset -------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        n = self.num_envs
        if seed is not None:
            seeds = [seed + i for i in range(n)] if isinstance(seed, int) else list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed must be an int or a list of {n} ints, got {seed!r}")
            self._rngs = [seeding.np_random(int(s))[0] for s in seeds]
        elif self._rngs is None:
            self._rngs = [seeding.np_random(None)[0] for _ in range(n)]
        options = options or {}
        mask = checked_reset_mask(options, n)
        scenario = None
        if options.get("scenario") is not None:
            scenario = scenario_option(options["scenario"], len(self.scenarios), (n,))
        self._reset_envs(mask, scenario)
        info = self._info(mask)
        info["scenario"], info["_scenario"] = np.where(mask, self._sim.scenario, 0), mask.copy()
        return self._obs.copy(), info

    def _reset_envs(self, mask: np.ndarray, scenario: np.ndarray | None) -> None:
        rows = np.flatnonzero(mask)
        if len(rows) == 0:
            return
        chosen = np.empty(len(rows), dtype=np.int64)
        noise = np.empty((len(rows), self._sim.n_steps + 1))
        for k, i in enumerate(rows):  # each sub-env draws from its own generator, as a single env
            rng = self._rngs[i]
            chosen[k] = int(rng.integers(len(self.scenarios))) if scenario is None else int(scenario[i])
            noise[k] = draw_noise(rng, self._sim.n_steps)
        idx = slice(None) if len(rows) == self.num_envs else rows
        self._sim.reset(idx, chosen, noise)
        self._obs[idx] = self._sim.observe(idx)
        self._terminated[idx] = False
        self._truncated[idx] = False
        self._ended[idx] = False
        for i in self.render_envs if self.render_mode else ():
            if mask[i]:
                self._paths[i] = [(float(self._sim.x[i]), float(self._sim.y[i]))]

    def _info(self, mask: np.ndarray) -> dict[str, Any]:
        values = self._sim.info(slice(None))
        info: dict[str, Any] = {}
        for key in INFO_KEYS:
            v = values[key]
            info[key] = np.where(mask, v, np.zeros((), dtype=v.dtype))
            info["_" + key] = mask.copy()
        return info

    # -- step --------------------------------------------------------------------------------
    def step(self, actions):
        n = self.num_envs
        actions = checked_actions(self.single_action_space, actions, n)
        rewards = np.zeros((n, *self._reward_shape), dtype=np.float64)
        again = np.zeros(n, dtype=bool)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP and self._ended.any():
            again = self._ended.copy()
            self._reset_envs(again, None)
        active = ~self._ended & ~again
        if active.any():
            idx = slice(None) if active.all() else np.flatnonzero(active)
            out = self._sim.step(idx, actions[idx])
            self._obs[idx] = out["obs"]
            rewards[idx] = self._rewards(out)
            self._terminated[idx], self._truncated[idx] = out["terminated"], out["truncated"]
            self._ended[idx] = out["terminated"] | out["truncated"]
        for i in self.render_envs if self.render_mode else ():
            if active[i] and i in self._paths:
                self._paths[i].append((float(self._sim.x[i]), float(self._sim.y[i])))
        info = self._info(active | again)
        if again.any():
            info["scenario"], info["_scenario"] = np.where(again, self._sim.scenario, 0), again
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            return self._obs.copy(), rewards, self._terminated & active, self._truncated & active, info
        return self._obs.copy(), rewards, self._terminated.copy(), self._truncated.copy(), info

    _reward_shape: tuple[int, ...] = ()

    def _rewards(self, out) -> np.ndarray:
        """The stepped sub-envs' rewards from the simulator's step: the scalar ones."""
        return out["reward"]

    # -- rendering ------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            return None
        renderer = self._renderer_for(SolarRenderer)
        return tuple(renderer.draw(self._sim, i, self._paths.get(i, [])) for i in self.render_envs)

    def close_extras(self, **kwargs: Any) -> None:
        self._close_renderer()


class SolarExplorationV0VectorEnv(SolarExplorationVectorEnv):
    """The vector env of ``mentor/SolarExploration-v0``: v0's settings and train suite, as
    :class:`~mentor_envs.solar.env.SolarExplorationV0Env`."""

    suite_names = V0_SUITES

    def __init__(self, num_envs: int = 1, scenarios: CampusSuite | str = "train", **kwargs) -> None:
        super().__init__(num_envs, scenarios, **{**V0_OPTIONS, **kwargs})


class SolarExplorationMOVectorEnv(SolarExplorationVectorEnv):
    """The vector env of ``mentor/SolarExplorationMO-v1``: rewards ``(N, 2)`` (float32 values), the
    components :data:`~mentor_envs.solar.env.REWARD_COMPONENTS` of
    :class:`~mentor_envs.solar.env.SolarExplorationMOEnv`."""

    reward_dim = len(REWARD_COMPONENTS)
    _reward_shape = (len(REWARD_COMPONENTS),)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.single_reward_space = spaces.Box(-1.0, 1.0, shape=(self.reward_dim,), dtype=np.float32)
        self.reward_space = batch_space(self.single_reward_space, self.num_envs)

    def _rewards(self, out) -> np.ndarray:
        # float32 values, as the single env's reward vector holds.
        return np.stack([out["task_reward"], out["map_reward"]], axis=1).astype(np.float32)
