"""Compile a :class:`~gridbot.engine.description.Network` once into flat arrays: the
buffers and tables that :mod:`gridbot.engine.layout` describes, held by a
:class:`~gridbot.engine.layout.Built`."""

from __future__ import annotations

import numpy as np

from gridbot.engine import layout as L
from gridbot.engine.description import Conjunction, MapMemory, Multiply, Network, Projection
from gridbot.engine.layout import MAX_RUN_TABLE, Built, ChannelInfo, MultiplyInfo, ProjectionInfo
from gridbot.engine.order import topological_order


# ---- build -------------------------------------------------------------------------------
def _decay(tau: float, dt: float) -> float:
    return 0.0 if tau == 0 else float(np.exp(-dt / tau))


class _Alloc:
    """Hands out consecutive offsets."""

    def __init__(self) -> None:
        self.n = 0

    def take(self, k: int) -> int:
        off, self.n = self.n, self.n + k
        return off


def _tree_runs(b_index: np.ndarray, n_b: int) -> tuple[int, np.ndarray]:
    """Trees grouped by B neuron, for visiting only the trees of active B neurons while
    keeping the canonical ascending tree order.

    ``b_index`` is cut into its maximal non-decreasing runs (one run when it is sorted).
    ``bptr[r * (n_b + 1) + k] .. bptr[r * (n_b + 1) + k + 1]`` are the trees of run ``r``
    whose B synapse is neuron ``k`` (absolute tree indices, ascending). Visiting run after
    run, and in each run the active B neurons in ascending order, visits the trees in
    ascending order: the runs are consecutive ranges of trees, and within a run the trees
    of neuron k precede those of any larger neuron. Returns ``(0, [0])`` (visit every
    tree) when the table would be large (many short runs: an unsorted ``b_index``)."""
    starts = np.concatenate([[0], np.flatnonzero(np.diff(b_index) < 0) + 1, [b_index.size]])
    n_runs = starts.size - 1
    if n_runs * (n_b + 1) > MAX_RUN_TABLE * (b_index.size + n_b + 1):
        return 0, np.zeros(1, np.int64)
    keys = np.arange(n_b + 1)
    bptr = [starts[r] + np.searchsorted(b_index[starts[r] : starts[r + 1]], keys)
            for r in range(n_runs)]  # fmt: skip
    return n_runs, np.concatenate(bptr)


def build(network: Network) -> Built:
    """Compile ``network`` into flat arrays (see the module docstring)."""
    net = network
    dt = net.dt
    order = topological_order(net)
    pops = net.populations
    pop_off: dict[str, int] = {}
    n = 0
    for name in order:
        pop_off[name] = n
        n += pops[name].size
    pop_slices = {k: slice(o, o + pops[k].size) for k, o in pop_off.items()}

    # channels: one per unique (pre, tau, delay)
    channels: list[ChannelInfo] = []
    ch_key: dict[tuple[str, float, int], int] = {}
    xalloc = _Alloc()

    def channel(pre: str, tau: float, delay: int) -> int:
        key = (pre, float(tau), int(delay))
        if key not in ch_key:
            size = pops[pre].size
            ch_key[key] = len(channels)
            channels.append(ChannelInfo(pre, *key[1:], _decay(tau, dt), xalloc.take(size), size))
        return ch_key[key]

    walloc, malloc = _Alloc(), _Alloc()
    proj_info: dict[str, ProjectionInfo] = {}
    w_init: list[np.ndarray] = []
    masks: list[tuple[np.ndarray, np.ndarray]] = []  # (exists, allowed)
    plastic: list[str] = []
    for p in net.projections.values():
        shape = (pops[p.pre].size, pops[p.post].size)
        ch = channel(p.pre, p.tau, p.delay)
        w = p.weight_matrix(*shape).astype(np.float64)
        pl, moff = -1, -1
        if p.plasticity is not None:
            channel(p.pre, p.plasticity.tau_pre, p.delay)
            if p.plasticity.start_empty:  # allowed: non-zero entries, or all pairs if scalar
                allowed = np.ones(shape, bool) if np.isscalar(p.weights) else w != 0
                exists, w = np.zeros(shape, bool), np.zeros(shape)
            else:  # existing = allowed = the non-zero initial weights
                exists = allowed = w != 0
            pl, moff = len(plastic), malloc.take(w.size)
            plastic.append(p.name)
            masks.append((exists, allowed))
        proj_info[p.name] = ProjectionInfo(
            p.name, p.pre, p.post, ch, walloc.take(w.size), shape,
            1 if p.sign == "exc" else -1, pl, moff,
        )  # fmt: skip
        w_init.append(w.ravel())
    mult_info: dict[str, MultiplyInfo] = {}
    for m in net.multiplies.values():
        ca = channel(m.a_pre, m.a_tau, m.a_delay)
        cb = channel(m.b_pre, m.b_tau, m.b_delay)
        mult_info[m.name] = MultiplyInfo(m.name, m.post, ca, cb, m.n_trees,
                                         1 if m.sign == "exc" else -1)  # fmt: skip
    conj_ch = {c.name: (channel(c.a_pre, 0.0, 0), channel(c.b_pre, 0.0, 0))
               for c in net.conjunctions.values()}  # fmt: skip
    map_ch = {g.name: (channel(g.x_pre, 0.0, 0), channel(g.y_pre, 0.0, 0))
              for g in net.maps.values()}  # fmt: skip
    map_starts = {}
    for g in net.maps.values():  # the maps' weights follow the projections' in W, all 0
        map_starts[g.name] = walloc.take(g.shape[0] * g.shape[1])
        w_init.append(np.zeros(g.shape[0] * g.shape[1]))

    # ---- state buffers
    N, X, WN, E = n, xalloc.n, walloc.n, malloc.n
    R = 1 + max([c.delay for c in channels], default=0)
    max_post = max([pops[k].size for k in order], default=1)
    fl = _Alloc()
    o_v, o_x, o_w = fl.take(N), fl.take(X + 1), fl.take(WN)
    o_ext, o_noise, o_i, o_c = fl.take(N), fl.take(N), fl.take(N), fl.take(max_post)
    pooled = [g for g in net.maps.values() if g.pool is not None]
    o_mcf = {g.name: fl.take(pops[g.x_pre].size + pops[g.y_pre].size + pops[g.post].size)
             for g in pooled}  # fmt: skip
    fbuf = np.zeros(fl.n)
    if w_init:
        fbuf[o_w : o_w + WN] = np.concatenate(w_init)
    n_ch, P = len(channels), len(order)
    il = _Alloc()
    o_refr, o_iscr, o_nzc, o_nzl = il.take(N), il.take(max_post), il.take(n_ch), il.take(X)
    o_hcnt, o_hlst, o_mscr = il.take(R * P), il.take(R * N), il.take(max_post)
    o_reach, o_awake = il.take(len(proj_info)), il.take(P)
    sparse = {k: is_sparse(net, k) for k in order}
    o_busy = {k: il.take(pops[k].size + 1) for k in order if sparse[k]}
    o_mci = {g.name: il.take(3 + pops[g.x_pre].size + pops[g.y_pre].size) for g in pooled}
    ibuf = np.zeros(il.n, np.int64)
    bl = _Alloc()
    o_spk, o_hist, o_ex, o_al = bl.take(N), bl.take(R * N), bl.take(E), bl.take(E)
    bbuf = np.zeros(bl.n, np.bool_)
    for name in plastic:
        p = proj_info[name]
        ex, al = masks[p.plastic]
        bbuf[o_ex + p.mask_start : o_ex + p.mask_start + ex.size] = ex.ravel()
        bbuf[o_al + p.mask_start : o_al + p.mask_start + al.size] = al.ravel()

    # ---- metadata tables
    itabs: list[np.ndarray] = []
    ftabs: list[np.ndarray] = []
    head = np.zeros(L.HEADER, np.int64)
    ipos, fpos = [L.HEADER], [1]

    def iput(rows) -> int:
        arr = np.asarray(rows, np.int64).ravel()
        off = ipos[0]
        itabs.append(arr)
        ipos[0] += arr.size
        return off

    def fput(rows) -> int:
        arr = np.asarray(rows, np.float64).ravel()
        off = fpos[0]
        ftabs.append(arr)
        fpos[0] += arr.size
        return off

    # incoming items, zero-delay channels and plastic projections, grouped by population
    in_rows, zch_rows, stl_rows, pop_rows, fpop_rows = [], [], [], [], []
    for name in order:
        pop = pops[name]
        i0 = len(in_rows)
        for p in net.projections.values():
            if p.post == name:
                in_rows.append((0, proj_info[p.name].sign, list(proj_info).index(p.name)))
        for m in net.multiplies.values():
            if m.post == name:
                in_rows.append((1, mult_info[m.name].sign, list(mult_info).index(m.name)))
        for q, c in enumerate(net.conjunctions.values()):
            if c.post == name:
                in_rows.append((2, 1 if c.sign == "exc" else -1, q))
        for q, g in enumerate(net.maps.values()):
            if g.post == name:
                in_rows.append((3, 1 if g.sign == "exc" else -1, q))
        for q, g in enumerate(net.maps.values()):
            if g.probe_post == name:
                in_rows.append((4, 1, q))
        z0 = len(zch_rows)
        zch_rows += [i for i, c in enumerate(channels) if c.pre == name and c.delay == 0]
        s0 = len(stl_rows)
        stl_rows += [proj_info[k].plastic for k in plastic if proj_info[k].post == name]
        pop_rows.append((pop_off[name], pop.size, pop.reset == "subtract", pop.leak,
                         pop.refractory, pop.noise_std > 0, i0, len(in_rows), z0,
                         len(zch_rows), s0, len(stl_rows), can_rest(pop),
                         pop.input_port, sparse[name], o_busy.get(name, 0)))  # fmt: skip
        fpop_rows.append((dt / pop.tau_m, pop.r, pop.threshold, pop.bias))
    head[L.H_POP] = iput(pop_rows)
    head[L.H_CH] = iput(
        [(pop_off[c.pre], c.size, c.delay, o_x + c.start, order.index(c.pre)) for c in channels]
    )
    head[L.H_DEL] = iput([i for i, c in enumerate(channels) if c.delay > 0])
    head[L.H_IN] = iput(in_rows)
    head[L.H_PROJ] = iput(
        [(p.channel, o_w + p.w_start, *p.shape, pop_off[p.post]) for p in proj_info.values()]
    )
    mult_rows = []
    for m in net.multiplies.values():
        info = mult_info[m.name]
        xa0 = o_x + channels[info.channel_a].start
        ag = np.where(m.a_index >= 0, xa0 + m.a_index, o_x + X)  # -1 -> the zero slot
        bg = o_x + channels[info.channel_b].start + m.b_index
        n_runs, bptr = _tree_runs(np.asarray(m.b_index, np.int64), pops[m.b_pre].size)
        single, aptr, apost, amax = m.n_trees == 1, [0], [0], [0]
        if single:  # inverse of a_index: posts grouped by their A neuron, ascending
            a0 = m.a_index[0]
            posts = np.flatnonzero(a0 >= 0)
            posts = posts[np.argsort(a0[posts], kind="stable")]
            apost = posts
            aptr = np.searchsorted(a0[posts], np.arange(pops[m.a_pre].size + 1))
            amax = np.zeros(pops[m.a_pre].size, np.int64)
            np.maximum.at(amax, a0[a0 >= 0], np.flatnonzero(a0 >= 0) + 1)
        mult_rows.append((info.channel_a, info.channel_b, m.n_trees, pops[m.post].size,
                          pop_off[m.post], iput(ag), iput(bg), fput(m.a_weight),
                          fput(m.b_weight), n_runs, iput(bptr), single, iput(aptr),
                          iput(apost), iput(amax)))  # fmt: skip
    head[L.H_MULT] = iput(mult_rows) if mult_rows else ipos[0]
    conj_rows = []
    for c in net.conjunctions.values():
        ca, cb = conj_ch[c.name]
        conj_rows.append((ca, cb, pops[c.a_pre].size, pops[c.b_pre].size, pops[c.post].size,
                          pop_off[c.post], iput(c.table), fput([c.weight])))  # fmt: skip
    head[L.H_CONJ] = iput(conj_rows) if conj_rows else ipos[0]

    def _pool_rows(g: MapMemory) -> tuple[int, int, int]:
        """The pool as rows of (post, weight) per window cell: (row pointers, posts,
        weights) offsets, or (-1, 0, 0)."""
        if g.pool is None:
            return -1, 0, 0
        o, i = np.nonzero(g.pool)  # row-major: window cells ascending, posts ascending
        ptr = np.searchsorted(o, np.arange(g.pool.shape[0] + 1))
        return iput(ptr), iput(i if i.size else [0]), fput(g.pool[o, i] if i.size else [0.0])

    def _probe_rows(g: MapMemory) -> tuple[int, ...]:
        """The probe's neuron offset and index, shift count, shifts (imeta) and weights
        (fmeta) offsets; (-1, -1, 0, 0, 0) without one."""
        if g.probe is None:
            return -1, -1, 0, 0, 0
        return (pop_off[g.probe], order.index(g.probe), g.probe_shifts.shape[0],
                iput(g.probe_shifts), fput(g.probe_weights))  # fmt: skip

    map_rows = []
    for g in net.maps.values():
        cx, cy = map_ch[g.name]
        map_rows.append((cx, cy, *g.shape, *g.window, o_w + map_starts[g.name], pop_off[g.post],
                         pop_off[g.teach], order.index(g.teach),
                         fput([g.weight, g.A, g.wmax, g.B]), *g.teach_window,
                         pop_off[g.gate] if g.gate is not None else -1,
                         *_pool_rows(g), o_mci.get(g.name, -1), o_mcf.get(g.name, -1),
                         pop_off[g.clear] if g.clear is not None else -1,
                         order.index(g.clear) if g.clear is not None else -1,
                         *_probe_rows(g)))  # fmt: skip
    head[L.H_MAP] = iput(map_rows) if map_rows else ipos[0]
    pl_rows, fpl_rows = [], []
    for name in plastic:
        p, stdp = proj_info[name], net.projections[name].plasticity
        sch = ch_key[(p.pre, float(stdp.tau_pre), net.projections[name].delay)]
        gate = stdp.gate
        g_off, g_size = (pop_off[gate], pops[gate].size) if gate is not None else (0, 0)
        pl_rows.append((sch, o_w + p.w_start, *p.shape, pop_off[p.post], p.mask_start, g_off,
                        g_size, list(proj_info).index(name)))  # fmt: skip
        fpl_rows.append((stdp.A, stdp.wmax, float(np.exp(-stdp.decay * dt))))
    head[L.H_PL] = iput(pl_rows) if pl_rows else ipos[0]
    head[L.H_ZCH] = iput(zch_rows) if zch_rows else ipos[0]
    head[L.H_STL] = iput(stl_rows) if stl_rows else ipos[0]
    head[L.H_FPOP] = fput(fpop_rows)
    head[L.H_FCH] = fput([c.decay for c in channels]) if channels else fpos[0]
    head[L.H_FPL] = fput(fpl_rows) if fpl_rows else fpos[0]
    head[[L.H_N, L.H_R, L.H_NPOP, L.H_NDEL, L.H_NPL]] = (
        N,
        R,
        len(order),
        int(sum(c.delay > 0 for c in channels)),
        len(plastic),
    )
    head[[L.H_X, L.H_W, L.H_EXT, L.H_NOISE, L.H_I, L.H_C]] = o_x, o_w, o_ext, o_noise, o_i, o_c
    head[[L.H_SPK, L.H_HIST, L.H_EXISTS, L.H_ALLOWED, L.H_ISCR]] = o_spk, o_hist, o_ex, o_al, o_iscr
    head[[L.H_NZC, L.H_NZL, L.H_HCNT, L.H_HLST, L.H_MSCR]] = o_nzc, o_nzl, o_hcnt, o_hlst, o_mscr
    head[[L.H_REACH, L.H_AWAKE]] = o_reach, o_awake
    head[L.H_NMAP] = len(map_rows)
    imeta = np.concatenate([head, *itabs]) if itabs else head
    fmeta = np.concatenate([np.array([net.trace_floor]), *ftabs])

    views = {
        "v": fbuf[o_v : o_v + N],
        "x": fbuf[o_x : o_x + X],
        "W": fbuf[o_w : o_w + WN],
        "ext": fbuf[o_ext : o_ext + N],
        "noise": fbuf[o_noise : o_noise + N],
        "I": fbuf[o_i : o_i + N],
        "refr": ibuf[o_refr : o_refr + N],
        "nz_count": ibuf[o_nzc : o_nzc + n_ch],
        "nz_list": ibuf[o_nzl : o_nzl + X],
        "spiked": bbuf[o_spk : o_spk + N],
        "hist": bbuf[o_hist : o_hist + R * N].reshape(R, N),
        "hist_count": ibuf[o_hcnt : o_hcnt + R * P].reshape(R, P),
        "hist_list": ibuf[o_hlst : o_hlst + R * N].reshape(R, N),
        "exists": bbuf[o_ex : o_ex + E],
        "allowed": bbuf[o_al : o_al + E],
        "reach": ibuf[o_reach : o_reach + len(proj_info)],
        "awake": ibuf[o_awake : o_awake + P],
    }
    built = Built(net, order, pop_slices, channels, proj_info, mult_info,
                  fbuf, ibuf, bbuf, imeta, fmeta, views, map_starts)  # fmt: skip
    built.refresh_bounds()
    return built


def is_sparse(net: Network, name: str) -> bool:
    """Whether the numba kernel updates population ``name`` at the cost of its busy
    neurons: a memoryless unit (leak, ``tau_m == dt``, reset to zero, no refractoriness)
    that can rest (:func:`can_rest`) and whose every input is an excitatory
    :class:`Conjunction` (so the posts it drives are listed by its active pairs), with no
    plastic projection into it. Its busy list (the neurons with ``v``, ``I`` or a spike
    not at rest) replaces the awake bound. Exact: a neuron at rest with no input stays
    at rest (docs/engine.md)."""
    pop = net.populations[name]
    if not (can_rest(pop) and pop.leak and pop.tau_m == net.dt and pop.reset == "zero"
            and pop.refractory == 0):  # fmt: skip
        return False
    into = [c for c in net.conjunctions.values() if c.post == name]
    others = [p for p in net.projections.values() if p.post == name]
    others += [m for m in net.multiplies.values() if m.post == name]
    others += [g for g in net.maps.values() if name in (g.post, g.probe_post)]
    return bool(into) and not others and all(c.sign == "exc" for c in into)


def can_rest(pop) -> bool:
    """Whether the kernel may skip ``pop``'s neurons that are at rest (v = 0, I = 0, not
    refractory, no spike) and get no input: with no port, bias or noise and a positive
    threshold such a neuron stays at rest exactly (v + k*(r*0 - v) == +0, 0 < threshold)."""
    return (not pop.input_port and pop.bias == 0.0 and pop.noise_std == 0.0
            and pop.threshold > 0.0)  # fmt: skip


def incoming(built: Built, post: str) -> list[Projection | Multiply | Conjunction | MapMemory]:
    """The projections, multiplies, conjunctions and map reads into ``post`` in the order
    their currents are added."""
    net = built.network
    tables = (net.projections, net.multiplies, net.conjunctions, net.maps)
    probes = [g for g in net.maps.values() if g.probe_post == post]
    return [item for t in tables for item in t.values() if item.post == post] + probes
