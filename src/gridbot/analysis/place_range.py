"""How far from its learning point a place cell can fire: the position code's range, offline.

    gridbot analyse range [--size 30] [--learn 200] [--seed 0] [--resolution 0.05]

A check of a design before the network changes (issue: worlds up to 30 m). In an open
``size`` x ``size`` m square, ``learn`` PCs "learn" the GC cells active at random points
(each module's bump disc, as ``decode.gc_pattern``) and fire wherever the weighted
fraction of their learned cells that are active reaches their fraction (PC0 0.75, PC1
0.6, the default weights 0 / 0.2 / 0.2 / 0.6 over the 0.25 / 0.7 / 1.0 / 7 m modules).
Candidates add a *gate* module of weight 0 in the score: a PC is silenced (vetoed)
wherever fewer than ``gate_min`` of the cells it learned in that module are active. For
each candidate: the share of PCs that fire anywhere more than ``far`` m from their
learning point (an alias), the farthest such point, and the share whose field within
``far`` m differs from the ungated one (a gate that cuts the field it should keep).

The score at a point depends only on the circular cell offset of its bump centre from the
learning point's in each module, so it is a table lookup per module (no dense patterns).
"""

from __future__ import annotations

import argparse

import numpy as np

MODULES = ((0.25, 0.7, 1.0, 7.0), (0.0, 0.2, 0.2, 0.6))
FRACTIONS = {"PC0": 0.75, "PC1": 0.6}
#: (label, gate spacing m, gate torus side, cells of the learned disc that keep the gate
#: open, offset of the gate's cells from the other modules' in m: path integration that
#: lets the gate's bump cross a cell edge a little before or after the 7 m module's)
CANDIDATES = (
    ("today: no gate (7 m range)", None, 0, 0, 0.0),
    ("35 m gate on a 10 x 10 torus (3.5 m cells)", 35.0, 10, 2, 0.0),
    ("35 m gate, 10 x 10, its cell edges 2 cm off", 35.0, 10, 2, 0.02),
    ("35 m gate, 10 x 10, its cell edges 10 cm off", 35.0, 10, 2, 0.10),
    ("35 m gate on a 20 x 20 torus (1.75 m cells)", 35.0, 20, 2, 0.0),
    ("35 m gate, 20 x 20, its cell edges 10 cm off", 35.0, 20, 2, 0.10),
)


def overlap_table(n: int, radius: float = 1.0) -> np.ndarray:
    """``(n, n)``: cells shared by the bump disc and its copy moved by (dx, dy) on an
    n x n torus (the network's discs, ``grid.disc_offsets``)."""
    from gridbot.connectome.grid import disc_offsets

    d = disc_offsets(radius)
    base = np.zeros((n, n), bool)
    base[d[:, 0] % n, d[:, 1] % n] = True
    return np.array([[np.count_nonzero(base & np.roll(np.roll(base, dx, 0), dy, 1))
                      for dy in range(n)] for dx in range(n)])  # fmt: skip


def _cells(pts: np.ndarray, spacing: float, n: int) -> np.ndarray:
    return np.floor(pts / (spacing / n) + 0.5).astype(np.int64) % n


def evaluate(size: float, learn: int, seed: int, res: float, far: float = 2.0,
             radius: float = 1.0) -> list[dict]:  # fmt: skip
    """One row per (candidate, PC type): see the module docstring."""
    from gridbot.connectome.grid import disc_offsets

    n_disc = len(disc_offsets(radius))
    xs = np.arange(res / 2, size, res)
    gx, gy = np.meshgrid(xs, xs)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    rng = np.random.default_rng(seed)
    learn_pts = rng.uniform(0.0, size, (learn, 2))
    spacings, weights = MODULES
    w = np.asarray(weights) / np.sum(weights)
    base = [(wk, _cells(pts, s, 10), _cells(learn_pts, s, 10), overlap_table(10, radius))
            for s, wk in zip(spacings, w, strict=True) if wk > 0]  # fmt: skip
    rows = []
    for kind, fraction in FRACTIONS.items():
        scores = []
        for i in range(learn):  # the ungated field of each PC
            sc = np.zeros(len(pts))
            for wk, c, c0, tab in base:
                d = (c - c0[i]) % 10
                sc += wk * tab[d[:, 0], d[:, 1]] / n_disc
            scores.append(sc >= fraction - 1e-9)
        dist = [np.hypot(*(pts - learn_pts[i]).T) for i in range(learn)]
        for label, g_spacing, g_n, g_min, g_off in CANDIDATES:
            if g_spacing is not None:
                gc, gtab = _cells(pts + g_off, g_spacing, g_n), overlap_table(g_n, radius)
                gc0 = _cells(learn_pts + g_off, g_spacing, g_n)
            aliased, farthest, cut = 0, 0.0, 0
            for i in range(learn):
                fire = scores[i]
                if g_spacing is not None:
                    d = (gc - gc0[i]) % g_n
                    gate = gtab[d[:, 0], d[:, 1]] >= g_min
                    near = dist[i] <= far
                    cut += bool(np.any(fire[near] & ~gate[near]))
                    fire = fire & gate
                out = fire & (dist[i] > far)
                if out.any():
                    aliased += 1
                    farthest = max(farthest, float(dist[i][out].max()))
            rows.append({"candidate": label, "type": kind, "pcs": learn,
                         "aliased": aliased / learn, "farthest_m": farthest,
                         "field_cut": cut / learn})  # fmt: skip
    return rows


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--size", type=float, default=30.0,
                        help="side of the open square, m (default: %(default)s)")  # fmt: skip
    parser.add_argument("--learn", type=int, default=200,
                        help="learning points (PCs) per type (default: %(default)s)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the learning points (default: %(default)s)")  # fmt: skip
    parser.add_argument("--resolution", type=float, default=0.05,
                        help="sampling grid, m (default: %(default)s)")  # fmt: skip
    parser.add_argument("--far", type=float, default=2.0,
                        help="a PC firing farther than this from its learning point is "
                        "aliased, m (default: %(default)s)")  # fmt: skip


def main(args: argparse.Namespace) -> int:
    from gridbot.errors import ValidationError, check_positive

    check_positive(args, ("size", "resolution", "far"))
    if args.learn < 1:
        raise ValidationError(f"--learn {args.learn}: must be >= 1")
    rows = evaluate(args.size, args.learn, args.seed, args.resolution, args.far)
    print(f"{args.size:g} m x {args.size:g} m open square, {args.learn} PCs per type, "
          f"{args.resolution:g} m grid, seed {args.seed}")  # fmt: skip
    print(f"| candidate | PC type | PCs firing > {args.far:g} m away | farthest (m) | "
          f"fields cut within {args.far:g} m |")  # fmt: skip
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['candidate']} | {r['type']} | {r['aliased']:.1%} | "
              f"{r['farthest_m']:.1f} | {r['field_cut']:.1%} |")  # fmt: skip
    return 0
