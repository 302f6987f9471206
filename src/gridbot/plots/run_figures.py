"""The figures of a run (paper Figure 3): each function draws the arrays it is given,
takes ``ax=None`` (``axes=None`` for the figures of several panels: a new figure) and
returns the axes, and never touches global rcParams. Nothing here reads a run folder:
:mod:`gridbot.experiment.report.figures` reads the run through ``RunData`` and calls these.

The time axes (recruitment, errors) mark the stages (:class:`StageTimes`): a dashed line
at each boundary, the stage's name above it and a grey band where vision is off."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import MaxNLocator

from gridbot.errors import ValidationError
from gridbot.world.plot import plot_maze

STAGE_COLOURS = ("tab:orange", "tab:purple", "tab:gray", "tab:green", "tab:brown")
GOAL_COLOURS = ("red", "green", "blue", "gold")
#: the shade of the time spans without vision
BLIND_SHADE = {"color": "0.88", "lw": 0, "zorder": 0}


class StageTimes(NamedTuple):
    """One stage on a time axis: robot seconds ``[start_s, stop_s)`` and whether the
    robot saw."""

    name: str
    start_s: float
    stop_s: float
    vision: bool


def _ax(ax, size=(6.4, 5.6)):
    if ax is None:
        ax = Figure(figsize=size, layout="constrained").add_subplot()
    return ax


def mark_stages(ax: Axes, stages: Sequence[StageTimes], *, per_s: float = 1 / 60,
                names: bool = True) -> Axes:  # fmt: skip
    """Mark ``stages`` on a time axis in units of ``per_s`` per second (default minutes):
    dashed lines between stages, a grey band over the stages without vision and (``names``)
    each stage's name above its span (give the axes' title ``pad=14``)."""
    for k, s in enumerate(stages):
        a, b = s.start_s * per_s, s.stop_s * per_s
        if not s.vision:
            ax.axvspan(a, b, **BLIND_SHADE)
        if k:
            ax.axvline(a, color="0.45", lw=0.7, ls="--", zorder=1)
        if names:  # just above the axes, so that no legend or curve hides them
            ax.text((a + b) / 2, 1.01, s.name + ("" if s.vision else " (no vision)"),
                    transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=7,
                    color="0.3")  # fmt: skip
    return ax


def stage_legend_handle() -> Patch:
    """The legend entry of the grey band :func:`mark_stages` draws."""
    return Patch(facecolor=BLIND_SHADE["color"], label="vision off")


def plot_trajectories(maze, true_pose: np.ndarray, stage: np.ndarray,
                      stages: Sequence[StageTimes], axes=None) -> np.ndarray:  # fmt: skip
    """(a) one panel per stage: the maze and the robot's true path in that stage, where
    the stage began (circle) and ended (cross), titled with its time span, vision and path
    length. ``stage``: per tick, the index into ``stages``."""
    if axes is None:
        fig = Figure(figsize=(4.6 * len(stages), 4.9), layout="constrained")
        axes = fig.subplots(1, len(stages), squeeze=False, sharex=True, sharey=True)[0]
    for k, (ax, s) in enumerate(zip(axes, stages, strict=True)):
        plot_maze(maze, ax=ax, dimensions=False, start=k == 0)
        colour = STAGE_COLOURS[k % len(STAGE_COLOURS)]
        p = true_pose[stage == k, :2]
        span = f"{s.start_s / 60:.0f}–{s.stop_s / 60:.0f} min"
        vision = "vision on" if s.vision else "vision off"
        if len(p):
            length = np.hypot(*np.diff(p, axis=0).T).sum()
            ax.plot(p[:, 0], p[:, 1], lw=0.5, alpha=0.8, color=colour)
            ax.plot(*p[0], "o", ms=7, mfc="none", mew=1.5, color="k", zorder=6)
            ax.plot(*p[-1], "x", ms=7, mew=1.5, color="k", zorder=6)
            ax.set_title(f"{k + 1}. {s.name}: {span}, {vision}\n{length:.0f} m of path",
                         fontsize=9)  # fmt: skip
        else:
            ax.set_title(f"{k + 1}. {s.name}: not reached", fontsize=9)
        ax.label_outer()
    marks = [
        Line2D([], [], ls="none", marker="o", mfc="none", mew=1.5, color="k", label="stage begins"),
        Line2D([], [], ls="none", marker="x", mew=1.5, color="k", label="stage ends"),
    ]
    axes[-1].legend(handles=marks, loc="upper center", fontsize=7, ncol=2)
    return axes


def plot_place_fields(maze, centres, radii, types, ax=None) -> Axes:
    """(b) each recruited PC's field: the largest connected blob of where it fires, drawn
    as a circle of the blob's area at its centre; PC0 red, PC1 blue (paper Figure 3B)."""
    ax = _ax(ax)
    plot_maze(maze, ax=ax, dimensions=False, start=False)
    for c, r, t in zip(centres, radii, types, strict=True):
        if not np.isfinite(c).all():
            continue
        colour = "red" if t == 0 else "blue"
        ax.add_patch(Circle(c, r, fill=False, lw=0.6, color=colour, alpha=0.8))
        ax.plot(*c, ".", ms=2, color=colour)
    n0, n1 = int(np.sum(types == 0)), int(np.sum(types == 1))
    empty = int(np.sum(~np.isfinite(np.asarray(centres, float)).all(axis=1)))
    note = f" ({empty} without a field)" if empty else ""
    ax.set_title(f"place fields of the {n0 + n1} recruited PCs{note}: each a circle of the area "
                 f"of its largest blob\nred: {n0} PC0, recruited where a border was near; "
                 f"blue: {n1} PC1, where no PC1 fired", fontsize=8.5)  # fmt: skip
    return ax


def plot_firing_map(maze, points, fired, colour, title, ax=None, *, marker: str = ".",
                    ms: float = 2.5, alpha: float = 0.6) -> Axes:  # fmt: skip
    """Markers at the ``points`` where a cell fired (paper Figure 3D-I style)."""
    ax = _ax(ax)
    plot_maze(maze, ax=ax, dimensions=False, start=False)
    p = points[fired]
    ax.plot(p[:, 0], p[:, 1], marker, ms=ms, color=colour, alpha=alpha, mew=0.5, ls="none")
    ax.set_title(title, fontsize=9)
    return ax


def row_heights(sizes: Sequence[int], min_share: float) -> np.ndarray:
    """Height of each layer's band in a raster: its number of cells, but at least
    ``min_share`` of the total height (so a layer of one cell gets room for its label)."""
    n = np.asarray(sizes, float)
    small = np.sum(n < n.max())
    if min_share * small >= 1:
        raise ValidationError(
            f"row_heights: min_share={min_share} leaves no room for {small} small layers; "
            f"give min_share < {1 / small:.3g}"
        )
    m = 0.0
    for _ in range(100):  # the fixed point m = min_share * sum(max(n, m)): a contraction
        m, old = min_share * np.maximum(n, m).sum(), m
        if abs(m - old) < 1e-9 * m:
            break
    return np.maximum(n, m)


def plot_raster(
    spikes_by_layer: Mapping[str, tuple], t0: float, dt: float, ax=None, *,
    title: str = "spikes of every layer", min_share: float = 1 / 48,
) -> Axes:  # fmt: skip
    """(e) a raster of every layer over a window, the first layer at the top. Each spike is
    a vertical mark filling its cell's row (at least 1.2 pt tall); every layer gets a band of
    at least ``min_share`` of the height (:func:`row_heights`), so the one-cell layers are
    visible and their labels do not overlap. ``spikes_by_layer``: ``name -> (ticks from t0,
    cell index in the layer, number of cells)``."""
    ax = _ax(ax, (9, 10))
    layers = list(spikes_by_layer.items())
    # more layers than min_share leaves room for (the anchoring's): each gets less
    share = min(min_share, 0.9 / max(len(layers), 1))
    heights = row_heights([n for _, (_, _, n) in layers], share)
    fig = ax.get_figure()
    points = max(ax.get_position().height * fig.get_size_inches()[1] * 72, 1.0)
    least = 1.2 * heights.sum() / points  # a mark at least 1.2 pt tall, even in a 500-row band
    base = 0.0
    ticks, labels = [], []
    for k, ((name, (t, i, n)), h) in enumerate(zip(layers, heights, strict=True)):
        row = h / n
        y = base + (np.asarray(i) + 0.5) * row
        half = max(0.4 * row, least / 2)
        ax.vlines(t0 + np.asarray(t) * dt, y - half, y + half, lw=0.6, color=f"C{k % 10}")
        ticks.append(base + h / 2)
        labels.append(f"{name} ({n})")
        base += h
        ax.axhline(base, color="0.8", lw=0.4)
    ax.set_yticks(ticks, labels, fontsize=7)
    ax.tick_params(axis="y", length=0)
    ax.set_ylim(base, 0)
    ax.set_xlabel("robot time (s)")
    ax.set_ylabel("layer (cells)")
    ax.set_title(title, fontsize=10)
    return ax


def plot_recruitment(recruit_ticks, types, dt: float, stages: Sequence[StageTimes],
                     ax=None) -> Axes:  # fmt: skip
    """(f) how many PCs of each type had been recruited by each time of the run (the
    count holds to the end of the run), with the stages marked."""
    ax = _ax(ax, (7, 3.5))
    end = stages[-1].stop_s / 60
    mark_stages(ax, stages)
    for t, colour, label in ((0, "red", "PC0"), (1, "blue", "PC1")):
        tt = np.sort(recruit_ticks[types == t]) * dt / 60
        ax.step(np.r_[0, tt, end], np.r_[np.arange(len(tt) + 1), len(tt)], where="post",
                color=colour, label=f"{label} ({len(tt)})")  # fmt: skip
    ax.set_xlim(0, end)
    ax.set_ylim(0, max(1.0, 1.12 * max(np.sum(types == 0), np.sum(types == 1))))
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("robot time (min)")
    ax.set_ylabel("PCs recruited")
    handles = [*ax.get_legend_handles_labels()[0]]
    if not all(s.vision for s in stages):
        handles.append(stage_legend_handle())
    ax.legend(handles=handles, loc="center right", fontsize=7)
    ax.set_title("place cells recruited over time", fontsize=10, pad=14)
    return ax


def _quote(values: np.ndarray, unit: str) -> str:
    """``max X, final Y`` with enough digits for a tiny error to read as tiny."""
    if not len(values):
        return "no samples"
    return f"max {values.max():.3g}{unit}, final {values[-1]:.3g}{unit}"


def _net_corrections(ax, lines, unit: str) -> None:
    """The anchoring's cumulative corrections on ``ax``'s right axis: ``lines`` of
    ``(t_s, net, colour, what, suffix)`` (an empty one is left out)."""
    r = ax.twinx()
    for ts, net, colour, what, suffix in lines:
        ts, net = np.asarray(ts, float) / 60, np.asarray(net, float)
        if not ts.size:
            continue
        step = max(1, ts.size // 4000)  # a line, not a million points
        label = f"net {what} correction by the anchoring ({net[-1]:+.1f}{suffix})"
        r.plot(ts[::step], net[::step], lw=0.8, color=colour, label=label)
    r.set_ylabel(f"net correction ({unit})", color="C2", fontsize=8)
    r.tick_params(axis="y", colors="C2", labelsize=7)
    r.legend(loc="upper right", fontsize=7)


def plot_errors(
    t, heading_err, pos_err, clearance=None, axes=None, collisions_s=None, *,
    stages: Sequence[StageTimes] = (), odometry: str | None = None,
    heading_floor_deg: float = 1.0, position_floor_m: float = 0.05, corrections=None,
    position_corrections=None,
) -> np.ndarray:  # fmt: skip
    """(g) three panels over robot time: heading error (deg), position error (m) with the
    wall ``clearance`` and the wall-contact onsets (``collisions_s``, robot seconds), and
    the ``stages`` marked on each. The error axes start at 0 (a sliver below, so that a
    zero error shows above the spine) and reach at least
    ``heading_floor_deg`` / ``position_floor_m``, so the rounding-level errors of ideal
    odometry read as a flat zero (their size is written in the panel) and a drift of tens of
    degrees still fits. ``corrections``: ``(t_s, net_deg)``, the wall compass's
    cumulative heading correction, drawn on the heading panel's right axis;
    ``position_corrections``: ``[(t_s, net_x_m), (t_s, net_y_m)]``, the wall memory's
    cumulative position corrections, on the position panel's right axis (cm)."""
    if axes is None:
        fig = Figure(figsize=(7.5, 6), layout="constrained")
        axes = fig.subplots(3, 1, sharex=True, height_ratios=(1, 1, 0.35))
    t = np.asarray(t, float) / 60
    heading_err, pos_err = np.asarray(heading_err, float), np.asarray(pos_err, float)
    collisions_s = np.asarray([] if collisions_s is None else collisions_s, float)
    end = max(stages[-1].stop_s / 60 if stages else 0.0, t.max() if len(t) else 0.0)
    for k, ax in enumerate(axes):
        mark_stages(ax, stages, names=k == 0)
    h, p, c = axes
    top = max(heading_floor_deg, 1.1 * heading_err.max(initial=0.0))
    h.plot(t, heading_err, lw=0.6, color="C0", label=_quote(heading_err, "°"))
    h.set_ylim(-0.02 * top, top)  # a sliver below 0: an error of ~0 shows above the spine
    h.set_ylabel("heading error (°)")
    h.legend(loc="upper left", fontsize=7)
    if corrections is not None and len(corrections[0]):
        _net_corrections(h, [(*corrections, "C2", "heading", "° at the end")], "°")
    if position_corrections is not None and any(len(ts) for ts, _n in position_corrections):
        xy = zip(position_corrections, "xy", ("C2", "C4"), strict=True)
        cm = [(ts, 100 * np.asarray(net, float), c, axis, " cm") for (ts, net), axis, c in xy]
        _net_corrections(p, cm, "cm")
    p.plot(t, pos_err, lw=0.6, color="C0", label=_quote(pos_err, " m"))
    top = max(position_floor_m, 1.1 * pos_err.max(initial=0.0))
    if clearance is not None:
        p.axhline(clearance, color="r", ls="--", lw=0.7, label=f"wall clearance ({clearance:g} m)")
        top = max(top, 1.2 * clearance)
    p.set_ylim(-0.02 * top, top)
    p.set_ylabel("position error (m)")
    handles = p.get_legend_handles_labels()[0]
    if not all(s.vision for s in stages):
        handles.append(stage_legend_handle())
    p.legend(handles=handles, loc="upper left" if position_corrections else "best", fontsize=7)
    c.eventplot(collisions_s / 60, lineoffsets=0.5, linelengths=0.8, lw=0.6, colors="k")
    c.set_ylim(0, 1)
    c.set_yticks([])
    c.set_ylabel("contacts", fontsize=8)
    n = len(collisions_s)
    c.text(0.01, 0.5, f"{n} wall-contact onsets" if n else "no wall contacts",
           transform=c.transAxes, fontsize=7, va="center",
           bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})  # fmt: skip
    c.set_xlim(0, end if end > 0 else None)
    c.set_xlabel("robot time (min)")
    what = "error of the network's decoded pose"
    h.set_title(f"{what} ({odometry} odometry)" if odometry else what, fontsize=10, pad=14)
    return axes
