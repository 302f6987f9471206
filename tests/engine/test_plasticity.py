"""STDP (eq. 3) against a hand-computed series, structural plasticity, gates, decay."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gridbot.engine import STDP, Network, Population, Probe, Projection, Simulator


def _pair_net(stdp: STDP, w0: float, n_pre: int = 1, n_post: int = 1) -> Network:
    net = Network(trace_floor=0.0)
    net.add(Population("pre", n_pre, input_port=True))
    net.add(Population("post", n_post, input_port=True, threshold=100.0))  # > learned input
    net.add(Projection("pp", "pre", "post", weights=np.full((n_pre, n_post), w0),
                       tau=0.0, delay=0, plasticity=stdp))  # fmt: skip
    net.add(Probe("pp", "weights"))
    return net


def test_stdp_hand_computed_series(backend):
    A, wmax, tau_pre, dt = 0.3, 2.0, 0.03, 0.01
    net = _pair_net(STDP(A=A, wmax=wmax, tau_pre=tau_pre), w0=0.1)
    sim = Simulator(net, backend=backend)
    pre_ticks = {0, 3, 4, 10, 11, 20, 35}
    post_ticks = {1, 4, 6, 12, 30, 36}
    x, w, expected = 0.0, 0.1, []
    decay = math.exp(-dt / tau_pre)
    for t in range(40):
        sim.step({"pre": np.array([2.0 * (t in pre_ticks)]),
                  "post": np.array([500.0 * (t in post_ticks)])})  # fmt: skip
        # hand rule: pre trace first (pre precedes post), then LTP on a post spike
        x = x * decay + (t in pre_ticks)
        if t in post_ticks and x > 0:
            w = w + A * (wmax - w) * x
        expected.append(w)
        assert sim.spikes("post")[0] == (t in post_ticks)
    _, ws = sim.data["pp.weights"]
    np.testing.assert_allclose(ws[:, 0, 0], expected, rtol=1e-12)
    assert len(set(expected)) > 4  # the series really moved


def test_stdp_never_passes_wmax(backend):
    net = _pair_net(STDP(A=1.0, wmax=0.7, tau_pre=0.05), w0=0.05, n_pre=3, n_post=2)
    sim = Simulator(net, backend=backend)
    for _ in range(200):
        sim.step({"pre": np.full(3, 2.0), "post": np.full(2, 500.0)})
        assert np.all(sim.weights("pp") <= 0.7)
    assert np.all(sim.weights("pp") > 0.69)


def test_start_empty_creates_synapses_on_coactivity(backend):
    rng = np.random.default_rng(0)
    allowed = (rng.random((40, 10)) < 0.5).astype(float)
    net = Network()
    net.add(Population("g", 40, input_port=True))
    net.add(Population("p", 10, input_port=True, threshold=1000.0))  # learned input < 40
    stdp = STDP(A=0.5, wmax=1.0, tau_pre=0.0, start_empty=True)
    net.add(Projection("gp", "g", "p", weights=allowed, plasticity=stdp))
    sim = Simulator(net, backend=backend)
    assert sim.n_synapses("gp") == 0
    assert not sim.weights("gp").any()
    created = np.zeros((40, 10), bool)
    for _ in range(15):
        g = rng.random(40) < 0.2
        p = rng.random(10) < 0.3
        sim.step({"g": 2.0 * g, "p": 2000.0 * p})
        created |= np.outer(g, p) & (allowed > 0)
        np.testing.assert_array_equal(sim.synapses("gp"), created)
    assert sim.n_synapses("gp") == created.sum() > 0
    np.testing.assert_array_equal(sim.weights("gp") > 0, created)


def test_start_empty_scalar_allows_all_pairs(backend):
    net = Network()
    net.add(Population("g", 5, input_port=True))
    net.add(Population("p", 3, input_port=True))
    net.add(Projection("gp", "g", "p", weights=1.0, plasticity=STDP(A=0.5, wmax=1.0,
                                                                    start_empty=True)))  # fmt: skip
    sim = Simulator(net, backend=backend)
    sim.step({"g": np.array([2.0, 0, 2, 0, 0]), "p": np.array([0, 2.0, 2])})
    assert sim.n_synapses("gp") == 4
    np.testing.assert_array_equal(sim.weights("gp")[[0, 2]][:, [1, 2]], 0.5)


def test_existing_plastic_synapses_only(backend):
    w0 = np.array([[0.2, 0.0], [0.0, 0.3]])
    net = _pair_net(STDP(A=0.5, wmax=1.0, tau_pre=0.0), w0=0.0, n_pre=2, n_post=2)
    net.projections["pp"] = Projection("pp", "pre", "post", weights=w0,
                                       plasticity=STDP(A=0.5, wmax=1.0, tau_pre=0.0))  # fmt: skip
    sim = Simulator(net, backend=backend)
    sim.step({"pre": np.full(2, 2.0), "post": np.full(2, 500.0)})
    np.testing.assert_allclose(sim.weights("pp"), [[0.6, 0.0], [0.0, 0.65]])
    assert sim.n_synapses("pp") == 2


def test_slow_decay(backend):
    net = _pair_net(STDP(A=0.5, wmax=1.0, tau_pre=0.0, decay=2.0), w0=0.4)
    sim = Simulator(net, backend=backend)
    sim.run(50)
    assert sim.weights("pp")[0, 0] == pytest.approx(0.4 * math.exp(-2.0 * 0.01 * 50), rel=1e-12)


@pytest.mark.parametrize("gate_size", [1, 3])
def test_stdp_gate(backend, gate_size):
    net = Network()
    net.add(Population("gate", gate_size, input_port=True))
    net.add(Population("pre", 2, input_port=True))
    net.add(Population("post", 3, input_port=True))
    stdp = STDP(A=0.5, wmax=1.0, tau_pre=0.0, start_empty=True, gate="gate")
    net.add(Projection("pp", "pre", "post", weights=1.0, plasticity=stdp))
    sim = Simulator(net, backend=backend)
    sim.step({"pre": np.full(2, 2.0), "post": np.full(3, 2.0)})  # gate silent: no learning
    assert sim.n_synapses("pp") == 0
    gate = np.array([2.0]) if gate_size == 1 else np.array([2.0, 0.0, 2.0])
    sim.step({"gate": gate, "pre": np.full(2, 2.0), "post": np.full(3, 2.0)})
    assert sim.n_synapses("pp") == (6 if gate_size == 1 else 4)
