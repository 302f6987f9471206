"""Pictures of a world. Each function takes ``ax=None`` (a new figure when None), returns
the axes and never touches global rcParams."""

from __future__ import annotations

import numpy as np

from gridbot.world import geometry
from gridbot.world.model import Maze

WALL_COLOUR = "0.35"


def _axes(ax, figsize=(6.4, 5.6)):
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=figsize, layout="constrained").add_subplot()
    return ax


def plot_maze(
    maze: Maze, ax=None, *, dimensions: bool = True, start: bool = True, marks=()
):  # fmt: skip
    """Top view: walls, goal patches in their colours, start pose arrow, axes in metres.
    ``marks`` are extra dimension lines ``(from, to, label)`` (e.g. ``default.DIMENSIONS``)."""
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    for corners in geometry.wall_corners(maze):
        ax.add_patch(Polygon(corners, closed=True, fc=WALL_COLOUR, ec="none", zorder=2))
    for g in maze.goals:
        w = maze.walls[g.wall]
        d, n = w.direction, w.normal * g.side
        face = np.asarray(w.start) + n * w.thickness / 2
        a, b = face + d * g.extent[0], face + d * g.extent[1]
        depth = max(0.06, w.thickness)
        quad = np.array([a, b, b + n * depth, a + n * depth])
        ax.add_patch(Polygon(quad, closed=True, fc=g.rgba, ec="k", lw=0.5, zorder=3))
        label = a + (b - a) / 2 + n * (depth + 0.12)
        ax.text(*label, g.colour, ha="center", va="center", fontsize=8, zorder=4)
    if start:
        s, r = maze.start, maze.robot
        ax.add_patch(_circle((s.x, s.y), r.radius))
        ax.annotate(
            "",
            xy=(s.x + 0.4 * np.cos(s.heading), s.y + 0.4 * np.sin(s.heading)),
            xytext=(s.x, s.y),
            arrowprops={"arrowstyle": "->", "lw": 1.5, "color": "tab:purple"},
            zorder=5,
        )
        ax.text(s.x + 0.15, s.y - 0.12, "start", fontsize=8, color="tab:purple")
    for a, b, text in marks:
        _dimension(
            ax, a, b, f"{text} m", rot=90 if abs(b[0] - a[0]) < 1e-9 else 0, colour="tab:blue"
        )
    xmin, ymin, xmax, ymax = maze.bounds()
    if dimensions:
        _dimension(ax, (xmin, ymin - 0.3), (xmax, ymin - 0.3), f"{xmax - xmin:.2f} m")
        _dimension(ax, (xmax + 0.3, ymin), (xmax + 0.3, ymax), f"{ymax - ymin:.2f} m", rot=90)
    ax.set_xlim(xmin - 0.5, xmax + 0.6)
    ax.set_ylim(ymin - 0.6, ymax + 0.4)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(maze.name)
    ax.grid(True, lw=0.3, alpha=0.5)
    return ax


def _circle(centre, radius):
    from matplotlib.patches import Circle

    return Circle(centre, radius, fc="tab:purple", alpha=0.35, ec="tab:purple", zorder=4)


def _dimension(ax, a, b, text, rot=0, colour="k"):
    arrow = {"arrowstyle": "<->", "lw": 0.8, "color": colour, "shrinkA": 0, "shrinkB": 0}
    ax.annotate("", xy=b, xytext=a, arrowprops=arrow)
    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    ax.text(*mid, text, ha="center", va="center", rotation=rot, fontsize=7, color=colour,
            bbox={"fc": "white", "ec": "none", "pad": 1})  # fmt: skip


def plot_scan(pose, angles, scan, colour, ax=None, *, range_max: float = 4.0):
    """Rays of one scan from ``pose`` (x, y, heading) on a top view: hits in the goal
    colour (grey for walls), rays without return dotted to ``range_max``."""
    from gridbot.world.model import GOAL_COLOURS, GOAL_RGBA

    ax = _axes(ax)
    x, y, h = pose
    a = h + np.asarray(angles)
    finite = np.isfinite(scan)
    reach = np.where(finite, scan, range_max)
    ends = np.stack([x + reach * np.cos(a), y + reach * np.sin(a)], axis=1)
    for k, (ex, ey) in enumerate(ends):
        if np.isnan(scan[k]):
            continue
        style = "-" if finite[k] else ":"
        ax.plot([x, ex], [y, ey], style, color="tab:orange", lw=0.4, alpha=0.6, zorder=6)
    cols = [GOAL_RGBA[GOAL_COLOURS[c]] if c >= 0 else (0.2, 0.2, 0.2, 1) for c in colour]
    ax.scatter(ends[finite, 0], ends[finite, 1], s=6, c=np.array(cols)[finite], zorder=7)
    return ax


def plot_rgbd(rgb: np.ndarray, depth: np.ndarray, axes=None, *, range_max: float = 4.0):
    """The camera's RGB image and depth image side by side; returns ``(ax_rgb, ax_depth)``."""
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.0, 3.4), layout="constrained")
        axes = fig.subplots(1, 2)
    ax_rgb, ax_depth = axes
    ax_rgb.imshow(rgb)
    ax_rgb.set_title("RGB")
    im = ax_depth.imshow(np.clip(depth, 0, range_max * 1.5), cmap="viridis_r")
    ax_depth.set_title("depth (m, along the optical axis)")
    ax_depth.figure.colorbar(im, ax=ax_depth, shrink=0.8)
    h = rgb.shape[0]
    for ax in axes:
        ax.axhline((h - 1) / 2, color="w", lw=0.5, ls="--")
        ax.set_xticks([])
        ax.set_yticks([])
    return ax_rgb, ax_depth
