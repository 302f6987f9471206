"""The operations one compiled tick is made of: traces, projections, dendritic trees, LIF
updates and STDP, each a numba function over the flat buffers of :class:`Built` (called
by :func:`gridbot.engine.numba_backend.tick_kernel`, in the numpy backend's order)."""

from __future__ import annotations

from numba import njit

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
def _project(c, x, w, npost, width, lst, cnt):  # pragma: no cover - compiled
    """c[:width] = sum over j with x_j != 0 (lst[:cnt], ascending) of x_j * W[j, :width].

    Skipping the x_j == 0 rows is exact: c starts at +0.0 and only gains terms >= 0; so is
    skipping the columns past ``width`` (the projection's reach), which are all 0."""
    if cnt == 0:
        return False
    for i in range(width):
        c[i] = 0.0
    for u in range(cnt):
        j = lst[u]
        xj = x[j]
        row = w[j * npost : j * npost + width]
        for i in range(width):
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
          wmax, npost, rslot):  # pragma: no cover - compiled  # fmt: skip
    """On post spikes (gated), w += A*(wmax - w)*x_pre for allowed pairs with x_pre > 0;
    the projection's reach ``ib[rslot]`` grows to cover every post that may learn."""
    if gsize == 1 and not bb[goff]:
        return
    n_post = 0  # the post neurons that spiked (and whose gate spiked)
    for u in range(scnt):
        i = ib[spl + u]
        if gsize <= 1 or bb[goff + i]:
            ib[scr + n_post] = i
            n_post += 1
    if n_post == 0 or cnt == 0:
        return
    last = ib[scr + n_post - 1] + 1  # the spike list is ascending
    if last > ib[rslot]:
        ib[rslot] = last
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
