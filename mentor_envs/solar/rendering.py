"""pygame drawing of the solar exploration task (``rgb_array`` and ``human``).

One frame, :data:`FRAME_SHAPE` ``(720, 600, 3)``: the campus (600 x 600 pixels, north up)
with the belief's mean as a heat map on the open ground (dark blue 0.3 .. yellow 1.0
clear-sky fraction), the current cloud cover as a grey veil, the buildings' current
shadows, the buildings, the task regions (outline; filled in proportion to their
coverage), the robot's path and body (its panels drawn as yellow wings while open);
below, a 120-pixel strip with the battery gauge (the threshold marked), the local clock
and the episode's figures. pygame is imported only when something is drawn;
``rgb_array`` needs no display.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mentor_envs.rendering import import_pygame, present
from mentor_envs.solar.shadows import shadow_polygons
from mentor_envs.solar.sun import COLUMNS

__all__ = ["SolarRenderer", "FRAME_SHAPE"]

MAP_PIXELS = 600
STRIP_PIXELS = 120
#: ``(height, width, 3)`` of an ``rgb_array`` frame.
FRAME_SHAPE = (MAP_PIXELS + STRIP_PIXELS, MAP_PIXELS, 3)
BACKGROUND = (245, 245, 240)
BUILDING = (110, 110, 120)
SHADOW = (20, 20, 40, 90)
TASK = (200, 40, 40)
PATH = (30, 80, 200)
ROBOT = (255, 140, 0)
PANEL = (250, 220, 40)
TEXT = (20, 20, 20)
_COL = {name: i for i, name in enumerate(COLUMNS)}
_HEAT_CELLS = 30
_CLOUD_CELLS = 20

def _heat(value: float) -> tuple[int, int, int]:
    """Dark blue (0.3) to yellow (1.0) through green: the clear-sky fraction."""
    u = min(max((value - 0.3) / 0.7, 0.0), 1.0)
    return int(40 + 210 * u), int(60 + 170 * u), int(150 - 110 * u)


class SolarRenderer:
    """Draws robot ``i`` of a :class:`~mentor_envs.solar.simulation.SolarSimulator`.

    :param render_mode: ``"rgb_array"`` (returns frames) or ``"human"`` (a window).
    :param render_fps: frames per second in ``human`` mode.
    """

    def __init__(self, render_mode: str, render_fps: int) -> None:
        self.render_mode, self.render_fps = render_mode, render_fps
        self.pygame = import_pygame()
        self.window = None
        self.clock = None
        self.font = None

    def draw(self, sim, i: int, path: Sequence[Sequence[float]]):
        """A frame of robot ``i``; an ``(720, 600, 3)`` uint8 array in ``rgb_array`` mode."""
        pygame = self.pygame
        if self.font is None:
            pygame.font.init()
            self.font = pygame.font.Font(None, 22)
        scenario = sim.suite[int(sim.scenario[i])]
        campus = scenario.campus
        w, h = campus.size
        scale = MAP_PIXELS / max(w, h)

        def px(x: float, y: float) -> tuple[int, int]:
            return int(round(x * scale)), int(round(MAP_PIXELS - y * scale))

        surf = pygame.Surface((FRAME_SHAPE[1], FRAME_SHAPE[0]))
        surf.fill(BACKGROUND)
        # Belief mean as a heat map.
        xs = (np.arange(_HEAT_CELLS) + 0.5) * w / _HEAT_CELLS
        ys = (np.arange(_HEAT_CELLS) + 0.5) * h / _HEAT_CELLS
        gx, gy = np.meshgrid(xs, ys, indexing="xy")
        phi = sim.belief.separable_features(np.stack([gx.ravel(), gy.ravel()], axis=-1))[None]
        mean, _ = sim.belief.mean_std_features(phi, np.array([i]))
        cw, ch = w / _HEAT_CELLS * scale, h / _HEAT_CELLS * scale
        for (x, y), value in zip(np.column_stack([gx.ravel(), gy.ravel()]), mean[0], strict=True):
            left, top = px(x - 0.5 * w / _HEAT_CELLS, y + 0.5 * h / _HEAT_CELLS)
            pygame.draw.rect(surf, _heat(float(value)), pygame.Rect(left, top, math.ceil(cw), math.ceil(ch)))
        overlay = pygame.Surface((MAP_PIXELS, MAP_PIXELS), pygame.SRCALPHA)
        # Clouds: a grey veil, opaque in proportion to the cover.
        t = float(sim.clock[i])
        cxs = (np.arange(_CLOUD_CELLS) + 0.5) * w / _CLOUD_CELLS
        cys = (np.arange(_CLOUD_CELLS) + 0.5) * h / _CLOUD_CELLS
        cx, cy = np.meshgrid(cxs, cys, indexing="xy")
        cover = sim.clouds.cover_at(int(sim.scenario[i]), cx.ravel(), cy.ravel(), t)
        for x, y, c in zip(cx.ravel(), cy.ravel(), cover, strict=True):
            left, top = px(x - 0.5 * w / _CLOUD_CELLS, y + 0.5 * h / _CLOUD_CELLS)
            size = math.ceil(w / _CLOUD_CELLS * scale)
            pygame.draw.rect(overlay, (235, 235, 235, int(140 * c)), pygame.Rect(left, top, size, size))
        # Shadows where the sun is up.
        sun = sim.sun.sample(int(sim.scenario[i]), t)
        elevation = float(sun[_COL["elevation"]])
        azimuth = math.degrees(math.atan2(float(sun[_COL["sun_x"]]), float(sun[_COL["sun_y"]])))
        for polygon in shadow_polygons(campus.building_array, elevation, azimuth):
            if len(polygon) >= 3:
                pygame.draw.polygon(overlay, SHADOW, [px(*p) for p in polygon])
        if elevation <= 0.0:  # night
            pygame.draw.rect(overlay, (10, 10, 40, 110), pygame.Rect(0, 0, MAP_PIXELS, MAP_PIXELS))
        surf.blit(overlay, (0, 0))
        for x0, y0, x1, y1, _height in campus.buildings:
            left, top = px(x0, y1)
            pygame.draw.rect(surf, BUILDING, pygame.Rect(left, top, max(1, round((x1 - x0) * scale)),
                                                          max(1, round((y1 - y0) * scale))))
        progress = sim.task_progress(np.array([i]))[0]
        for (x, y, r), eta in zip(campus.tasks, progress[:len(campus.tasks)], strict=True):
            radius = max(2, round(r * scale))
            if eta > 0:
                pygame.draw.circle(surf, (240, 150, 150), px(x, y), max(1, round(radius * math.sqrt(min(eta, 1.0)))))
            pygame.draw.circle(surf, TASK, px(x, y), radius, width=2)
        if len(path) >= 2:
            pygame.draw.lines(surf, PATH, False, [px(p[0], p[1]) for p in path], 2)
        self._robot(surf, sim, i, px, scale)
        self._strip(surf, sim, i)

        return present(self, surf, (FRAME_SHAPE[1], FRAME_SHAPE[0]))

    def _robot(self, surf, sim, i, px, scale) -> None:
        # Drawn at least 12 pixels long (a 0.4 m body is under a pixel on a 300 m campus).
        pygame = self.pygame
        x, y, heading = float(sim.x[i]), float(sim.y[i]), float(sim.heading[i])
        c, s = math.cos(heading), math.sin(heading)
        a = max(0.5 * sim.robot.length, 6.0 / scale)
        b = a * sim.robot.width / sim.robot.length
        if float(sim.battery.panel[i]) > 0.0:
            wing = b * (1.0 + 2.0 * float(sim.battery.panel[i]))
            corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in ((0.6 * a, wing), (-0.6 * a, wing),
                                                                        (-0.6 * a, -wing), (0.6 * a, -wing))]
            pygame.draw.polygon(surf, PANEL, [px(*p) for p in corners])
        corners = [(x + c * u - s * v, y + s * u + c * v) for u, v in ((a, b), (-a, b), (-a, -b), (a, -b))]
        pygame.draw.polygon(surf, ROBOT, [px(*p) for p in corners])
        pygame.draw.line(surf, TEXT, px(x, y), px(x + 1.5 * a * c, y + 1.5 * a * s), 2)

    def _strip(self, surf, sim, i) -> None:
        pygame = self.pygame
        top = MAP_PIXELS
        pygame.draw.rect(surf, (225, 225, 220), pygame.Rect(0, top, FRAME_SHAPE[1], STRIP_PIXELS))
        bp = sim.params.battery
        soc = float(sim.battery.charge[i]) / bp.capacity_wh
        gauge = pygame.Rect(20, top + 20, 200, 36)
        colour = (60, 170, 60) if sim.battery.charge[i] >= bp.threshold_wh else (210, 50, 50)
        pygame.draw.rect(surf, colour, pygame.Rect(gauge.left, gauge.top, round(gauge.width * soc), gauge.height))
        pygame.draw.rect(surf, TEXT, gauge, width=2)
        mark = gauge.left + round(gauge.width * bp.threshold_wh / bp.capacity_wh)
        pygame.draw.line(surf, (200, 0, 0), (mark, gauge.top - 4), (mark, gauge.bottom + 4), 2)
        clock = float(sim.clock[i])
        day, rest = divmod(clock, 86_400.0)
        hours, minutes = int(rest // 3600), int(rest % 3600 // 60)
        scenario = sim.suite[int(sim.scenario[i])]
        lines = [f"{float(sim.battery.charge[i]):5.1f} Wh  ({soc:4.0%})",
                 f"{scenario.date} +{int(day)}d  {hours:02d}:{minutes:02d}",
                 f"tasks {float(sim.completion[i]):4.0%}   map U/U0 {float(sim.uncertainty[i]):.2f}",
                 f"irradiance {float(sim.irradiance[i]):4.0f} W/m2   panel {float(sim.battery.panel[i]):.0%}"]
        surf.blit(self.font.render(lines[0], True, TEXT), (20, top + 64))
        for k, line in enumerate(lines[1:]):
            surf.blit(self.font.render(line, True, TEXT), (250, top + 16 + 30 * k))

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
