"""One tick as ONE compiled numba call over the flat buffers of :class:`Built`.

The kernel performs the same floating-point operations in the same order as
:mod:`gridbot.engine.numpy_backend` (no fastmath, so LLVM neither reassociates nor
contracts to FMA), which makes both backends bit-identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gridbot.engine.build import (
    CH_W,
    FPL_W,
    FPOP_W,
    H_ALLOWED,
    H_C,
    H_CH,
    H_DEL,
    H_EXISTS,
    H_EXT,
    H_FCH,
    H_FPL,
    H_FPOP,
    H_HIST,
    H_I,
    H_IN,
    H_MULT,
    H_N,
    H_NDEL,
    H_NOISE,
    H_NPL,
    H_NPOP,
    H_PL,
    H_POP,
    H_PROJ,
    H_R,
    H_SPK,
    H_STL,
    H_ZCH,
    IN_W,
    MULT_W,
    PL_W,
    POP_W,
    PROJ_W,
    Built,
)  # fmt: skip


@njit(cache=True, nogil=True)
def _trace_update(fb, bb, im, fm, c, src, floor):  # pragma: no cover - compiled
    """x = x*decay + s over channel ``c``; ``src`` is the bbuf offset of its spikes."""
    row = im[H_CH] + c * CH_W
    size, xoff = im[row + 1], im[row + 3]
    decay = fm[im[H_FCH] + c]
    for j in range(size):
        xv = fb[xoff + j] * decay + (1.0 if bb[src + j] else 0.0)
        fb[xoff + j] = 0.0 if xv < floor else xv


@njit(cache=True, nogil=True)
def tick_kernel(fb, ib, bb, im, fm, tick):  # pragma: no cover - compiled
    """One whole tick (steps 1-4 of docs/engine.md)."""
    N, R = im[H_N], im[H_R]
    floor = fm[0]
    o_hist, o_spk, o_i, o_c = im[H_HIST], im[H_SPK], im[H_I], im[H_C]
    o_ext, o_noise = im[H_EXT], im[H_NOISE]
    o_ex, o_al = im[H_EXISTS], im[H_ALLOWED]
    # (1) delayed channels
    for k in range(im[H_NDEL]):
        c = im[im[H_DEL] + k]
        row = im[H_CH] + c * CH_W
        pre_off, delay = im[row], im[row + 2]
        src = o_hist + ((tick - delay) % R) * N + pre_off
        _trace_update(fb, bb, im, fm, c, src, floor)
    # (2) populations in topological order
    for p in range(im[H_NPOP]):
        row = im[H_POP] + p * POP_W
        off, size = im[row], im[row + 1]
        subtract, leak, refractory, has_noise = im[row + 2], im[row + 3], im[row + 4], im[row + 5]
        frow = im[H_FPOP] + p * FPOP_W
        k, r, thr, bias = fm[frow], fm[frow + 1], fm[frow + 2], fm[frow + 3]
        for i in range(size):
            cur = 0.0
            cur += fb[o_ext + off + i]
            if bias != 0.0:
                cur += bias
            if has_noise:
                cur += fb[o_noise + off + i]
            fb[o_i + off + i] = cur
        for q in range(im[row + 6], im[row + 7]):
            irow = im[H_IN] + q * IN_W
            kind, sign, idx = im[irow], im[irow + 1], im[irow + 2]
            any_nz = False
            if kind == 0:
                prow = im[H_PROJ] + idx * PROJ_W
                ch, woff, npre, npost = im[prow], im[prow + 1], im[prow + 2], im[prow + 3]
                xoff = im[im[H_CH] + ch * CH_W + 3]
                for i in range(npost):
                    fb[o_c + i] = 0.0
                for j in range(npre):
                    xj = fb[xoff + j]
                    if xj != 0.0:
                        any_nz = True
                        wrow = woff + j * npost
                        for i in range(npost):
                            fb[o_c + i] += xj * fb[wrow + i]
            else:
                mrow = im[H_MULT] + idx * MULT_W
                m, npost = im[mrow + 2], im[mrow + 3]
                ag, bg, aw, bw = im[mrow + 5], im[mrow + 6], im[mrow + 7], im[mrow + 8]
                for i in range(npost):
                    fb[o_c + i] = 0.0
                for j in range(m):
                    bval = fm[bw + j] * fb[im[bg + j]]
                    if bval != 0.0:
                        any_nz = True
                        base = j * npost
                        for i in range(npost):
                            fb[o_c + i] += (fm[aw + base + i] * fb[im[ag + base + i]]) * bval
            if any_nz:
                if sign > 0:
                    for i in range(size):
                        fb[o_i + off + i] += fb[o_c + i]
                else:
                    for i in range(size):
                        fb[o_i + off + i] -= fb[o_c + i]
        # LIF
        any_spike = False
        for i in range(size):
            n = off + i
            if refractory > 0 and ib[n] > 0:
                fb[n] = 0.0
                ib[n] -= 1
                bb[o_spk + n] = False
                continue
            vv = fb[n]
            vv = vv + k * (r * fb[o_i + n] - vv) if leak else vv + k * (r * fb[o_i + n])
            s = vv >= thr
            if s:
                any_spike = True
                vv = vv - thr if subtract else 0.0
                if refractory > 0:
                    ib[n] = refractory
            fb[n] = vv
            bb[o_spk + n] = s
        # zero-delay channels of this population
        for z in range(im[row + 8], im[row + 9]):
            _trace_update(fb, bb, im, fm, im[im[H_ZCH] + z], o_spk + off, floor)
        # STDP of plastic projections into this population
        if any_spike:
            for z in range(im[row + 10], im[row + 11]):
                q = im[im[H_STL] + z]
                lrow = im[H_PL] + q * PL_W
                sch, woff, npre, npost, moff = (
                    im[lrow], im[lrow + 1], im[lrow + 2], im[lrow + 3], im[lrow + 5],
                )  # fmt: skip
                goff, gsize = im[lrow + 6], im[lrow + 7]
                if gsize == 1 and not bb[o_spk + goff]:
                    continue
                A, wmax = fm[im[H_FPL] + q * FPL_W], fm[im[H_FPL] + q * FPL_W + 1]
                xoff = im[im[H_CH] + sch * CH_W + 3]
                for j in range(npre):
                    xj = fb[xoff + j]
                    if xj > 0.0:
                        for i in range(npost):
                            if bb[o_spk + off + i] and (gsize <= 1 or bb[o_spk + goff + i]):
                                e = j * npost + i
                                if bb[o_al + moff + e]:
                                    w = fb[woff + e]
                                    fb[woff + e] = w + A * (wmax - w) * xj
                                    bb[o_ex + moff + e] = True
    # (3) slow decay of plastic weights
    for q in range(im[H_NPL]):
        f = fm[im[H_FPL] + q * FPL_W + 2]
        if f != 1.0:
            lrow = im[H_PL] + q * PL_W
            woff, sz = im[lrow + 1], im[lrow + 2] * im[lrow + 3]
            for e in range(sz):
                fb[woff + e] *= f
    # (4) this tick's spikes into the history
    hrow = o_hist + (tick % R) * N
    for n in range(N):
        bb[hrow + n] = bb[o_spk + n]


class NumbaBackend:
    """Steps a :class:`Built` with :func:`tick_kernel`; ``step(tick)`` runs one tick."""

    name = "numba"

    def __init__(self, built: Built) -> None:
        self.built = built
        self._args = (built.fbuf, built.ibuf, built.bbuf, built.imeta, built.fmeta)

    def step(self, tick: int) -> None:
        tick_kernel(*self._args, np.int64(tick))


def compile_kernel() -> None:
    """Force compilation (or a cache load) of the kernel; used by the benchmark."""
    from gridbot.engine.build import build
    from gridbot.engine.description import Network, Population

    net = Network()
    net.add(Population("a", 1))
    NumbaBackend(build(net)).step(0)
