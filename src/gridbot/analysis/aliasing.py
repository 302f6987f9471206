"""Do place fields alias in a 30 m world? The network itself, mapped open loop.

    gridbot analyse aliasing [--size 30] [--rows 3] [--out aliasing.png]

The default connectome (and the same modules without the gate, ``place.gate_layer:
null``) drives along a lawn-mower over an open ``size`` x ``size`` m room, rows ``rows``
m apart, recruiting as the closed loop does (PC1 where no PC fires, away from the walls).
Then every learned PC's firing (its GC current and the gate, :func:`decode.pc_firing`)
is sampled on a 10 cm grid over the room: the farthest point where it fires from its
learning point (the true pose of its recruitment tick) says whether it aliases. The test
``tests/connectome/test_gate.py`` asserts what this prints; ``--out`` draws it
(:func:`gridbot.plots.aliasing.aliasing_figure`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np


@dataclass
class MappedRoom:
    """An open room mapped open loop: the brain, each learned PC's learning point (pc ->
    (x, y)), the true poses (ticks x 3) and the room's side."""

    brain: object
    learned: dict[int, np.ndarray]
    poses: np.ndarray
    size: float


def map_open_room(conn, size: float = 30.0, rows: float = 3.0, v: float = 0.25) -> MappedRoom:
    """Drive ``conn`` open loop along a lawn-mower (rows ``rows`` m apart) over an open
    ``size`` x ``size`` m room, recruiting where no PC fires more than 0.5 m from a wall."""
    from gridbot.connectome import Brain
    from gridbot.connectome.synthetic import Box, integrate, lawnmower, segments_odometry

    brain = Brain(conn, seed=0)
    box = Box(0.0, 0.0, size, size)
    start, segs = lawnmower(box, spacing=rows, margin=0.3)
    vs, ws = segments_odometry(segs, dt=conn.config.dt, v=v)
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2], decode_centre=(size / 2, size / 2))
    angles = brain.encoder.ray_angles_deg
    for k in range(len(vs)):
        scan, colour = box.scan(poses[k], angles)
        recruit = 1.0 if box.wall_distance(poses[k][:2])[0] > 0.5 else 0.0
        drive = np.cos(np.deg2rad(conn.sdc_deg - poses[k][2])).clip(0, None)
        brain.step(scan, colour, (vs[k], ws[k]), drive, recruit)
    learned = {int(pc): poses[int(t)][:2] for t, pc, _ in brain.recruitment.events}
    return MappedRoom(brain, learned, poses, float(size))


def room_grid(size: float, step: float = 0.1) -> np.ndarray:
    """``(n, 2)``: the centres of a ``step`` grid over the room."""
    xs = np.arange(step / 2, size, step)
    gx, gy = np.meshgrid(xs, xs)
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def farthest_firing(
    conn, room: MappedRoom, step: float = 0.1, keep: tuple[int, ...] = ()
) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Per learned PC (in index order), the farthest point of a ``step`` grid over the
    room where it fires from its learning point; and the firing masks of the PCs in
    ``keep`` (for the figure)."""
    from gridbot.connectome import decode

    pts = room_grid(room.size, step)
    cells = np.array(sorted(room.learned))
    out, masks = np.zeros(cells.size), {}
    for lo in range(0, cells.size, 100):
        part = cells[lo : lo + 100]
        fire = decode.pc_firing(conn, room.brain.sim, pts, part)
        for j, c in enumerate(part):
            d = np.hypot(*(pts[fire[:, j]] - room.learned[c]).T)
            out[lo + j] = d.max() if d.size else 0.0
            if int(c) in keep:
                masks[int(c)] = fire[:, j].copy()
    return out, masks


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--size", type=float, default=30.0,
                        help="side of the open room, m (default: %(default)s)")  # fmt: skip
    parser.add_argument("--rows", type=float, default=3.0,
                        help="lawn-mower rows this far apart, m "
                        "(default: %(default)s)")  # fmt: skip
    parser.add_argument("--far", type=float, default=2.0,
                        help="a PC firing farther than this from its learning point "
                        "aliases, m (default: %(default)s)")  # fmt: skip
    parser.add_argument("--out", metavar="FILE.png",
                        help="draw the farthest firing and some fields (a new "
                        "file)")  # fmt: skip


def main(args: argparse.Namespace) -> int:
    from pathlib import Path

    from gridbot.connectome import Connectome, ConnectomeConfig
    from gridbot.errors import ValidationError, check_positive

    check_positive(args, ("size", "rows", "far"))
    if args.out and Path(args.out).exists():
        raise ValidationError(f"--out {args.out}: the file exists; give a new name")
    found = {}
    for label, cfg in (("the default (the gate)", None),
                       ("place.gate_layer: null", {"place": {"gate_layer": None}})):  # fmt: skip
        conn = Connectome(ConnectomeConfig.from_dict(cfg) if cfg else None)
        room = map_open_room(conn, args.size, args.rows)
        cells = sorted(room.learned)
        keep = tuple(cells[:: max(1, len(cells) // 4)][:4])
        far, masks = farthest_firing(conn, room, keep=keep)
        found[label] = (room, far, masks)
        n_far = int(np.count_nonzero(far > args.far))
        print(f"{label}: {len(cells)} PCs learned, {n_far} fire more than {args.far:g} m "
              f"from their learning point (farthest {far.max():.1f} m)")  # fmt: skip
    if args.out:
        from gridbot.plots.aliasing import aliasing_figure

        panels = {label: (far, {c: (room.learned[c], m) for c, m in masks.items()})
                  for label, (room, far, masks) in found.items()}  # fmt: skip
        fig = aliasing_figure(panels, room_grid(args.size), args.size, args.far)
        fig.savefig(args.out, dpi=110)
        print(f"wrote {args.out}")
    return 0
