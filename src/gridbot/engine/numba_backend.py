"""One tick as ONE compiled numba call over the flat buffers of :class:`Built`.

The kernel performs the same floating-point operations in the same order as
:mod:`gridbot.engine.numpy_backend` (no fastmath, so LLVM neither reassociates nor
contracts to FMA), which makes both backends bit-identical.
"""

from __future__ import annotations

import functools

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
    H_HCNT,
    H_HIST,
    H_HLST,
    H_I,
    H_IN,
    H_ISCR,
    H_MSCR,
    H_MULT,
    H_N,
    H_NDEL,
    H_NOISE,
    H_NPL,
    H_NPOP,
    H_NZC,
    H_NZL,
    H_PL,
    H_POP,
    H_PROJ,
    H_R,
    H_SPK,
    H_STL,
    H_X,
    H_ZCH,
    IN_W,
    MULT_W,
    PL_W,
    POP_W,
    PROJ_W,
    Built,
)  # fmt: skip

# Helpers take whole buffers plus offsets: slicing inside numba loops costs reference
# counting (measured 4x slower on an idle 360-tree multiply), so there is none per tick.


@njit(cache=True, nogil=True)
def _trace_update(x, decay, floor, lst, cnt, spl, scnt, tmp):  # pragma: no cover - compiled
    """x = x*decay + s, flushing x < floor to 0, visiting only the entries that can change.

    ``lst[:cnt]``: ascending indices of x != 0 (updated; the new count is returned);
    ``spl[:scnt]``: ascending indices of the spikes; ``tmp``: scratch. Exact: an entry that
    is 0 and does not spike stays 0 (0*decay + 0), and with decay 0 the trace is s."""
    if scnt == 0 and cnt == 0:
        return 0
    if decay == 0.0 and floor <= 1.0:  # x*0 + s == s exactly (x is finite and >= 0)
        for u in range(cnt):
            x[lst[u]] = 0.0
        for u in range(scnt):
            j = spl[u]
            x[j] = 1.0
            lst[u] = j
        return scnt
    a = b = n = 0
    while a < cnt or b < scnt:  # merge the two ascending lists
        ja = lst[a] if a < cnt else 1 << 62
        jb = spl[b] if b < scnt else 1 << 62
        if ja <= jb:
            j = ja
            a += 1
        else:
            j = jb
        s = 0.0
        if jb == j:
            s = 1.0
            b += 1
        xv = x[j] * decay + s
        if xv < floor:
            xv = 0.0
        x[j] = xv
        if xv != 0.0:
            tmp[n] = j
            n += 1
    for u in range(n):
        lst[u] = tmp[u]
    return n


@njit(cache=True, nogil=True)
def _project(c, x, w, npost, lst, cnt):  # pragma: no cover - compiled
    """c = sum over j with x_j != 0 (lst[:cnt], ascending) of x_j * W[j, :].

    Skipping the x_j == 0 rows is exact: c starts at +0.0 and only gains terms >= 0."""
    if cnt == 0:
        return False
    c[:] = 0.0
    for u in range(cnt):
        j = lst[u]
        xj = x[j]
        row = w[j * npost : (j + 1) * npost]
        for i in range(npost):
            c[i] += xj * row[i]
    return True


@njit(cache=True, nogil=True, inline="always")
def _add_tree(fb, im, fm, o_c, ag, aw, bg, bw, npost, j, any_nz):  # pragma: no cover
    """Add tree j's terms (a_w[j,i] * xa[a_index[j,i]]) * bval_j to c when bval_j != 0;
    c is zeroed by the first tree that contributes. Returns whether any tree has."""
    bval = fm[bw + j] * fb[im[bg + j]]
    if bval != 0.0:
        if not any_nz:
            any_nz = True
            for i in range(npost):
                fb[o_c + i] = 0.0
        base = j * npost
        for i in range(npost):
            fb[o_c + i] += (fm[aw + base + i] * fb[im[ag + base + i]]) * bval
    return any_nz


@njit(cache=True, nogil=True)
def _multiply(fb, im, fm, o_c, ag, aw, bg, bw, m, npost):  # pragma: no cover - compiled
    """c = sum over trees j with bval_j != 0 of (a_w[j,i] * xa[a_index[j,i]]) * bval_j."""
    any_nz = False
    for j in range(m):
        any_nz = _add_tree(fb, im, fm, o_c, ag, aw, bg, bw, npost, j, any_nz)
    return any_nz


@njit(cache=True, nogil=True)
def _multiply_events(
    fb, ib, im, fm, o_c, ag, aw, bg, bw, npost, bptr, nruns, nb1, blst, bcnt
):  # pragma: no cover - compiled
    """As :func:`_multiply`, visiting only the trees of active B neurons.

    ``b_index`` is cut into ``nruns`` non-decreasing runs (``build._tree_runs``); the trees
    of run r with B neuron k are ``im[bptr + r*nb1 + k] .. im[bptr + r*nb1 + k + 1]``. Runs
    in order, and in a run the active B neurons ``ib[blst:blst+bcnt]`` in ascending order,
    visit the trees in ascending order, the order of :func:`_multiply`."""
    any_nz = False
    for r in range(nruns):
        rp = bptr + r * nb1
        for u in range(bcnt):
            k = ib[blst + u]
            for j in range(im[rp + k], im[rp + k + 1]):
                any_nz = _add_tree(fb, im, fm, o_c, ag, aw, bg, bw, npost, j, any_nz)
    return any_nz


@njit(cache=True, nogil=True)
def _single_tree(fb, ib, im, fm, ci, sign, xa, alst, acnt, aw, bval, aptr, apost):  # noqa: E501
    """A Multiply with one tree per post: post i gets the single term
    (a_w[i] * xa[a_index[i]]) * bval, added to (subtracted from) I directly. Exact: with one
    term, 0 + term == term; posts whose A trace is 0 get +0, which changes nothing."""
    if bval == 0.0:
        return
    for u in range(acnt):
        k = ib[alst + u]
        xk = fb[xa + k]
        for t in range(im[aptr + k], im[aptr + k + 1]):
            i = im[apost + t]
            term = (fm[aw + i] * xk) * bval
            if sign > 0:
                fb[ci + i] += term
            else:
                fb[ci + i] -= term


@njit(cache=True, nogil=True)
def _lif(v, refr, cur, spk, k, r, thr, subtract, leak, refractory, spl):  # pragma: no cover
    """Euler LIF step, refractoriness, spike and reset; the ascending indices of the neurons
    that spiked go to ``spl``, their count is returned."""
    n_spk = 0
    if refractory == 0:  # branch-free form of the loop below (vectorises), then compaction
        any_spike = False
        for n in range(v.size):
            vv = v[n]
            vv = vv + k * (r * cur[n] - vv) if leak else vv + k * (r * cur[n])
            s = vv >= thr
            reset = vv - thr if subtract else 0.0
            v[n] = reset if s else vv
            spk[n] = s
            any_spike |= s
        if any_spike:
            for n in range(v.size):
                spl[n_spk] = n
                n_spk += 1 if spk[n] else 0
        return n_spk
    for n in range(v.size):
        if refr[n] > 0:
            v[n] = 0.0
            refr[n] -= 1
            spk[n] = False
            continue
        vv = v[n]
        vv = vv + k * (r * cur[n] - vv) if leak else vv + k * (r * cur[n])
        s = vv >= thr
        if s:
            vv = vv - thr if subtract else 0.0
            refr[n] = refractory
            spl[n_spk] = n
            n_spk += 1
        v[n] = vv
        spk[n] = s
    return n_spk


@njit(cache=True, nogil=True)
def _stdp(fb, ib, bb, woff, exoff, aloff, xoff, lst, cnt, spl, scnt, goff, gsize, scr, A,
          wmax, npost):  # pragma: no cover - compiled  # fmt: skip
    """On post spikes (gated), w += A*(wmax - w)*x_pre for allowed pairs with x_pre > 0."""
    if gsize == 1 and not bb[goff]:
        return
    n_post = 0  # the post neurons that spiked (and whose gate spiked)
    for u in range(scnt):
        i = ib[spl + u]
        if gsize <= 1 or bb[goff + i]:
            ib[scr + n_post] = i
            n_post += 1
    if n_post == 0:
        return
    for v in range(cnt):  # the pre neurons with x_pre != 0 (x >= 0, so > 0), ascending
        j = ib[lst + v]
        xj = fb[xoff + j]
        base = j * npost
        for u in range(n_post):
            e = base + ib[scr + u]
            if bb[aloff + e]:
                wv = fb[woff + e]
                fb[woff + e] = wv + A * (wmax - wv) * xj
                bb[exoff + e] = True


@njit(cache=True, nogil=True)
def tick_kernel(fb, ib, bb, im, fm, tick):  # pragma: no cover - compiled
    """One whole tick (steps 1-4 of docs/engine.md). Returns -1, or the index of the first
    neuron whose external input is NaN or infinite (then nothing was changed)."""
    N, R = im[H_N], im[H_R]
    floor = fm[0]
    o_hist, o_spk, o_i, o_c = im[H_HIST], im[H_SPK], im[H_I], im[H_C]
    o_ext, o_noise = im[H_EXT], im[H_NOISE]
    o_ex, o_al, o_iscr = im[H_EXISTS], im[H_ALLOWED], im[H_ISCR]
    o_x, o_nzc, o_nzl, P = im[H_X], im[H_NZC], im[H_NZL], im[H_NPOP]
    o_hcnt, o_hlst, o_mscr = im[H_HCNT], im[H_HLST], im[H_MSCR]
    now = tick % R
    # (0) refuse non-finite external input before touching any state
    bad = 0
    for n in range(N):
        bad += 0 if abs(fb[o_ext + n]) <= 1.7976931348623157e308 else 1
    if bad:
        for n in range(N):
            if not abs(fb[o_ext + n]) <= 1.7976931348623157e308:
                return n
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
        ci = o_i + off
        cur = fb[ci : ci + size]
        ext = fb[o_ext + off : o_ext + off + size]
        for i in range(size):  # I = 0 + ext (+ bias) (+ noise), the numpy order
            cur[i] = 0.0 + ext[i]
        if bias != 0.0:
            for i in range(size):
                cur[i] += bias
        if has_noise:
            noise = fb[o_noise + off : o_noise + off + size]
            for i in range(size):
                cur[i] += noise[i]
        for q in range(im[row + 6], im[row + 7]):
            irow = im[H_IN] + q * IN_W
            kind, sign, idx = im[irow], im[irow + 1], im[irow + 2]
            if kind == 0:
                prow = im[H_PROJ] + idx * PROJ_W
                ch, woff, npre = im[prow], im[prow + 1], im[prow + 2]
                xoff = im[im[H_CH] + ch * CH_W + 3]
                lo = o_nzl + xoff - o_x
                any_nz = _project(fb[o_c : o_c + size], fb[xoff : xoff + npre],
                                  fb[woff : woff + npre * size], size, ib[lo : lo + npre],
                                  ib[o_nzc + ch])  # fmt: skip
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
                    for i in range(size):
                        fb[ci + i] += fb[o_c + i]
                else:
                    for i in range(size):
                        fb[ci + i] -= fb[o_c + i]
        spk = bb[o_spk + off : o_spk + off + size]
        spl = o_hlst + now * N + off  # this tick's spike list of the population
        n_spk = _lif(fb[off : off + size], ib[off : off + size], fb[ci : ci + size], spk,
                     k, r, thr, subtract, leak, refractory, ib[spl : spl + size])  # fmt: skip
        ib[o_hcnt + now * P + p] = n_spk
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
                goff, gsize = im[lrow + 6], im[lrow + 7]
                A, wmax = fm[im[H_FPL] + q * FPL_W], fm[im[H_FPL] + q * FPL_W + 1]
                xoff = im[im[H_CH] + sch * CH_W + 3]
                _stdp(fb, ib, bb, woff, o_ex + moff, o_al + moff, xoff, o_nzl + xoff - o_x,
                      ib[o_nzc + sch], spl, n_spk, o_spk + goff, gsize, o_iscr, A, wmax,
                      size)  # fmt: skip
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
    bb[hrow : hrow + N] = bb[o_spk : o_spk + N]
    return -1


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
