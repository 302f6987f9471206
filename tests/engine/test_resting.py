"""Neurons at rest are skipped, exactly: a pool's cost follows the cells that learned.

The numba kernel updates a population that can rest (no port, bias or noise) only up to
its last neuron that is not at rest or may get input (``Built.views["awake"]``), and
computes a projection's current over its ``reach`` columns only. The numpy backend
updates every neuron; both must give the same state and spikes, bit for bit.
"""

from __future__ import annotations

import numpy as np

from gridbot.engine import STDP, Multiply, Network, Population, Projection, Simulator


def _pool(n: int = 400, tau_pc: float = 0.01) -> Network:
    """A token chain recruiting pool cells one by one, as the place layer does: a one-hot
    ``token`` that holds itself (a single-tree product with an always-on cell) and moves
    on at each ``relay`` spike; each move drives the next ``pc`` and its ``cue -> pc``
    synapses (start empty) are learned; the relay inhibits the whole pool."""
    net = Network()
    net.add(Population("cue", 20, input_port=True))
    net.add(Population("go", 1, input_port=True))
    net.add(Population("on", 1, threshold=0.5, bias=1.0))
    net.add(Population("relay", 1))
    net.add(Projection("go_relay", "go", "relay", 1.0))
    net.add(Population("token", n))
    i = np.arange(n)
    net.add(Multiply("hold", "token", "token", i[None, :], "on", [0], a_delay=1))
    prev = np.where(i > 0, i - 1, -1)[None, :]
    net.add(Multiply("shift", "token", "token", prev, "relay", [0], a_delay=1, b_delay=1))
    net.add(Multiply("leave", "token", "token", i[None, :], "relay", [0], a_delay=1,
                     b_delay=1, sign="inh"))  # fmt: skip
    net.add(Population("pc", n, threshold=1.0, tau_m=tau_pc))
    net.add(Multiply("drive", "pc", "token", i[None, :], "relay", [0], a_delay=1,
                     a_weight=2.0))  # fmt: skip
    net.add(Projection("relay_pc", "relay", "pc", 0.3, sign="inh"))
    net.add(Projection("cue_pc", "cue", "pc", 1.0, plasticity=STDP(
        A=1.0, wmax=0.25, tau_pre=0.0, start_empty=True, gate="relay")))  # fmt: skip
    return net


def _drive(sim: Simulator, ticks: int, rng: np.random.Generator) -> list[np.ndarray]:
    spikes = []
    for t in range(ticks):
        cue = (rng.random(20) < 0.3).astype(float)
        sim.step({"cue": cue, "go": np.array([1.0 if t % 25 == 5 else 0.0])})
        spikes.append(sim.built.spiked.copy())
    return spikes


def test_resting_cells_are_skipped_and_the_result_is_the_same_as_updating_all():
    n = 400
    sims = {b: Simulator(_pool(n), backend=b) for b in ("numba", "numpy")}
    for sim in sims.values():
        sim.set_previous_spikes("token", [0])
    out = {b: _drive(s, 600, np.random.default_rng(3)) for b, s in sims.items()}
    a, b = sims["numba"].built, sims["numpy"].built
    np.testing.assert_array_equal(np.array(out["numba"]), np.array(out["numpy"]))
    for name in ("v", "I", "W", "x", "exists", "hist", "refr"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    recruited = int(sims["numba"].synapses("cue_pc").any(axis=0).sum())
    assert 10 <= recruited < 40  # 24 relay spikes: the pool is far from full
    awake = dict(zip(a.order, a.views["awake"].tolist(), strict=True))
    reach = dict(zip(a.projections, a.views["reach"].tolist(), strict=True))
    # the kernel's bounds follow the cells recruited, not the pool of 400
    assert awake["token"] <= recruited + 2 and awake["pc"] <= recruited + 2
    assert reach["cue_pc"] == recruited
    assert awake["on"] == 1  # a biased cell cannot rest: always updated
    assert reach["relay_pc"] == n  # a static projection reaches every post it has weight to


def test_a_resting_cell_written_from_outside_is_taken_in():
    spikes = {}
    for backend in ("numba", "numpy"):
        sim = Simulator(_pool(50, tau_pc=0.1), backend=backend)  # a leaky pool: v lasts
        sim.step(None)
        if backend == "numba":
            assert sim.built.views["awake"][sim.built.order.index("pc")] == 0
        sim.voltage("pc")[30] = 5.0  # a resting cell given a charge by hand
        sim.step(None)
        fired = [np.flatnonzero(sim.spikes("pc")).tolist()]
        w = sim.weights("cue_pc")  # a weight written by hand: the projection reaches it
        w[:, 40] = 1.0
        sim.step({"cue": np.ones(20)})
        fired.append(np.flatnonzero(sim.spikes("pc")).tolist())
        spikes[backend] = fired
    assert spikes["numba"] == spikes["numpy"] == [[30], [40]]


def test_a_non_port_population_ignores_external_current_on_both_backends():
    for backend in ("numba", "numpy"):
        net = Network()
        net.add(Population("p", 3, input_port=True))
        net.add(Population("q", 3))
        sim = Simulator(net, backend=backend)
        sim.built.ext[sim.built.pop_slices["q"]] = 5.0  # not a port: never read
        sim.built.ext[sim.built.pop_slices["p"]] = [0.0, 2.0, 0.0]
        sim.step(None)
        assert sim.spikes("p").tolist() == [False, True, False]
        assert not sim.spikes("q").any(), backend
