"""An independent ray caster for tests: rays against the walls and goal patches as
oriented rectangles in the top view (slab method), in plain numpy.

It shares nothing with the MuJoCo backend but the world description (walls' centre
lines, thicknesses; goals' wall, side and extent) and the patch thickness.
"""

from __future__ import annotations

import numpy as np

PATCH_THICKNESS = 0.002  # as documented in gridbot.world.mjcf


def rectangles(maze):
    """``(centre (n, 2), axis u (n, 2), half sizes (n, 2), colour id (n,))``."""
    centres, axes, halves, colours = [], [], [], []
    for w in maze.walls:
        a, b = np.array(w.start), np.array(w.end)
        u = (b - a) / np.hypot(*(b - a))
        centres.append((a + b) / 2)
        axes.append(u)
        halves.append((np.hypot(*(b - a)) / 2, w.thickness / 2))
        colours.append(-1)
    for g in maze.goals:
        w = maze.walls[g.wall]
        a, b = np.array(w.start), np.array(w.end)
        u = (b - a) / np.hypot(*(b - a))
        n = np.array([-u[1], u[0]]) * g.side
        mid = a + u * (g.extent[0] + g.extent[1]) / 2 + n * (w.thickness + PATCH_THICKNESS) / 2
        centres.append(mid)
        axes.append(u)
        halves.append(((g.extent[1] - g.extent[0]) / 2, PATCH_THICKNESS / 2))
        colours.append(g.colour_id)
    return np.array(centres), np.array(axes), np.array(halves), np.array(colours)


def cast(maze, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the first rectangle along each ray (inf if none) and its colour id."""
    c, u, h, col = rectangles(maze)
    v = np.stack([-u[:, 1], u[:, 0]], axis=1)
    rel = origins[:, None, :] - c[None]  # (rays, rects, 2)
    o = np.stack([np.einsum("rkj,kj->rk", rel, u), np.einsum("rkj,kj->rk", rel, v)], -1)
    d = np.stack([directions @ u.T, directions @ v.T], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-h[None] - o) / d
        t2 = (h[None] - o) / d
    t_near = np.nanmax(np.minimum(t1, t2), axis=-1)
    t_far = np.nanmin(np.maximum(t1, t2), axis=-1)
    hit = (t_far >= t_near) & (t_near >= 0)
    t = np.where(hit, t_near, np.inf)
    first = np.argmin(t, axis=1)
    dist = t[np.arange(len(t)), first]
    colour = np.where(np.isfinite(dist), col[first], -1)
    return dist, colour
