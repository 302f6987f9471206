"""Build: topological order, zero-delay cycles, shapes, channel sharing, multiplies."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.engine import STDP, Multiply, Network, Population, Projection, Simulator, build
from gridbot.engine.numpy_backend import colsum
from gridbot.errors import BuildError, ValidationError


def _pops(net: Network, *names: str, size: int = 3) -> None:
    for name in names:
        net.add(Population(name, size, input_port=True))


def test_zero_delay_cycle_names_the_cycle():
    net = Network()
    _pops(net, "a", "b", "c")
    net.add(Projection("ab", "a", "b"))
    net.add(Projection("bc", "b", "c"))
    net.add(Projection("ca", "c", "a"))
    with pytest.raises(BuildError, match=r"zero-delay cycle: a -> b -> c -> a; give one"):
        build(net)


def test_self_projection_zero_delay_is_a_cycle():
    net = Network()
    _pops(net, "ring")
    net.add(Projection("self", "ring", "ring", delay=0))
    with pytest.raises(BuildError, match=r"zero-delay cycle: ring -> ring"):
        build(net)


def test_delay_breaks_cycle_and_order_is_topological():
    net = Network()
    _pops(net, "c", "b", "a")
    net.add(Projection("ab", "a", "b"))
    net.add(Projection("bc", "b", "c"))
    net.add(Projection("ca", "c", "a", delay=1))
    net.add(Multiply("m", "c", "a", np.zeros((1, 3), int), "b", [0], a_delay=1, b_delay=0))
    assert build(net).order == ["a", "b", "c"]


def test_multiply_zero_delay_edges_count():
    net = Network()
    _pops(net, "a", "b")
    net.add(Multiply("m", "a", "a", np.zeros((1, 3), int), "b", [0], a_delay=1))
    net.add(Projection("ab", "a", "b"))
    with pytest.raises(BuildError, match="a -> b -> a|b -> a -> b"):
        build(net)


def test_weight_shape_error_message():
    net = Network()
    net.add(Population("GC", 300))
    net.add(Population("PC", 500))
    with pytest.raises(ValidationError) as err:
        net.add(Projection("gc_to_pc", "GC", "PC", weights=np.zeros((300, 400))))
    assert str(err.value) == (
        "Projection 'gc_to_pc': weights shape (300, 400) does not match pre 'GC' (300) × "
        "post 'PC' (500)"
    )


def test_channels_shared_per_pre_tau_delay():
    net = Network()
    _pops(net, "a", "b", "c")
    net.add(Projection("ab", "a", "b", tau=0.02))
    net.add(Projection("ac", "a", "c", tau=0.02))
    net.add(Projection("ac2", "a", "c", tau=0.02, delay=1))
    net.add(Projection("bc", "b", "c", tau=0.02, plasticity=STDP(A=0.1, wmax=1, tau_pre=0.02)))
    b = build(net)
    keys = [(c.pre, c.tau, c.delay) for c in b.channels]
    assert keys == [("a", 0.02, 0), ("a", 0.02, 1), ("b", 0.02, 0)]
    assert b.projections["ab"].channel == b.projections["ac"].channel
    assert b.channels[0].decay == pytest.approx(np.exp(-0.01 / 0.02))
    assert b.history_rows == 2


def test_weights_are_live_views(backend):
    net = Network()
    _pops(net, "a", "b")
    net.add(Projection("ab", "a", "b", weights=np.eye(3) * 0.5))
    sim = Simulator(net, backend=backend)
    w = sim.weights("ab")
    assert np.shares_memory(w, sim.built.fbuf)
    w[0, 1] = 0.75  # changes the live run
    sim.step({"a": np.array([2.0, 0, 0])})
    np.testing.assert_allclose(sim.voltage("b"), [0.5, 0.75, 0.0])


def test_multiply_is_product_of_currents(backend):
    rng = np.random.default_rng(5)
    net = Network()
    net.add(Population("hd", 6, input_port=True))
    net.add(Population("rot", 4, input_port=True))
    net.add(Population("out", 5, threshold=1e9))  # memoryless: v == I
    m, n = 4, 5
    a_index = rng.integers(-1, 6, size=(m, n))
    a_w, b_w = rng.random((m, n)), rng.random(m)
    b_index = np.array([0, 1, 3, 1])
    net.add(Multiply("tr", "out", "hd", a_index, "rot", b_index, a_weight=a_w, b_weight=b_w,
                     a_tau=0.03, b_tau=0.0))  # fmt: skip
    sim = Simulator(net, backend=backend)
    xa = np.zeros(6)
    for _ in range(30):
        hd, rot = rng.random(6) < 0.4, rng.random(4) < 0.5
        sim.step({"hd": 2.0 * hd, "rot": 2.0 * rot})
        xa = xa * np.exp(-0.01 / 0.03) + hd
        expect = np.zeros(n)
        for j in range(m):
            for i in range(n):
                if a_index[j, i] >= 0:
                    expect[i] += (a_w[j, i] * xa[a_index[j, i]]) * (b_w[j] * rot[b_index[j]])
        np.testing.assert_allclose(sim.voltage("out"), expect, rtol=1e-12, atol=1e-15)


def test_one_tree_equals_product():
    net = Network()
    _pops(net, "a", "b", size=1)
    net.add(Population("o", 1, threshold=1e9))
    net.add(Multiply("m", "o", "a", [[0]], "b", [0], a_weight=0.7, b_weight=3.0))
    sim = Simulator(net, backend="numpy")
    for sa, sb in [(1, 1), (1, 0), (0, 1), (0, 0)]:
        sim.step({"a": np.array([2.0 * sa]), "b": np.array([2.0 * sb])})
        assert sim.voltage("o")[0] == (0.7 * sa) * (3.0 * sb)


@pytest.mark.parametrize("n", [1, 2, 3, 7])
@pytest.mark.parametrize("k", [1, 9, 130, 700])
def test_colsum_is_sequential(n, k):
    rng = np.random.default_rng(n * 1000 + k)
    m = rng.random((k, n)) * rng.random((k, 1)) * 10.0 ** rng.integers(-8, 8, size=(k, 1))
    ref = np.zeros(n)
    for row in m:
        ref = ref + row
    np.testing.assert_array_equal(colsum(m), ref)


def test_gate_errors():
    net = Network()
    _pops(net, "a", "b")
    net.add(Population("g", 2))
    net.add(Projection("ab", "a", "b", plasticity=STDP(A=0.1, wmax=1, gate="g")))
    with pytest.raises(BuildError, match="gate 'g' has size 2; it must be 1 or the post size 3"):
        build(net)
