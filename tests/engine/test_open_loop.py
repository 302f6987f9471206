"""Simulator.run_inputs (a whole run in one call) gives exactly what stepping gives."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from engine_nets import random_inputs, random_network

from gridbot.engine import Network, Population, Probe, Simulator
from gridbot.engine.bench_network import BenchDriver, bench_network, seed_bumps
from gridbot.errors import ValidationError


def _stacked(net, inputs):
    ports = [p.name for p in net.populations.values() if p.input_port]
    return {k: np.stack([row[k] for row in inputs]) for k in ports}


def _same_state(a: Simulator, b: Simulator) -> None:
    sa, sb = a.get_state(), b.get_state()
    for k in ("v", "refr", "x", "W", "exists", "hist", "spiked"):
        assert getattr(sa, k).tobytes() == getattr(sb, k).tobytes(), k
    assert sa.tick == sb.tick
    assert sa.rng_state == sb.rng_state  # the same noise draws


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_run_inputs_equals_stepping(backend, seed):
    """Random networks: noise, refractoriness, delays 0-2, trees, STDP, spike probes."""
    net = random_network(seed)
    assert any(p.noise_std > 0 for p in net.populations.values()) or seed != 0
    inputs = random_inputs(seed, net, 200)
    stepped = Simulator(net, backend=backend, seed=seed)
    spikes = []
    for row in inputs:
        stepped.step(row)
        spikes.append(np.flatnonzero(stepped.built.spiked))
    one = Simulator(net, backend=backend, seed=seed)
    one.step(inputs[0])  # start mid-run: tick numbers and history rows carry on
    rec = one.run_inputs({k: v[1:] for k, v in _stacked(net, inputs).items()})
    _same_state(stepped, one)
    want_t = np.concatenate([np.full(s.size, t) for t, s in enumerate(spikes)][1:])
    np.testing.assert_array_equal(rec.ticks, want_t)
    np.testing.assert_array_equal(rec.indices, np.concatenate(spikes[1:]))
    assert len(rec) > 50
    for name in net.probes:
        np.testing.assert_array_equal(one.data[name].ticks, stepped.data[name].ticks)
        np.testing.assert_array_equal(one.data[name].indices, stepped.data[name].indices)


def test_run_inputs_bench_network_sparse_inputs_and_growth(backend):
    """The benchmark network with a scipy sparse input; enough spikes to grow the buffers."""
    n = 600
    drv = BenchDriver(n, seed=3)
    stepped = Simulator(bench_network(), backend=backend, seed=3)
    seed_bumps(stepped)
    for t in range(n):
        stepped.step(drv.inputs(t))
    one = Simulator(bench_network(), backend=backend, seed=3)
    seed_bumps(one)
    arrays = drv.arrays()
    assert sp.issparse(arrays["pc"])
    rec = one.run_inputs(arrays)
    _same_state(stepped, one)
    assert len(rec) > 4 * one.built.n_neurons  # more than the first buffer holds


def test_run_inputs_with_sampled_probes_and_errors(backend):
    net = Network()
    net.add(Population("a", 3, input_port=True, tau_m=0.03, noise_std=0.2))
    net.add(Probe("a", kind="voltage"))
    net.add(Probe("a"))
    cur = np.random.default_rng(0).random((50, 3)) * 2
    a, b = Simulator(net, backend=backend, seed=4), Simulator(net, backend=backend, seed=4)
    for row in cur:
        a.step({"a": row})
    b.run_inputs({"a": cur})
    np.testing.assert_array_equal(a.data["a.voltage"][1], b.data["a.voltage"][1])
    _same_state(a, b)
    with pytest.raises(ValidationError, match="shape"):
        b.run_inputs({"a": cur[:, :2]})
    with pytest.raises(ValidationError, match="not a population"):
        b.run_inputs({"b": cur})
    bad = cur.copy()
    bad[7, 1] = np.nan
    for row in cur[:7]:
        a.step({"a": row})
    with pytest.raises(ValidationError, match=r"'a' neuron 1 is NaN or infinite at tick 57"):
        b.run_inputs({"a": bad})
    with pytest.raises(ValidationError):
        a.step({"a": bad[7]})
    _same_state(a, b)  # the ticks before the bad one ran, with the same noise draws
