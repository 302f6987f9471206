"""The near-band figure (``gridbot analyse band --figure``), from arrays."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

#: the classes of :func:`gridbot.analysis.band.band`, in order, and their colours
CLASSES = (("covered", "tab:green"), ("missed: strip", "tab:orange"),
           ("missed: unvisited", "tab:purple"), ("missed: visited", "tab:red"))  # fmt: skip


def band_figure(panels: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Figure:
    """One panel per run: the near-band points coloured by class over the path seen.
    ``panels``: name -> (points ``(k, 2)``, class ``(k,)``, path seen ``(m, 2)``)."""
    n = len(panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig = Figure(figsize=(5.2 * cols, 5.0 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, (name, (pts, cls, path)) in zip(axes, panels.items(), strict=False):
        ax.plot(path[:, 0], path[:, 1], lw=0.2, color="0.75")
        for k, (label, colour) in enumerate(CLASSES):
            sel = cls == k
            share = sel.mean() if sel.size else 0.0
            ax.scatter(pts[sel, 0], pts[sel, 1], s=2 if k else 1, color=colour, lw=0,
                       label=f"{label} ({share:.2f})")  # fmt: skip
        ax.set_aspect("equal")
        ax.set_title(f"{name}: the near-wall band", fontsize=10)
        ax.legend(loc="upper right", fontsize=7, markerscale=5)
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig
