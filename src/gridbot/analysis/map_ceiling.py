"""How good can the border map of a finished run be, given its place fields?

    gridbot analyse map-ceiling RUN_DIR [RUN_DIR ...] [--lattice]

Loads each run's final checkpoint and scores the border map the way ``report.json`` does
(``metrics.map_quality``: 5 cm lattice of the reachable free space, 36 BC directions, a
wall nearer than the near band within the 10° bin), for

- ``learned``: the run's PC -> BC weights, all PCs (the reported figure), then PC0 rows
  only and PC1 rows only;
- ``tolerance t``: the learned map scored with a distance tolerance: a recalled direction
  counts as right if a wall is within near + t in that bin, a wall within near - t must be
  recalled (how far off the map's borders are, not whether they are exact);
- ``oracle q``: the run's own place fields with the best BC set a PC could hold: each PC
  recalls the directions that are true at >= q of the points of its field (what perfect
  learning over the whole field would store), combined as the BC layer does (any firing
  PC). This bounds the map any learning rule can reach with these fields.

With ``--lattice`` it also scores ideal maps that need no run: square fields of side ``s``
tiling the free space (the best of 5 tiling offsets), each recalling the directions true
at >= q of its points (best q of 0.3-0.7): the smallest fields, and so the most place
cells, a map must have to reach a given precision/recall on this metric.

Numbers quoted in docs/results.md ("Why the map is imprecise") come from this command.
"""

from __future__ import annotations

import argparse

import numpy as np

from gridbot.experiment.runfolder.rundata import RunData


def ceiling(run_dir: str) -> list[tuple[str, float, float, float]]:
    """``(label, precision, recall, coverage)`` rows for the run in ``run_dir``."""
    from gridbot.connectome import decode
    from gridbot.experiment.scoring import metrics
    from gridbot.experiment.scoring.groundtruth import true_border_directions

    data = RunData(run_dir)
    conn, sim, maze = data.brain.conn, data.brain.sim, data.maze
    pts = data.free_points(0.05)
    types = decode.pc_types(conn, sim)
    fire = decode.pc_firing(conn, sim, pts)
    W = sim.weights("pc_bc", writable=False)
    th = conn.config.border.threshold
    truth = true_border_directions(maze, pts, W.shape[1], data.border_near_m)
    rows = []
    for label, mask in (("learned, all PCs", types >= 0), ("learned, PC0 only", types == 0),
                        ("learned, PC1 only", types == 1)):  # fmt: skip
        rec = fire[:, mask].astype(float) @ W[mask] >= th
        rows.append((label, *metrics.score(rec, truth), float(fire[:, mask].any(axis=1).mean())))
    rec = fire.astype(float) @ W >= th
    near = data.border_near_m
    for tol in (0.1, 0.2):  # the same learned map, scored with a distance tolerance
        outer = true_border_directions(maze, pts, W.shape[1], near + tol)
        inner = true_border_directions(maze, pts, W.shape[1], max(near - tol, 1e-3))
        p = metrics.score(rec, outer)[0]  # a recalled border counts if a wall is within near + tol
        r = metrics.score(rec, inner)[1]  # a wall nearer than near - tol must be recalled
        rows.append((f"learned, all PCs, tolerance {tol} m", p, r, float(fire.any(1).mean())))
    for q in (0.3, 0.5, 0.7):
        for label, mask in (("all PCs", types >= 0), ("PC0 only", types == 0)):
            F = fire[:, mask].astype(float)
            share = (F.T @ truth) / np.maximum(F.sum(axis=0), 1.0)[:, None]
            rec = F @ (share >= q) >= 1
            p, r = metrics.score(rec, truth)
            rows.append((f"oracle q={q}, {label}", p, r, float(F.any(1).mean())))
    return rows


def lattice(maze, sizes=(0.1, 0.125, 0.15, 0.2, 0.25, 0.3, 0.5, 0.7), resolution=0.025):
    """``(s, precision, recall, q, fields, fields in the near band)`` of the best square
    tiling of side ``s`` (max of min(P, R) over tiling offsets and q)."""
    from gridbot.experiment.scoring import metrics
    from gridbot.experiment.scoring.groundtruth import true_border_directions

    pts = metrics.free_points(maze, resolution)
    truth = true_border_directions(maze, pts, 36, 0.35)
    near = truth.any(axis=1)
    rows = []
    for s in sizes:
        best = None
        for off in np.linspace(0.0, s, 5, endpoint=False):
            _, lab = np.unique(np.floor((pts + off) / s).astype(int), axis=0, return_inverse=True)
            lab = lab.ravel()
            n = int(lab.max()) + 1
            share = np.zeros((n, truth.shape[1]))
            np.add.at(share, lab, truth)
            share /= np.bincount(lab, minlength=n)[:, None]
            for q in (0.3, 0.4, 0.5, 0.6, 0.7):
                p, r = metrics.score(share[lab] >= q, truth)
                if best is None or min(p, r) > min(best[1], best[2]):
                    best = (s, p, r, q, n, len(np.unique(lab[near])))
        rows.append(best)
    return rows


def _f(x) -> str:
    return "n/a" if x is None else f"{x:.3f}"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="*", metavar="RUN_DIR", help="finished run folders")
    parser.add_argument(
        "--lattice", action="store_true", help="also score ideal square tilings of the default maze"
    )


def main(a: argparse.Namespace) -> int:
    if not a.runs and not a.lattice:
        from gridbot.errors import ValidationError

        raise ValidationError(
            "gridbot analyse map-ceiling: give RUN_DIR folders, --lattice, or both"
        )
    if a.lattice:
        from gridbot.world import Maze

        print("| field side | precision | recall | q | fields | in the near band |")
        print("|---|---|---|---|---|---|")
        for s, p, r, q, n, nb in lattice(Maze.default()):
            print(f"| {s} m | {_f(p)} | {_f(r)} | {q} | {n} | {nb} |")
    for run_dir in a.runs:
        print(f"{run_dir}\n| map | precision | recall | coverage |\n|---|---|---|---|")
        for label, p, r, c in ceiling(run_dir):
            print(f"| {label} | {_f(p)} | {_f(r)} | {_f(c)} |")
    return 0
