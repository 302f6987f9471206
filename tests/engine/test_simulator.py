"""Simulator: backends agree bit for bit, save/restore, probes, input errors."""

from __future__ import annotations

import numpy as np
import pytest
from engine_nets import random_inputs, random_network
from hypothesis import given, settings
from hypothesis import strategies as st

from gridbot.engine import Network, Population, Probe, Projection, Simulator
from gridbot.errors import SimulationError, ValidationError


def _run(net, backend, inputs, seed=0) -> Simulator:
    sim = Simulator(net, backend=backend, seed=seed)
    for i in inputs:
        sim.step(i)
    return sim


@pytest.mark.parametrize("seed,single", [(s, False) for s in range(6)] + [(7, True), (8, True)])
def test_numpy_and_numba_identical(seed, single):
    net = random_network(seed, single_tree=single)
    inputs = random_inputs(seed, net, 250)
    a, b = _run(net, "numpy", inputs, seed), _run(net, "numba", inputs, seed)
    for name in net.probes:
        np.testing.assert_array_equal(a.data[name].ticks, b.data[name].ticks)
        np.testing.assert_array_equal(a.data[name].indices, b.data[name].indices)
    assert a.built.W.tobytes() == b.built.W.tobytes()  # bitwise
    assert a.built.v.tobytes() == b.built.v.tobytes()
    assert a.built.x.tobytes() == b.built.x.tobytes()
    np.testing.assert_array_equal(a.built.exists, b.built.exists)
    assert sum(len(a.data[k]) for k in net.probes) > 0


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(100, 10_000), n_pops=st.integers(2, 6), single=st.booleans())
def test_numpy_and_numba_identical_hypothesis(seed, n_pops, single):
    net = random_network(seed, n_pops=n_pops, single_tree=single)
    inputs = random_inputs(seed, net, 120)
    a, b = _run(net, "numpy", inputs, seed), _run(net, "numba", inputs, seed)
    assert a.get_state().W.tobytes() == b.get_state().W.tobytes()
    for name in net.probes:
        np.testing.assert_array_equal(a.data[name].indices, b.data[name].indices)
        np.testing.assert_array_equal(a.data[name].ticks, b.data[name].ticks)


def test_random_networks_exercise_plasticity():
    """The equivalence test is only meaningful if the random nets learn."""
    learned = 0
    for seed in range(6):
        net = random_network(seed)
        sim = _run(net, "numpy", random_inputs(seed, net, 250), seed)
        for name, p in net.projections.items():
            if p.plasticity is not None:
                w0 = 0 if p.plasticity.start_empty else p.weights * 0 + np.asarray(p.weights)
                learned += int(np.any(sim.weights(name) != w0))
    assert learned >= 3


@pytest.mark.parametrize("seed", [1, 3])
def test_save_restore_continues_bit_identically(backend, tmp_path, seed):
    net = random_network(seed)
    inputs = random_inputs(seed, net, 200)
    ref = _run(net, backend, inputs, seed)
    first = _run(net, backend, inputs[:120], seed)
    path = first.save(tmp_path / "state")
    assert path.suffix == ".npz" and path.exists()
    second = Simulator.load(path, net, backend=backend, seed=99)  # seed is overridden
    assert second.tick == 120
    for i in inputs[120:]:
        second.step(i)
    assert second.built.W.tobytes() == ref.built.W.tobytes()
    assert second.built.v.tobytes() == ref.built.v.tobytes()
    for name in net.probes:
        r, s = ref.data[name], second.data[name]
        keep = r.ticks >= 120
        np.testing.assert_array_equal(r.ticks[keep], s.ticks)
        np.testing.assert_array_equal(r.indices[keep], s.indices)


def test_get_set_state_roundtrip(backend):
    net = random_network(2)
    inputs = random_inputs(2, net, 100)
    sim = _run(net, backend, inputs[:50], 2)
    state = sim.get_state()
    sim.run(10)
    assert state.tick == 50
    sim.set_state(state)
    for i in inputs[50:]:
        sim.step(i)
    ref = _run(net, backend, inputs, 2)
    assert sim.built.W.tobytes() == ref.built.W.tobytes()
    assert sim.built.v.tobytes() == ref.built.v.tobytes()


def test_state_from_other_network_is_refused():
    a = Simulator(random_network(0), backend="numpy")
    b = Simulator(random_network(1), backend="numpy")
    with pytest.raises(SimulationError, match="different network"):
        b.set_state(a.get_state())


def test_probes_spikes_and_samples(backend):
    net = Network()
    net.add(Population("a", 4, input_port=True))
    net.add(Population("b", 4))
    net.add(Projection("ab", "a", "b", weights=np.eye(4) * 2.0, tau=0.02, delay=1))
    net.add(Probe("a"))
    net.add(Probe("b", "voltage", every=3))
    net.add(Probe("ab", "trace", every=2, name="tr"))
    sim = Simulator(net, backend=backend)
    rng = np.random.default_rng(0)
    raster, traces = [], []
    for _ in range(40):
        s = rng.random(4) < 0.3
        sim.step({"a": 2.0 * s})
        raster.append(sim.spikes("a"))
        traces.append(sim.trace("ab").copy())
        np.testing.assert_array_equal(sim.spikes("a"), s)
    rec = sim.data["a.spikes"]
    np.testing.assert_array_equal(rec.dense(40), np.array(raster))
    np.testing.assert_array_equal(rec.counts(), np.array(raster).sum(axis=0))
    ticks, v = sim.data["b.voltage"]
    assert ticks.tolist() == list(range(0, 40, 3)) and v.shape == (14, 4)
    ticks, x = sim.data["tr"]
    assert ticks.tolist() == list(range(0, 40, 2)) and x.shape == (20, 4)
    np.testing.assert_array_equal(x, np.array(traces)[::2])


def test_input_errors_name_the_problem():
    net = Network()
    net.add(Population("a", 3, input_port=True))
    net.add(Population("b", 2))
    sim = Simulator(net, backend="numpy")
    with pytest.raises(ValidationError, match=r"input 'a' has shape \(2,\); population 'a'"):
        sim.step({"a": np.zeros(2)})
    with pytest.raises(ValidationError, match="input 'b' has input_port=False"):
        sim.step({"b": np.zeros(2)})
    with pytest.raises(ValidationError, match=r"input 'aa' is not a population \(did you mean"):
        sim.step({"aa": np.zeros(3)})
    with pytest.raises(ValidationError, match="backend must be one of"):
        Simulator(net, backend="cuda")


def test_non_finite_input_is_refused_before_the_tick(backend):
    net = Network()
    net.add(Population("a", 3, input_port=True))
    net.add(Population("b", 2, input_port=True))
    sim = Simulator(net, backend=backend)
    sim.step({"a": np.ones(3)})
    before = sim.get_state()
    with pytest.raises(ValidationError, match=r"input 'b' neuron 1 is NaN or infinite"):
        sim.step({"a": np.ones(3), "b": np.array([0.0, np.inf])})
    assert sim.tick == 1 and np.all(sim.built.ext == 0)
    np.testing.assert_array_equal(sim.get_state().v, before.v)
    sim.step()
    assert sim.tick == 2


def test_noise_is_seeded_and_input_is_one_tick():
    net = Network()
    net.add(Population("n", 50, noise_std=0.5, input_port=True))
    net.add(Probe("n"))
    a = _run(net, "numpy", [{"n": np.ones(50)}] + [None] * 99, seed=4)
    b = _run(net, "numba", [{"n": np.ones(50)}] + [None] * 99, seed=4)
    c = _run(net, "numpy", [{"n": np.ones(50)}] + [None] * 99, seed=5)
    np.testing.assert_array_equal(a.data["n.spikes"].indices, b.data["n.spikes"].indices)
    assert len(a.data["n.spikes"]) != len(c.data["n.spikes"]) or not np.array_equal(
        a.data["n.spikes"].indices, c.data["n.spikes"].indices
    )
    assert np.all(a.built.ext == 0)


def test_set_previous_spikes_starts_a_bump(backend):
    net = Network()
    net.add(Population("ring", 10))
    net.add(Projection("hold", "ring", "ring", weights=np.eye(10), delay=1))
    net.add(Probe("ring"))
    sim = Simulator(net, backend=backend)
    sim.set_previous_spikes("ring", [3, 4])
    sim.run(5)
    rec = sim.data["ring.spikes"]
    assert rec.ticks.tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4]
    assert set(rec.indices.tolist()) == {3, 4}
    with pytest.raises(ValidationError, match="out of range"):
        sim.set_previous_spikes("ring", [10])


def test_writing_voltage_and_ports_directly(backend):
    """Callers may set voltages (e.g. integrator charges) and write the ports themselves."""
    net = Network()
    net.add(Population("m", 3))  # memoryless, no input: the idle shortcut applies
    net.add(Population("i", 2, leak=False, reset="subtract", input_port=True))
    sim = Simulator(net, backend=backend)
    sim.voltage("m")[:] = [0.5, 2.0, 0.0]
    sim.voltage("i")[:] = [0.75, 0.25]
    sim.built.ext[sim.built.pop_slices["i"]] = [0.5, 0.5]
    sim.step(None)
    np.testing.assert_array_equal(sim.voltage("m"), 0.0)  # v + 1*(0 - v) == 0, no spike
    assert not sim.spikes("m").any()
    assert sim.spikes("i").tolist() == [True, False]
    np.testing.assert_allclose(sim.voltage("i"), [0.25, 0.75])
