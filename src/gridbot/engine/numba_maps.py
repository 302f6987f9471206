"""The compiled kernels of the engine's sparse items (``engine.maps``): conjunctions, map
reads (plain and pooled) and writes, and the sparse update of a population fed by
conjunctions alone (``build.is_sparse``). Called by ``numba_backend.tick_kernel``; the
same arithmetic, in the same order, as ``numpy_maps`` (docs/engine.md)."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def _conjunction(fb, ib, im, c, npost, xa, la, na_act, xb, lb, nb_act, tab, n_a, wgt):  # noqa: E501  # pragma: no cover
    """c[:npost] = the conjunction's terms (``description.Conjunction``): for the active B
    neurons ``ib[lb:lb+nb_act]`` then the active A neurons (both ascending), post
    ``table[b, a]`` (-1: none) gains ``(wgt * xa[a]) * xb[b]``."""
    if na_act == 0 or nb_act == 0:
        return False
    for i in range(npost):
        fb[c + i] = 0.0
    _conj_terms(fb, ib, im, c, xa, la, na_act, xb, lb, nb_act, tab, n_a, wgt)
    return True


@njit(cache=True, nogil=True, inline="always")
def _conj_terms(fb, ib, im, c, xa, la, na_act, xb, lb, nb_act, tab, n_a, wgt):  # noqa: E501  # pragma: no cover
    """Add a conjunction's terms into ``c``: for the active B neurons ``ib[lb:lb+nb_act]``
    then the active A neurons (both ascending), post ``table[b, a]`` (-1: none) gains
    ``(wgt * xa[a]) * xb[b]`` (the order both the dense and the sparse update keep)."""
    for u in range(nb_act):
        b = ib[lb + u]
        xbv = fb[xb + b]
        row = tab + b * n_a
        for t in range(na_act):
            a = ib[la + t]
            post = im[row + a]
            if post >= 0:
                fb[c + post] += (wgt * fb[xa + a]) * xbv


@njit(cache=True, nogil=True)
def _map_read(fb, ib, c, moff, nx, ny, wx, wy, xx, lx, nx_act, xy, ly, ny_act, wgt):  # noqa: E501  # pragma: no cover
    """c[:wx*wy] = the map read round the active position (``description.MapMemory``):
    window cell ``o = ox * wy + oy`` gains ``g[(jx + ox - wx//2) % nx, (jy + oy - wy//2)
    % ny] * ((wgt * xx[jx]) * xy[jy])`` for the active ``jx`` then ``jy``."""
    if nx_act == 0 or ny_act == 0:
        return False
    for i in range(wx * wy):
        fb[c + i] = 0.0
    hx, hy = wx // 2, wy // 2
    for u in range(nx_act):
        jx = ib[lx + u]
        fx = wgt * fb[xx + jx]
        for t in range(ny_act):
            jy = ib[ly + t]
            f = fx * fb[xy + jy]
            y0 = (jy - hy + ny) % ny  # the window's first map column
            split = min(wy, ny - y0)  # columns before the torus' seam
            gx = (jx - hx + nx) % nx
            for ox in range(wx):
                row = moff + gx * ny + y0
                o = c + ox * wy
                for oy in range(split):  # no modulo in the inner loops (it cost ~8 us)
                    fb[o + oy] += fb[row + oy] * f
                row -= ny
                for oy in range(split, wy):
                    fb[o + oy] += fb[row + oy] * f
                gx = gx + 1 if gx + 1 < nx else 0
    return True


@njit(cache=True, nogil=True)
def _map_write(fb, ib, moff, nx, ny, wx, wy, lx, nx_act, ly, ny_act, spl, n_teach, A, wmax, ci,
               floor):  # fmt: skip  # pragma: no cover
    """The map's write (``description.MapMemory``): for each teach spike ``o`` (the list
    ``ib[spl:spl+n_teach]``, ascending) and active position ``(jx, jy)``, ``g += A * (wmax
    - g)`` at the cell ``o`` lies at (a clear: ``A`` its ``B``, ``wmax`` 0, and a weight
    left below ``floor``, the trace floor, is flushed to 0 as traces are: no denormals;
    a teach passes ``floor`` 0); the pooled read's cache (``ib[ci]``, -1: none) goes
    stale."""
    if n_teach == 0 or nx_act == 0 or ny_act == 0:
        return
    if ci >= 0:
        ib[ci] = 0
    hx, hy = wx // 2, wy // 2
    for s in range(n_teach):
        o = ib[spl + s]
        ox, oy = o // wy, o % wy
        for u in range(nx_act):
            row = moff + ((ib[lx + u] + ox - hx + nx) % nx) * ny
            for t in range(ny_act):
                i = row + (ib[ly + t] + oy - hy + ny) % ny
                fb[i] += A * (wmax - fb[i])
                if fb[i] < floor:
                    fb[i] = 0.0


@njit(cache=True, nogil=True)
def _map_probe(fb, ib, im, fm, c, npost, moff, nx, ny, wx, wy, xx, lx, nx_act, xy, ly, ny_act,
               wgt, spl, n_probe, nsh, shp, pw):  # fmt: skip  # pragma: no cover
    """c[:npost] = the map probe (``description.MapMemory`` ``probe``): for each probe
    spike ``o`` (``ib[spl:spl+n_probe]``, ascending, laid out in the teach window
    ``wx`` x ``wy``) and active ``jx`` then ``jy``, for each shift ``k`` (``im[shp:]``,
    (dx, dy) pairs), post ``i`` gains ``(g[cell + shift_k] * f) * w[k, i]`` (``fm[pw:]``,
    k-major); returns whether there was a term."""
    if n_probe == 0 or nx_act == 0 or ny_act == 0:
        return False
    for i in range(npost):
        fb[c + i] = 0.0
    hx, hy = wx // 2, wy // 2
    for s in range(n_probe):
        o = ib[spl + s]
        ox, oy = o // wy, o % wy
        for u in range(nx_act):
            jx = ib[lx + u]
            fx = wgt * fb[xx + jx]
            bx = jx + ox - hx + nx
            for t in range(ny_act):
                jy = ib[ly + t]
                f = fx * fb[xy + jy]
                by = jy + oy - hy + ny
                for k in range(nsh):
                    gx = (bx + im[shp + 2 * k]) % nx
                    gy = (by + im[shp + 2 * k + 1]) % ny
                    val = fb[moff + gx * ny + gy]
                    if val != 0.0:
                        term = val * f
                        for i in range(npost):
                            fb[c + i] += term * fm[pw + k * npost + i]
    return True


@njit(cache=True, nogil=True)
def _sparse_update(
    fb,
    ib,
    bb,
    im,
    fm,
    conj,
    in_w,
    conj_w,
    ch,
    ch_w,
    first,
    last,
    busy,
    cur,
    v,
    spk,
    c,
    scr,
    spl,
    k,
    r,
    thr,
    o_nzc,
    o_nzl,
    o_x,
):  # pragma: no cover
    """One tick of a sparse population (``build.is_sparse``) at the cost of its busy
    neurons; returns its spike count (the spikes' ascending indices in ``spl``).

    The same arithmetic as the dense update on the neurons that are not at rest or get a
    term: ``I = 0``, then per conjunction (``im`` rows ``first..last`` of the incoming
    table) its terms summed from 0 in the kernel's order and added once, then the LIF step
    ``v + k*(r*I - v)``; the neurons at rest with no term would compute ``v = +0``, no
    spike, which they hold. ``busy`` (count, then indices) lists last tick's busy neurons
    and is replaced by this tick's."""
    nb = ib[busy]
    for u in range(nb):  # last tick's busy neurons: I = 0, no spike (yet)
        i = ib[busy + 1 + u]
        fb[cur + i] = 0.0
        bb[spk + i] = False
    nt = 0  # this tick's touched neurons, flagged in spk while the terms are added
    for q in range(first, last):
        idx = im[im[in_w] + q * 3 + 2]
        crow = im[conj] + idx * conj_w
        ca, cb = im[crow], im[crow + 1]
        na, nbb = ib[o_nzc + ca], ib[o_nzc + cb]
        if na == 0 or nbb == 0:
            continue
        xa, xb = im[im[ch] + ca * ch_w + 3], im[im[ch] + cb * ch_w + 3]
        la, lb = o_nzl + xa - o_x, o_nzl + xb - o_x
        tab, n_a, wgt = im[crow + 6], im[crow + 2], fm[im[crow + 7]]
        for u in range(nbb):  # c = 0 at this conjunction's posts
            rowt = tab + ib[lb + u] * n_a
            for t in range(na):
                post = im[rowt + ib[la + t]]
                if post >= 0:
                    fb[c + post] = 0.0
                    if not bb[spk + post]:
                        bb[spk + post] = True
                        ib[scr + nt] = post
                        nt += 1
        _conj_terms(fb, ib, im, c, xa, la, na, xb, lb, nbb, tab, n_a, wgt)  # as _conjunction
        for u in range(nbb):  # I += c, once per post (c back to 0: a repeat adds +0)
            rowt = tab + ib[lb + u] * n_a
            for t in range(na):
                post = im[rowt + ib[la + t]]
                if post >= 0:
                    fb[cur + post] += fb[c + post]
                    fb[c + post] = 0.0
    for u in range(nb):  # last tick's busy neurons without a term now: to rest
        i = ib[busy + 1 + u]
        if not bb[spk + i]:
            vv = fb[v + i]
            fb[v + i] = vv + k * (r * fb[cur + i] - vv)
    n_spk = 0
    for u in range(nt):
        i = ib[scr + u]
        vv = fb[v + i]
        vv = vv + k * (r * fb[cur + i] - vv)
        s = vv >= thr
        fb[v + i] = 0.0 if s else vv
        bb[spk + i] = s
        if s:  # insert in ascending order (few spikes)
            j = n_spk
            while j > 0 and ib[spl + j - 1] > i:
                ib[spl + j] = ib[spl + j - 1]
                j -= 1
            ib[spl + j] = i
            n_spk += 1
    ib[busy] = nt
    for u in range(nt):
        ib[busy + 1 + u] = ib[scr + u]
    return n_spk


@njit(cache=True, nogil=True)
def _map_pool(
    fb,
    ib,
    im,
    fm,
    c,
    npost,
    moff,
    nx,
    ny,
    wx,
    wy,
    xx,
    lx,
    nx_act,
    xy,
    ly,
    ny_act,
    wgt,
    pptr,
    pidx,
    pw,
):  # pragma: no cover
    """c[:npost] = the pooled map read (``description.MapMemory`` ``pool``) of an active
    position (``nx_act``, ``ny_act`` > 0: the caller returns before, see
    ``numba_backend._map_term``): for the active ``jx`` then ``jy``, the window cells
    ``o`` ascending, post ``i`` of ``o``'s pool row gains ``(g[cell] * f) * pool[o, i]``;
    cells holding 0 add +0 and are skipped."""
    for i in range(npost):
        fb[c + i] = 0.0
    hx, hy = wx // 2, wy // 2
    for u in range(nx_act):
        jx = ib[lx + u]
        fx = wgt * fb[xx + jx]
        for t in range(ny_act):
            jy = ib[ly + t]
            f = fx * fb[xy + jy]
            gx = (jx - hx + nx) % nx
            for ox in range(wx):
                row = moff + gx * ny
                gy = (jy - hy + ny) % ny
                for oy in range(wy):
                    val = fb[row + gy]
                    if val != 0.0:
                        o = ox * wy + oy
                        term = val * f
                        for e in range(im[pptr + o], im[pptr + o + 1]):
                            fb[c + im[pidx + e]] += term * fm[pw + e]
                    gy = gy + 1 if gy + 1 < ny else 0
                gx = gx + 1 if gx + 1 < nx else 0


@njit(cache=True, nogil=True)
def _pool_cached(fb, ib, c, npost, ci, cf, nxs, nys, xx, lx, nx_act, xy, ly, ny_act):  # noqa: E501  # pragma: no cover
    """Whether the pooled read's cache holds this tick's position, and if so ``c[:npost]``
    = the terms it holds. The cache (``layout.MAP_W``): ``ib[ci]`` valid, ``ib[ci+1]``,
    ``ib[ci+2]`` the active counts, ``ib[ci+3:]`` the active x (``nxs`` slots) then y
    indices; ``fb[cf:]`` their values (``nxs`` then ``nys`` slots), then the ``npost``
    terms. Blind the map is not written and the position holds for tens of ticks: the
    read is the same sum of the same numbers, so its terms are those of the last read."""
    if ib[ci] == 0 or ib[ci + 1] != nx_act or ib[ci + 2] != ny_act:
        return False
    for u in range(nx_act):
        j = ib[lx + u]
        if ib[ci + 3 + u] != j or fb[cf + u] != fb[xx + j]:
            return False
    for t in range(ny_act):
        j = ib[ly + t]
        if ib[ci + 3 + nxs + t] != j or fb[cf + nxs + t] != fb[xy + j]:
            return False
    o = cf + nxs + nys
    for i in range(npost):
        fb[c + i] = fb[o + i]
    return True


@njit(cache=True, nogil=True)
def _pool_keep(fb, ib, c, npost, ci, cf, nxs, nys, xx, lx, nx_act, xy, ly, ny_act):  # noqa: E501  # pragma: no cover
    """Store this tick's position and pooled terms ``c[:npost]`` in the cache (see
    :func:`_pool_cached`)."""
    ib[ci], ib[ci + 1], ib[ci + 2] = 1, nx_act, ny_act
    for u in range(nx_act):
        j = ib[lx + u]
        ib[ci + 3 + u] = j
        fb[cf + u] = fb[xx + j]
    for t in range(ny_act):
        j = ib[ly + t]
        ib[ci + 3 + nxs + t] = j
        fb[cf + nxs + t] = fb[xy + j]
    o = cf + nxs + nys
    for i in range(npost):
        fb[o + i] = fb[c + i]
