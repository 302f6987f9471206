"""What a stage's true path did: length, reach, stops and the boundary it followed.

Computed after the run from the per-tick true pose (ground truth, for the report only):

- ``distance_m``: the path length (the step into a stage's first tick counts in it);
- ``reach``: the share of the reachable free space within 0.25 m of the path;
  ``reach_clear`` (stages without vision, report v13): the same of the blind samples
  (every 0.1 m of path) taken while not touching a wall, so ground covered pressing or
  sliding along a wall does not count;
- ``stopped_s`` and ``longest_stop_s``: time with a true translation speed below 1 cm/s
  (turning in place included), in all and in the longest run; split into
  ``standing_s`` / ``longest_standing_s`` (not moving and not turning: true rotation
  below 1 deg/s) and ``turning_in_place_s`` (not moving, turning);
- ``boundary_followed``: the share of the boundary that encloses the space the robot's
  centre can reach (the free space at least a robot radius from every wall, connected to
  the start; pillars and inner blocks are holes, left out) that the centre came within
  0.25 m of (0.35 m of the wall face, less the radius). The robot cannot reach into a
  recess narrower than itself, nor pass between a wall and an obstacle closer than its
  width, so this is the boundary a follower can follow; ``boundary_followed_cells`` (report
  v4 and before) measured the boundary of the map's free cells instead, within 0.35 m,
  which on ragged SLAM walls counts every recess and the wall behind stray cells.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: stopped: a true translation speed below this (m/s)
STOP_SPEED = 0.01
#: standing (not turning either): a true rotation speed below this (deg/s)
TURN_SPEED_DEG = 1.0
#: the boundary counts as followed where the centre came this close (m)
FOLLOW_M = 0.35
#: the boundary followed is read from every this many ticks of the path
FOLLOW_EVERY = 5
#: reach: a free point counts as reached within this of the path (m)
REACH_M = 0.25


def stops(pose: np.ndarray, dt: float) -> dict[str, float]:
    """Time stopped along a path of poses ``(n, 2 or 3)`` (x, y in m; heading in degrees)
    sampled every ``dt``: ``stopped_s`` and ``longest_stop_s`` (not translating), and of
    that ``standing_s`` / ``longest_standing_s`` (not turning either) and
    ``turning_in_place_s``; without headings every stop counts as standing."""
    out = dict.fromkeys(("stopped_s", "longest_stop_s", "standing_s", "longest_standing_s",
                         "turning_in_place_s"), 0.0)  # fmt: skip
    pose = np.asarray(pose, float)
    if len(pose) < 2:
        return out
    still = np.hypot(*np.diff(pose[:, :2], axis=0).T) / dt < STOP_SPEED
    if pose.shape[1] > 2:
        turn = np.abs((np.diff(pose[:, 2]) + 180.0) % 360.0 - 180.0) / dt
        standing = still & (turn < TURN_SPEED_DEG)
    else:
        standing = still
    out["stopped_s"], out["longest_stop_s"] = float(still.sum() * dt), _longest(still) * dt
    out["standing_s"], out["longest_standing_s"] = (float(standing.sum() * dt),
                                                    _longest(standing) * dt)  # fmt: skip
    out["turning_in_place_s"] = float((still & ~standing).sum() * dt)
    return out


def _longest(flags: np.ndarray) -> float:
    """The longest run of True in ``flags`` (0 without one)."""
    if not flags.any():
        return 0.0
    edges = np.diff(np.r_[0, flags.astype(np.int8), 0])
    return float((np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)).max())


def outer_boundary(maze: Any, resolution: float = 0.05, clearance: float = 0.0) -> np.ndarray:
    """Cell centres ``(k, 2)`` along the boundary of the region enclosing the start (its
    holes filled: pillars and inner blocks are not part of it): the free cells at least
    ``clearance`` from every wall (0: the map's free cells; the robot's radius: the space
    its centre can reach)."""
    from scipy import ndimage

    from gridbot.world import geometry

    fs = geometry.free_space_mask(maze, resolution, clearance)
    region = ndimage.binary_fill_holes(fs.mask)
    edge = region & ~ndimage.binary_erosion(region, border_value=0)
    gx, gy = np.meshgrid(fs.xs, fs.ys)
    return np.stack([gx[edge], gy[edge]], axis=1)


def covered(points: np.ndarray, path_xy: np.ndarray, within: float) -> float | None:
    """The share of ``points`` within ``within`` of some point of ``path_xy`` (``None``
    without points)."""
    from scipy.spatial import cKDTree

    if not len(points):
        return None
    if not len(path_xy):
        return 0.0
    d, _ = cKDTree(path_xy).query(points, distance_upper_bound=within)
    return float((d <= within).mean())


def stage_paths(data: Any, blind_samples: list | None = None) -> list[dict]:
    """Per stage of the run read by ``data`` (a ``RunData``): the figures above
    (``blind_samples``: the scorer's, ``(tick, x, y, bcs, in contact, ...)``; without
    them ``reach_clear`` is ``None``)."""
    from gridbot.experiment.scoring import metrics

    table, stage = data.table, data.stage_index
    step = np.hypot(np.diff(table[:, 0]), np.diff(table[:, 1]))
    free = metrics.free_points(data.maze)
    radius = data.maze.robot.radius
    boundary = outer_boundary(data.maze, clearance=radius)
    cells = outer_boundary(data.maze)
    samples = np.array([(t, x, y, bool(c)) for t, x, y, _, c, *_ in blind_samples or []],
                       float).reshape(-1, 4)  # fmt: skip
    out = []
    for k, (sp, st) in enumerate(zip(data.stages, data.protocol.stages, strict=True)):
        sel = stage == k
        xy = table[sel, :2]
        mine = (samples[:, 0] >= sp.start) & (samples[:, 0] < sp.stop) & (samples[:, 3] == 0)
        clear = None if st.vision or blind_samples is None else metrics.path_reach(
            free, samples[mine, 1:3], REACH_M)  # fmt: skip
        out.append({
            "distance_m": float(step[stage[1:] == k].sum()),
            "reach": metrics.path_reach(free, table[sel][::10, :2], REACH_M),
            "reach_clear": clear,
            **stops(table[sel, :3], data.dt),
            "boundary_followed": covered(boundary, xy[::FOLLOW_EVERY], FOLLOW_M - radius),
            "boundary_followed_cells": covered(cells, xy[::FOLLOW_EVERY], FOLLOW_M),
        })  # fmt: skip
    return out
