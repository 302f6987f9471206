"""The aliasing figure of a large room (``gridbot analyse aliasing --out``), from arrays."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure


def aliasing_figure(panels: Mapping[str, tuple[np.ndarray, Mapping[int, tuple]]],
                    points: np.ndarray, size: float, far: float) -> Figure:  # fmt: skip
    """A row per condition: the histogram of each PC's farthest firing from its learning
    point (``far``: the line an alias crosses), and the fields of a few PCs over the
    room (``points``: the grid the masks are on) with their learning points.
    ``panels``: label -> (farthest per PC, {pc: (learning point, firing mask)})."""
    fig = Figure(figsize=(10.5, 4.6 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 2, squeeze=False, width_ratios=(1.0, 1.1))
    colours = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange")
    top = max(float(f.max()) for f, _ in panels.values())
    bins = np.linspace(0.0, max(top, far) * 1.02 + 1e-9, 60)
    for row, (label, (farthest, fields)) in enumerate(panels.items()):
        ax = axes[row, 0]
        ax.hist(farthest, bins=bins, color="0.35")
        ax.axvline(far, color="tab:red", ls="--", lw=1)
        n = int(np.count_nonzero(farthest > far))
        ax.set_title(f"{label}: {farthest.size} PCs, {n} fire > {far:g} m away", fontsize=10)
        ax.set_xlabel("farthest firing from the learning point (m)")
        ax.set_ylabel("place cells")
        ax = axes[row, 1]
        for k, (pc, (xy, mask)) in enumerate(fields.items()):
            c = colours[k % len(colours)]
            p = points[mask]
            ax.scatter(p[:, 0], p[:, 1], s=1.5, color=c, marker="s", lw=0,
                       label=f"PC {pc}")  # fmt: skip
            ax.plot(*xy, marker="x", color="k", ms=7, mew=2)
        ax.set_xlim(0, size)
        ax.set_ylim(0, size)
        ax.set_aspect("equal")
        ax.set_title("where four PCs fire (x: where each was learned)", fontsize=10)
        ax.legend(loc="upper right", fontsize=7, markerscale=6)
    return fig
