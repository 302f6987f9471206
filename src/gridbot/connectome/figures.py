"""Regenerate the figures of ``docs/connectome.md`` (``python -m gridbot.connectome.figures``).

- ``connectome_wiring.png``: the wiring diagram drawn from the network description;
- ``connectome_maps.png``: place fields and BC firing maps with vision on and off
  (the paper's Fig. 3 in a synthetic room, open loop).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from gridbot.connectome import Brain, Connectome
from gridbot.connectome.plot import border_map, place_fields, wiring_diagram
from gridbot.connectome.synthetic import Box, integrate, lawnmower_path, segments_odometry

BLIND = np.full(64, np.nan)
NONE = np.full(64, -1)


def _wall_loop(conn: Connectome):
    """Two passes with vision and one without around a 3 m x 2 m room, 0.15 m from
    the walls; returns the brain, the poses and the per-tick BC spikes of each pass."""
    brain = Brain(conn, backend="numba", seed=0)
    box, d = Box(0.0, 0.0, 3.0, 2.0), 0.15
    w, h = 3.0 - 2 * d, 2.0 - 2 * d
    start, segs = (d, d, 0.0), [(0.0, w), (90.0, h), (90.0, w), (90.0, h), (90.0, 0.0)]
    vs, ws = segments_odometry(segs, dt=conn.config.dt, v=0.2, turn_deg_per_tick=0.5)
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    angles, zero = brain.encoder.ray_angles_deg, np.zeros(brain.n_sdc)
    passes = []
    for vision in (True, True, False):
        rows = []
        for k in range(len(vs)):
            scan, colour = box.scan(poses[k], angles) if vision else (BLIND, NONE)
            brain.step(scan, colour, (vs[k], ws[k]), zero, 0.0)
            rows.append(brain.spikes("bcv" if vision else "bc"))
        passes.append(np.array(rows))
    return brain, poses, passes


def _lawnmower(conn: Connectome) -> tuple[Brain, np.ndarray]:
    brain = Brain(conn, backend="numba", seed=0)
    box = Box()
    start, vs, ws, poses = lawnmower_path(box, dt=conn.config.dt, spacing=0.5, margin=0.2)
    brain.reset(heading_deg=start[2], position=start[:2])
    angles, zero = brain.encoder.ray_angles_deg, np.zeros(brain.n_sdc)
    for k in range(len(vs)):
        scan, colour = box.scan(poses[k], angles)
        rec = 1.0 if box.wall_distance(poses[k, :2])[0] > 0.45 else 0.0
        brain.step(scan, colour, (vs[k], ws[k]), zero, rec)
    return brain, poses


def main(out: str | Path = "docs/figures") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ax = wiring_diagram(Connectome())
    ax.figure.tight_layout()
    ax.figure.savefig(out / "connectome_wiring.png", dpi=110)
    plt.close(ax.figure)

    conn = Connectome({"place": {"n_cells": 2000}})
    brain, poses, passes = _wall_loop(conn)
    mower, path = _lawnmower(conn)
    fig, axs = plt.subplots(1, 4, figsize=(20, 4.8))
    place_fields(conn, brain.sim, np.arange(0, 3, 0.005), np.arange(0, 2, 0.005), ax=axs[0])
    axs[0].set_title("wall loop: place fields (learned GC→PC)")
    dirs = ((33, "tab:red"), (6, "tab:green"), (15, "tab:blue"), (24, "tab:orange"),
            (0, "tab:purple"), (9, "tab:brown"))  # fmt: skip
    panels = (
        (axs[1], passes[1], "BC firing, vision on (visual BC)"),
        (axs[2], passes[2], "BC firing, vision off (PC→BC recall)"),
    )
    for ax, fired, title in panels:
        for d, colour in dirs:
            border_map(poses[:, :2], fired, d, conn.bc_deg[d], ax=ax, colour=colour)
        ax.set_title(title)
        ax.set_xlim(0, 3)
        ax.set_ylim(0, 2)
        ax.legend(fontsize=7, markerscale=4, loc="center", ncol=2)
    for ax in axs[:3]:
        ax.plot([0, 3, 3, 0, 0], [0, 0, 2, 2, 0], "k-", lw=1)
    place_fields(conn, mower.sim, np.arange(0, 1.5, 0.0025), np.arange(0, 1.2, 0.0025),
                 ax=axs[3])  # fmt: skip
    axs[3].plot(path[:, 0], path[:, 1], "k-", lw=0.3)
    axs[3].set_xlim(0, 1.5)
    axs[3].set_ylim(0, 1.2)
    axs[3].set_title("4 m x 3 m lawn-mower, detail")
    fig.tight_layout()
    fig.savefig(out / "connectome_maps.png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main(*sys.argv[1:])
