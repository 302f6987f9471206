"""Where a run's near-wall band has no place field, and how close its seeing robot kept.

    gridbot analyse band RUN_DIR [RUN_DIR ...] [--figure PNG]

The report's ``coverage_near`` is the share of the near-wall band (the points of the
free-space lattice with a wall within the border cells' near band in some 10° bin, the
robot's centre kept a radius from every wall) where some place cell fires. This command
splits the band points no place cell covers by why:

- ``strip``: the robot's centre within :data:`STRIP_M` of the closest it can come to a
  wall (the body within 5 cm of it). While it sees, the SDC layer blocks any step
  direction with a border-cell spike within the near band, so the robot enters the
  strip only by sliding along a wall; a field covers it only if it reaches that far;
- ``unvisited``: the rest of the band farther than :data:`VISIT_M` from every place the
  robot passed while it saw (the stages with vision): no field could be learned there;
- ``visited``: passed with vision on, yet no field.

It also gives the wall-follow stages' standoff (the true distance from the robot's centre
to the nearest wall face, 10th / 50th / 90th percentile), the share of the reachable
boundary followed within the report's distance (``boundary_followed``) and within
:data:`SLACK_M` more, and the nearest the seeing robot came to a wall. These are the
numbers docs/results.md quotes for issue 20's near-band and boundary targets.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from gridbot.analysis.table import _f
from gridbot.experiment.runfolder.rundata import RunData

#: the strip: the centre within this of the closest it can be to a wall (m)
STRIP_M = 0.05
#: a band point counts as visited within this of the seeing path (m): the near band
VISIT_M = 0.35
#: the boundary followed again with this much more distance (m)
SLACK_M = 0.05
#: path samples: every this many ticks
EVERY = 10


def band(data: RunData) -> dict:
    """The split of one run (``data``): shares of the band and the figures above; and,
    under ``"points"``, the band points ``(k, 2)`` with their class (0 covered, 1 strip,
    2 unvisited, 3 visited) for the figure."""
    from scipy.spatial import cKDTree

    from gridbot.experiment.scoring import metrics, paths
    from gridbot.world import geometry

    maze, radius = data.maze, data.maze.robot.radius
    n_bc = data.connectome_config.border.n_directions
    pts, truth = metrics._ground_truth(maze, 0.05, n_bc, data.border_near_m)
    pts = pts[truth.any(axis=1)]
    fires = data.place_cells_at(pts).any(axis=1)
    strip = geometry.distance_to_walls(maze, pts) < radius + STRIP_M
    seeing = [(s, data.trajectory(s.name)[:, :2]) for s in data.stages if s.vision]
    empty = np.zeros((0, 2))
    path = np.concatenate([xy[::EVERY] for _, xy in seeing] or [empty])
    to_wall = geometry.distance_to_walls(maze, path)
    far = (cKDTree(path).query(pts)[0] > VISIT_M) if len(path) else np.ones(len(pts), bool)
    cls = np.zeros(len(pts), np.int8)
    cls[~fires & strip] = 1
    cls[~fires & ~strip & far] = 2
    cls[~fires & ~strip & ~far] = 3
    n = len(pts)
    out = {
        "band_points": int(n),
        "coverage_near": metrics.ratio(int(fires.sum()), n),
        "missed_strip": float((cls == 1).sum() / max(1, n)),
        "missed_unvisited": float((cls == 2).sum() / max(1, n)),
        "missed_visited": float((cls == 3).sum() / max(1, n)),
        "strip_points": int(strip.sum()),
        "coverage_beyond_strip": metrics.ratio(int(fires[~strip].sum()), int((~strip).sum())),
    }
    # the follower's standoff from the seeing path's distances; its boundary sampled as
    # the report samples it (paths.FOLLOW_EVERY)
    follows = np.concatenate([np.full(len(xy[::EVERY]), s.strategy == "wall_follow")
                              for s, xy in seeing] or [np.zeros(0, bool)])  # fmt: skip
    follow_xy = np.concatenate([xy[:: paths.FOLLOW_EVERY] for s, xy in seeing
                                if s.strategy == "wall_follow"] or [empty])  # fmt: skip
    if len(follow_xy):
        boundary = paths.outer_boundary(maze, clearance=radius)
        within = paths.FOLLOW_M - radius
        out["standoff_m"] = [float(v) for v in np.percentile(to_wall[follows], [10, 50, 90])]
        out["boundary_followed"] = paths.covered(boundary, follow_xy, within)
        out["boundary_followed_slack"] = paths.covered(boundary, follow_xy, within + SLACK_M)
    else:
        out["standoff_m"] = out["boundary_followed"] = out["boundary_followed_slack"] = None
    out["nearest_seeing_m"] = float(to_wall.min()) if len(path) else None
    out["points"] = (pts, cls)
    out["path"] = path
    return out


def row(name: str, b: dict) -> str:
    """One markdown row of :func:`band`'s figures."""
    so = b["standoff_m"]
    standoff = " / ".join(_f(v) for v in so) if so else "–"
    cells = (_f(b["coverage_near"], ".2f"), _f(b["missed_strip"]), _f(b["missed_unvisited"]),
             _f(b["missed_visited"]), _f(b["coverage_beyond_strip"], ".2f"), standoff,
             _f(b["boundary_followed"], ".2f"), _f(b["boundary_followed_slack"], ".2f"),
             _f(b["nearest_seeing_m"]))  # fmt: skip
    return f"| {name} | " + " | ".join(cells) + " |"


HEADER = (
    "| run | near band covered | missed: strip | missed: unvisited | missed: visited | "
    "covered beyond the strip | wall-follow standoff p10 / p50 / p90 (m) | boundary "
    f"followed | within +{SLACK_M:g} m | nearest with vision (m) |\n"
    "|---|---|---|---|---|---|---|---|---|---|"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR", help="finished run folders")
    parser.add_argument("--figure", type=Path, default=None, metavar="FILE.png",
                        help="draw the band points by class (one panel per run)")  # fmt: skip


def main(a: argparse.Namespace) -> int:
    from gridbot.errors import ValidationError

    if a.figure is not None and a.figure.exists():
        raise ValidationError(f"--figure {a.figure}: the file exists; give a new name")
    print(HEADER)
    panels = {}
    for run_dir in a.runs:
        data = RunData(run_dir)
        b = band(data)
        name = Path(run_dir).name
        print(row(name, b))
        panels[name] = (b["points"][0], b["points"][1], b["path"])
    if a.figure is not None:
        from gridbot.plots.band import band_figure

        band_figure(panels).savefig(a.figure, dpi=110)
        print(f"wrote {a.figure}")
    return 0
