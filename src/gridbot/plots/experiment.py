"""Figures of a run (paper Figure 3 and DESIGN.md §7): each function takes ``ax=None``,
returns the axes and never touches global rcParams; :func:`all_figures` writes them all."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from gridbot.world.plot import plot_maze  # noqa: E402

STAGE_COLOURS = ("tab:orange", "tab:purple", "tab:gray", "tab:green", "tab:brown")
GOAL_COLOURS = ("red", "green", "blue", "gold")
DIRECTIONS = {"E": 0.0, "N": 90.0, "W": 180.0, "S": 270.0}


def _ax(ax, size=(6.4, 5.6)):
    if ax is None:
        _, ax = plt.subplots(figsize=size)
    return ax


def plot_trajectories(maze, true_pose, stage, stage_names, ax=None):
    """(a) the world with the trajectory of each stage."""
    ax = _ax(ax)
    plot_maze(maze, ax=ax, dimensions=False)
    for k, name in enumerate(stage_names):
        sel = stage == k
        if sel.any():
            p = true_pose[sel]
            ax.plot(p[:, 0], p[:, 1], lw=0.4, alpha=0.7, color=STAGE_COLOURS[k % 5], label=name)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("trajectory per stage")
    return ax


def plot_place_fields(maze, centres, radii, types, ax=None):
    """(b) PC0 (red) and PC1 (blue) field centres and sizes (paper Figure 3B)."""
    ax = _ax(ax)
    plot_maze(maze, ax=ax, dimensions=False, start=False)
    for c, r, t in zip(centres, radii, types, strict=True):
        if not np.isfinite(c).all():
            continue
        colour = "red" if t == 0 else "blue"
        ax.add_patch(Circle(c, r, fill=False, lw=0.6, color=colour, alpha=0.8))
        ax.plot(*c, ".", ms=2, color=colour)
    n0, n1 = int(np.sum(types == 0)), int(np.sum(types == 1))
    ax.set_title(f"place fields (largest blob): {n0} PC0 (red), {n1} PC1 (blue)")
    return ax


def plot_firing_map(maze, points, fired, colour, title, ax=None):
    """Dots where a cell fired (paper Figure 3D-I style)."""
    ax = _ax(ax)
    plot_maze(maze, ax=ax, dimensions=False, start=False)
    p = points[fired]
    ax.plot(p[:, 0], p[:, 1], ".", ms=1.5, color=colour, alpha=0.6)
    ax.set_title(title, fontsize=8)
    return ax


def plot_raster(spikes_by_layer: dict[str, np.ndarray], t0: float, dt: float, ax=None):
    """(e) a raster of every layer over a window; layers stacked, each at least
    ``min_rows`` rows tall so that small layers (1-8 cells) stay visible."""
    ax = _ax(ax, (8, 7))
    base = 0.0
    ticks, labels = [], []
    for k, (name, (t, i, n)) in enumerate(spikes_by_layer.items()):
        h = max(n, 24)
        ax.plot(t0 + t * dt, base + (i + 0.5) * h / n, "|", ms=1.5, color=f"C{k % 10}")
        ticks.append(base + h / 2)
        labels.append(f"{name} ({n})")
        base += h
        ax.axhline(base, color="0.85", lw=0.4)
    ax.set_yticks(ticks, labels, fontsize=6)
    ax.set_xlabel("robot time (s)")
    ax.set_ylim(0, base)
    ax.set_title("spikes of every layer")
    return ax


def plot_recruitment(recruit_ticks, types, dt, stage_ends, stage_names, ax=None):
    """(f) PCs recruited over time."""
    ax = _ax(ax, (7, 3.5))
    for t, colour, label in ((0, "red", "PC0"), (1, "blue", "PC1")):
        tt = np.sort(recruit_ticks[types == t]) * dt / 60
        ax.step(np.r_[0, tt], np.arange(len(tt) + 1), where="post", color=colour, label=label)
    for e, name in zip(stage_ends, stage_names, strict=True):
        ax.axvline(e * dt / 60, color="0.6", lw=0.6, ls="--")
        ax.text(e * dt / 60, 0, f" {name} end", fontsize=6, rotation=90, va="bottom")
    ax.set_xlabel("robot time (min)")
    ax.set_ylabel("recruited")
    ax.legend()
    return ax


def plot_errors(t, heading_err, pos_err, clearance=None, axes=None, collisions_s=None):
    """(g) heading and position error over time; ``collisions_s`` (robot seconds of
    contact onsets) are marked along the position panel's time axis."""
    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
    axes[0].plot(t / 60, heading_err, lw=0.5)
    axes[0].set_ylabel("heading error (°)")
    axes[1].plot(t / 60, pos_err, lw=0.5)
    axes[1].set_ylabel("position error (m)")
    if clearance is not None:
        axes[1].axhline(clearance, color="r", ls="--", lw=0.6, label="wall clearance")
    if collisions_s is not None and len(collisions_s):
        c = np.asarray(collisions_s) / 60
        axes[1].plot(c, np.zeros_like(c), "|", color="k", ms=10, mew=0.8,
                     label=f"collisions ({len(c)})")  # fmt: skip
    if clearance is not None or (collisions_s is not None and len(collisions_s)):
        axes[1].legend(fontsize=7)
    axes[1].set_xlabel("robot time (min)")
    return axes


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def all_figures(run: Any, report: dict) -> None:
    """Write figures (a)-(g) into ``run.out / 'figures'``."""
    out = run.out / "figures"
    out.mkdir(exist_ok=True)
    agent, maze, dt = run.agent, run.maze, run.dt
    names = [s.name for s in run.protocol.stages]
    vision = np.array([s.vision for s in run.protocol.stages])
    with h5py.File(run.out / "recording.h5", "r") as f:
        table = f["tick"][()]
        sp_t = f["spikes/tick"][()]
        sp_i = f["spikes/index"][()]
        layers = json.loads(f.attrs["layers"])
        hits = f["collisions"][()] * dt  # robot seconds of contact onsets
    true, stage = table[:, :3], table[:, 7].astype(np.int64)

    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    plot_trajectories(maze, true, stage, names, ax=ax)
    _save(fig, out / "trajectory.png")

    centres, radii, types, recruit = agent.place_field_summary()
    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    plot_place_fields(maze, centres, radii, types, ax=ax)
    _save(fig, out / "place_fields.png")

    # (c) BC maps with vision (spikes during vision stages) and from recall (weights)
    bc0, bc1 = layers["bc"]
    n_bc = bc1 - bc0
    from gridbot.experiment.metrics import free_points

    grid = free_points(maze, 0.05)
    recalled = agent.border_cells_at(grid)
    vis_ticks = vision[stage]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.5))
    for col, (label, deg) in enumerate(DIRECTIONS.items()):
        d = int(round(deg / (360 / n_bc))) % n_bc
        sel = (sp_i == bc0 + d) & vis_ticks[np.minimum(sp_t, len(stage) - 1)]
        fired = np.zeros(len(true), bool)
        fired[sp_t[sel]] = True
        plot_firing_map(maze, true[:, :2], fired, "red", f"BC {label} with vision", ax=axes[0, col])
        plot_firing_map(
            maze, grid, recalled[:, d], "red", f"BC {label} recalled (no vision)", ax=axes[1, col]
        )
    _save(fig, out / "border_maps.png")

    # (d) GoalC maps with and without vision
    g0, _ = layers["goalc"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    plot_maze(maze, ax=axes[0], dimensions=False, start=False)
    plot_maze(maze, ax=axes[1], dimensions=False, start=False)
    goal_recall = agent.goal_cells_at(grid)
    for c in range(4):
        sel = (sp_i == g0 + c) & vis_ticks[np.minimum(sp_t, len(stage) - 1)]
        p = true[sp_t[sel]]
        axes[0].plot(p[:, 0], p[:, 1], ".", ms=2, color=GOAL_COLOURS[c])
        sel = (sp_i == g0 + c) & ~vis_ticks[np.minimum(sp_t, len(stage) - 1)]
        p = true[sp_t[sel]]
        axes[1].plot(p[:, 0], p[:, 1], ".", ms=2, color=GOAL_COLOURS[c])
        q = grid[goal_recall[:, c]]
        axes[1].plot(q[:, 0], q[:, 1], "s", ms=2, mfc="none", color=GOAL_COLOURS[c], alpha=0.3)
    axes[0].set_title("GoalC firing with vision")
    axes[1].set_title("GoalC without vision (dots: blind stage, squares: recalled map)")
    _save(fig, out / "goal_maps.png")

    # (e) raster over 10 s in the middle of the explore stage (or the run)
    w = int(10 / dt)
    start = max(
        0,
        min(
            len(true) - w,
            run.stage_ticks[0] + run.stage_ticks[1] // 2
            if len(run.stage_ticks) > 1
            else len(true) // 2,
        ),
    )
    sel = (sp_t >= start) & (sp_t < start + w)
    by_layer = {}
    for name, (a, b) in layers.items():
        m = sel & (sp_i >= a) & (sp_i < b)
        by_layer[name] = (sp_t[m] - start, sp_i[m] - a, b - a)
    fig, ax = plt.subplots(figsize=(9, 8))
    plot_raster(by_layer, start * dt, dt, ax=ax)
    _save(fig, out / "raster.png")

    fig, ax = plt.subplots(figsize=(7, 3.5))
    plot_recruitment(recruit, types, dt, np.cumsum(run.stage_ticks), names, ax=ax)
    _save(fig, out / "recruitment.png")

    from gridbot.experiment.report import pose_errors

    ticks, herr, perr = pose_errors(run.out / "recording.h5")
    fig, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
    plot_errors(ticks * dt, herr, perr, clearance=agent.clearance_m, axes=axes,
                collisions_s=hits)  # fmt: skip
    _save(fig, out / "errors.png")
