"""A picture of the maze, the robot, its sensor cones and its trail, drawn with numpy."""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

Point = Tuple[float, float]
Color = Tuple[int, int, int]
Region = Tuple[Tuple[slice, slice], np.ndarray, np.ndarray]

_BACKGROUND = (255, 255, 255)
_WALL = (20, 20, 20)
_TRAIL = (40, 110, 220)
_ROBOT = (230, 120, 20)
_ROBOT_HIT = (210, 30, 30)
_CONE = (120, 200, 120)
_CONE_DEAD = (190, 190, 190)

LONG_SIDE_PX = 640
DEAD_CONE_M = 0.15
MARGIN_PX = 12


class Canvas:
    """Pixels over the world's bounding box (y up in the world, down in the image)."""

    def __init__(self, bounds: Sequence[float]) -> None:
        x0, y0, x1, y1 = bounds
        w, h = max(x1 - x0, 1e-6), max(y1 - y0, 1e-6)
        self.scale = (LONG_SIDE_PX - 2 * MARGIN_PX) / max(w, h)
        self.x0, self.y1 = x0, y1
        self.width = int(round(w * self.scale)) + 2 * MARGIN_PX
        self.height = int(round(h * self.scale)) + 2 * MARGIN_PX
        self.img = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.img[:] = _BACKGROUND

    def px(self, x: float, y: float) -> Point:
        return (MARGIN_PX + (x - self.x0) * self.scale, MARGIN_PX + (self.y1 - y) * self.scale)

    def _region(self, xs: Sequence[float], ys: Sequence[float], pad: float) -> Optional[Region]:
        c0 = max(int(math.floor(min(xs) - pad)), 0)
        c1 = min(int(math.ceil(max(xs) + pad)) + 1, self.width)
        r0 = max(int(math.floor(min(ys) - pad)), 0)
        r1 = min(int(math.ceil(max(ys) + pad)) + 1, self.height)
        if c0 >= c1 or r0 >= r1:
            return None
        cols = np.arange(c0, c1) + 0.5
        rows = np.arange(r0, r1) + 0.5
        return (slice(r0, r1), slice(c0, c1)), cols[None, :], rows[:, None]

    def _paint(self, where: Tuple[slice, slice], mask: np.ndarray, color: Color, alpha: float = 1.0) -> None:
        patch = self.img[where]
        if alpha >= 1.0:
            patch[mask] = color
        else:
            patch[mask] = (patch[mask] * (1 - alpha) + np.array(color) * alpha).astype(np.uint8)

    def line(self, a: Point, b: Point, width_px: float, color: Color) -> None:
        (ax, ay), (bx, by) = self.px(*a), self.px(*b)
        reg = self._region((ax, bx), (ay, by), width_px)
        if reg is None:
            return
        where, cx, cy = reg
        dx, dy = bx - ax, by - ay
        ll = dx * dx + dy * dy
        t = np.clip(((cx - ax) * dx + (cy - ay) * dy) / ll, 0, 1) if ll > 0 else 0.0
        d2 = (cx - ax - t * dx) ** 2 + (cy - ay - t * dy) ** 2
        self._paint(where, d2 <= (width_px / 2) ** 2, color)

    def disk(self, c: Point, radius_m: float, color: Color) -> None:
        cx0, cy0 = self.px(*c)
        r = radius_m * self.scale
        reg = self._region((cx0,), (cy0,), r + 1)
        if reg is None:
            return
        where, cx, cy = reg
        self._paint(where, (cx - cx0) ** 2 + (cy - cy0) ** 2 <= r * r, color)

    def wedge(
        self, apex: Point, direction: float, half_angle: float, radius_m: float, color: Color, alpha: float
    ) -> None:
        ax, ay = self.px(*apex)
        r = max(radius_m * self.scale, 1.0)
        reg = self._region((ax,), (ay,), r + 1)
        if reg is None:
            return
        where, cx, cy = reg
        vx, vy = cx - ax, ay - cy  # image y down → world y up
        ang = np.arctan2(vy, vx) - direction
        ang = (ang + np.pi) % (2 * np.pi) - np.pi
        mask = (vx * vx + vy * vy <= r * r) & (np.abs(ang) <= half_angle)
        self._paint(where, mask, color, alpha)


def draw(data: Dict[str, Any]) -> np.ndarray:
    """An RGB image (H × W × 3, uint8) of the state described by ``Sim.render_data()``."""
    c = Canvas(data["bounds"])
    for apex_x, apex_y, direction, half, reading, working in data["cones"]:
        # A dead sensor reads its maximum range: it is drawn as a short grey stub.
        radius = reading if working else min(reading, DEAD_CONE_M)
        c.wedge((apex_x, apex_y), direction, half, radius, _CONE if working else _CONE_DEAD, 0.45)
    trail = data["trail"]
    for a, b in zip(trail[:-1], trail[1:]):
        c.line(a, b, 2.0, _TRAIL)
    for x1, y1, x2, y2 in data["walls"]:
        c.line((x1, y1), (x2, y2), 3.0, _WALL)
    x, y, theta = data["pose"]
    r = data["radius"]
    c.disk((x, y), r, _ROBOT_HIT if data["collided"] else _ROBOT)
    c.line((x, y), (x + r * math.cos(theta), y + r * math.sin(theta)), 2.0, _WALL)
    return c.img
