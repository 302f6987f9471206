"""Vectorised geometry of a :class:`~gridbot.world.model.Maze`'s walls (top view).

Each wall is an oriented rectangle: centre ``c``, unit direction ``u``, half-length ``hl``
along ``u``, half-thickness ``ht`` across. All functions take ``(N, 2)`` point arrays and
never loop over points in Python.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

_CHUNK = 65536  # points per block, to bound memory (N x n_walls temporaries)


@dataclass(frozen=True)
class Rects:
    """The walls as oriented rectangles (arrays of length ``n_walls``)."""

    centre: np.ndarray  # (n, 2)
    direction: np.ndarray  # (n, 2) unit
    half_length: np.ndarray  # (n,)
    half_thickness: np.ndarray  # (n,)

    @property
    def normal(self) -> np.ndarray:
        return np.stack([-self.direction[:, 1], self.direction[:, 0]], axis=1)


@functools.lru_cache(maxsize=32)
def rects(maze) -> Rects:
    seg = maze.wall_segments()
    a, b = seg[:, :2], seg[:, 2:]
    d = b - a
    length = np.linalg.norm(d, axis=1)
    return Rects((a + b) / 2.0, d / length[:, None], length / 2.0, maze.wall_thickness() / 2.0)


def wall_corners(maze) -> np.ndarray:
    """``(n_walls, 4, 2)`` corners of each wall box, counter-clockwise."""
    r = rects(maze)
    u = r.direction * r.half_length[:, None]
    n = r.normal * r.half_thickness[:, None]
    c = r.centre
    return np.stack([c - u - n, c + u - n, c + u + n, c - u + n], axis=1)


def signed_distance(maze, points: np.ndarray) -> np.ndarray:
    """``(N, n_walls)`` signed distance from each point to each wall box (< 0 inside)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    r = rects(maze)
    d = p[:, None, :] - r.centre[None, :, :]
    along = np.abs(np.einsum("pwk,wk->pw", d, r.direction)) - r.half_length
    across = np.abs(np.einsum("pwk,wk->pw", d, r.normal)) - r.half_thickness
    outside = np.hypot(np.maximum(along, 0.0), np.maximum(across, 0.0))
    inside = np.minimum(np.maximum(along, across), 0.0)
    return outside + inside


def distance_to_walls(maze, points: np.ndarray) -> np.ndarray:
    """``(N,)`` signed distance from each point to the nearest wall (< 0 inside a wall)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.empty(len(p))
    for i in range(0, len(p), _CHUNK):
        out[i : i + _CHUNK] = signed_distance(maze, p[i : i + _CHUNK]).min(axis=1)
    return out


@dataclass(frozen=True)
class FreeSpace:
    """A grid over the world's bounds: ``mask[j, i]`` is cell ``(xs[i], ys[j])``."""

    mask: np.ndarray  # (ny, nx) bool: free (clearance kept) and reachable from the start
    xs: np.ndarray  # (nx,) cell-centre x
    ys: np.ndarray  # (ny,) cell-centre y
    resolution: float

    def lookup(self, points: np.ndarray) -> np.ndarray:
        """Mask value of the cell holding each point (False outside the grid)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        i = np.floor((p[:, 0] - self.xs[0]) / self.resolution + 0.5).astype(np.int64)
        j = np.floor((p[:, 1] - self.ys[0]) / self.resolution + 0.5).astype(np.int64)
        inside = (i >= 0) & (i < len(self.xs)) & (j >= 0) & (j < len(self.ys))
        out = np.zeros(len(p), dtype=bool)
        out[inside] = self.mask[j[inside], i[inside]]
        return out


@functools.lru_cache(maxsize=32)
def free_space_mask(maze, resolution: float = 0.05, clearance: float = 0.0) -> FreeSpace:
    """Cells whose centre is at least ``clearance`` from every wall and that are connected
    (4-neighbourhood) to the robot's start cell."""
    from scipy import ndimage

    xmin, ymin, xmax, ymax = maze.bounds()
    xs = np.arange(xmin + resolution / 2, xmax, resolution)
    ys = np.arange(ymin + resolution / 2, ymax, resolution)
    gx, gy = np.meshgrid(xs, ys)
    sdf = distance_to_walls(maze, np.stack([gx.ravel(), gy.ravel()], axis=1))
    free = (sdf > clearance).reshape(gx.shape)
    labels, _ = ndimage.label(free)
    i = int(np.clip(round((maze.start.x - xs[0]) / resolution), 0, len(xs) - 1))
    j = int(np.clip(round((maze.start.y - ys[0]) / resolution), 0, len(ys) - 1))
    start_label = labels[j, i]
    mask = (labels == start_label) if start_label > 0 else np.zeros_like(free)
    mask.setflags(write=False)
    return FreeSpace(mask, xs, ys, resolution)


@functools.lru_cache(maxsize=32)
def _reachable(maze) -> FreeSpace:
    """Reachable cells, dilated by one cell so points near a wall face still count.

    Cells are a third of the thinnest wall (so the dilation cannot cross a wall), at most
    2 cm and at least 5 mm (walls thinner than 1.5 cm may then leak)."""
    from scipy import ndimage

    res = max(0.005, min(0.02, float(maze.wall_thickness().min()) / 3.0))
    grid = free_space_mask(maze, res, 0.0)
    mask = ndimage.binary_dilation(grid.mask, iterations=1)
    return FreeSpace(mask, grid.xs, grid.ys, res)


def is_free(maze, points: np.ndarray, clearance: float = 0.0) -> np.ndarray:
    """``(N,)`` bool: each point is more than ``clearance`` from every wall and in the
    region reachable from the start (points outside the maze are not free)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return (distance_to_walls(maze, p) > clearance) & _reachable(maze).lookup(p)


def sample_free_poses(maze, rng: np.random.Generator, n: int, clearance: float) -> np.ndarray:
    """``(n, 3)`` poses ``x, y, heading`` uniform over the free space (rejection sampling)."""
    xmin, ymin, xmax, ymax = maze.bounds()
    out = np.empty((0, 2))
    while len(out) < n:
        cand = rng.uniform((xmin, ymin), (xmax, ymax), size=(max(4 * n, 64), 2))
        out = np.concatenate([out, cand[is_free(maze, cand, clearance)]])
    heading = rng.uniform(-np.pi, np.pi, size=n)
    return np.column_stack([out[:n], heading])
