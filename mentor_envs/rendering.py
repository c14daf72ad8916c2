"""pygame drawing shared by the navigation envs (``rgb_array`` and ``human``).

pygame is imported only when something is drawn; without it a
:class:`gymnasium.error.DependencyNotInstalled` says how to install it. ``rgb_array``
draws on an off-screen surface and needs no display, so it works headless.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

from mentor_envs.layouts import Layout
from mentor_envs.robots import RobotSpec

__all__ = ["NavigationRenderer", "RendererOwner"]

def present(renderer: Any, surf: Any, size: tuple[int, int]) -> np.ndarray | None:
    """Show ``surf`` in ``renderer``'s window (``human``, opened on first use, at its
    ``render_fps``) and return None, or return it as an ``[H, W, 3]`` uint8 array
    (``rgb_array``). ``renderer`` holds ``render_mode``, ``render_fps``, ``window`` and ``clock``."""
    pygame = import_pygame()
    if renderer.render_mode == "human":
        if renderer.window is None:
            pygame.init()
            pygame.display.init()
            renderer.window = pygame.display.set_mode(size)
            renderer.clock = pygame.time.Clock()
        renderer.window.blit(surf, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        renderer.clock.tick(renderer.render_fps)
        return None
    return np.transpose(np.array(pygame.surfarray.pixels3d(surf)), axes=(1, 0, 2)).copy()


class RendererOwner:
    """What an env that draws with pygame shares: its renderer is made on the first
    ``render``, closed with the env, and left out when the env is pickled (pygame surfaces
    do not pickle; it is made again on demand)."""

    _renderer: Any = None

    def _renderer_for(self, make: Callable[[str, int], Any]) -> Any:
        """The renderer, made by ``make(render_mode, render_fps)`` the first time."""
        if self._renderer is None:
            self._renderer = make(self.render_mode, self.metadata["render_fps"])
        return self._renderer

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state


WINDOW_PIXELS = 600
BACKGROUND = (250, 250, 245)
WALL = (40, 40, 40)
OBSTACLE = (120, 120, 130)
START = (40, 160, 60)
GOAL = (210, 50, 50)
PATH = (40, 90, 200)
ROBOT = (255, 170, 0)
RAY = (230, 60, 160)


def import_pygame():
    """pygame, or a :class:`gymnasium.error.DependencyNotInstalled` that says how to install it."""
    try:
        import pygame
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise DependencyNotInstalled(
            'pygame is not installed, run `pip install "pygame-ce"` (or `pip install "gymnasium[classic-control]"`)'
        ) from e
    return pygame


class NavigationRenderer:
    """Draws one robot's scene: arena, obstacles, start, goal, path, body and sensor rays.

    :param render_mode: ``"rgb_array"`` (returns frames) or ``"human"`` (a window).
    :param render_fps: frames per second in ``human`` mode.
    """

    def __init__(self, render_mode: str, render_fps: int) -> None:
        self.render_mode = render_mode
        self.render_fps = render_fps
        self.pygame = import_pygame()
        self.window = None
        self.clock = None

    def draw(self, layout: Layout, robot: RobotSpec, pose: Sequence[float], readings: np.ndarray,
             start: Sequence[float], goal: Sequence[float], path: Sequence[Sequence[float]]):
        """Draw a frame; returns an ``(H, W, 3)`` uint8 array in ``rgb_array`` mode."""
        pygame = self.pygame
        w, h = layout.arena_size
        scale = WINDOW_PIXELS / max(w, h)
        size = (int(round(w * scale)), int(round(h * scale)))

        def px(x: float, y: float) -> tuple[int, int]:
            return int(round(x * scale)), int(round(size[1] - y * scale))  # y up

        surf = pygame.Surface(size)
        surf.fill(BACKGROUND)
        for x0, y0, x1, y1 in layout.obstacles:
            left, top = px(x0, y1)
            pygame.draw.rect(surf, OBSTACLE, pygame.Rect(left, top, max(1, round((x1 - x0) * scale)),
                                                          max(1, round((y1 - y0) * scale))))
        pygame.draw.rect(surf, WALL, pygame.Rect(0, 0, *size), width=3)
        pygame.draw.circle(surf, GOAL, px(*goal[:2]), max(2, round(robot.goal_radius * scale)), width=2)
        pygame.draw.circle(surf, GOAL, px(*goal[:2]), 4)
        pygame.draw.circle(surf, START, px(*start[:2]), 5)
        if len(path) >= 2:
            pygame.draw.lines(surf, PATH, False, [px(p[0], p[1]) for p in path], 2)
        x, y, heading = pose
        c, s = math.cos(heading), math.sin(heading)
        for (mx, my), d, r in zip(robot.sensor_mounts, robot.sensor_directions, readings):
            ox, oy = x + c * mx - s * my, y + s * mx + c * my
            end = (ox + r * math.cos(heading + d), oy + r * math.sin(heading + d))
            pygame.draw.line(surf, RAY, px(ox, oy), px(*end), 1)
        a, b = 0.5 * robot.length, 0.5 * robot.width
        corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in ((a, b), (-a, b), (-a, -b), (a, -b))]
        pygame.draw.polygon(surf, ROBOT, [px(*p) for p in corners])
        pygame.draw.line(surf, WALL, px(x, y), px(x + a * c, y + a * s), 2)  # heading mark

        return present(self, surf, size)

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
