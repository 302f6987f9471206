"""The figures a run leaves in ``figures/`` (paper Figure 3), read through
:class:`~gridbot.experiment.runfolder.rundata.RunData` and drawn by
:mod:`gridbot.plots.run_figures`.

    all_figures(RunData("runs/latest"))     # (re)draw every figure of a finished run

(a) the trajectory, one panel per stage, (b) place fields, (c) border-cell maps for the
walls to the N, E, S and W (columns), with vision (top) and recalled (bottom), (d) goal-cell
maps: fired with vision, fired without, recalled, (e) a spike raster of every layer over
10 s in the middle of the second stage, (f) recruitment over time, (g) heading error,
position error and wall contacts over time, stages marked (grey: vision off).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from gridbot.experiment.runfolder.rundata import RunData
from gridbot.plots.run_figures import (
    GOAL_COLOURS,
    StageTimes,
    plot_errors,
    plot_firing_map,
    plot_place_fields,
    plot_raster,
    plot_recruitment,
    plot_trajectories,
)
from gridbot.world.model import GOAL_COLOURS as GOAL_NAMES
from gridbot.world.plot import plot_maze

#: the four border directions drawn in figure (c), in the order of its columns (compass
#: order, clockwise from north): label -> (allocentric direction in degrees, arrow)
DIRECTIONS = {"N": (90.0, "↑"), "E": (0.0, "→"), "S": (270.0, "↓"), "W": (180.0, "←")}

#: the figures a run leaves in ``figures/``
FIGURES = (
    "trajectory.png",
    "place_fields.png",
    "border_maps.png",
    "goal_maps.png",
    "raster.png",
    "recruitment.png",
    "errors.png",
)

#: the resolution (m) of the grid the recalled maps of (c) and (d) are drawn on
GRID_M = 0.05


def _save(fig: Figure, path: Path) -> None:
    fig.savefig(path, dpi=130)


def _names(stages, vision: bool) -> str:
    return ", ".join(s.name for s in stages if s.vision == vision) or "none"


def all_figures(data: RunData, out: Path | None = None) -> list[Path]:
    """Write figures (a)-(g) into ``out`` (default ``data.out / 'figures'``); returns the
    paths, in the order of :data:`FIGURES`."""
    out = Path(out) if out is not None else data.out / "figures"
    maze, dt = data.maze, data.dt  # the recording is read first: a damaged one makes nothing
    spans = data.stages
    out.mkdir(exist_ok=True)
    times = [StageTimes(s.name, s.start * dt, s.stop * dt, s.vision) for s in spans]
    vision = np.array([s.vision for s in spans])
    seen, blind = _names(spans, True), _names(spans, False)
    true, stage = data.trajectory(), data.stage_index
    n = len(stage)
    paths = [out / name for name in FIGURES]
    trajectory, place, border, goal, raster, recruitment, errors = paths

    # (a) one panel per stage
    fig = Figure(figsize=(4.6 * len(spans), 4.9), layout="constrained")
    axes = fig.subplots(1, len(spans), squeeze=False, sharex=True, sharey=True)[0]
    plot_trajectories(maze, true, stage, times, axes=axes)
    fig.suptitle("the robot's true path in each stage", fontsize=11)
    _save(fig, trajectory)

    # (b)
    fields = data.place_fields()
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    plot_place_fields(maze, fields.centres, fields.radii, fields.types, ax=fig.add_subplot())
    _save(fig, place)

    # (c) BC maps with vision (spikes during vision stages) and from recall (weights)
    grid = data.free_points(GRID_M)
    recalled, goal_recall = data.recalled_at(grid)  # (c) and (d): the PCs' firing once
    n_bc = recalled.shape[1]
    read = data.spikes_of(["bc", "goalc"])  # one pass over a long run's spikes
    bt, bi = read["bc"]
    b_vis = vision[stage[np.minimum(bt, n - 1)]]
    fig = Figure(figsize=(15, 8), layout="constrained")
    axes = fig.subplots(2, len(DIRECTIONS), sharex=True, sharey=True)
    for col, (label, (deg, arrow)) in enumerate(DIRECTIONS.items()):
        d = int(round(deg / (360 / n_bc))) % n_bc
        fired = np.zeros(n, bool)
        fired[bt[(bi == d) & b_vis]] = True
        head = f"{arrow} wall to the {label} (BC {d} of {n_bc}, {deg:.0f}°)"
        seen_title = f"{head}\nfired with vision: {fired.sum()} ticks"
        plot_firing_map(maze, true[:, :2], fired, "red", seen_title, ax=axes[0, col])
        plot_firing_map(maze, grid, recalled[:, d], "red", f"{head}\nrecalled, vision off",
                        ax=axes[1, col], marker="s", ms=2.0, alpha=0.35)  # fmt: skip
    for ax in axes.flat:
        ax.label_outer()
    fig.suptitle(
        f"border cells (BC): each fires while a wall lies nearer than {data.border_near_m:g} m "
        f"in its {360 / n_bc:g}° sector of directions.  Top: the robot's true position "
        f"at each BC spike with vision ({seen}).\nBottom: the points of a {GRID_M * 100:.0f} cm "
        f"grid of the free space where the BC fires from {recall_source(data)} (vision off, "
        "weights at the end of the run).",
        fontsize=10,
    )
    _save(fig, border)

    # (d) GoalC: fired with vision, fired without vision, recalled map
    fig = Figure(figsize=(15, 5.3), layout="constrained")
    axes = fig.subplots(1, 3, sharex=True, sharey=True)
    for ax in axes:
        plot_maze(maze, ax=ax, dimensions=False, start=False)
    gt, gi = read["goalc"]
    g_vis = vision[stage[np.minimum(gt, n - 1)]]
    for c in range(goal_recall.shape[1]):
        colour = GOAL_COLOURS[c % len(GOAL_COLOURS)]
        p = true[gt[(gi == c) & g_vis]]
        axes[0].plot(p[:, 0], p[:, 1], ".", ms=2, color=colour)
        p = true[gt[(gi == c) & ~g_vis]]
        axes[1].plot(p[:, 0], p[:, 1], ".", ms=2, color=colour)
        q = grid[goal_recall[:, c]]
        axes[2].plot(q[:, 0], q[:, 1], "s", ms=2, mfc="none", color=colour, alpha=0.35)
    axes[0].set_title(f"fired with vision ({seen})", fontsize=9)
    axes[1].set_title(f"fired without vision ({blind})", fontsize=9)
    axes[2].set_title(f"recalled map, vision off ({GRID_M * 100:.0f} cm grid)", fontsize=9)
    for ax in axes:
        ax.label_outer()
    handles = [Line2D([], [], ls="none", marker="s", color=GOAL_COLOURS[c % len(GOAL_COLOURS)],
                      label=f"GoalC {c}: {GOAL_NAMES[c % len(GOAL_NAMES)]} goal")
               for c in range(goal_recall.shape[1])]  # fmt: skip
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(
        "goal cells (GoalC), one per goal colour: dots at the robot's true position at each "
        "spike; squares where the cell fires from place-cell input alone",
        fontsize=10,
    )
    _save(fig, goal)

    # (e) a raster over 10 s in the middle of the second stage (or of the run)
    w = int(10 / dt)
    k = 1 if len(spans) > 1 else 0
    middle = spans[k].start + (spans[k].stop - spans[k].start) // 2
    start = max(0, min(n - w, middle - w // 2))
    st, si = data.spikes(None, start, start + w)
    by_layer = {}
    for name, (a, b) in data.layers.items():
        m = (si >= a) & (si < b)
        by_layer[name] = (st[m] - start, si[m] - a, b - a)
    where = spans[int(stage[min(start, n - 1)])]
    title = (f"spikes of every layer, robot time {start * dt:.0f}–{(start + w) * dt:.0f} s: "
             f"the {where.name} stage, vision {'on' if where.vision else 'off'}\n"
             "(the layers' names: docs/glossary.md)")  # fmt: skip
    fig = Figure(figsize=(9, 10), layout="constrained")
    plot_raster(by_layer, start * dt, dt, ax=fig.add_subplot(), title=title)
    _save(fig, raster)

    # (f)
    fig = Figure(figsize=(7.5, 3.6), layout="constrained")
    plot_recruitment(fields.recruit_ticks, fields.types, dt, times, ax=fig.add_subplot())
    _save(fig, recruitment)

    # (g)
    ticks, herr, perr = data.pose_errors()
    fig = Figure(figsize=(7.5, 6), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True, height_ratios=(1, 1, 0.35))
    clearance = data.border_near_m - maze.robot.radius
    corrections = None
    if data.heading_charge is not None:  # the anchoring's net rotation charge over time
        parts = data.heading_charge
        c_ticks = np.concatenate([t for _k, t, _c, _g in parts])
        charge = np.concatenate([np.where(c == 1, g, -g) for _k, _t, c, g in parts])
        order = np.argsort(c_ticks, kind="stable")
        corrections = (c_ticks[order] * dt, np.cumsum(charge[order]))
    moved = None
    if data.position_charge is not None:  # the wall memory's net position charge, x and y
        moved = [(t * dt, np.cumsum(np.where(c == 1, m, -m))) for _a, t, c, m in
                 data.position_charge]  # fmt: skip
    plot_errors(ticks * dt, herr, perr, clearance=clearance, axes=axes,
                collisions_s=data.collisions() * dt, stages=times,
                odometry=data.protocol.odometry.kind, corrections=corrections,
                position_corrections=moved)  # fmt: skip
    _save(fig, errors)
    return paths


def recall_source(data) -> str:
    """What the BCs fire from with vision off: the fine map (``fine_map.enabled``) or the
    place cells (the paper's recall)."""
    if data.connectome_config.fine_map.enabled:
        return "the fine map alone (the walls seen, held round the robot's position)"
    return "place-cell input alone"
