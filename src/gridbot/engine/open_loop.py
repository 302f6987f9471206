"""A whole open-loop run in one call: :meth:`Simulator.run_inputs`.

The inputs of every tick are known in advance, so the numba backend runs all ticks in one
compiled loop (:func:`run_ticks`, which calls the tick kernel unchanged) and records every
spike in flat arrays; the numpy backend, and any network with sampled probes (voltage,
trace, weights), runs the same ticks one by one from Python. Either way the result is what
``for t in range(T): sim.step({name: inputs[name][t] ...})`` gives: the same spikes,
state and noise draws (``tests/engine/test_open_loop.py``).
"""

from __future__ import annotations

import sys
from collections.abc import Mapping

import numpy as np

from gridbot.errors import ValidationError


def _csr_inputs(sim, inputs: Mapping, n_ticks: int | None):
    """(T, ptr, col, val): every tick's non-zero input currents, neuron indices into
    ``built.ext`` (ascending within a tick)."""
    sp = sys.modules.get("scipy.sparse")
    rows = {}
    for name, value in inputs.items():
        sl = sim._ports.get(name)
        if sl is None:
            sim._bad_input(name)
        size = sl.stop - sl.start
        if sp is not None and sp.issparse(value):
            m = sp.csr_array(value, dtype=np.float64)
        else:
            arr = np.asarray(value, dtype=np.float64)
            if arr.ndim == 1:  # one current per tick for the whole population
                arr = np.repeat(arr[:, None], size, axis=1)
            m = arr
        if m.ndim != 2 or m.shape[1] != size:
            raise ValidationError(
                f"Simulator.run_inputs: input {name!r} has shape {m.shape}; give (ticks, "
                f"{size}) currents (or (ticks,) for one current per tick)"
            )
        rows[name] = m
    lengths = {k: m.shape[0] for k, m in rows.items()}
    if n_ticks is None:
        if not lengths:
            raise ValidationError("Simulator.run_inputs: no inputs; give n_ticks")
        n_ticks = next(iter(lengths.values()))
    bad = {k: n for k, n in lengths.items() if n != n_ticks}
    if bad:
        raise ValidationError(
            f"Simulator.run_inputs: inputs {bad} (rows) do not match {n_ticks} ticks; give "
            f"one row per tick for every input"
        )
    ticks, cols, vals = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)], [np.zeros(0)]
    for name, m in rows.items():
        start = sim._ports[name].start
        if sp is not None and sp.issparse(m):
            coo = m.tocoo()
            t, c, v = coo.row, coo.col, coo.data
        else:
            t, c = np.nonzero(m)  # non-finite entries are non-zero: the kernel refuses them
            v = m[t, c]
        ticks.append(t.astype(np.int64))
        cols.append(c.astype(np.int64) + start)
        vals.append(v.astype(np.float64))
    t, c, v = np.concatenate(ticks), np.concatenate(cols), np.concatenate(vals)
    keep = v != 0.0  # explicit zeros of a sparse matrix
    t, c, v = t[keep], c[keep], v[keep]
    order = np.lexsort((c, t))
    ptr = np.searchsorted(t[order], np.arange(n_ticks + 1)).astype(np.int64)
    return int(n_ticks), ptr, c[order], v[order]


def _noise(sim, n_ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """Every tick's noise, drawn as :meth:`Simulator.step` draws it (per tick, per noisy
    population in topological order: ``std * standard_normal(size)``; one draw of shape
    (ticks, total size) gives the same numbers in the same order)."""
    if not sim._noisy:
        return np.zeros(0, np.int64), np.zeros((n_ticks, 0))
    ncol = np.concatenate([np.arange(sl.start, sl.stop) for sl, _ in sim._noisy])
    std = np.concatenate([np.full(sl.stop - sl.start, s) for sl, s in sim._noisy])
    return ncol.astype(np.int64), std * _noise_draw(sim, n_ticks)


def _noise_draw(sim, n_ticks: int) -> np.ndarray:
    size = sum(sl.stop - sl.start for sl, _ in sim._noisy)
    return sim.rng.standard_normal((n_ticks, size)) if size else np.zeros((n_ticks, 0))


def run_inputs(sim, inputs: Mapping, n_ticks: int | None = None):
    """See :meth:`Simulator.run_inputs`."""
    from gridbot.engine.spikes import SpikeRecord

    n_ticks, ptr, col, val = _csr_inputs(sim, inputs, n_ticks)
    b = sim.built
    b.ext.fill(0.0)
    sim.sync()
    rng_before = sim.rng.bit_generator.state
    ncol, noise = _noise(sim, n_ticks)
    cap = max(1024, 4 * b.n_neurons)
    out_t, out_i = np.empty(cap, np.int64), np.empty(cap, np.int64)
    tick0, u, n_out, bad = sim.tick, 0, 0, -1
    if sim.backend_name == "numba" and not sim._samples:
        from gridbot.engine.numba_loop import run_ticks

        while True:
            u, n_out, bad = run_ticks(b.fbuf, b.ibuf, b.bbuf, b.imeta, b.fmeta, tick0, u,
                                      n_ticks, ptr, col, val, ncol, noise, out_t, out_i,
                                      n_out)  # fmt: skip
            if bad >= 0 or u == n_ticks:
                break
            out_t, out_i = np.resize(out_t, 2 * out_t.size), np.resize(out_i, 2 * out_i.size)
        sim.tick = tick0 + u
        _to_probes(sim, out_t[:n_out], out_i[:n_out])
    else:  # tick by tick from Python: numpy backend, or probes sampled per tick
        ext, fnoise = b.ext, b.noise
        for u in range(n_ticks):  # noqa: B007 (u is the tick reached on a bad input)
            lo, hi = ptr[u], ptr[u + 1]
            ext[col[lo:hi]] = val[lo:hi]
            if ncol.size:
                fnoise[ncol] = noise[u]
            bad = sim._backend_step(sim.tick)
            ext[col[lo:hi]] = 0.0
            if bad >= 0:
                break
            if sim._has_probes:
                sim._record()
            idx = np.flatnonzero(b.spiked)
            if n_out + idx.size > out_t.size:
                out_t, out_i = np.resize(out_t, 2 * out_t.size), np.resize(out_i, 2 * out_i.size)
            out_t[n_out : n_out + idx.size] = sim.tick
            out_i[n_out : n_out + idx.size] = idx
            n_out += idx.size
            sim.tick += 1
    if bad >= 0:  # as if stepped: the noise of the ticks up to the refused one was drawn
        sim.rng.bit_generator.state = rng_before
        _noise_draw(sim, u + 1)
        pop = next(k for k, sl in b.pop_slices.items() if sl.start <= bad < sl.stop)
        raise ValidationError(
            f"Simulator.run_inputs: input {pop!r} neuron {bad - b.pop_slices[pop].start} is "
            f"NaN or infinite at tick {sim.tick}; give finite currents (the ticks before it "
            f"ran, that one did not)"
        )
    return SpikeRecord(out_t[:n_out].copy(), out_i[:n_out].copy(), b.n_neurons)


def _to_probes(sim, ticks: np.ndarray, idx: np.ndarray) -> None:
    """Hand the spikes of a compiled run to the spike probes (ticks ascending)."""
    for sl, buf in sim._spike_bufs.values():
        keep = (idx >= sl.start) & (idx < sl.stop)
        buf.extend(ticks[keep], idx[keep] - sl.start)
