"""Envs that fail the way a worker does in the field, for the fault tests of every backend.

Registered on import: ``tests/ExitingCartPole-v0`` and ``tests/RaisingCartPole-v0``.
"""

import os
from pathlib import Path

import gymnasium as gym
from gymnasium.envs.classic_control.cartpole import CartPoleEnv


class ExitingCartPole(CartPoleEnv):
    """CartPole whose process exits (as a killed one would) at an episode's 20th step in a
    worker (a process other than ``driver_pid``), ``exits`` times in all (a file in
    ``folder`` per exit), once the workers have reset ``start_after`` episodes (counted in
    a file of ``folder``); in the driver process it is plain CartPole."""

    def __init__(self, folder: str, exits: int, driver_pid: int, start_after: int = 0, render_mode=None):
        super().__init__(render_mode=render_mode)
        self.folder, self.exits, self.driver_pid, self.start_after = Path(folder), exits, driver_pid, start_after
        self.steps = 0

    def _in_worker(self) -> bool:
        return os.getpid() != self.driver_pid

    def reset(self, *, seed=None, options=None):
        self.steps = 0
        if self._in_worker() and self.start_after:
            with open(self.folder / "resets", "ab") as counter:
                counter.write(b".")
        return super().reset(seed=seed, options=options)

    def step(self, action):
        self.steps += 1
        if self.steps == 20 and self._in_worker():
            counter = self.folder / "resets"
            if not self.start_after or (counter.exists() and counter.stat().st_size > self.start_after):
                for k in range(self.exits):
                    try:
                        os.close(os.open(self.folder / f"exit-{k}", os.O_CREAT | os.O_EXCL))
                    except FileExistsError:
                        continue
                    os._exit(1)
        return super().step(action)


class RaisingCartPole(CartPoleEnv):
    def step(self, action):
        raise ValueError("the cart left the track")


def exits(folder: Path) -> list[str]:
    """The exits that happened, by file name."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("exit-"))


gym.register("tests/ExitingCartPole-v0", entry_point=f"{__name__}:ExitingCartPole", max_episode_steps=500)
gym.register("tests/RaisingCartPole-v0", entry_point=f"{__name__}:RaisingCartPole", max_episode_steps=500)
