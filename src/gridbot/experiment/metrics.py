"""Learned-map metrics (docs/experiment.md "Figures of merit"), computed from the learned
weights with the connectome's own decoders and compared with ground truth from the
world's geometry. The learned network is read through a
:class:`~gridbot.experiment.rundata.RunData`.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from gridbot.experiment.groundtruth import true_border_directions
from gridbot.world import geometry


def precision_recall(tp: int, fp: int, fn: int) -> tuple[float, float]:
    precision = tp / (tp + fp) if tp + fp else 1.0
    recall = tp / (tp + fn) if tp + fn else 1.0
    return float(precision), float(recall)


def score(recalled: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """``(precision, recall)`` of boolean ``recalled`` against boolean ``truth`` (same
    shape), over all their entries."""
    tp = int((recalled & truth).sum())
    return precision_recall(tp, int((recalled & ~truth).sum()), int((~recalled & truth).sum()))


def free_points(maze, resolution: float = 0.05) -> np.ndarray:
    """Cell centres of the reachable free space (robot centre positions, radius kept)."""
    fs = geometry.free_space_mask(maze, resolution, maze.robot.radius)
    gx, gy = np.meshgrid(fs.xs, fs.ys)
    return np.stack([gx[fs.mask], gy[fs.mask]], axis=1)


def goal_points(maze, goal, depth: float, resolution: float = 0.05) -> np.ndarray:
    """Free points in front of a goal patch, up to ``depth`` from its wall face."""
    wall = maze.walls[goal.wall]
    s0, s1 = goal.extent
    a = np.asarray(wall.start) + wall.direction * s0
    b = np.asarray(wall.start) + wall.direction * s1
    off = wall.normal * goal.side * (wall.thickness / 2)
    pts = []
    for t in np.linspace(0, 1, max(2, int(np.linalg.norm(b - a) / resolution))):
        base = a + (b - a) * t + off
        for d in np.arange(maze.robot.radius + resolution, depth, resolution):
            pts.append(base + wall.normal * goal.side * d)
    pts = np.array(pts).reshape(-1, 2)
    return pts[geometry.is_free(maze, pts, maze.robot.radius)]


def map_quality(data: Any, resolution: float = 0.05, goal_resolution: float = 0.01) -> dict:
    """Coverage, BC map precision/recall and goal recall of what the network learned
    (``data``: a :class:`~gridbot.experiment.rundata.RunData`).

    Goal recall is sampled on a finer lattice (``goal_resolution``) than the map: place
    fields can be a few cm across, and a 5 cm lattice in front of a goal can miss them all.
    """
    maze = data.maze
    n_bc = data.connectome_config.border.n_directions
    pts, truth = _ground_truth(maze, float(resolution), n_bc, data.border_near_m)
    pc = data.place_cells_at(pts)  # (N, n_pc) bool
    coverage = float(pc.any(axis=1).mean()) if len(pts) else 0.0
    recalled = data.border_cells_at(pts)  # (N, n_bc) bool, from PC -> BC weights alone
    precision, recall = score(recalled, truth)
    goals = {}
    for goal in maze.goals:
        gp = goal_points(maze, goal, data.goal_near_m, goal_resolution)
        fired = data.goal_cells_at(gp)[:, goal.colour_id] if len(gp) else np.zeros(0, bool)
        goals[goal.colour] = bool(fired.any())
    return {
        "coverage": coverage,
        "precision": precision,
        "recall": recall,
        "goal_recall": goals,
        "n_points": int(len(pts)),
    }


@functools.lru_cache(maxsize=8)
def _ground_truth(maze, resolution: float, n_directions: int, near: float):
    """``(free points, true borders)`` of a world (read-only; the ray casting is the
    costly part of a report, the same for every run in that world, so it is kept for the
    few worlds a process scores)."""
    pts = free_points(maze, resolution)
    truth = true_border_directions(maze, pts, n_directions, near)
    pts.setflags(write=False)
    truth.setflags(write=False)
    return pts, truth


def field_blobs(fs: Any, fire: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre ``(k, 2)`` and equivalent radius ``(k,)`` of the largest blob of each of
    ``k`` place fields, given where each fires over the free-space mask ``fs``
    (``fire``: ``(fs.mask.sum(), k)`` bool); NaN centre and radius 0 for an empty field."""
    from scipy import ndimage

    gx, gy = np.meshgrid(fs.xs, fs.ys)
    k = fire.shape[1]
    centres = np.full((k, 2), np.nan)
    radii = np.zeros(k)
    grid = np.zeros(fs.mask.shape, bool)
    for j in range(k):  # analysis only, once per run
        grid[:] = False
        grid[fs.mask] = fire[:, j]
        labels, n = ndimage.label(grid, structure=np.ones((3, 3)))
        if n == 0:
            continue
        sizes = np.bincount(labels.ravel())[1:]
        big = labels == 1 + int(np.argmax(sizes))
        centres[j] = gx[big].mean(), gy[big].mean()
        radii[j] = np.sqrt(big.sum() * fs.resolution**2 / np.pi)
    return centres, radii


def blind_path_map(maze, samples: list, n_directions: int, near: float) -> dict:
    """Precision/recall of the BCs that fired along the blind walk (vision off: recall
    only, as the robot's drifting path integration placed it) against the true borders
    at the true position, in all ``n_directions``. ``samples`` are ``(tick, x, y, BC
    indices)``; ``n`` is how many were scored (0: no blind stage, both 1.0)."""
    if not samples:
        return {"precision": 1.0, "recall": 1.0, "n": 0}
    pts = np.array([(x, y) for _, x, y, _ in samples], dtype=float)
    recalled = np.zeros((len(samples), n_directions), dtype=bool)
    for k, (_, _, _, idx) in enumerate(samples):
        recalled[k, list(idx)] = True
    precision, recall = score(recalled, true_border_directions(maze, pts, n_directions, near))
    return {"precision": precision, "recall": recall, "n": int(len(samples))}


def path_reach(free: np.ndarray, path_xy: np.ndarray, within: float = 0.25) -> float:
    """Fraction of the free-space lattice ``free`` (``free_points(maze)``, ``(m, 2)``)
    within ``within`` metres of some point of ``path_xy`` ``(n, 2)``: how much of the maze
    a stage visited (0.0 for an empty path)."""
    from scipy.spatial import cKDTree

    pts = np.asarray(free, dtype=float).reshape(-1, 2)
    path = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    if not len(pts) or not len(path):
        return 0.0
    d, _ = cKDTree(path).query(pts, distance_upper_bound=within)
    return float((d <= within).mean())
