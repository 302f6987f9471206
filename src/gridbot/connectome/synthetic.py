"""Tiny synthetic worlds for tests, census and benchmark (no MuJoCo).

A rectangular room of axis-aligned walls, a depth scan by ray/box intersection, goal
patches on the walls, and exact odometry for piecewise (turn, straight) trajectories.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Box:
    """A room ``[x0, x1] x [y0, y1]`` (walls on its edges) with goal patches:
    ``goals`` rows ``(x_a, y_a, x_b, y_b, colour)`` segments lying on the walls."""

    x0: float = 0.0
    y0: float = 0.0
    x1: float = 4.0
    y1: float = 3.0
    goals: tuple[tuple[float, float, float, float, int], ...] = field(default_factory=tuple)

    def scan(self, pose, angles_deg: np.ndarray, rmin: float = 0.1, rmax: float = 4.0):
        """``(ranges, colour)`` of rays from ``pose = (x, y, heading_deg)``."""
        x, y, h = pose
        a = np.deg2rad(h + np.asarray(angles_deg, float))
        dx, dy = np.cos(a), np.sin(a)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(dx > 0, (self.x1 - x) / dx, np.where(dx < 0, (self.x0 - x) / dx, np.inf))
            ty = np.where(dy > 0, (self.y1 - y) / dy, np.where(dy < 0, (self.y0 - y) / dy, np.inf))
        r = np.minimum(tx, ty)
        colour = np.full(r.shape, -1, np.int64)
        hx, hy = x + r * dx, y + r * dy
        for xa, ya, xb, yb, c in self.goals:
            on = (np.minimum(xa, xb) - 1e-6 <= hx) & (hx <= np.maximum(xa, xb) + 1e-6)
            on &= (np.minimum(ya, yb) - 1e-6 <= hy) & (hy <= np.maximum(ya, yb) + 1e-6)
            colour[on & (r <= rmax)] = c
        r = np.where(r > rmax, np.inf, r)
        r = np.where(r < rmin, np.nan, r)
        return r, colour

    def wall_distance(self, xy: np.ndarray) -> np.ndarray:
        xy = np.atleast_2d(xy)
        return np.minimum.reduce([xy[:, 0] - self.x0, self.x1 - xy[:, 0],
                                  xy[:, 1] - self.y0, self.y1 - xy[:, 1]])  # fmt: skip


def segments_odometry(segments, dt: float = 0.01, v: float = 0.2, turn_deg_per_tick: float = 0.5):
    """Exact ``(v, omega)`` per tick for ``segments`` of ``(turn_deg, distance_m)``: each
    turn in place at ``turn_deg_per_tick`` (whole ticks, the last one partial), then a
    straight run at ``v`` (the last tick partial)."""
    vs, ws = [], []
    for turn, dist in segments:
        n_full = int(abs(turn) // turn_deg_per_tick)
        rest = abs(turn) - n_full * turn_deg_per_tick
        step = np.sign(turn) * np.deg2rad(turn_deg_per_tick) / dt
        ws += [step] * n_full + ([np.sign(turn) * np.deg2rad(rest) / dt] if rest > 1e-12 else [])
        vs += [0.0] * (len(ws) - len(vs))
        n_run = int(dist // (v * dt))
        rest = dist - n_run * v * dt
        vs += [v] * n_run + ([rest / dt] if rest > 1e-12 else [])
        ws += [0.0] * (len(vs) - len(ws))
    return np.array(vs), np.array(ws)


def integrate(start, vs: np.ndarray, ws: np.ndarray, dt: float = 0.01) -> np.ndarray:
    """True poses ``(T, 3)`` (x, y, heading_deg) after each tick: heading first, then the
    translation along the new heading (the order the network uses)."""
    h = np.deg2rad(start[2]) + np.cumsum(ws * dt)
    x = start[0] + np.cumsum(vs * dt * np.cos(h))
    y = start[1] + np.cumsum(vs * dt * np.sin(h))
    return np.stack([x, y, np.rad2deg(h)], axis=1)


def lawnmower(box: Box, spacing: float = 0.25, margin: float = 0.2, start_heading: float = 0.0):
    """``(start pose, segments)`` of a boustrophedon over ``box`` (rows along x)."""
    y = box.y0 + margin
    x_a, x_b = box.x0 + margin, box.x1 - margin
    segs, heading, k = [], start_heading, 0
    while y <= box.y1 - margin + 1e-9:
        target = 0.0 if k % 2 == 0 else 180.0
        segs.append((((target - heading + 180) % 360) - 180, x_b - x_a))
        heading = target
        if y + spacing > box.y1 - margin + 1e-9:
            break
        segs.append((((90 - heading + 180) % 360) - 180, spacing))
        heading, y, k = 90.0, y + spacing, k + 1
    return (x_a, box.y0 + margin, start_heading), segs


def lawnmower_path(
    box: Box, dt: float = 0.01, spacing: float = 0.25, margin: float = 0.2, v: float = 0.2
) -> tuple[tuple[float, float, float], np.ndarray, np.ndarray, np.ndarray]:
    """``(start, vs, ws, poses)``: a boustrophedon's odometry and its exact poses."""
    start, segs = lawnmower(box, spacing=spacing, margin=margin)
    vs, ws = segments_odometry(segs, dt=dt, v=v)
    return start, vs, ws, integrate(start, vs, ws, dt=dt)
