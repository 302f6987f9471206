"""One tick as ONE compiled numba call over the flat buffers of :class:`Built`.

The kernel performs the same floating-point operations in the same order as
:mod:`gridbot.engine.numpy_backend` (no fastmath, so LLVM neither reassociates nor
contracts to FMA), which makes both backends bit-identical.
"""

from __future__ import annotations

import functools

from numba import njit

from gridbot.engine.layout import (
    CH_W,
    CONJ_W,
    FPL_W,
    FPOP_W,
    H_ALLOWED,
    H_AWAKE,
    H_C,
    H_CH,
    H_CONJ,
    H_DEL,
    H_EXISTS,
    H_EXT,
    H_FCH,
    H_FPL,
    H_FPOP,
    H_HCNT,
    H_HIST,
    H_HLST,
    H_I,
    H_IN,
    H_ISCR,
    H_MAP,
    H_MSCR,
    H_MULT,
    H_N,
    H_NDEL,
    H_NMAP,
    H_NOISE,
    H_NPL,
    H_NPOP,
    H_NZC,
    H_NZL,
    H_PL,
    H_POP,
    H_PROJ,
    H_R,
    H_REACH,
    H_SPK,
    H_STL,
    H_X,
    H_ZCH,
    IN_W,
    MAP_W,
    MULT_W,
    PL_W,
    POP_W,
    PROJ_W,
    Built,
)  # fmt: skip
from gridbot.engine.numba_maps import (
    _conjunction,
    _map_pool,
    _map_probe,
    _map_read,
    _map_write,
    _pool_cached,
    _pool_keep,
    _sparse_update,
)
from gridbot.engine.numba_ops import (
    _lif,
    _multiply,
    _multiply_events,
    _project,
    _single_tree,
    _stdp,
    _trace_update,
)


@njit(cache=True, nogil=True)
def tick_kernel(fb, ib, bb, im, fm, tick):  # pragma: no cover - compiled
    """One whole tick (steps 1-4 of docs/engine.md). Returns -1, or the index of the first
    input-port neuron whose external input is NaN or infinite (then nothing was changed).

    A population that can rest (``build.can_rest``) is updated only up to the last neuron
    that is not at rest or may get input this tick (its ``awake`` bound, the ``reach`` of
    its projections whose pre neurons are active, every post of a multiply whose B neurons
    are active, the posts of a single tree's active A neurons): the others would compute
    v = +0, I = +0 and no spike, which they hold already. A projection's current is
    computed and added over its ``reach`` columns only (the rest add +0). Exact: the
    same state and spikes as updating every neuron (docs/engine.md)."""
    N, R = im[H_N], im[H_R]
    floor = fm[0]
    o_hist, o_spk, o_i, o_c = im[H_HIST], im[H_SPK], im[H_I], im[H_C]
    o_ext, o_noise = im[H_EXT], im[H_NOISE]
    o_ex, o_al, o_iscr = im[H_EXISTS], im[H_ALLOWED], im[H_ISCR]
    o_x, o_nzc, o_nzl, P = im[H_X], im[H_NZC], im[H_NZL], im[H_NPOP]
    o_hcnt, o_hlst, o_mscr = im[H_HCNT], im[H_HLST], im[H_MSCR]
    o_reach, o_awake = im[H_REACH], im[H_AWAKE]
    now = tick % R
    # (0) refuse non-finite external input (of the input ports: no other population reads
    # its ext) before touching any state
    bad = 0
    for p in range(P):
        row = im[H_POP] + p * POP_W
        if im[row + 13]:
            o = o_ext + im[row]
            for n in range(im[row + 1]):
                bad += 0 if abs(fb[o + n]) <= 1.7976931348623157e308 else 1
    if bad:
        for p in range(P):
            row = im[H_POP] + p * POP_W
            if im[row + 13]:
                o = o_ext + im[row]
                for n in range(im[row + 1]):
                    if not abs(fb[o + n]) <= 1.7976931348623157e308:
                        return im[row] + n
    # (1) delayed channels
    for kk in range(im[H_NDEL]):
        c = im[im[H_DEL] + kk]
        row = im[H_CH] + c * CH_W
        pre_off, size, delay, xoff, pre = (
            im[row],
            im[row + 1],
            im[row + 2],
            im[row + 3],
            im[row + 4],
        )
        hrow = (tick - delay) % R
        src = o_hlst + hrow * N + pre_off
        lo = o_nzl + xoff - o_x
        ib[o_nzc + c] = _trace_update(fb[xoff : xoff + size], fm[im[H_FCH] + c], floor,
                                      ib[lo : lo + size], ib[o_nzc + c], ib[src : src + size],
                                      ib[o_hcnt + hrow * P + pre],
                                      ib[o_mscr : o_mscr + size])  # fmt: skip
    # (2) populations in topological order
    for p in range(im[H_NPOP]):
        row = im[H_POP] + p * POP_W
        off, size = im[row], im[row + 1]
        subtract, leak, refractory, has_noise = im[row + 2], im[row + 3], im[row + 4], im[row + 5]
        frow = im[H_FPOP] + p * FPOP_W
        k, r, thr, bias = fm[frow], fm[frow + 1], fm[frow + 2], fm[frow + 3]
        rests = im[row + 12]
        ci = o_i + off
        if im[row + 14]:  # sparse: at the cost of its busy neurons (build.is_sparse)
            spl = o_hlst + now * N + off
            hb = o_hist + now * N + off
            for u in range(ib[o_hcnt + now * P + p]):
                bb[hb + ib[spl + u]] = False
            n_spk = _sparse_update(fb, ib, bb, im, fm, H_CONJ, H_IN, CONJ_W, H_CH, CH_W,
                                   im[row + 6], im[row + 7], im[row + 15], ci, off,
                                   o_spk + off, o_c, o_iscr, spl, k, r, thr, o_nzc, o_nzl,
                                   o_x)  # fmt: skip
            ib[o_hcnt + now * P + p] = n_spk
            for u in range(n_spk):
                bb[hb + ib[spl + u]] = True
            for z in range(im[row + 8], im[row + 9]):  # its zero-delay channels
                ch = im[im[H_ZCH] + z]
                xoff = im[im[H_CH] + ch * CH_W + 3]
                lo = o_nzl + xoff - o_x
                ib[o_nzc + ch] = _trace_update(fb[xoff : xoff + size], fm[im[H_FCH] + ch],
                                               floor, ib[lo : lo + size], ib[o_nzc + ch],
                                               ib[spl : spl + size], n_spk,
                                               ib[o_mscr : o_mscr + size])  # fmt: skip
            continue
        hi = (
            _awake(ib, bb, im, o_awake + p, row, o_nzc, o_nzl, o_x, o_reach, size)
            if rests
            else size
        )
        cur = fb[ci : ci + hi]
        if im[row + 13]:  # I = 0 + ext (+ bias) (+ noise), the numpy order
            ext = fb[o_ext + off : o_ext + off + hi]
            for i in range(hi):
                cur[i] = 0.0 + ext[i]
        else:
            for i in range(hi):
                cur[i] = 0.0
        if bias != 0.0:
            for i in range(hi):
                cur[i] += bias
        if has_noise:
            noise = fb[o_noise + off : o_noise + off + hi]
            for i in range(hi):
                cur[i] += noise[i]
        for q in range(im[row + 6], im[row + 7]):
            irow = im[H_IN] + q * IN_W
            kind, sign, idx = im[irow], im[irow + 1], im[irow + 2]
            width = size
            if kind == 0:
                prow = im[H_PROJ] + idx * PROJ_W
                ch, woff, npre = im[prow], im[prow + 1], im[prow + 2]
                xoff = im[im[H_CH] + ch * CH_W + 3]
                lo = o_nzl + xoff - o_x
                width = ib[o_reach + idx]
                any_nz = width > 0 and _project(fb[o_c : o_c + size], fb[xoff : xoff + npre],
                                                fb[woff : woff + npre * size], size, width,
                                                ib[lo : lo + npre], ib[o_nzc + ch])  # fmt: skip
            elif kind == 2:
                any_nz = _conj_term(fb, ib, im, fm, o_c, o_nzc, o_nzl, o_x, idx, size)
            elif kind == 3:
                any_nz = _map_term(fb, ib, bb, im, fm, o_c, o_nzc, o_nzl, o_x, o_spk, idx,
                                   size)  # fmt: skip
            elif kind == 4:  # the map's probe (what is seen against the map, shifted)
                g = im[H_MAP] + idx * MAP_W
                cx, cy = im[g], im[g + 1]
                xx, xy = im[im[H_CH] + cx * CH_W + 3], im[im[H_CH] + cy * CH_W + 3]
                any_nz = _map_probe(fb, ib, im, fm, o_c, size, im[g + 6], im[g + 2],
                                    im[g + 3], im[g + 11], im[g + 12], xx, o_nzl + xx - o_x,
                                    ib[o_nzc + cx], xy, o_nzl + xy - o_x, ib[o_nzc + cy],
                                    fm[im[g + 10]], o_hlst + now * N + im[g + 21],
                                    ib[o_hcnt + now * P + im[g + 22]], im[g + 23],
                                    im[g + 24], im[g + 25])  # fmt: skip
            else:
                mrow = im[H_MULT] + idx * MULT_W
                ca, cb, m = im[mrow], im[mrow + 1], im[mrow + 2]
                ag, bg, aw, bw = im[mrow + 5], im[mrow + 6], im[mrow + 7], im[mrow + 8]
                if ib[o_nzc + cb] == 0:
                    any_nz = False
                elif im[mrow + 11]:  # one tree per post: scatter each term straight into I
                    _single_tree(fb, ib, im, fm, ci, sign, im[im[H_CH] + ca * CH_W + 3],
                                 o_nzl + im[im[H_CH] + ca * CH_W + 3] - o_x, ib[o_nzc + ca],
                                 aw, fm[bw] * fb[im[bg]], im[mrow + 12], im[mrow + 13])  # fmt: skip
                    any_nz = False
                elif im[mrow + 9]:  # n_runs > 0: only the trees of active B neurons
                    cbrow = im[H_CH] + cb * CH_W
                    blst = o_nzl + im[cbrow + 3] - o_x
                    any_nz = _multiply_events(fb, ib, im, fm, o_c, ag, aw, bg, bw, size,
                                              im[mrow + 10], im[mrow + 9], im[cbrow + 1] + 1,
                                              blst, ib[o_nzc + cb])  # fmt: skip
                else:
                    any_nz = _multiply(fb, im, fm, o_c, ag, aw, bg, bw, m, size)
            if any_nz:
                if sign > 0:
                    for i in range(width):
                        fb[ci + i] += fb[o_c + i]
                else:
                    for i in range(width):
                        fb[ci + i] -= fb[o_c + i]
        spk = bb[o_spk + off : o_spk + off + hi]
        spl = o_hlst + now * N + off  # this tick's spike list of the population
        hb = o_hist + now * N + off  # its history row: clear the spikes of tick - R
        for u in range(ib[o_hcnt + now * P + p]):
            bb[hb + ib[spl + u]] = False
        n_spk = _lif(fb[off : off + hi], ib[off : off + hi], fb[ci : ci + hi], spk,
                     k, r, thr, subtract, leak, refractory, ib[spl : spl + hi])  # fmt: skip
        ib[o_hcnt + now * P + p] = n_spk
        for u in range(n_spk):  # (4) this tick's spikes into the history, as they come
            bb[hb + ib[spl + u]] = True
        if rests:
            ib[o_awake + p] = _last_busy(fb, ib, bb, off, ci, o_spk + off, hi)
        # zero-delay channels of this population
        for z in range(im[row + 8], im[row + 9]):
            ch = im[im[H_ZCH] + z]
            xoff = im[im[H_CH] + ch * CH_W + 3]
            lo = o_nzl + xoff - o_x
            ib[o_nzc + ch] = _trace_update(fb[xoff : xoff + size], fm[im[H_FCH] + ch], floor,
                                           ib[lo : lo + size], ib[o_nzc + ch],
                                           ib[spl : spl + size], n_spk,
                                           ib[o_mscr : o_mscr + size])  # fmt: skip
        # STDP of plastic projections into this population
        if n_spk:
            for z in range(im[row + 10], im[row + 11]):
                q = im[im[H_STL] + z]
                lrow = im[H_PL] + q * PL_W
                sch, woff, moff = im[lrow], im[lrow + 1], im[lrow + 5]
                goff, gsize, rslot = im[lrow + 6], im[lrow + 7], o_reach + im[lrow + 8]
                A, wmax = fm[im[H_FPL] + q * FPL_W], fm[im[H_FPL] + q * FPL_W + 1]
                xoff = im[im[H_CH] + sch * CH_W + 3]
                _stdp(fb, ib, bb, woff, o_ex + moff, o_al + moff, xoff, o_nzl + xoff - o_x,
                      ib[o_nzc + sch], spl, n_spk, o_spk + goff, gsize, o_iscr, A, wmax,
                      size, rslot)  # fmt: skip
    # (2b) the map memories' writes: this tick's clear, then teach spikes at this tick's
    # position
    for q in range(im[H_NMAP]):
        g = im[H_MAP] + q * MAP_W
        lx = o_nzl + im[im[H_CH] + im[g] * CH_W + 3] - o_x
        ly = o_nzl + im[im[H_CH] + im[g + 1] * CH_W + 3] - o_x
        fo, nxa, nya = im[g + 10], ib[o_nzc + im[g]], ib[o_nzc + im[g + 1]]
        mo, mnx, mny, mci = im[g + 6], im[g + 2], im[g + 3], im[g + 17]
        twx, twy = im[g + 11], im[g + 12]
        spl0 = o_hlst + now * N  # this tick's spike lists
        if im[g + 20] >= 0:  # the clear spikes first: g += B (0 - g), flushed below floor
            _map_write(fb, ib, mo, mnx, mny, twx, twy, lx, nxa, ly, nya, spl0 + im[g + 19],
                       ib[o_hcnt + now * P + im[g + 20]], fm[fo + 3], 0.0, mci,
                       floor)  # fmt: skip
        _map_write(fb, ib, mo, mnx, mny, twx, twy, lx, nxa, ly, nya, spl0 + im[g + 8],
                   ib[o_hcnt + now * P + im[g + 9]], fm[fo + 1], fm[fo + 2], mci,
                   0.0)  # fmt: skip
    # (3) slow decay of plastic weights
    for q in range(im[H_NPL]):
        f = fm[im[H_FPL] + q * FPL_W + 2]
        if f != 1.0:
            lrow = im[H_PL] + q * PL_W
            woff, sz = im[lrow + 1], im[lrow + 2] * im[lrow + 3]
            for e in range(sz):
                fb[woff + e] *= f
    # (4) this tick's spikes are in the history already (per population, above: the row
    # of tick - R loses that tick's spikes and gains this one's; O(spikes), not O(N))
    return -1


@njit(cache=True, nogil=True, inline="always")
def _awake(ib, bb, im, slot, row, o_nzc, o_nzl, o_x, o_reach, size):  # pragma: no cover
    """How many of a resting population's neurons to update this tick (see tick_kernel)."""
    hi = ib[slot]
    for q in range(im[row + 6], im[row + 7]):
        if hi >= size:
            return size
        irow = im[H_IN] + q * IN_W
        kind, idx = im[irow], im[irow + 2]
        if kind == 0:
            prow = im[H_PROJ] + idx * PROJ_W
            if ib[o_nzc + im[prow]] > 0:
                hi = max(hi, ib[o_reach + idx])
            continue
        if kind == 2:  # a conjunction: any post, when both codes are active
            crow = im[H_CONJ] + idx * CONJ_W
            if ib[o_nzc + im[crow]] > 0 and ib[o_nzc + im[crow + 1]] > 0:
                return size
            continue
        if kind == 4:  # a map probe: any post
            return size
        if kind == 3:  # a map read: the whole window, when the position is active
            grow = im[H_MAP] + idx * MAP_W
            shut = im[grow + 13] >= 0 and bb[im[H_SPK] + im[grow + 13]]
            if not shut and ib[o_nzc + im[grow]] > 0 and ib[o_nzc + im[grow + 1]] > 0:
                return size
            continue
        mrow = im[H_MULT] + idx * MULT_W
        if ib[o_nzc + im[mrow + 1]] == 0:  # no B neuron active: no current
            continue
        if not im[mrow + 11]:
            return size
        ca = im[mrow]  # one tree per post: the posts of the active A neurons
        lst = o_nzl + im[im[H_CH] + ca * CH_W + 3] - o_x
        amax = im[mrow + 14]
        for u in range(ib[o_nzc + ca]):
            hi = max(hi, im[amax + ib[lst + u]])
    return min(hi, size)


@njit(cache=True, nogil=True, inline="always")
def _conj_term(fb, ib, im, fm, o_c, o_nzc, o_nzl, o_x, idx, size):  # pragma: no cover
    """Conjunction ``idx``'s current into ``c`` (``numba_ops._conjunction``)."""
    crow = im[H_CONJ] + idx * CONJ_W
    ca, cb = im[crow], im[crow + 1]
    xa, xb = im[im[H_CH] + ca * CH_W + 3], im[im[H_CH] + cb * CH_W + 3]
    return _conjunction(fb, ib, im, o_c, size, xa, o_nzl + xa - o_x, ib[o_nzc + ca], xb,
                        o_nzl + xb - o_x, ib[o_nzc + cb], im[crow + 6], im[crow + 2],
                        fm[im[crow + 7]])  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _map_term(fb, ib, bb, im, fm, o_c, o_nzc, o_nzl, o_x, o_spk, idx, size):  # pragma: no cover
    """Map memory ``idx``'s read into ``c`` (``numba_ops._map_read``); none on a tick its
    gate spiked."""
    g = im[H_MAP] + idx * MAP_W
    if im[g + 13] >= 0 and bb[o_spk + im[g + 13]]:
        return False
    cx, cy = im[g], im[g + 1]
    xx, xy = im[im[H_CH] + cx * CH_W + 3], im[im[H_CH] + cy * CH_W + 3]
    if im[g + 14] >= 0:  # pooled into post, through the cache (numba_maps._pool_cached)
        lx, ly, nxa, nya = o_nzl + xx - o_x, o_nzl + xy - o_x, ib[o_nzc + cx], ib[o_nzc + cy]
        ci, cf = im[g + 17], im[g + 18]
        nxs, nys = im[im[H_CH] + cx * CH_W + 1], im[im[H_CH] + cy * CH_W + 1]
        if nxa == 0 or nya == 0:
            return False
        if _pool_cached(fb, ib, o_c, size, ci, cf, nxs, nys, xx, lx, nxa, xy, ly, nya):
            return True
        _map_pool(fb, ib, im, fm, o_c, size, im[g + 6], im[g + 2], im[g + 3], im[g + 4],
                  im[g + 5], xx, lx, nxa, xy, ly, nya, fm[im[g + 10]], im[g + 14], im[g + 15],
                  im[g + 16])  # fmt: skip
        _pool_keep(fb, ib, o_c, size, ci, cf, nxs, nys, xx, lx, nxa, xy, ly, nya)
        return True
    return _map_read(fb, ib, o_c, im[g + 6], im[g + 2], im[g + 3], im[g + 4], im[g + 5], xx,
                     o_nzl + xx - o_x, ib[o_nzc + cx], xy, o_nzl + xy - o_x, ib[o_nzc + cy],
                     fm[im[g + 10]])  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _last_busy(fb, ib, bb, off, ci, so, hi):  # pragma: no cover - compiled
    """1 + the last of the first ``hi`` neurons not at rest (v, I != 0, refractory or
    spiked); 0 if all are."""
    for i in range(hi - 1, -1, -1):
        if fb[off + i] != 0.0 or fb[ci + i] != 0.0 or ib[off + i] != 0 or bb[so + i]:
            return i + 1
    return 0


class NumbaBackend:
    """Steps a :class:`Built` with :func:`tick_kernel`; ``step(tick)`` runs one tick."""

    name = "numba"

    def __init__(self, built: Built) -> None:
        self.built = built
        self._args = (built.fbuf, built.ibuf, built.bbuf, built.imeta, built.fmeta)
        # step(tick) == tick_kernel(*args, tick), with the arguments bound once (cheaper)
        self.step = functools.partial(tick_kernel, *self._args)

    def step(self, tick: int) -> int:  # replaced per instance by the bound partial
        return tick_kernel(*self._args, tick)

    def refresh(self) -> None:
        """Nothing to do: the kernel's derived arrays live in the Built (refresh_derived)."""


def compile_kernel() -> None:
    """Force compilation (or a cache load) of the kernel; used by the benchmark."""
    from gridbot.engine.build import build
    from gridbot.engine.description import Network, Population

    net = Network()
    net.add(Population("a", 1))
    NumbaBackend(build(net)).step(0)
