"""An ideal fine border-map memory, replayed offline from a run's recording (issue 22,
step 1: the check that can stop the plan before any network change).

    gridbot analyse fine-map RUN_DIR [RUN_DIR ...] [--pose true|decoded|both]
        [--memory points segments] [--fallback M ...] [--store M] [--cell M]

(the runs need ``gridbot run --record-scan``).

Today each place cell (PC) stores one set of blocked directions (PC -> BC weights) for
its whole field, so the recalled map is piecewise constant at the field's size. The
memory scored here stores, per PC, **the coordinates of the wall points it saw**, in the
frame the network has (its path-integrated position): while vision is on, every camera
ray that hit a wall within ``store_m`` is placed at ``pose + range * (heading + ray
angle)`` and quantised to a ``cell_m`` lattice, and every PC that fires at the pose (the
run's learned fields, ``RunData.place_cells_at``) holds that point. Blind, at a position
``x`` the active PCs' points are pooled and BC direction ``d`` is recalled when a held
point lies nearer than the near band in the 10-degree bin ``d`` seen from ``x``. Recall
therefore varies within a field, and walls of any orientation, pillars and wall ends are
held alike (points carry no axis). Where the memory holds no point of an active PC within
``fallback_m`` in a bin, the run's coarse PC -> BC recall is used instead (``None``: no
fallback; ``inf``: only where the active PCs hold no point at all).

A second, compact memory (``--memory segments``, :func:`build_segments`) holds the same
hits as wall segments per PC, grouped by their normal direction (any orientation) and
offset; it is scored through the same recall, its segments drawn as points.

"Ideal": unlimited points per PC, exact ranges, every frame of the decoded-pose samples
(one per 10 ticks). The poses are either the true ones (``pose="true"``) or the network's
decoded pose (``"decoded"``: both where the points are put and which PCs hold them). The
map is scored by :func:`gridbot.experiment.scoring.metrics.map_quality` itself, on a
:class:`FineRecall` view of the run whose ``border_cells_at`` is this memory's recall.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: pairs (lattice point, held point) checked per chunk when pooling the active PCs
_CHUNK = 1 << 20


@dataclass(frozen=True)
class WallMemory:
    """Wall points held by the PCs: ``points`` ``(u, 2)`` (m, the pose frame's
    coordinates, lattice-cell centres) and ``members`` ``(u, n_pc)`` bool (which PCs
    hold each point)."""

    points: np.ndarray
    members: np.ndarray

    @property
    def n_held(self) -> int:
        """(PC, point) pairs held: the memory's size."""
        return int(self.members.sum())


def scan_points(
    poses: np.ndarray, ranges: np.ndarray, ray_angles_deg: np.ndarray, store_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """World points of the wall hits of each frame: ``(points (k, 2), frame (k,))``.

    ``poses`` ``(f, 3)``: x, y (m), heading (deg); ``ranges`` ``(f, n_rays)`` with
    LaserScan semantics (NaN / inf: no wall); only hits nearer than ``store_m`` count."""
    poses = np.asarray(poses, float).reshape(-1, 3)
    ranges = np.asarray(ranges, float).reshape(len(poses), -1)
    hit = np.isfinite(ranges) & (ranges <= store_m)
    f, r = np.nonzero(hit)
    ang = np.deg2rad(poses[f, 2] + np.asarray(ray_angles_deg, float)[r])
    d = ranges[f, r]
    pts = poses[f, :2] + d[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return pts, f


def _held(item: np.ndarray, frame: np.ndarray, active: np.ndarray):
    """``(item, pc)`` pairs: each ``item`` seen at ``frame`` once per PC active there."""
    fa, pa = np.nonzero(active)  # sorted by frame
    cnt = np.bincount(fa, minlength=len(active))[frame]
    first = np.searchsorted(fa, frame)
    rep = np.repeat(np.arange(len(item)), cnt)
    offs = np.arange(len(rep)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    return item[rep], pa[first[rep] + offs]


def build_memory(
    poses: np.ndarray,
    ranges: np.ndarray,
    ray_angles_deg: np.ndarray,
    active: np.ndarray,
    *,
    store_m: float = 1.5,
    cell_m: float = 0.02,
) -> WallMemory:
    """The ideal memory of frames ``poses`` / ``ranges`` (see :func:`scan_points`):
    each PC active at a frame (``active`` ``(f, n_pc)`` bool) holds the frame's wall
    points, quantised to ``cell_m`` cells (a point once per PC)."""
    active = np.asarray(active, bool).reshape(len(poses), -1)
    n_pc = active.shape[1]
    pts, frame = scan_points(poses, ranges, ray_angles_deg, store_m)
    cell = np.floor(pts / cell_m).astype(np.int64)
    if not len(cell) or not active.any():
        return WallMemory(np.zeros((0, 2)), np.zeros((0, n_pc), bool))
    cells, inv = np.unique(cell, axis=0, return_inverse=True)
    inv = inv.ravel()
    key = np.unique(inv * np.int64(len(poses)) + frame)  # (cell, frame) once
    c, pc = _held(key // len(poses), key % len(poses), active)
    members = np.zeros((len(cells), n_pc), bool)
    members[c, pc] = True
    keep = members.any(axis=1)
    return WallMemory((cells[keep] + 0.5) * cell_m, members[keep])


def build_segments(
    poses: np.ndarray,
    ranges: np.ndarray,
    ray_angles_deg: np.ndarray,
    active: np.ndarray,
    *,
    store_m: float = 1.5,
    normal_bins: int = 36,
    offset_m: float = 0.02,
    gap_m: float = 0.1,
    span: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """A compact memory: per PC, the walls it saw as segments, by normal direction.

    Each hit's wall normal comes from the rays ``span`` either side of it (facing the
    robot; hits at a depth step, those rays > 0.05 m * span apart, have none and are
    dropped). A PC's hits are grouped
    by normal bin (``normal_bins`` over 360 degrees, so a wall's two faces differ) and
    offset along the bin's normal (``offset_m`` bins); a group is cut where its hits
    leave a gap over ``gap_m`` along the wall, and each piece is one segment at the
    mean offset, from its first to its last hit. Returns ``(segments (s, 2, 2), owner
    (s,))``."""
    poses = np.asarray(poses, float).reshape(-1, 3)
    ranges = np.asarray(ranges, float).reshape(len(poses), -1)
    active = np.asarray(active, bool).reshape(len(poses), -1)
    ang = np.deg2rad(poses[:, 2:3] + np.asarray(ray_angles_deg, float)[None])
    hit = np.isfinite(ranges) & (ranges <= store_m)
    d = np.where(hit, ranges, np.nan)
    P = poses[:, None, :2] + d[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    k = int(span)
    tan = P[:, 2 * k :] - P[:, : -2 * k]
    ok = np.isfinite(tan).all(axis=-1) & np.isfinite(P[:, k:-k]).all(axis=-1)
    ok &= np.hypot(*np.moveaxis(tan, -1, 0)) < 0.1 * k
    f, r = np.nonzero(ok)
    p, t = P[f, r + k], tan[f, r]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    n *= np.where(((poses[f, :2] - p) * n).sum(axis=1) < 0, -1.0, 1.0)[:, None]
    width = 2 * np.pi / normal_bins
    phi = np.arctan2(n[:, 1], n[:, 0])
    nb = np.floor((phi + width / 2) % (2 * np.pi) / width) % normal_bins  # centred on k*width
    if not len(p) or not active.any():
        return np.zeros((0, 2, 2)), np.zeros(0, np.int64)
    i, pc = _held(np.arange(len(p)), f, active)
    group = pc * normal_bins + nb[i].astype(np.int64)
    order = np.argsort(group, kind="stable")
    group, i, pc = group[order], i[order], pc[order]
    gs = np.flatnonzero(np.diff(group, prepend=-1))  # each (PC, normal bin): its mean normal
    g = np.repeat(np.arange(len(gs)), np.diff(np.append(gs, len(group))))
    th = np.arctan2(np.add.reduceat(np.sin(phi[i]), gs), np.add.reduceat(np.cos(phi[i]), gs))[g]
    nrm, tg = np.stack([np.cos(th), np.sin(th)], 1), np.stack([-np.sin(th), np.cos(th)], 1)
    off, along = (p[i] * nrm).sum(axis=1), (p[i] * tg).sum(axis=1)
    ob = np.round(off / offset_m).astype(np.int64)
    key = group * (1 << 30) + (ob - ob.min())
    order = np.lexsort((along, key))
    key, along, off, nrm, tg, pc = (x[order] for x in (key, along, off, nrm, tg, pc))
    cut = np.flatnonzero((np.diff(key) != 0) | (np.diff(along) > gap_m)) + 1
    start = np.concatenate([[0], cut])
    cnt = np.diff(np.concatenate([start, [len(key)]]))
    t0, t1 = along[start], np.maximum.reduceat(along, start)
    c = (np.add.reduceat(off, start) / cnt)[:, None]
    nrm, tg = nrm[start], tg[start]
    seg = np.stack([c * nrm + t0[:, None] * tg, c * nrm + t1[:, None] * tg], axis=1)
    return seg, pc[start]


def segment_memory(
    segments: np.ndarray, owner: np.ndarray, n_pc: int, cell_m: float = 0.01
) -> WallMemory:
    """The segments as a :class:`WallMemory` (points every ``cell_m`` along each, held by
    its owner), so that :func:`recall` reads both memories alike."""
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    if not len(seg):
        return WallMemory(np.zeros((0, 2)), np.zeros((0, n_pc), bool))
    k = np.ceil(np.hypot(*(seg[:, 1] - seg[:, 0]).T) / cell_m).astype(np.int64) + 1
    s = np.repeat(np.arange(len(seg)), k)
    u = (np.arange(k.sum()) - np.repeat(np.cumsum(k) - k, k)) / np.maximum(k - 1, 1)[s]
    pts = seg[s, 0] + u[:, None] * (seg[s, 1] - seg[s, 0])
    cells, inv = np.unique(np.floor(pts / cell_m).astype(np.int64), axis=0, return_inverse=True)
    members = np.zeros((len(cells), n_pc), bool)
    members[inv.ravel(), np.asarray(owner)[s]] = True
    return WallMemory((cells + 0.5) * cell_m, members)


def recall(
    memory: WallMemory,
    points: np.ndarray,
    fire: np.ndarray,
    n_bins: int,
    near: float,
    *,
    coarse: np.ndarray | None = None,
    fallback_m: float | None = None,
) -> np.ndarray:
    """``(N, n_bins)`` bool: the BC directions recalled at ``points`` ``(N, 2)`` where
    the PCs ``fire`` ``(N, n_pc)``: bin ``d`` (``[d - 1/2, d + 1/2) * 360 / n_bins``
    degrees, centred on BC ``d``'s direction as the report's truth) is
    recalled when a point held by a firing PC lies nearer than ``near`` in it. With
    ``coarse`` ``(N, n_bins)`` and ``fallback_m``, a bin in which no point of a firing
    PC lies within ``fallback_m`` takes ``coarse``'s value (the PC -> BC recall);
    ``fallback_m = inf``: only where the firing PCs hold no point at all."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, float).reshape(-1, 2)
    fire = np.asarray(fire, bool).reshape(len(points), -1)
    out = np.zeros((len(points), n_bins), bool)
    known = np.zeros_like(out)
    by_place = fallback_m is not None and np.isinf(fallback_m)
    reach = near if fallback_m is None or by_place else max(near, float(fallback_m))
    if len(memory.points) and len(points):
        pairs = cKDTree(points).sparse_distance_matrix(
            cKDTree(memory.points), reach, output_type="ndarray"
        )
        fp, mp = np.packbits(fire, axis=1), np.packbits(memory.members, axis=1)
        width = 2 * np.pi / n_bins
        for lo in range(0, len(pairs), _CHUNK):
            p = pairs[lo : lo + _CHUNK]
            i, u, dist = p["i"], p["j"], p["v"]
            held = (fp[i] & mp[u]).any(axis=1)  # some PC firing at x holds the point
            i, u, dist = i[held], u[held], dist[held]
            rel = memory.points[u] - points[i]
            ang = (np.arctan2(rel[:, 1], rel[:, 0]) + width / 2) % (2 * np.pi)
            b = np.minimum(np.floor(ang / width).astype(int), n_bins - 1)
            close = dist < near
            out[i[close], b[close]] = True
            known[i, b] = True
    if by_place:
        known[:] = (fire & memory.members.any(axis=0)).any(axis=1, keepdims=True)
    if coarse is not None and fallback_m is not None:
        out |= np.asarray(coarse, bool) & ~known
    return out


def frames(data: Any, pose: str = "true", stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """``(poses (f, 3), ranges (f, n_rays))`` of the run's camera frames with vision on,
    at the decoded-pose samples (every ``stride``-th), under the ``"true"`` or the
    network's ``"decoded"`` pose."""
    from gridbot.errors import ValidationError

    if pose not in ("true", "decoded"):
        raise ValidationError(f"fine_map: pose must be 'true' or 'decoded' (got {pose!r})")
    ticks, dec = data.decoded()
    seeing = np.zeros(data.n_ticks, bool)
    for s in data.stages:
        if s.vision:
            seeing[s.start : min(s.stop, data.n_ticks)] = True
    scan_t, ranges, _ = data.scans()
    has_scan = np.zeros(data.n_ticks, bool)
    has_scan[scan_t] = True
    pick = np.flatnonzero(seeing[ticks] & has_scan[ticks])[::stride]
    row = np.searchsorted(scan_t, ticks[pick])
    poses = data.table[ticks[pick], :3] if pose == "true" else dec[pick]
    return np.asarray(poses, float), np.asarray(ranges[row], float)


def replay(
    data: Any, pose: str = "true", *, kind: str = "points", store_m: float = 1.5,
    cell_m: float = 0.02, stride: int = 1,
) -> tuple[WallMemory, int]:  # fmt: skip
    """The ideal memory of a run (a :class:`~gridbot.experiment.runfolder.rundata.RunData`
    recorded with ``--record-scan``), its PCs active where the pose puts them, and its
    size: ``kind="points"`` (:func:`build_memory`; size: (PC, point) pairs) or
    ``"segments"`` (:func:`build_segments`; size: segments)."""
    poses, ranges = frames(data, pose, stride)
    active = data.place_cells_at(poses[:, :2])
    if kind == "segments":
        seg, owner = build_segments(poses, ranges, data.ray_angles_deg, active,
                                    store_m=store_m)  # fmt: skip
        return segment_memory(seg, owner, active.shape[1]), len(seg)
    memory = build_memory(poses, ranges, data.ray_angles_deg, active,
                          store_m=store_m, cell_m=cell_m)  # fmt: skip
    return memory, memory.n_held


class FineRecall:
    """A run seen through the fine memory: everything is the run's (``data``) except
    ``border_cells_at``, which is :func:`recall` of ``memory`` (with the run's PC -> BC
    recall as the fallback when ``fallback_m`` is set). ``metrics.map_quality`` scores it
    as it scores the run."""

    def __init__(self, data: Any, memory: WallMemory, fallback_m: float | None = None):
        self._data, self.memory, self.fallback_m = data, memory, fallback_m

    def __getattr__(self, name: str) -> Any:
        return getattr(self._data, name)

    def border_cells_at(self, points: np.ndarray) -> np.ndarray:
        d = self._data
        n_bins = d.connectome_config.border.n_directions
        coarse = d.border_cells_at(points) if self.fallback_m is not None else None
        return recall(self.memory, points, d.place_cells_at(points), n_bins,
                      d.border_near_m, coarse=coarse, fallback_m=self.fallback_m)  # fmt: skip


#: the figures of ``map_quality`` reported per row
FIGURES = ("precision", "recall", "precision_tol", "near_recall")


def score(
    data: Any, pose: str = "true", *, kind: str = "points",
    fallbacks: Sequence[float | None] = (None,), store_m: float = 1.5, cell_m: float = 0.02,
    stride: int = 1,
) -> list[dict]:  # fmt: skip
    """``map_quality`` figures (:data:`FIGURES` plus ``held``, the memory's size, see
    :func:`replay`) of the run's fine memory under ``pose``, one dict per fallback."""
    from gridbot.experiment.scoring import metrics

    memory, size = replay(data, pose, kind=kind, store_m=store_m, cell_m=cell_m,
                          stride=stride)  # fmt: skip
    rows = []
    for fb in fallbacks:
        q = metrics.map_quality(FineRecall(data, memory, fb))
        rows.append({"pose": pose, "kind": kind, "fallback_m": fb, "held": size,
                     **{k: q[k] for k in FIGURES}})  # fmt: skip
    return rows


def learned(data: Any) -> dict:
    """The run's own (today's PC -> BC) map figures, from its ``report.json``."""
    rep = data.report or {}
    return {k: rep.get(f"map_{k}") for k in FIGURES}


def _f(x: Any) -> str:
    return "n/a" if x is None else f"{x:.3f}"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR",
                        help="finished run folders recorded with --record-scan")  # fmt: skip
    parser.add_argument("--pose", choices=("true", "decoded", "both"), default="both",
                        help="the pose the memory is built with (default: both)")  # fmt: skip
    parser.add_argument("--store", type=float, default=1.5, metavar="M",
                        help="wall hits nearer than this are stored (m, default 1.5)")  # fmt: skip
    parser.add_argument("--cell", type=float, default=0.02, metavar="M",
                        help="the memory's lattice (m, default 0.02)")  # fmt: skip
    parser.add_argument("--fallback", type=float, nargs="*", default=[], metavar="M",
                        help="also score with the coarse recall where no held point lies "
                             "within M in a bin (m)")  # fmt: skip
    parser.add_argument("--memory", nargs="+", choices=("points", "segments"),
                        default=["points"], help="memories to score (default: points)")  # fmt: skip
    parser.add_argument("--stride", type=int, default=1,
                        help="use every N-th decoded-pose sample's frame (default 1)")  # fmt: skip


def run(a: argparse.Namespace) -> int:
    from gridbot.experiment.runfolder.rundata import RunData

    poses = ("true", "decoded") if a.pose == "both" else (a.pose,)
    fallbacks = [None, *a.fallback]
    print("| run | memory | fallback | strict P | strict R | tolerant P | near R | held |")
    print("|---|---|---|---|---|---|---|---|")
    for run_dir in a.runs:
        data = RunData(run_dir)
        lr = learned(data)
        print(f"| {run_dir} | learned (report.json) | - | "
              + " | ".join(_f(lr[k]) for k in FIGURES) + " | - |")  # fmt: skip
        for kind, pose in ((k, p) for k in a.memory for p in poses):
            for row in score(data, pose, kind=kind, fallbacks=fallbacks, store_m=a.store,
                             cell_m=a.cell, stride=a.stride):  # fmt: skip
                fb = "none" if row["fallback_m"] is None else f"{row['fallback_m']:g} m"
                fb = "no point held" if fb == "inf m" else fb
                cells = " | ".join(_f(row[k]) for k in FIGURES)
                print(f"| {run_dir} | {kind}, {pose} pose | {fb} | {cells} | {row['held']} |")
    return 0


def main(argv: Sequence[str] | argparse.Namespace | None = None) -> int:
    """``python -m gridbot.analysis.fine_map RUN_DIR ...`` (see the module docstring); an
    already parsed ``argparse.Namespace`` (``gridbot analyse``'s convention, with
    :func:`add_arguments`) is run as it is."""
    if isinstance(argv, argparse.Namespace):
        return run(argv)
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="gridbot.analysis.fine_map", description=__doc__, formatter_class=raw
    )
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
