"""The numpy (reference) form of the engine's sparse items (``engine.maps``): the same
arithmetic, in the same order, as ``numba_maps`` (docs/engine.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def colsum(m: np.ndarray) -> np.ndarray:
    """Column sums of ``m`` (k, n) accumulated row by row from 0 (sequential in k).

    numpy reduces axis 0 of a C-contiguous 2-D array row after row, but when n == 1 the
    reduction becomes the inner loop and numpy switches to pairwise summation, so that
    case goes through ``cumsum`` (always sequential).
    """
    if m.shape[1] == 1:
        return np.cumsum(m[:, 0])[-1:]
    return np.add.reduce(m, axis=0)  # what m.sum(axis=0) calls, without its wrapper


@dataclass
class _Conj:
    sign: int
    ch_a: int
    ch_b: int
    xa: np.ndarray  # traces (views)
    xb: np.ndarray
    table: np.ndarray  # (n_b, n_a) post indices, -1: none
    weight: float
    size: int


@dataclass
class _Map:
    sign: int
    ch_x: int
    ch_y: int
    xx: np.ndarray  # traces (views)
    xy: np.ndarray
    g: np.ndarray  # (nx, ny) view of the map in W
    window: tuple[int, int]
    teach: slice  # the teach population's spikes (in ``spiked``)
    weight: float
    A: float
    wmax: float
    teach_window: tuple[int, int]
    gate: int  # the gate neuron (-1: none)
    pool: np.ndarray | None = None  # (window cells, post) or None
    clear: slice | None = None  # the clear population's spikes (in ``spiked``) or None
    B: float = 1.0
    floor: float = 0.0  # the trace floor: a cleared weight below it is 0

    def cells(self, jx: int, jy: int) -> tuple[np.ndarray, np.ndarray]:
        """The map rows and columns of the window round position ``(jx, jy)``."""
        (nx, ny), (wx, wy) = self.g.shape, self.window
        return (jx + np.arange(wx) - wx // 2 + nx) % nx, (jy + np.arange(wy) - wy // 2 + ny) % ny


def conjunction(q: _Conj, nz: list) -> np.ndarray | None:
    """The conjunction's current (``numba_ops._conjunction``), or None (no term)."""
    na, nb = nz[q.ch_a], nz[q.ch_b]
    if na.size == 0 or nb.size == 0:
        return None
    posts = q.table[nb[:, None], na[None, :]].ravel()  # b-major, as the kernel
    terms = ((q.weight * q.xa[na])[None, :] * q.xb[nb][:, None]).ravel()
    keep = posts >= 0
    c = np.zeros(q.size)
    np.add.at(c, posts[keep], terms[keep])  # in order, one term after the other
    return c


def map_read(g: _Map, nz: list, spiked: np.ndarray) -> np.ndarray | None:
    """The map read round the position (``numba_ops._map_read``), or None."""
    jxs, jys = nz[g.ch_x], nz[g.ch_y]
    if jxs.size == 0 or jys.size == 0 or (g.gate >= 0 and spiked[g.gate]):
        return None
    if g.pool is not None:  # every pair's window, cell after cell, summed in order
        terms = []
        for jx in jxs:
            fx = g.weight * g.xx[jx]
            for jy in jys:
                rows, cols = g.cells(int(jx), int(jy))
                val = g.g[rows[:, None], cols[None, :]].ravel() * (fx * g.xy[jy])
                terms.append(val[:, None] * g.pool)
        return colsum(np.concatenate(terms)) + 0.0
    c = np.zeros(g.window[0] * g.window[1])
    for jx in jxs:  # the active position cells (a few), not neurons
        fx = g.weight * g.xx[jx]
        for jy in jys:
            rows, cols = g.cells(int(jx), int(jy))
            c += (g.g[rows[:, None], cols[None, :]] * (fx * g.xy[jy])).ravel()
    return c


@dataclass
class _Probe:
    """A map's probe (``MapMemory.probe``): the map, the probe's spikes, shifts, weights."""

    map: _Map
    probe: slice  # the probe population's spikes (in ``spiked``)
    shifts: np.ndarray  # (k, 2)
    w: np.ndarray  # (k, post)
    sign: int = 1


def map_probe(q: _Probe, nz: list, spiked: np.ndarray) -> np.ndarray | None:
    """The probe's current (``numba_maps._map_probe``): for each probe spike (ascending),
    active ``jx`` then ``jy`` and shift, the map's weight at the spike's cell moved by the
    shift, times the position's trace and the shift's weights; summed in that order."""
    g = q.map
    jxs, jys = nz[g.ch_x], nz[g.ch_y]
    spk = np.flatnonzero(spiked[q.probe])
    if spk.size == 0 or jxs.size == 0 or jys.size == 0:
        return None
    (nx, ny), (wx, wy) = g.g.shape, g.teach_window
    ox, oy = np.divmod(spk, wy)
    fx = g.weight * g.xx[jxs]  # (jx,)
    f = fx[:, None] * g.xy[jys][None, :]  # (jx, jy)
    bx = ox[:, None] + jxs[None, :] - wx // 2 + nx  # (spike, jx)
    by = oy[:, None] + jys[None, :] - wy // 2 + ny  # (spike, jy)
    gx = (bx[:, :, None, None] + q.shifts[None, None, None, :, 0]) % nx  # (s, jx, 1, k)
    gy = (by[:, None, :, None] + q.shifts[None, None, None, :, 1]) % ny  # (s, 1, jy, k)
    val = g.g[gx, gy]  # (s, jx, jy, k): the order of the kernel's loops
    term = (val * f[None, :, :, None]).ravel()
    k = np.broadcast_to(np.arange(q.shifts.shape[0]), val.shape).ravel()
    keep = val.ravel() != 0.0
    c = np.zeros(q.w.shape[1])
    if keep.any():
        c = c + colsum(term[keep][:, None] * q.w[k[keep]])
    return c


def map_write(g: _Map, nz: list, spiked: np.ndarray) -> None:
    """The map's write (``numba_ops._map_write``): the clear spikes (``g += B (0 - g)``),
    then the teach spikes (``g += A (wmax - g)``), spike after spike, each at every
    active position; a cell met twice in a tick is updated twice, in order."""
    if g.clear is not None:  # a weight left below the trace floor is 0 (no denormals)
        _write(g, nz, np.flatnonzero(spiked[g.clear]), g.B, 0.0, g.floor)
    _write(g, nz, np.flatnonzero(spiked[g.teach]), g.A, g.wmax, 0.0)


def _write(g: _Map, nz: list, teach: np.ndarray, A: float, target: float, floor: float) -> None:
    jxs, jys = nz[g.ch_x], nz[g.ch_y]
    if teach.size == 0 or jxs.size == 0 or jys.size == 0:
        return
    (nx, ny), (wx, wy) = g.g.shape, g.teach_window
    ox, oy = np.divmod(teach, wy)
    gx = (ox[:, None] + jxs[None, :] - wx // 2 + nx) % nx  # (spike, jx)
    gy = (oy[:, None] + jys[None, :] - wy // 2 + ny) % ny  # (spike, jy)
    cell = (gx[:, :, None] * ny + gy[:, None, :]).ravel()  # the kernel's order
    flat = g.g.reshape(-1)
    # occurrence k of a cell is applied in round k, so repeats stay in order
    order = np.argsort(cell, kind="stable")
    sc = cell[order]
    first = np.r_[True, sc[1:] != sc[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(sc.size), 0))
    rank = np.empty(sc.size, np.int64)
    rank[order] = np.arange(sc.size) - start
    for k in range(int(rank.max()) + 1):
        i = cell[rank == k]
        new = flat[i] + A * (target - flat[i])
        flat[i] = np.where(new < floor, 0.0, new)
