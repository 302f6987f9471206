"""The same network in Brian2: one built engine network written as Brian2 objects that
perform the engine's tick (``docs/engine.md``, "One tick") operation for operation, so the
spikes agree exactly (``gridbot bench engine --vs brian2``).

Everything runs in Brian2's ``groups`` slot, ordered like our tick:

* order 0: event accumulators of delay-1 projections move to the current (``I_q = J_q``),
  those of delay-0 projections are zeroed; order 1: delayed traces ``x = x*d + s`` from
  the previous tick's spike flags ``s``;
* then population after population in our topological order (``100*(k+1)`` + offset):
  +0 tree terms, +1 summed variables, +2 the LIF step (``s = 0``, ``v += k*(r*I - v)``,
  ``I = 0 + ext (+ bias) ± I_q ...`` in our order), +3 threshold, +4 reset (``s = 1``),
  +5 the zero-delay traces of the population, +10.. STDP ``on_post``, +50.. the
  ``on_pre`` deliveries of its projections.

Projections whose trace is the spike (``tau == 0``) are event driven (``on_pre``:
``I_q_post += w``, or ``J_q_post += w`` for delay 1); the rest (trace ``tau > 0``, or
plastic with delay 1, whose weight may change between delivery and use) are summed
variables ``I_q_post = x_pre*w``. Synapses are created pre-major, so Brian2 adds a post's
terms in ascending pre order, as we do. A multiplicative tree (eq. 4) becomes one neuron
per term in a "term group" whose linked variables read the A and B traces,
``term = (a_w*xa)*(b_w*xb)``, summed into the post (terms tree-major, so again ascending
tree order). Terms that are exactly 0 (``a_index == -1``, ``a_w == 0`` or ``b_w == 0``)
are not created: they add +0.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from gridbot.errors import BuildError

GROUPS = "groups"
# Parts of the benchmark network that Brian2 cannot express and that were therefore left
# out of both networks: none. Every tree is a set of summed-variable terms (term groups);
# only terms that are exactly 0 are not created (counted as "zero_terms_not_created").
LEFT_OUT: list[dict] = []


@dataclass
class Brian2Net:
    """A Brian2 network equivalent to a simulator's, with what is needed to read it."""

    net: object  # brian2.Network
    monitors: dict[str, object]  # population -> SpikeMonitor
    plastic: dict[str, object]  # plastic projection -> Synapses (``w``)
    ports: dict[str, object]  # input population -> NeuronGroup with ``ext`` (stepped)
    pop_start: dict[str, int]  # population -> first neuron index in Built order
    synapses: dict[str, int] = field(default_factory=dict)  # Brian2 synapses per kind

    def spikes(self) -> tuple[np.ndarray, np.ndarray]:
        """(ticks, neuron indices in Built order), sorted by tick then neuron."""
        import brian2 as b2

        dt = float(b2.defaultclock.dt)
        ticks, idx = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
        for name, mon in self.monitors.items():
            ticks.append(np.round(np.asarray(mon.t_) / dt).astype(np.int64))
            idx.append(np.asarray(mon.i[:], np.int64) + self.pop_start[name])
        t, i = np.concatenate(ticks), np.concatenate(idx)
        order = np.lexsort((i, t))
        return t[order], i[order]

    def weights(self, name: str, shape: tuple[int, int]) -> np.ndarray:
        syn = self.plastic[name]
        w = np.zeros(shape)
        w[np.asarray(syn.i[:]), np.asarray(syn.j[:])] = np.asarray(syn.w_[:])
        return w


def check_translatable(sim) -> None:
    """Raise :class:`BuildError` for what this translation does not cover."""
    net = sim.network
    for p in net.populations.values():
        if p.noise_std > 0:
            raise BuildError(f"Population {p.name!r}: noise_std > 0 has no Brian2 equivalent "
                             f"here (its random numbers differ); set noise_std=0")  # fmt: skip
        if p.refractory > 0:
            raise BuildError(f"Population {p.name!r}: refractory > 0 is not translated to "
                             f"Brian2; set refractory=0")  # fmt: skip
    for q in net.projections.values():
        stdp = q.plasticity
        if stdp is not None and (stdp.decay > 0 or stdp.gate is not None):
            raise BuildError(f"Projection {q.name!r}: STDP decay or gate is not translated "
                             f"to Brian2; use decay=0, gate=None")  # fmt: skip
    for kind, table in (("Conjunction", net.conjunctions), ("MapMemory", net.maps)):
        for name in table:
            raise BuildError(f"{kind} {name!r} is not translated to Brian2 (its sparse "
                             f"products have no Brian2 form here); check it against the "
                             f"numpy backend (tests/engine/test_map_memory.py)")  # fmt: skip
    for c in sim.built.channels:
        if c.delay > 1:
            raise BuildError(f"a trace of {c.pre!r} has delay {c.delay}; the Brian2 "
                             f"translation handles delays 0 and 1")  # fmt: skip
    if sim.tick != 0:
        raise BuildError(f"Simulator is at tick {sim.tick}; translate a fresh simulator "
                         f"(tick 0)")  # fmt: skip


def _is_event(proj, info) -> bool:
    """Delivered by ``on_pre``: the trace is the spike and the weight cannot change
    between delivery (the pre's slot) and use (the post's slot)."""
    return proj.tau == 0 and (proj.plasticity is None or proj.delay == 0)


def _ext_code(name: str, value, ns: dict, b2) -> str:
    """The expression of a port's external current at tick ``t`` (a TimedArray)."""
    sp = sys.modules.get("scipy.sparse")
    dt = float(b2.defaultclock.dt) * b2.second
    if sp is not None and sp.issparse(value):
        m = sp.csr_array(value)
        nnz = np.diff(m.indptr)
        if nnz.max(initial=0) <= 1:  # one-hot: index and value per tick
            idx = np.full(m.shape[0], -1.0)
            val = np.zeros(m.shape[0])
            rows = np.flatnonzero(nnz)
            idx[rows] = m.indices[m.indptr[rows]]
            val[rows] = m.data[m.indptr[rows]]
            ns[f"ext_i_{name}"] = b2.TimedArray(idx, dt=dt, name=f"ext_i_{name}")
            ns[f"ext_v_{name}"] = b2.TimedArray(val, dt=dt, name=f"ext_v_{name}")
            return f"ext_v_{name}(t)*int(i == ext_i_{name}(t))"
        value = m.toarray()
    arr = np.asarray(value, np.float64)
    ns[f"ext_{name}"] = b2.TimedArray(arr, dt=dt, name=f"ext_{name}")
    return f"ext_{name}(t, i)"


def to_brian2(sim, inputs: dict | None = None) -> Brian2Net:
    """Brian2 objects equivalent to ``sim`` (a fresh simulator: tick 0, with any previous
    spikes set). With ``inputs`` (``(ticks, size)`` arrays per port, as for
    :meth:`Simulator.run_inputs`) the ports read TimedArrays; without, each port has a
    variable ``ext`` to be written every tick (a ``network_operation``)."""
    import brian2 as b2

    check_translatable(sim)
    b, net = sim.built, sim.network
    pops, chans = net.populations, b.channels
    b2.defaultclock.dt = net.dt * b2.second
    prev = b.hist[(sim.tick - 1) % b.history_rows]  # spikes of the previous tick
    ns_all: dict[str, dict] = {name: {"xfloor": net.trace_floor} for name in b.order}
    # which channels need a trace variable: summed projections, STDP, trees
    need: set[int] = set()
    proj_kind = {}
    for name, q in net.projections.items():
        info = b.projections[name]
        proj_kind[name] = "event" if _is_event(q, info) else "summed"
        if proj_kind[name] == "summed":
            need.add(info.channel)
        if q.plasticity is not None:
            need.add(_stdp_channel(b, q))
    for m in b.multiplies.values():
        need |= {m.channel_a, m.channel_b}
    eqs = {name: ["v : 1", "s : 1"] for name in b.order}
    for c in sorted(need):
        eqs[chans[c].pre].append(f"x{c} : 1")
        ns_all[chans[c].pre][f"d{c}"] = chans[c].decay
    if inputs is None:
        for name in b.order:
            if pops[name].input_port:
                eqs[name].append("ext : 1")
    # incoming currents per population, in our order: I_q per projection / multiply
    cur_terms: dict[str, list[str]] = {name: [] for name in b.order}
    start_code: dict[str, list[str]] = {name: [] for name in b.order}
    items = list(net.projections.values()) + list(net.multiplies.values())
    for q in items:
        sign = "+" if q.sign == "exc" else "-"
        cur_terms[q.post].append(f" {sign} I_{q.name}")
        eqs[q.post].append(f"I_{q.name} : 1")
        if q.name in proj_kind and proj_kind[q.name] == "event":
            if q.delay == 1:
                eqs[q.post].append(f"J_{q.name} : 1")
                start_code[q.post] += [f"I_{q.name} = J_{q.name}", f"J_{q.name} = 0"]
            else:
                start_code[q.post].append(f"I_{q.name} = 0")
    groups = {}
    ext_code = {}
    for name in b.order:
        p, ns = pops[name], ns_all[name]
        ns.update(k_=net.dt / p.tau_m, r_=p.r, thr_=p.threshold, bias_=p.bias)
        reset = "v = v - thr_" if p.reset == "subtract" else "v = 0"
        g = b2.NeuronGroup(p.size, "\n".join(eqs[name]), threshold="v >= thr_",
                           reset=f"{reset}\ns = 1", namespace=ns, name=f"p_{name}")  # fmt: skip
        sl = b.pop_slices[name]
        g.v = b.v[sl]
        g.s = prev[sl].astype(float)
        for c in sorted(need):
            if chans[c].pre == name:
                ch = chans[c]
                setattr(g, f"x{c}", b.x[ch.start : ch.start + ch.size])
        if p.input_port:
            ext_code[name] = "ext" if inputs is None else (
                _ext_code(name, inputs[name], ns, b2) if name in inputs else "0")  # fmt: skip
        groups[name] = g
    objs: list = list(groups.values())
    base = {name: 100 * (k + 1) for k, name in enumerate(b.order)}
    # order 0 / 1: accumulators and delayed traces
    for name, g in groups.items():
        if start_code[name]:
            objs.append(g.run_regularly("\n".join(start_code[name]), when=GROUPS, order=0,
                                        name=f"p_{name}_start"))  # fmt: skip
        dl = [c for c in sorted(need) if chans[c].pre == name and chans[c].delay == 1]
        if dl:
            objs.append(g.run_regularly(_trace_code(dl), when=GROUPS, order=1,
                                        name=f"p_{name}_delayed"))  # fmt: skip
    # populations
    for name, g in groups.items():
        o, p = base[name], pops[name]
        cur = "0" if name not in ext_code else f"(0 + {ext_code[name]})"
        if p.bias != 0:
            cur = f"({cur} + bias_)"
        for term in cur_terms[name]:
            cur = f"({cur}{term})"
        lif = "k_*(r_*I - v)" if p.leak else "k_*(r_*I)"
        objs.append(g.run_regularly(f"s = 0\nI = {cur}\nv_new = v + {lif}\nv = v_new",
                                    when=GROUPS, order=o + 2, name=f"p_{name}_lif"))  # fmt: skip
        g.thresholder["spike"].when, g.thresholder["spike"].order = GROUPS, o + 3
        g.resetter["spike"].when, g.resetter["spike"].order = GROUPS, o + 4
        g.state_updater.active = False  # no differential equations
        zl = [c for c in sorted(need) if chans[c].pre == name and chans[c].delay == 0]
        if zl:
            objs.append(g.run_regularly(_trace_code(zl), when=GROUPS, order=o + 5,
                                        name=f"p_{name}_traces"))  # fmt: skip
    counts = {"event_driven": 0, "summed": 0, "tree_terms": 0, "zero_terms_not_created": 0}
    plastic = {}
    for name, q in net.projections.items():
        info = b.projections[name]
        w_block = b.weight_block(name)
        mask = b.mask_block(name, "allowed") if info.plastic >= 0 else w_block != 0
        ii, jj = np.nonzero(mask)  # pre-major: a post's terms in ascending pre order
        kind = proj_kind[name]
        model = "w : 1"
        on_pre = None
        if kind == "summed":
            model += f"\nI_{name}_post = x{info.channel}_pre*w : 1 (summed)"
        else:
            on_pre = f"{'J' if q.delay == 1 else 'I'}_{name}_post += w"
        on_post = None
        if q.plasticity is not None:
            st = q.plasticity
            ns = {"A_": st.A, "wmax_": st.wmax}
            on_post = f"w_new = w + A_*(wmax_ - w)*x{_stdp_channel(b, q)}_pre\nw = w_new"
        else:
            ns = {}
        syn = b2.Synapses(groups[q.pre], groups[q.post], model, on_pre=on_pre,
                          on_post=on_post, namespace=ns, name=f"s_{name}")  # fmt: skip
        syn.connect(i=ii, j=jj)
        syn.w = w_block[ii, jj]
        counts[kind if kind == "summed" else "event_driven"] += ii.size
        if on_pre is not None:
            syn.pre.when, syn.pre.order = GROUPS, base[q.pre] + 50
        if on_post is not None:
            syn.post.when, syn.post.order = GROUPS, base[q.post] + 10
            plastic[name] = syn
        if kind == "summed":
            upd = syn.summed_updaters[f"I_{name}_post"]
            upd.when, upd.order = GROUPS, base[q.post] + 1
        elif q.delay == 1 and prev[b.pop_slices[q.pre]].any():  # previous spikes in flight
            acc = np.zeros(w_block.shape[1])
            for j in np.flatnonzero(prev[b.pop_slices[q.pre]]):  # ascending, as on_pre
                acc += w_block[j]
            setattr(groups[q.post], f"J_{name}", acc)
        objs.append(syn)
    for m in net.multiplies.values():
        objs += _tree(b2, b, m, groups, base[m.post], need, counts)
    monitors = {name: b2.SpikeMonitor(g, name=f"m_{name}") for name, g in groups.items()}
    objs += list(monitors.values())
    ports = {k: groups[k] for k in ext_code if inputs is None}
    return Brian2Net(b2.Network(*objs), monitors, plastic, ports,
                     {k: sl.start for k, sl in b.pop_slices.items()}, counts)  # fmt: skip


def _stdp_channel(b, q) -> int:
    key = (q.pre, float(q.plasticity.tau_pre), int(q.delay))
    return next(c for c, ch in enumerate(b.channels) if (ch.pre, ch.tau, ch.delay) == key)


def _trace_code(chs: list[int]) -> str:
    """x = x*d + s, then flush below the floor (our trace update)."""
    return "\n".join(f"x{c}_new = x{c}*d{c} + s\nx{c} = x{c}_new*int(x{c}_new >= xfloor)"
                     for c in chs)  # fmt: skip


def _tree(b2, b, m, groups, base: int, need: set[int], counts: dict) -> list:
    """A multiply as a term group (one neuron per non-zero term) summed into the post."""
    a_w = np.broadcast_to(np.asarray(m.a_weight, np.float64), m.a_index.shape)
    b_w = np.broadcast_to(np.asarray(m.b_weight, np.float64), (m.n_trees,))
    keep = (m.a_index >= 0) & (a_w != 0) & (b_w[:, None] != 0)
    tj, ti = np.nonzero(keep)  # tree-major: a post's terms in ascending tree order
    counts["tree_terms"] += tj.size
    counts["zero_terms_not_created"] += int(keep.size - tj.size)
    if tj.size == 0:  # contributes +0 every tick: the current stays 0
        return []
    info = b.multiplies[m.name]
    ca, cb = info.channel_a, info.channel_b
    name = m.name
    tg = b2.NeuronGroup(tj.size, "xa : 1 (linked)\nxb : 1 (linked)\naw : 1 (constant)\n"
                        "bw : 1 (constant)\nterm : 1", name=f"t_{name}")  # fmt: skip
    tg.xa = b2.linked_var(groups[m.a_pre], f"x{ca}", index=m.a_index[tj, ti].astype(np.int64))
    tg.xb = b2.linked_var(groups[m.b_pre], f"x{cb}", index=np.asarray(m.b_index)[tj])
    tg.aw = a_w[tj, ti]
    tg.bw = b_w[tj]
    tg.state_updater.active = False
    run = tg.run_regularly("term = (aw*xa)*(bw*xb)", when=GROUPS, order=base, name=f"t_{name}_term")
    syn = b2.Synapses(tg, groups[m.post], f"I_{name}_post = term_pre : 1 (summed)",
                      name=f"s_{name}")  # fmt: skip
    syn.connect(i=np.arange(tj.size), j=ti)
    upd = syn.summed_updaters[f"I_{name}_post"]
    upd.when, upd.order = GROUPS, base + 1
    return [tg, run, syn]
