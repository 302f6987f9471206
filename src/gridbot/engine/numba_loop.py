"""Many ticks in one compiled call (the numba side of :meth:`Simulator.run_inputs`).

:func:`run_ticks` loops the unchanged :func:`~gridbot.engine.numba_backend.tick_kernel`
over pre-computed inputs and records every spike; :mod:`gridbot.engine.open_loop` prepares
its arguments.
"""

from __future__ import annotations

from numba import njit

from gridbot.engine.layout import H_EXT, H_HCNT, H_HLST, H_N, H_NOISE, H_NPOP, H_POP, H_R, POP_W
from gridbot.engine.numba_backend import tick_kernel


@njit(cache=True, nogil=True)
def run_ticks(fb, ib, bb, im, fm, tick0, u, n_ticks, ptr, col, val, ncol, noise, out_t,
              out_i, n_out):  # pragma: no cover - compiled  # fmt: skip
    """Run ticks ``tick0 + u .. tick0 + n_ticks - 1``.

    Tick ``tick0 + u`` gets the external currents ``ext[col[e]] = val[e]`` for ``e`` in
    ``ptr[u]:ptr[u+1]`` and the noise ``noise[ncol[q]] = noise[u, q]``; the tick kernel runs;
    the currents are cleared; the tick's spikes are appended to ``out_t`` (tick) and
    ``out_i`` (neuron, ``Built`` order) from position ``n_out``. Stops before a tick when
    ``out_*`` has room for fewer than N spikes, or after a tick whose input is not finite
    (the kernel then changed nothing). Returns ``(u, n_out, bad)``: the next tick to run
    (relative), the spikes recorded, and -1 or the neuron whose input was not finite."""
    N, R, P = im[H_N], im[H_R], im[H_NPOP]
    o_ext, o_noise, o_hcnt, o_hlst = im[H_EXT], im[H_NOISE], im[H_HCNT], im[H_HLST]
    while u < n_ticks:
        if n_out + N > out_t.size:
            return u, n_out, -1
        for e in range(ptr[u], ptr[u + 1]):
            fb[o_ext + col[e]] = val[e]
        for q in range(ncol.size):
            fb[o_noise + ncol[q]] = noise[u, q]
        tick = tick0 + u
        bad = tick_kernel(fb, ib, bb, im, fm, tick)
        for e in range(ptr[u], ptr[u + 1]):
            fb[o_ext + col[e]] = 0.0
        if bad >= 0:
            return u, n_out, bad
        now = tick % R
        for p in range(P):
            off = im[im[H_POP] + p * POP_W]
            lst = o_hlst + now * N + off
            for k in range(ib[o_hcnt + now * P + p]):
                out_t[n_out] = tick
                out_i[n_out] = off + ib[lst + k]
                n_out += 1
        u += 1
    return u, n_out, -1
