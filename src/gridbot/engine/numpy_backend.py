"""One tick in vectorised numpy (reference backend).

The loops here run over populations, channels and projections only, never over neurons,
synapses or trees. Every floating-point operation is the one the numba kernel performs,
in the same order, so both backends give bit-identical spikes and weights (see
``docs/engine.md`` for the tick semantics).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from gridbot.engine.layout import Built
from gridbot.engine.numpy_maps import (
    _Conj,
    _Map,
    _Probe,
    colsum,
    conjunction,
    map_probe,
    map_read,
    map_write,
)

_EMPTY = np.zeros(0, np.int64)
# multiplies with at least this many trees read only the trees of active B neurons; below
# it, reading every tree's B synapse is cheaper (measured: break-even near 360 trees with
# 5 active B neurons, 1.3 us saved per 720-tree multiply)
EVENT_MIN_TREES = 400


@dataclass
class _Chan:
    id: int
    x: np.ndarray  # view of its trace
    decay: float
    delay: int
    pre: slice


@dataclass
class _Proj:
    sign: int
    ch: int
    x: np.ndarray
    w: np.ndarray  # (pre, post) view


@dataclass
class _Mult:
    sign: int
    ch_b: int
    xb_idx: np.ndarray  # (m,) indices into fbuf
    bw: np.ndarray  # (m,)
    xa_idx: np.ndarray  # (m, n) indices into fbuf (-1 mapped to a zero slot)
    aw: np.ndarray  # (m, n)
    # trees by B neuron (large multiplies only, else None): tob[r, k, :] are the trees of
    # run r of b_index (build._tree_runs) whose B neuron is k, ascending, padded with the
    # tree m, whose b weight is 0 and whose B synapse is the zero slot (so bval == 0)
    tob: np.ndarray | None = None
    xb_ext: np.ndarray | None = None  # xb_idx and bw with the padding tree m appended
    bw_ext: np.ndarray | None = None


@dataclass
class _Plastic:
    ch: int
    x: np.ndarray  # STDP pre trace
    w: np.ndarray  # (pre, post) view
    exists: np.ndarray
    allowed: np.ndarray
    A: float
    wmax: float
    f: float  # slow-decay factor per tick (1.0: none)
    gate: np.ndarray | None  # view of the gate's spikes (size 1 or post size)
    all_allowed: bool = False


@dataclass
class _Pop:
    sl: slice
    k: float
    r: float
    threshold: float
    bias: float
    subtract: bool
    leak: bool
    refractory: int
    noise: bool
    port: bool
    index: int
    idle_ok: bool  # memoryless (leak, k == 1), no port/bias/noise/refractoriness
    incoming: list
    channels: list[_Chan]
    plastic: list[_Plastic]


class NumpyBackend:
    """Steps a :class:`Built` with numpy; ``step(tick)`` runs one whole tick."""

    name = "numpy"

    def __init__(self, built: Built) -> None:
        B = importlib.import_module("gridbot.engine.layout")
        self.built = built
        im, fm, fb = built.imeta, built.fmeta, built.fbuf
        self.floor = float(fm[B.F_FLOOR])
        chans = []
        for c in range(len(built.channels)):
            pre_off, size, delay, xoff, _ = im[im[B.H_CH] + c * B.CH_W :][: B.CH_W]
            chans.append(
                _Chan(
                    c,
                    fb[xoff : xoff + size],
                    float(fm[im[B.H_FCH] + c]),
                    int(delay),
                    slice(int(pre_off), int(pre_off + size)),
                )  # fmt: skip
            )
        self.delayed = [chans[c] for c in range(len(chans)) if chans[c].delay > 0]
        projs = []
        for q in range(len(built.projections)):
            ch, woff, npre, npost, _ = im[im[B.H_PROJ] + q * B.PROJ_W :][: B.PROJ_W]
            w = fb[woff : woff + npre * npost].reshape(npre, npost)
            projs.append((int(ch), chans[ch].x, w))
        mults = []
        zero_slot = int(im[B.H_X]) + built.x.size  # the permanent 0 after the traces
        for q in range(len(built.multiplies)):
            row = im[im[B.H_MULT] + q * B.MULT_W :][: B.MULT_W]
            _, cb, m, npost, _, ag, bg, aw, bw, n_runs, bptr = (int(v) for v in row[:11])
            sz = m * npost
            a_idx, a_w = im[ag : ag + sz].reshape(m, npost), fm[aw : aw + sz].reshape(m, npost)
            item = [int(cb), im[bg : bg + m], fm[bw : bw + m], a_idx, a_w]
            if n_runs and m >= EVENT_MIN_TREES:
                nb1 = chans[cb].x.size + 1
                ptr = im[bptr : bptr + n_runs * nb1].reshape(n_runs, nb1)
                cnt = np.diff(ptr, axis=1)  # (n_runs, n_b) trees per run and B neuron
                g = np.arange(cnt.max())
                tob = np.where(g < cnt[:, :, None], ptr[:, :-1, None] + g, m)
                item += [tob, np.append(item[1], zero_slot), np.append(item[2], 0.0)]
            mults.append(item)
        conjs = []
        for q in range(len(built.network.conjunctions)):
            row = im[im[B.H_CONJ] + q * B.CONJ_W :][: B.CONJ_W]
            ca, cb, na, nb, npost, _, tab, wo = (int(v) for v in row)
            table = im[tab : tab + nb * na].reshape(nb, na)
            conjs.append((ca, cb, chans[ca].x, chans[cb].x, table, float(fm[wo]), npost))
        maps = []
        g_sign = [1 if g.sign == "exc" else -1 for g in built.network.maps.values()]
        for q in range(int(im[B.H_NMAP])):
            row = im[im[B.H_MAP] + q * B.MAP_W :][: B.MAP_W]
            cx, cy, nx, ny, wx, wy, moff, _, toff, _, fo, twx, twy, gate = (
                int(v) for v in row[:14]
            )
            teach = slice(toff, toff + twx * twy)
            coff = int(row[19])
            clear = slice(coff, coff + twx * twy) if coff >= 0 else None
            maps.append(_Map(g_sign[q], cx, cy, chans[cx].x, chans[cy].x,
                             fb[moff : moff + nx * ny].reshape(nx, ny), (wx, wy), teach,
                             *(float(v) for v in fm[fo : fo + 3]), (twx, twy), gate,
                             list(built.network.maps.values())[q].pool, clear,
                             float(fm[fo + 3]), float(fm[B.F_FLOOR])))  # fmt: skip
        self.maps = maps
        probes = {}
        for q, desc in enumerate(built.network.maps.values()):
            if desc.probe is not None:
                row = im[im[B.H_MAP] + q * B.MAP_W :][: B.MAP_W]
                poff, twx, twy = int(row[21]), maps[q].teach_window[0], maps[q].teach_window[1]
                probes[q] = _Probe(maps[q], slice(poff, poff + twx * twy),
                                   np.asarray(desc.probe_shifts),
                                   np.asarray(desc.probe_weights))  # fmt: skip
        plast = []
        ex, al = built.exists, built.allowed
        for q in range(int(im[B.H_NPL])):
            row = im[im[B.H_PL] + q * B.PL_W :][: B.PL_W]
            sch, woff, npre, npost, _, moff, goff, gsize = (int(v) for v in row[:8])
            A, wmax, f = fm[im[B.H_FPL] + q * B.FPL_W :][: B.FPL_W]
            sz = npre * npost
            plast.append(
                _Plastic(
                    sch,
                    chans[sch].x,
                    fb[woff : woff + sz].reshape(npre, npost),
                    ex[moff : moff + sz].reshape(npre, npost),
                    al[moff : moff + sz].reshape(npre, npost),
                    float(A),
                    float(wmax),
                    float(f),
                    built.spiked[goff : goff + gsize] if gsize else None,
                )
            )
        self.decaying = [p for p in plast if p.f != 1.0]
        for q in plast:
            q.all_allowed = bool(q.allowed.all())
        self.pops = []
        for p in range(int(im[B.H_NPOP])):
            row = im[im[B.H_POP] + p * B.POP_W :][: B.POP_W]
            off, size, sub, leak, refr, noise, i0, i1, z0, z1, s0, s1 = (int(v) for v in row[:12])
            k, r, thr, bias = fm[im[B.H_FPOP] + p * B.FPOP_W :][: B.FPOP_W]
            inc = []
            rows = im[im[B.H_IN] + i0 * B.IN_W : im[B.H_IN] + i1 * B.IN_W].reshape(-1, B.IN_W)
            for kind, sign, idx in rows:
                if kind == 0:
                    inc.append(_Proj(int(sign), *projs[idx]))
                elif kind == 2:
                    inc.append(_Conj(int(sign), *conjs[idx]))
                elif kind == 3:
                    inc.append(maps[idx])
                elif kind == 4:
                    inc.append(probes[idx])
                else:
                    inc.append(_Mult(int(sign), *mults[idx]))
            zch = [chans[int(c)] for c in im[im[B.H_ZCH] :][z0:z1]]
            stl = [plast[int(q)] for q in im[im[B.H_STL] :][s0:s1]]
            self.pops.append(
                _Pop(
                    slice(off, off + size),
                    float(k),
                    float(r),
                    float(thr),
                    float(bias),
                    bool(sub),
                    bool(leak),
                    refr,
                    bool(noise),
                    bool(built.network.populations[built.order[p]].input_port),
                    p,
                    bool(leak)
                    and float(k) == 1.0
                    and float(bias) == 0.0
                    and not noise
                    and refr == 0
                    and not built.network.populations[built.order[p]].input_port,
                    inc,
                    zch,
                    stl,
                )  # fmt: skip
            )
        self.R = built.history_rows
        self.chans = chans
        self.ports = [p for p in self.pops if p.port]
        for p in self.pops:
            p.tmp = np.empty(p.sl.stop - p.sl.start)
        b = built
        self._views = (b.fbuf, b.v, b.refr, b.spiked, b.hist, b.ext, b.noise, b.I)
        self.refresh()

    def refresh(self) -> None:
        """Rebuild the caches derived from the state (after set_state)."""
        self.nz = [np.flatnonzero(c.x) for c in self.chans]

    def _update(self, c: _Chan, idx: np.ndarray) -> None:
        """x = x*decay + s for the spikes ``idx`` (ascending), flush, refresh the cache.

        Exactly the numba arithmetic: ``x*decay + 0.0 == x*decay`` as x >= 0, and with
        decay 0 the trace is the spikes themselves."""
        old = self.nz[c.id]
        x = c.x
        if c.decay == 0.0 and self.floor <= 1.0:
            if old.size:
                x[old] = 0.0
            if idx.size:
                x[idx] = 1.0
            self.nz[c.id] = idx
            return
        if old.size == 0 and idx.size == 0:
            return
        x *= c.decay
        if idx.size:
            x[idx] += 1.0
        if self.floor > 0.0:
            x[x < self.floor] = 0.0
        self.nz[c.id] = x.nonzero()[0]

    # ------------------------------------------------------------------------------------
    def step(self, tick: int) -> int:
        """One tick; returns -1, or the index of the first neuron whose external input is
        NaN or infinite (then nothing was changed)."""
        fb, v, refr, spiked, hist, ext, noise, cur = self._views
        for p in self.ports:  # only the input ports read ext
            bad = ~np.isfinite(ext[p.sl])
            if bad.any():
                return p.sl.start + int(np.flatnonzero(bad)[0])
        nzc = self.nz
        # (1) delayed channels from the history at tick - delay
        for c in self.delayed:
            self._update(c, hist[(tick - c.delay) % self.R, c.pre].nonzero()[0])
        # (2) populations in topological order
        for p in self.pops:
            sl = p.sl
            current = cur[sl]
            if p.port:
                np.add(ext[sl], 0.0, out=current)  # 0 + ext, as the numba kernel
            else:
                current.fill(0.0)
            if p.bias != 0.0:
                current += p.bias
            if p.noise:
                current += noise[sl]
            contributed = False
            for q in p.incoming:
                if isinstance(q, _Proj):
                    nz = nzc[q.ch]
                    if nz.size == 0:
                        continue
                    if nz.size == 1:  # a one-row column sum is the row itself
                        j = nz[0]
                        c = q.x[j] * q.w[j]
                    else:  # (take is faster than fancy indexing)
                        m = q.w.take(nz, axis=0)
                        m *= q.x.take(nz)[:, None]
                        c = colsum(m)
                elif isinstance(q, _Conj):
                    c = conjunction(q, self.nz)
                    if c is None:
                        continue
                elif isinstance(q, _Map):
                    c = map_read(q, self.nz, self.built.spiked)
                    if c is None:
                        continue
                elif isinstance(q, _Probe):
                    c = map_probe(q, self.nz, self.built.spiked)
                    if c is None:
                        continue
                else:
                    if nzc[q.ch_b].size == 0:
                        continue
                    if q.xb_idx.size == 1:  # one tree: its single row is the column sum
                        b0 = q.bw[0] * fb[q.xb_idx[0]]
                        if b0 == 0.0:
                            continue
                        c = (q.aw[0] * fb[q.xa_idx[0]]) * b0
                        contributed = True
                        if q.sign > 0:
                            current += c
                        else:
                            current -= c
                        continue
                    if q.tob is None:  # every tree's B synapse
                        bval = q.bw * fb.take(q.xb_idx)
                        nz = bval.nonzero()[0]
                        trees = nz
                    else:  # the trees of active B neurons, ascending (run-major order)
                        cand = q.tob.take(nzc[q.ch_b], axis=1).ravel()
                        bval = q.bw_ext.take(cand) * fb.take(q.xb_ext.take(cand))
                        nz = bval.nonzero()[0]
                        trees = cand.take(nz)
                    if nz.size == 0:
                        continue
                    m = q.aw.take(trees, axis=0)  # (a_w * xa) * bval
                    m *= fb.take(q.xa_idx.take(trees, axis=0))
                    m *= bval.take(nz)[:, None]
                    c = colsum(m)
                contributed = True
                if q.sign > 0:
                    current += c
                else:
                    current -= c
            vv, rf = v[sl], refr[sl]
            s = spiked[sl]
            if p.idle_ok and not contributed:
                # memoryless unit with I == 0: v + 1*(0 - v) == +0 exactly, no spike
                vv.fill(0.0)
                s.fill(False)
                for c in p.channels:
                    self._update(c, _EMPTY)
                continue
            tmp = p.tmp  # v += k*(r*I - v) (leak) or v += k*(r*I); r == 1, k == 1 are exact
            if p.r != 1.0:
                np.multiply(current, p.r, out=tmp)
                if p.leak:
                    tmp -= vv
            elif p.leak:
                np.subtract(current, vv, out=tmp)
            else:
                tmp[:] = current
            if p.k != 1.0:
                tmp *= p.k
            vv += tmp
            np.greater_equal(vv, p.threshold, out=s)
            if p.refractory > 0:
                inref = rf > 0
                if inref.any():
                    vv[inref] = 0.0
                    rf[inref] -= 1
                    s &= ~inref
            idx = s.nonzero()[0]  # (np.flatnonzero costs 3 us more per call)
            if idx.size:
                if p.subtract:
                    vv[idx] -= p.threshold
                else:
                    vv[idx] = 0.0
                if p.refractory > 0:
                    rf[idx] = p.refractory
            for c in p.channels:
                self._update(c, idx)
            if p.plastic and idx.size:
                for q in p.plastic:
                    pres = nzc[q.ch]
                    if pres.size == 0:
                        continue
                    gated = idx
                    if q.gate is not None:
                        if q.gate.size == 1:
                            if not q.gate[0]:
                                continue
                        else:
                            gated = idx[q.gate[idx]]
                            if gated.size == 0:
                                continue
                    ix = (pres[:, None], gated[None, :])  # np.ix_, without its overhead
                    w = q.w[ix]
                    upd = q.wmax - w  # w + A*(wmax - w)*x, in the kernel's order
                    upd *= q.A
                    upd *= q.x[pres, None]
                    upd += w
                    if q.all_allowed:
                        q.w[ix] = upd
                        q.exists[ix] = True
                    else:
                        ok = q.allowed[ix]
                        q.w[ix] = np.where(ok, upd, w)
                        q.exists[ix] |= ok
        # (2b) the map memories' writes: this tick's clear, then teach spikes at this
        # tick's position
        for g in self.maps:
            map_write(g, self.nz, self.built.spiked)
        # (3) slow decay of plastic weights
        for q in self.decaying:
            q.w *= q.f
        # (4) this tick's spikes into the history
        hist[tick % self.R] = spiked
        return -1
