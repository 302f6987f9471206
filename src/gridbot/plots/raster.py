"""Spike raster plots."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def raster(
    spikes,
    ax=None,
    *,
    dt: float = 0.01,
    order: list[str] | None = None,
    colors: Mapping[str, str] | None = None,
    title: str | None = None,
    markersize: float = 2.0,
):
    """Draw spike rasters, one band per population, stacked bottom to top.

    spikes: a :class:`~gridbot.engine.SpikeRecord`, or a mapping name -> SpikeRecord (e.g.
        ``{"hdc": sim.data["hdc.spikes"], ...}``); any object with ``ticks``, ``indices``
        and ``size`` works.
    ax: the matplotlib axes to draw into; a new figure is made when ``None``.
    dt: seconds per tick (x axis in seconds).
    Returns the axes.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(9, 5))
    records = dict(spikes) if isinstance(spikes, Mapping) else {"": spikes}
    names = list(order) if order is not None else list(records)
    cycle = [f"C{i}" for i in range(10)]
    base, centres, edges = 0, [], []
    for k, name in enumerate(names):
        rec = records[name]
        color = (colors or {}).get(name, cycle[k % len(cycle)])
        ax.plot(np.asarray(rec.ticks) * dt, np.asarray(rec.indices) + base, "|",
                color=color, markersize=markersize, markeredgewidth=0.8)  # fmt: skip
        centres.append(base + rec.size / 2)
        base += rec.size
        edges.append(base)
    for y in edges[:-1]:
        ax.axhline(y - 0.5, color="0.8", linewidth=0.6)
    ax.set_ylim(-0.5, max(base, 1) - 0.5)
    if any(names):
        ax.set_yticks(centres)
        ax.set_yticklabels(names)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("neuron (by population)")
    if title:
        ax.set_title(title)
    return ax
