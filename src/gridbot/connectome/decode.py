"""Decoders for analysis: heading, position, place fields, recalled BC / GoalC maps.

Everything reads the simulator's own arrays (spikes, voltages, ``sim.weights(...)``);
responses at arbitrary positions use the GC pattern the network would hold there and
the *learned* weights, the same arrays the simulator steps (RatInABox's
``get_state(evaluate_at=...)`` idea), not a second model.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from gridbot.connectome.grid import cell_index
from gridbot.connectome.head_direction import BACK, CCW, CW, FWD

if TYPE_CHECKING:
    from gridbot.connectome.connectome import Connectome
    from gridbot.engine import Simulator


def _circ_centre(idx: np.ndarray, n: int) -> float:
    """Circular mean of cell indices on a ring of ``n``, with the C library's ``cos``,
    ``sin`` and ``atan2`` (numpy's SIMD ufuncs can differ in the last bit between CPUs;
    the compiled loop computes exactly this, connectome/compiled.py)."""
    re = im = 0.0
    for i in idx:
        a = 2 * math.pi * float(i) / n
        re += math.cos(a)
        im += math.sin(a)
    scl = 1.0 / len(idx)
    return (math.atan2(im * scl, re * scl) * n / (2 * math.pi)) % n


def heading_deg(conn: Connectome, sim: Simulator) -> float:
    """Decoded heading (degrees in [0, 360)): active HDC cell + the rotation cells'
    sub-degree charge; NaN when no HDC cell fires."""
    active = np.flatnonzero(sim.spikes("hdc"))
    if active.size == 0:
        return float("nan")
    deg = conn.deg_per_hdc
    cell = _circ_centre(active, conn.hdc_deg.size) * deg
    v = sim.voltage("rot", writable=False)
    ccw = v[CCW] + (deg if sim.spikes("rot")[CW] else 0.0)  # partner charge due next tick
    return float((cell + ccw - 0.5 * deg) % 360.0)


def hdc_heading_deg(conn: Connectome, sim: Simulator) -> float:
    """The heading the HDC spikes alone give (degrees in [0, 360)): the centre of the
    active cell(s), to one cell (1 degree by default); NaN when no HDC cell fires. What
    the decision module reads (:meth:`heading_deg` adds the rotation cells' sub-cell
    charge, a membrane voltage)."""
    active = np.flatnonzero(sim.spikes("hdc"))
    if active.size == 0:
        return float("nan")
    return float((_circ_centre(active, conn.hdc_deg.size) * conn.deg_per_hdc) % 360.0)


def grid_phases(conn: Connectome, sim: Simulator) -> np.ndarray:
    """``(L, 2)`` continuous bump position of each GC layer, in cells (mod n_side): the
    circular centre of the active cells rounded to a cell, plus the velocity integrator's
    charge (and its partner's, due next tick; y is held while x shifts); NaN for a layer
    with no active cell."""
    spk = np.concatenate([sim.spikes(name) for name in conn.gc_layers])
    out = np.empty((len(conn.gc_layers), 2))
    vx, vy = sim.voltage("gc_vx", writable=False), sim.voltage("gc_vy", writable=False)
    _phases(spk, conn.n_sides, vx, vy,
            sim.spikes("gc_vx"), sim.spikes("gc_vy"), float(conn.config.grid.turn_inhibition),
            out)  # fmt: skip
    return out


def combine_phases(conn: Connectome, phases: np.ndarray, centre=(0.0, 0.0)) -> np.ndarray:
    """Position (m) from per-layer phases: the finest layer's reading, unwrapped by the
    candidate that best agrees with the coarser layers, searched over the unique range
    centred on ``centre``."""
    out = np.empty(2)
    _combine(np.ascontiguousarray(phases, dtype=float), conn.n_sides,
             np.asarray(conn.gc_width, float), np.asarray(conn.gc_spacing, float),
             conn.unique_range(), float(centre[0]), float(centre[1]), out)  # fmt: skip
    return out


@njit(cache=True, nogil=True)
def _phases(spk, sides, vx, vy, sx, sy, K, out):  # pragma: no cover
    two_pi = 2.0 * np.pi
    o = 0  # the layer's first cell in spk (the layers' n x n cells one after another)
    for k in range(out.shape[0]):
        n = sides[k]
        nn = n * n
        o += (sides[k - 1] * sides[k - 1]) if k else 0
        cx = sxn = cy = syn = 0.0
        count = 0
        for i in range(nn):
            if spk[o + i]:
                ix, iy = i // n, i % n
                cx += np.cos(two_pi * ix / n)
                sxn += np.sin(two_pi * ix / n)
                cy += np.cos(two_pi * iy / n)
                syn += np.sin(two_pi * iy / n)
                count += 1
        if count == 0:
            out[k, 0] = out[k, 1] = np.nan
            continue
        bx = np.round(np.arctan2(sxn, cx) * n / two_pi)
        by = np.round(np.arctan2(syn, cy) * n / two_pi)
        rx = vx[2 * k] + (1.0 if sx[2 * k + 1] else 0.0)
        ry = vy[2 * k] + (1.0 if sy[2 * k + 1] else 0.0)
        if sx[2 * k] or sx[2 * k + 1]:
            ry += K
        out[k, 0] = (bx + rx - 0.5) % n
        out[k, 1] = (by + ry - 0.5) % n


@njit(cache=True, nogil=True)
def _combine(phases, sides, width, lam, R, c0, c1, out):  # pragma: no cover
    n_cand = int(np.ceil(R / lam[0])) + 1
    for ax in range(2):
        c = c0 if ax == 0 else c1
        p0 = phases[0, ax] * width[0]
        k0 = np.ceil((c - R / 2 - p0) / lam[0])
        best, best_cost = 0.0, np.inf
        for j in range(n_cand):
            cand = p0 + (k0 + j) * lam[0]
            cost = 0.0
            for L in range(1, width.size):
                n = sides[L]
                d = (cand / width[L] - phases[L, ax] + n / 2.0) % n - n / 2.0
                cost += (d * width[L]) ** 2
            if cost < best_cost:  # first minimum, as argmin
                best, best_cost = cand, cost
        out[ax] = best


def position(conn: Connectome, sim: Simulator, centre=(0.0, 0.0)) -> np.ndarray:
    """Decoded ``(x, y)`` in metres (plus the speed cell's uncounted charge along the
    decoded heading)."""
    ph = grid_phases(conn, sim)
    if np.isnan(ph).any():
        return np.full(2, np.nan)
    xy = combine_phases(conn, ph, centre)
    h = heading_deg(conn, sim) * (math.pi / 180.0)
    if math.isfinite(h):
        delta = conn.config.odometry.distance_per_spike
        fwd = sim.voltage("speed", writable=False)[FWD]
        fwd += delta if sim.spikes("speed")[BACK] else 0.0
        xy[0] += (fwd - 0.5 * delta) * math.cos(h)
        xy[1] += (fwd - 0.5 * delta) * math.sin(h)
    return xy


def gc_pattern(conn: Connectome, positions: np.ndarray, layers=None) -> list[np.ndarray]:
    """Per layer, the ``(k, n²)`` 0/1 GC activity the network holds at ``positions``
    (``layers``: only those layers' patterns, the others None)."""
    pos = np.atleast_2d(np.asarray(positions, float))
    out = []
    for L, (width, n) in enumerate(zip(conn.gc_width, conn.n_sides, strict=True)):
        if layers is not None and L not in layers:
            out.append(None)
            continue
        n = int(n)
        c = np.floor(pos / width + 0.5).astype(np.int64)
        pat = np.zeros((pos.shape[0], n * n))
        rows = np.arange(pos.shape[0])[:, None]
        idx = cell_index(c[:, :1] + conn.disc[None, :, 0], c[:, 1:] + conn.disc[None, :, 1], n)
        pat[rows, idx] = 1.0
        out.append(pat)
    return out


def pc_current(conn: Connectome, sim: Simulator, positions: np.ndarray, cells=None) -> np.ndarray:
    """``(k, n_pc)`` GC -> PC current at ``positions`` from the learned weights (only the
    PC columns ``cells`` if given)."""
    cols = slice(None) if cells is None else np.asarray(cells)
    pats = gc_pattern(conn, positions, conn.gc_pc_layer)
    cur = sim.weights("tonic_pc", writable=False)[0][None, cols]  # the tonic cell fires every tick
    for k, proj in zip(conn.gc_pc_layer, conn.gc_pc, strict=True):
        cur = cur + pats[k] @ sim.weights(proj, writable=False)[:, cols]
    return cur


def learned_cells(conn: Connectome, sim: Simulator) -> np.ndarray:
    """The PCs holding any GC -> PC synapse (ascending): the only ones that can fire from
    the GC code (a free PC gets no current)."""
    has = np.zeros(conn.config.place.pool, dtype=bool)
    for proj in conn.gc_pc:
        has |= sim.synapses(proj).any(axis=0)
    return np.flatnonzero(has)


def gate_open(conn: Connectome, sim: Simulator, positions: np.ndarray, cells) -> np.ndarray:
    """``(k, len(cells))`` bool: where the gate (``place.gate_layer``) lets each PC fire:
    at least ``gate_min`` of the gate module's cells its veto cell learned are active (all
    True without a gate)."""
    p = conn.config.place
    pos = np.atleast_2d(np.asarray(positions, float))
    if p.gate_layer is None:
        return np.ones((pos.shape[0], len(cells)), dtype=bool)
    pat = gc_pattern(conn, pos, [p.gate_layer])[p.gate_layer]
    learned = sim.synapses(f"{conn.gc_layers[p.gate_layer]}_veto")[:, cells]
    return pat @ learned >= p.gate_min


def _fires(conn: Connectome, sim: Simulator, positions, cells, chunk: int = 20000) -> np.ndarray:
    """Which of ``cells`` fire at ``positions``, ``chunk`` points at a time (the GC
    patterns of a large world's lattice would not fit at once)."""
    pos = np.atleast_2d(np.asarray(positions, float))
    out = np.zeros((pos.shape[0], len(cells)), dtype=bool)
    for lo in range(0, pos.shape[0], chunk):
        part = pos[lo : lo + chunk]
        cur = pc_current(conn, sim, part, cells) >= conn.config.place.threshold
        out[lo : lo + chunk] = cur & gate_open(conn, sim, part, cells)
    return out


def pc_firing(conn: Connectome, sim: Simulator, positions: np.ndarray, cells=None) -> np.ndarray:
    """``(k, n_pc)`` bool (or ``(k, len(cells))``): which PCs fire at ``positions`` (their
    GC current and the gate), computed for the learned PCs only (the cost follows the
    PCs recruited, not the pool)."""
    if cells is not None:
        return _fires(conn, sim, positions, np.asarray(cells))
    used = learned_cells(conn, sim)
    k = np.atleast_2d(np.asarray(positions, float)).shape[0]
    out = np.zeros((k, conn.config.place.pool), dtype=bool)
    if used.size:
        out[:, used] = _fires(conn, sim, positions, used)
    return out


def pc_types(conn: Connectome, sim: Simulator) -> np.ndarray:
    """Per PC: -1 not recruited, 0 PC0 (border), 1 PC1 (general)."""
    out = np.full(conn.config.place.pool, -1)
    has = learned_cells(conn, sim)
    out[has] = 0
    out[has[sim.synapses("tonic_pc")[0][has]]] = 1
    return out


def _recall(conn: Connectome, sim: Simulator, positions, projections) -> list[np.ndarray]:
    """Per ``(projection, threshold)``: which of its targets fire from PC input alone at
    ``positions``, the learned PCs' firing computed once for all."""
    used = learned_cells(conn, sim)  # a free PC never fires: its rows add nothing
    fire = _fires(conn, sim, positions, used).astype(float)
    return [fire @ sim.weights(proj, writable=False)[used] >= threshold
            for proj, threshold in projections]  # fmt: skip


def bc_recall(conn: Connectome, sim: Simulator, positions: np.ndarray) -> np.ndarray:
    """``(k, n_bc)``: which BC fire vision off at ``positions``: from PC input alone, or
    with ``fine_map.enabled`` from the fine map alone (which then holds that recall off)."""
    if conn.config.fine_map.enabled:
        return fine_bc_recall(conn, sim, positions)
    return _recall(conn, sim, positions, [("pc_bc", conn.config.border.threshold)])[0]


def fine_bc_recall(conn: Connectome, sim: Simulator, positions: np.ndarray) -> np.ndarray:
    """``(k, n_bc)``: the BCs the fine map (``fine_map``) makes fire at ``positions`` with
    vision off: the held cells of the read window round each point's map cell, pooled by
    direction (``fine_map.read_sectors``)."""
    from gridbot.connectome import fine_map as fm

    cfg = conn.config
    g = sim.built.map_block("fine_map")
    n = g.shape[0]
    members, J = fm.read_sectors(cfg)
    cells = fm.position_cells(cfg, np.atleast_2d(np.asarray(positions, float)))
    o = np.arange(-J, J + 1)
    out = np.zeros((cells.shape[0], members.shape[1]), bool)
    held = g >= cfg.fine_map.recall
    for lo in range(0, cells.shape[0], 4096):  # chunks of points (analysis, not per tick)
        c = cells[lo : lo + 4096]
        gx = (c[:, :1] + o[None, :]) % n  # (k, w)
        gy = (c[:, 1:] + o[None, :]) % n
        win = held[gx[:, :, None], gy[:, None, :]].reshape(c.shape[0], -1)  # x-major
        out[lo : lo + 4096] = (win.astype(float) @ members) > 0
    return out


def goal_recall(conn: Connectome, sim: Simulator, positions: np.ndarray) -> np.ndarray:
    """``(k, n_goal)``: which GoalC fire from PC input alone at ``positions``."""
    return _recall(conn, sim, positions, [("pc_goalc", conn.config.goal.threshold)])[0]


def recall(
    conn: Connectome, sim: Simulator, positions: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(bc_recall, goal_recall)`` at ``positions``, the place cells' firing computed once."""
    cfg = conn.config
    goal = ("pc_goalc", cfg.goal.threshold)
    if cfg.fine_map.enabled:  # the BCs from the fine map: the PC -> BC product not needed
        return fine_bc_recall(conn, sim, positions), _recall(conn, sim, positions, [goal])[0]
    bc, goal_fire = _recall(conn, sim, positions, [("pc_bc", cfg.border.threshold), goal])
    return bc, goal_fire


def place_fields(
    conn: Connectome, sim: Simulator, xs: np.ndarray, ys: np.ndarray
) -> dict[str, np.ndarray]:
    """Fields of the recruited PCs on the grid ``xs x ys``: ``pc`` (indices), ``type``,
    ``area`` (m²), ``centre`` (m), ``blobs`` (connected components, 8-neighbourhood)."""
    from scipy import ndimage

    types = pc_types(conn, sim)
    pcs = np.flatnonzero(types >= 0)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    fire = np.zeros((pts.shape[0], pcs.size), bool)
    for lo in range(0, pts.shape[0], 20000):
        fire[lo : lo + 20000] = pc_firing(conn, sim, pts[lo : lo + 20000], pcs)
    cell = abs((xs[1] - xs[0]) * (ys[1] - ys[0])) if xs.size > 1 and ys.size > 1 else 0.0
    blobs = np.zeros(pcs.size, np.int64)
    centre = np.full((pcs.size, 2), np.nan)
    for j in range(pcs.size):  # analysis only, not per tick
        m = fire[:, j].reshape(gx.shape)
        blobs[j] = ndimage.label(m, structure=np.ones((3, 3)))[1]
        if m.any():
            centre[j] = pts[fire[:, j]].mean(axis=0)
    return {"pc": pcs, "type": types[pcs], "area": fire.sum(axis=0) * cell,
            "centre": centre, "blobs": blobs}  # fmt: skip
