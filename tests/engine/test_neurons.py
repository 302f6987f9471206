"""Closed-form checks of LIF neurons, traces and delays on both backends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gridbot.engine import Network, Population, Probe, Projection, Simulator


def _driven(backend: str, **pop) -> tuple[Simulator, Network]:
    net = Network()
    net.add(Population("n", 1, input_port=True, **pop))
    net.add(Probe("n"))
    net.add(Probe("n", "voltage"))
    return Simulator(net, backend=backend), net


@pytest.mark.parametrize("I", [1.3, 2.0, 5.0])
def test_lif_charging_and_period(backend, I):
    tau_m, dt, theta = 0.05, 0.01, 1.0
    sim, _ = _driven(backend, tau_m=tau_m, threshold=theta)
    k = dt / tau_m
    # Euler from v=0: v_n = I * (1 - (1 - k)^n) until the first spike
    n_first = next(n for n in range(1, 1000) if I * (1 - (1 - k) ** n) >= theta)
    sim.run(5 * n_first, {"n": np.array([I])})
    ticks, v = sim.data["n.voltage"]
    for n in range(1, n_first):
        assert v[n - 1, 0] == pytest.approx(I * (1 - (1 - k) ** n), rel=1e-12)
    spikes = sim.data["n.spikes"].ticks
    assert spikes[0] == n_first - 1  # the n-th tick has index n-1
    assert np.all(np.diff(spikes) == n_first)  # zero reset: a regular period
    assert len(spikes) == 5


def test_lif_below_rheobase_never_fires(backend):
    sim, _ = _driven(backend, tau_m=0.05, threshold=1.0)
    sim.run(500, {"n": np.array([0.999])})
    assert len(sim.data["n.spikes"]) == 0
    assert sim.voltage("n")[0] == pytest.approx(0.999, rel=1e-6)


def test_memoryless_unit(backend):
    """tau_m == dt with leak: v equals r*I every tick."""
    sim, _ = _driven(backend, tau_m=0.01, r=2.0, threshold=10.0)
    for value in (0.5, 3.0, 0.25, 0.0):
        sim.step({"n": np.array([value])})
        assert sim.voltage("n")[0] == 2.0 * value


def test_no_leak_integrator_counts_exactly(backend):
    rng = np.random.default_rng(3)
    theta = 1.0
    sim, _ = _driven(backend, tau_m=0.01, leak=False, reset="subtract", threshold=theta)
    # currents on a 1/16 grid keep the arithmetic exact, so floor() is unambiguous
    currents = rng.integers(0, 17, size=2000) / 16.0
    for c in currents:
        sim.step({"n": np.array([c])})
    dt_over_tau = 1.0
    assert len(sim.data["n.spikes"]) == math.floor(currents.sum() * dt_over_tau / theta)
    assert sim.voltage("n")[0] == pytest.approx(currents.sum() % theta)


def test_refractory_ticks(backend):
    sim, _ = _driven(backend, tau_m=0.01, threshold=1.0, refractory=3)
    sim.run(20, {"n": np.array([5.0])})
    ticks = sim.data["n.spikes"].ticks
    assert ticks.tolist() == list(range(0, 20, 4))


def test_bias_and_inhibition(backend):
    net = Network()
    net.add(Population("a", 1, input_port=True))
    net.add(Population("b", 2, bias=1.5, threshold=1.0))
    net.add(Projection("ab", "a", "b", weights=np.array([[1.0, 0.0]]), sign="inh"))
    sim = Simulator(net, backend=backend)
    sim.step({"a": np.array([1.0])})
    assert sim.spikes("b").tolist() == [False, True]
    assert sim.voltage("b")[0] == pytest.approx(0.5)


@pytest.mark.parametrize("tau,delay", [(0.02, 0), (0.05, 2), (0.0, 1)])
def test_trace_decay_and_delay(backend, tau, delay):
    net = Network(trace_floor=0.0)
    net.add(Population("a", 1, input_port=True))
    net.add(Population("b", 1, threshold=1e9))
    net.add(Projection("ab", "a", "b", weights=0.5, tau=tau, delay=delay))
    net.add(Probe("ab", "trace"))
    sim = Simulator(net, backend=backend)
    sim.step({"a": np.array([2.0])})  # a spikes at tick 0
    sim.run(30)
    ticks, x = sim.data["ab.trace"]
    for t, value in zip(ticks, x[:, 0], strict=True):
        if t < delay:
            assert value == 0.0
        elif tau == 0:
            assert value == (1.0 if t == delay else 0.0)
        else:
            assert value == pytest.approx(math.exp(-(t - delay) * 0.01 / tau), rel=1e-12)
    # the current into b is w * x (memoryless b: v == I)
    assert sim.voltage("b")[0] == pytest.approx(0.5 * x[-1, 0], rel=1e-12, abs=1e-300)


def test_trace_floor_flushes_to_zero(backend):
    net = Network(trace_floor=1e-3)
    net.add(Population("a", 1, input_port=True))
    net.add(Population("b", 1))
    net.add(Projection("ab", "a", "b", tau=0.01))
    sim = Simulator(net, backend=backend)
    sim.step({"a": np.array([2.0])})
    n = 0
    while sim.trace("ab")[0] > 0:
        n += 1
        sim.step()
    assert math.exp(-n) < 1e-3 <= math.exp(-(n - 1))
