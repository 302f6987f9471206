"""Multiplies visit only the trees of active B neurons, in the canonical ascending order.

``build._tree_runs`` cuts ``b_index`` into its non-decreasing runs and indexes the trees of
each run by B neuron; both backends read that table instead of every tree's B synapse (the
numpy backend for multiplies of at least ``EVENT_MIN_TREES`` trees). The sums must stay
bit-identical to the dense loop over all trees in ascending order.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from gridbot.engine import Multiply, Network, Population, Simulator
from gridbot.engine import numpy_backend as npb

B = importlib.import_module("gridbot.engine.build")  # the package exports build()
L = importlib.import_module("gridbot.engine.layout")


def _visit(n_runs: int, bptr: np.ndarray, n_b: int, active: np.ndarray) -> list[int]:
    """The trees the kernel visits for the ascending active B neurons ``active``."""
    out = []
    for r in range(n_runs):
        p = bptr[r * (n_b + 1) :]
        for k in active:
            out += range(p[k], p[k + 1])
    return out


@pytest.mark.parametrize(
    "b_index,n_b,runs",
    [
        (np.arange(6), 6, 1),  # sorted: one run
        (np.array([0, 0, 2, 2, 2, 5]), 6, 1),
        (np.tile(np.arange(360), 2), 360, 2),  # the connectome's velocity integrators
        (np.array([3, 1]), 4, 2),  # the connectome's ring shift (CCW, CW)
        (np.concatenate([np.sort(np.arange(50) % 7), [5, 0, 0, 3, 1]]), 7, 4),
    ],
)
def test_tree_runs_visit_active_trees_in_ascending_order(b_index, n_b, runs):
    n_runs, bptr = B._tree_runs(b_index, n_b)
    assert n_runs == runs
    rng = np.random.default_rng(b_index.size)
    for _ in range(20):
        active = np.flatnonzero(rng.random(n_b) < 0.3)
        expect = np.flatnonzero(np.isin(b_index, active)).tolist()
        assert _visit(n_runs, bptr, n_b, active) == expect


def test_tree_runs_fall_back_to_every_tree_when_unsorted():
    b_index = np.random.default_rng(0).permutation(500) % 200  # ~250 runs
    assert B._tree_runs(b_index, 200)[0] == 0


def _net(seed: int) -> Network:
    """Two big multiplies, one with 3 unequal runs (the event table, padded in numpy), one
    shuffled (every tree); weights spread over 16 decades, so the order of the sum shows."""
    rng = np.random.default_rng(seed)
    net = Network()
    net.add(Population("a", 30, input_port=True))
    net.add(Population("b", 40, input_port=True))
    for name in ("o_runs", "o_all"):
        net.add(Population(name, 20, threshold=1e300))
    m = npb.EVENT_MIN_TREES + 100
    runs = [np.sort(rng.integers(0, 40, size=k)) for k in (200, m - 250, 50)]
    for name, b_index in (("o_runs", np.concatenate(runs)), ("o_all", rng.integers(0, 40, m))):
        a_index = rng.integers(-1, 30, size=(m, 20))
        net.add(Multiply("m" + name[1:], name, "a", a_index, "b", b_index,
                         a_weight=10.0 ** rng.uniform(-8, 8, size=(m, 20)),
                         b_weight=rng.random(m) * (rng.random(m) < 0.9), a_tau=0.03,
                         b_tau=0.02))  # fmt: skip
    return net


def _reference(sim: Simulator, post: str, reverse: bool = False) -> np.ndarray:
    """c[i] = sum over trees j with bval_j != 0, ascending j (or descending), from 0."""
    name = "m" + post[1:]
    m, b = sim.network.multiplies[name], sim.built
    info = b.multiplies[name]
    ca, cb = b.channels[info.channel_a], b.channels[info.channel_b]
    xa = np.append(b.x[ca.start : ca.start + ca.size], 0.0)  # index -1: the zero slot
    xb = b.x[cb.start : cb.start + cb.size]
    aw, bw = np.broadcast_to(m.a_weight, m.a_index.shape), np.broadcast_to(m.b_weight, (m.n_trees,))
    c = [0.0] * m.a_index.shape[1]
    for j in reversed(range(m.n_trees)) if reverse else range(m.n_trees):
        bval = float(bw[j]) * float(xb[m.b_index[j]])
        if bval != 0.0:
            for i in range(len(c)):
                c[i] += (float(aw[j, i]) * float(xa[m.a_index[j, i]])) * bval
    return np.array(c)


def _current(sim: Simulator, name: str) -> np.ndarray:
    return sim.built.I[sim.built.pop_slices[name]].copy()


def _mult_row(sim: Simulator, post: str) -> int:
    q = list(sim.built.multiplies).index("m" + post[1:])
    return int(sim.built.imeta[L.H_MULT] + q * L.MULT_W)


@pytest.mark.parametrize("seed", [0, 1])
def test_active_tree_multiplies_are_bit_identical_to_every_tree(seed, monkeypatch):
    net = _net(seed)
    rng = np.random.default_rng(seed + 7)
    inputs = [{"a": 2.0 * (rng.random(30) < 0.3), "b": 2.0 * (rng.random(40) < 0.1)}
              for _ in range(40)]  # fmt: skip
    sims = {"numba": Simulator(net, backend="numba"), "numpy": Simulator(net, backend="numpy")}
    im = sims["numba"].built.imeta
    assert im[_mult_row(sims["numba"], "o_runs") + 9] == 3  # the event table (3 runs)
    assert im[_mult_row(sims["numba"], "o_all") + 9] == 0  # every tree
    tob = [q.tob for p in sims["numpy"]._backend.pops for q in p.incoming]
    assert tob[0] is not None and tob[1] is None
    dense = Simulator(net, backend="numba")  # the kernel's loop over every tree
    dense.built.imeta[_mult_row(dense, "o_runs") + 9] = 0
    monkeypatch.setattr(npb, "EVENT_MIN_TREES", 10**9)
    sims |= {"numba dense": dense, "numpy dense": Simulator(net, backend="numpy")}
    assert [q.tob for p in sims["numpy dense"]._backend.pops for q in p.incoming] == [None] * 2
    order_shows = 0
    for inp in inputs:
        for sim in sims.values():
            sim.step(inp)
        for name in ("o_runs", "o_all"):
            ref = _reference(sims["numba"], name)
            for sim in sims.values():
                assert _current(sim, name).tobytes() == ref.tobytes()
            order_shows += int(np.any(_reference(sims["numba"], name, reverse=True) != ref))
    for sim in sims.values():
        assert sim.built.v.tobytes() == sims["numba"].built.v.tobytes()
    assert order_shows > 10  # the test would notice a change of the summation order
