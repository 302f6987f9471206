"""The layout of a compiled network (:func:`gridbot.engine.build.build`): its flat buffers,
the metadata tables' slots, and :class:`Built`, which holds them.

All mutable state lives in three flat buffers (see ``docs/engine.md``):

- ``fbuf`` (float64): ``v (N) | x (X+1) | W (sum pre*post) | ext (N) | noise (N) | I (N) | c
  | per pooled map read, its cache (the position's values, the pooled terms)``
- ``ibuf`` (int64): ``refr (N) | scratch (max pop size) | nz count per channel (C) |
  nz list (X) | spike count per history row and population (R*P) | spike list per history
  row (R*N) | merge scratch (max pop size) | reach per projection (Q) | awake per
  population (P) | per sparse population its busy list | per pooled map read its cache's
  key (valid, counts, the active position's indices)``. The counts and lists are derived
  from ``x`` and ``hist`` (ascending indices of the non-zero entries, for event-driven
  propagation); ``reach`` (1 + the last post column with a non-zero weight or an existing
  synapse: the columns a projection can drive) and ``awake`` (of a population that can
  rest: 1 + its last neuron that is not at rest, v = 0, I = 0, not refractory, no spike;
  every neuron past it is at rest) are upper bounds the kernel keeps while it runs. All
  are rebuilt by :meth:`Built.refresh_derived` after the state is set from outside.
- ``bbuf`` (bool): ``spiked (N) | hist (R*N) | exists (E) | allowed (E)``

and the constant metadata in two tables ``imeta`` (int64) and ``fmeta`` (float64) whose
layout is described by the ``H_*`` / ``*_W`` constants below. The named attributes of
:class:`Built` (``v``, ``x``, ``W``, ...) are *views* into the buffers, so writing through
them changes the live simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gridbot.engine.description import Network

# ---- imeta header slots ------------------------------------------------------------------
H_N, H_R, H_NPOP, H_NDEL, H_NPL = 0, 1, 2, 3, 4
H_X, H_W, H_EXT, H_NOISE, H_I, H_C = 5, 6, 7, 8, 9, 10
H_SPK, H_HIST, H_EXISTS, H_ALLOWED = 11, 12, 13, 14
H_POP, H_CH, H_DEL, H_IN, H_PROJ, H_MULT, H_PL, H_ZCH, H_STL = 15, 16, 17, 18, 19, 20, 21, 22, 23
H_FPOP, H_FCH, H_FPL, H_ISCR, H_NZC, H_NZL = 24, 25, 26, 27, 28, 29
H_HCNT, H_HLST, H_MSCR, H_REACH, H_AWAKE = 30, 31, 32, 33, 34
H_CONJ, H_MAP, H_NMAP = 35, 36, 37
HEADER = 38
# per-row widths of the int tables
POP_W = 16  # off, size, subtract, leak, refractory, has_noise, in0, in1, zch0, zch1, st0, st1,
#            can rest (no port, bias or noise, threshold > 0: see can_rest), input port,
#            sparse (see is_sparse), busy list offset (ibuf, absolute: count, then size slots)
CH_W = 5  # pre neuron offset, size, delay, x offset (absolute in fbuf), pre population index
IN_W = 3  # kind (0 projection, 1 multiply, 2 conjunction, 3 map read, 4 map probe), sign
#          (+1 / -1), id
PROJ_W = 5  # channel, w offset (abs), n_pre, n_post, post offset
MULT_W = 15  # ch_a, ch_b, m, n_post, post offset, ag off (imeta), bg off (imeta), aw, bw
#             (fmeta), n_runs (0: visit every tree), bptr off (imeta, n_runs * (n_b + 1)
#             entries, see _tree_runs), single tree (m == 1), aptr off (imeta, n_a + 1),
#             apost off (imeta): the posts whose A synapse is a neuron k are
#             apost[aptr[k]:aptr[k+1]] (single tree only), amax off (imeta, n_a): 1 + the
#             last of those posts (single tree only)
PL_W = 9  # stdp channel, w offset (abs), n_pre, n_post, post offset, mask offset (rel),
#          gate neuron offset, gate size (0: no gate, 1: one gate neuron, n_post: one per
#          post), projection index (its reach slot)
CONJ_W = 8  # ch_a, ch_b, n_a, n_b, n_post, post offset, table off (imeta, n_b * n_a post
#            indices, -1: none), weight off (fmeta)
MAP_W = 26  # ch_x, ch_y, nx, ny, wx, wy, map offset (abs in fbuf, nx * ny, in W), post
#            offset, teach neuron offset, teach population index, fmeta off (weight, A, wmax,
#            B), teach window twx, twy, gate neuron offset (-1: none), pool: row pointers
#            (imeta, wx * wy + 1; -1: no pool), posts (imeta), weights (fmeta), the pooled
#            read's cache (see pool_cache; -1: no pool): ibuf offset, fbuf offset, the clear
#            population's neuron offset and index (-1: none), the probe's neuron offset
#            and index (-1: none), its shift count, shifts (imeta, k x 2), weights (fmeta,
#            k x probe_post's size)
# float tables: pop (k=dt/tau_m, r, threshold, bias), channel (decay), plastic (A, wmax, f)
FPOP_W, FPL_W = 4, 3
F_FLOOR = 0  # fmeta[0] = trace floor
# a multiply's trees-by-B-neuron table is kept when it has at most this many entries per
# tree and B neuron (n_runs * (n_b + 1) <= MAX_RUN_TABLE * (m + n_b + 1)); otherwise the
# kernel reads every tree's B synapse
MAX_RUN_TABLE = 4


@dataclass(frozen=True)
class ChannelInfo:
    pre: str
    tau: float
    delay: int
    decay: float
    start: int  # offset into Built.x
    size: int


@dataclass(frozen=True)
class ProjectionInfo:
    name: str
    pre: str
    post: str
    channel: int
    w_start: int  # offset into Built.W
    shape: tuple[int, int]
    sign: int
    plastic: int  # index into the plastic table or -1
    mask_start: int  # offset into Built.exists / allowed or -1


@dataclass(frozen=True)
class MultiplyInfo:
    name: str
    post: str
    channel_a: int
    channel_b: int
    n_trees: int
    sign: int


@dataclass
class Built:
    """A compiled network: flat state buffers, views into them, metadata tables."""

    network: Network
    order: list[str]  # populations in update (topological) order
    pop_slices: dict[str, slice]
    channels: list[ChannelInfo]
    projections: dict[str, ProjectionInfo]
    multiplies: dict[str, MultiplyInfo]
    fbuf: np.ndarray
    ibuf: np.ndarray
    bbuf: np.ndarray
    imeta: np.ndarray
    fmeta: np.ndarray
    views: dict[str, np.ndarray] = field(default_factory=dict)
    #: map memory -> offset of its map in ``W`` (``nx * ny`` weights, x-major)
    map_starts: dict[str, int] = field(default_factory=dict)

    @property
    def n_neurons(self) -> int:
        return int(self.imeta[H_N])

    @property
    def history_rows(self) -> int:
        return int(self.imeta[H_R])

    def __getattr__(self, name: str) -> np.ndarray:
        views = self.__dict__.get("views", {})
        if name in views:
            return views[name]
        raise AttributeError(name)

    def refresh_derived(self) -> None:
        """Rebuild what is derived from the state (after ``x``, ``hist``, ``v``, ``W`` ...
        were written from outside)."""
        self.refresh_bounds()
        x, cnt, lst = self.views["x"], self.views["nz_count"], self.views["nz_list"]
        for c, ch in enumerate(self.channels):
            nz = np.flatnonzero(x[ch.start : ch.start + ch.size])
            cnt[c] = nz.size
            lst[ch.start : ch.start + nz.size] = nz
        hist, hcnt, hlst = self.views["hist"], self.views["hist_count"], self.views["hist_list"]
        for p, name in enumerate(self.order):
            sl = self.pop_slices[name]
            for r in range(hist.shape[0]):
                nz = np.flatnonzero(hist[r, sl])
                hcnt[r, p] = nz.size
                hlst[r, sl.start : sl.start + nz.size] = nz

    def refresh_bounds(self) -> None:
        """Rebuild ``reach`` and ``awake`` (see the module docstring) from the weights,
        masks, voltages, currents and spikes, and mark the pooled map reads' caches stale
        (a map may have been written)."""
        reach, awake = self.views["reach"], self.views["awake"]
        for q, (name, p) in enumerate(self.projections.items()):
            used = self.weight_block(name) != 0
            if p.plastic >= 0:
                used |= self.mask_block(name, "exists")
            cols = np.flatnonzero(used.any(axis=0))
            reach[q] = cols[-1] + 1 if cols.size else 0
        for q in range(int(self.imeta[H_NMAP])):  # the pooled reads' caches: stale
            ci = self.imeta[self.imeta[H_MAP] + q * MAP_W + 17]
            if ci >= 0:
                self.ibuf[ci] = 0
        v, refr, spk, cur = self.views["v"], self.views["refr"], self.views["spiked"], self.I
        rests = self.imeta[self.imeta[H_POP] + 12 :: POP_W][: len(self.order)]
        sparse = self.imeta[self.imeta[H_POP] + 14 :: POP_W][: len(self.order)]
        busy_at = self.imeta[self.imeta[H_POP] + 15 :: POP_W][: len(self.order)]
        for p, name in enumerate(self.order):
            if sparse[p]:  # its busy list: every neuron not at rest, ascending
                sl = self.pop_slices[name]
                busy = np.flatnonzero((v[sl] != 0) | (refr[sl] != 0) | spk[sl] | (cur[sl] != 0))
                o = int(busy_at[p])
                self.ibuf[o] = busy.size
                self.ibuf[o + 1 : o + 1 + busy.size] = busy
        for p, name in enumerate(self.order):
            sl = self.pop_slices[name]
            if not rests[p]:
                awake[p] = sl.stop - sl.start
                continue
            busy = np.flatnonzero((v[sl] != 0) | (refr[sl] != 0) | spk[sl] | (cur[sl] != 0))
            awake[p] = busy[-1] + 1 if busy.size else 0

    def weight_block(self, name: str) -> np.ndarray:
        """The live ``(pre, post)`` weight block of projection ``name`` (a view)."""
        p = self.projections[name]
        n = p.shape[0] * p.shape[1]
        return self.views["W"][p.w_start : p.w_start + n].reshape(p.shape)

    def map_block(self, name: str) -> np.ndarray:
        """The live ``(nx, ny)`` map of map memory ``name`` (a view into ``W``)."""
        shape = self.network.maps[name].shape
        o = self.map_starts[name]
        return self.views["W"][o : o + shape[0] * shape[1]].reshape(shape)

    def mask_block(self, name: str, which: str = "exists") -> np.ndarray:
        p = self.projections[name]
        n = p.shape[0] * p.shape[1]
        return self.views[which][p.mask_start : p.mask_start + n].reshape(p.shape)
