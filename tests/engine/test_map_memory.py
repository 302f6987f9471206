"""Conjunctions (sparse products addressed by a table) and map memories (a map held in
synapses, written and read round a position): their currents and writes against plain
loops over the definitions in ``description.py``, bit-identical on both backends, the map
in the simulator's state, and the errors at the boundary."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.engine import Conjunction, MapMemory, Network, Population, Simulator
from gridbot.errors import ValidationError


def _unit(name: str, size: int) -> Population:
    """A unit that never fires: :func:`_current` shows what it got."""
    return Population(name, size, tau_m=0.01, threshold=1e9)


def _current(sim: Simulator, pop: str) -> np.ndarray:
    """This tick's input current of ``pop``."""
    return sim.built.I[sim.built.pop_slices[pop]].copy()


def _conj_net(rng: np.random.Generator) -> tuple[Network, np.ndarray]:
    net = Network()
    for name, size in (("a", 9), ("b", 5)):
        net.add(Population(name, size, threshold=0.5, input_port=True))
    net.add(_unit("post", 11))
    table = rng.integers(-1, 11, size=(5, 9))
    net.add(Conjunction("ab", "post", "a", "b", table, weight=0.37))
    return net, table


def test_a_conjunction_adds_each_active_pair_at_its_table_cell(backend):
    rng = np.random.default_rng(1)
    net, table = _conj_net(rng)
    sim = Simulator(net, backend=backend)
    for _ in range(40):
        a, b = rng.random(9) < 0.4, rng.random(5) < 0.5
        sim.step({"a": a * 1.0, "b": b * 1.0})
        want = np.zeros(11)
        for j in np.flatnonzero(b):  # the definition: b-major, then a, ascending
            for i in np.flatnonzero(a):
                if table[j, i] >= 0:
                    want[table[j, i]] += 0.37 * 1.0 * 1.0
        assert np.array_equal(_current(sim, "post"), want)


def _map_net(shape=(7, 6), window=(3, 5), A=0.5, teach_window=None) -> Network:
    net = Network()
    net.add(Population("x", shape[0], threshold=0.5, input_port=True))
    net.add(Population("y", shape[1], threshold=0.5, input_port=True))
    tw = teach_window or window
    net.add(Population("teach", tw[0] * tw[1], threshold=0.5, input_port=True))
    net.add(_unit("read", window[0] * window[1]))
    net.add(MapMemory("g", "read", "x", "y", "teach", shape, window, teach_window, weight=2.0,
                      A=A))  # fmt: skip
    return net


def _reference_step(g, jx, jy, teach, window, weight, A, wmax=1.0, teach_window=None):
    """The read (from the map before this tick's write), then the write, as defined."""
    (nx, ny), (wx, wy) = g.shape, window
    read = np.zeros(wx * wy)
    for x in jx:
        for y in jy:
            for o in range(wx * wy):
                ox, oy = divmod(o, wy)
                read[o] += g[(x + ox - wx // 2) % nx, (y + oy - wy // 2) % ny] * (weight * 1 * 1)
    twx, twy = teach_window or window
    for o in teach:
        ox, oy = divmod(o, twy)
        for x in jx:
            for y in jy:
                c = (x + ox - twx // 2) % nx, (y + oy - twy // 2) % ny
                g[c] += A * (wmax - g[c])
    return read


@pytest.mark.parametrize("teach_window", [None, (5, 3)])
def test_a_map_is_read_and_written_round_the_position_as_defined(backend, teach_window):
    rng = np.random.default_rng(2)
    shape, window = (7, 6), (3, 5)
    sim = Simulator(_map_net(shape, window, teach_window=teach_window), backend=backend)
    g, read_some = np.zeros(shape), 0
    for t in range(60):
        # mostly one cell per axis (a position), sometimes two or none; teach sometimes
        jx = rng.choice(7, size=rng.choice([0, 1, 1, 1, 2]), replace=False)
        jy = rng.choice(6, size=rng.choice([0, 1, 1, 1, 2]), replace=False)
        teach = np.flatnonzero(rng.random(15) < (0.3 if t % 3 else 0.0))
        ins = {"x": np.isin(np.arange(7), jx) * 1.0, "y": np.isin(np.arange(6), jy) * 1.0,
               "teach": np.isin(np.arange(15), teach) * 1.0}  # fmt: skip
        sim.step(ins)
        want = _reference_step(g, np.sort(jx), np.sort(jy), teach, window, 2.0, 0.5,
                               teach_window=teach_window)  # fmt: skip
        assert np.array_equal(_current(sim, "read"), want), t
        assert np.array_equal(sim.built.map_block("g"), g), t
        read_some += bool(want.any())
    assert read_some > 20 and 0 < g.min() < g.max() < 1  # read often, written unevenly


def _clear_net(B: float) -> Network:
    net = Network()
    for name, size in (("x", 7), ("y", 6), ("teach", 15), ("clear", 15)):
        net.add(Population(name, size, threshold=0.5, input_port=True))
    net.add(_unit("read", 15))
    net.add(MapMemory("g", "read", "x", "y", "teach", (7, 6), (3, 5), weight=2.0, A=0.5,
                      clear="clear", B=B))  # fmt: skip
    return net


def _random_tick(rng: np.random.Generator, **windows: float):
    """A random tick of the 7 x 6 map nets: zero to two active x and y cells, and each
    15-cell window of ``windows`` spiking with its probability; ``(jx, jy, spikes,
    inputs)``."""
    jx = rng.choice(7, size=rng.choice([0, 1, 1, 2]), replace=False)
    jy = rng.choice(6, size=rng.choice([0, 1, 1, 2]), replace=False)
    spikes = {k: np.flatnonzero(rng.random(15) < p) for k, p in windows.items()}
    inputs = {"x": np.isin(np.arange(7), jx) * 1.0, "y": np.isin(np.arange(6), jy) * 1.0}
    inputs |= {k: np.isin(np.arange(15), o) * 1.0 for k, o in spikes.items()}
    return jx, jy, spikes, inputs


@pytest.mark.parametrize("B", [0.25, 1.0])
def test_a_clear_depresses_its_cells_before_the_teach_potentiates(backend, B):
    """``clear`` spikes take ``B`` of each cell's weight away (toward 0), before the same
    tick's teach spikes: a cell cleared and taught in one tick ends taught."""
    rng = np.random.default_rng(5)
    sim = Simulator(_clear_net(B), backend=backend)
    g, n = np.zeros((7, 6)), {"cleared": 0, "both": 0}
    for t in range(80):
        jx, jy, spk, inputs = _random_tick(rng, teach=0.3, clear=0.4)
        teach, clear = spk["teach"], spk["clear"]
        sim.step(inputs)
        before = g.copy()
        for o in clear:  # the definition: clear spike after spike, then the teach
            ox, oy = divmod(int(o), 5)
            for x in np.sort(jx):
                for y in np.sort(jy):
                    c = (x + ox - 1) % 7, (y + oy - 2) % 6
                    g[c] += B * (0.0 - g[c])
                    g[c] = 0.0 if g[c] < 1e-12 else g[c]  # the trace floor
        cleared = g < before
        _reference_step(g, np.sort(jx), np.sort(jy), teach, (3, 5), 2.0, 0.5)
        n["cleared"] += int((cleared & (g < before)).sum())
        n["both"] += int((cleared & (g > before)).sum())
        assert np.array_equal(sim.built.map_block("g"), g), t
    assert n["cleared"] > 10 and n["both"] > 0  # both paths were taken
    # cleared again and again, a weight ends at 0 (below the trace floor), not a denormal
    sim = Simulator(_clear_net(0.5), backend=backend)
    at = {"x": np.eye(7)[3], "y": np.eye(6)[2]}
    sim.step({**at, "teach": np.eye(15)[7], "clear": np.zeros(15)})
    assert sim.built.map_block("g")[3, 2] == 0.5
    for k in range(60):
        sim.step({**at, "teach": np.zeros(15), "clear": np.eye(15)[7]})
        w = sim.built.map_block("g")[3, 2]
        assert w == (0.5 ** (k + 2) if 0.5 ** (k + 2) >= 1e-12 else 0.0), k


def test_a_wall_written_from_one_place_is_read_from_another():
    """The map is the world's, not the place's: a cell taught at offset (+1, +2) from
    (2, 1) lies at offset (+2, +1) from (1, 2) and (-2, +3) from (5, 0); one taught at
    (+2, +2) from (8, 7) lies across the torus' seam, at (+1, +1) from (0, 0)."""
    sim = Simulator(_map_net((9, 8), (5, 7), A=1.0), backend="numba")
    ex, ey = np.eye(9), np.eye(8)

    def at(x, y, teach=None):
        t = np.zeros(35)
        if teach is not None:
            t[(2 + teach[0]) * 7 + 3 + teach[1]] = 1.0  # the window's centre is (2, 3)
        sim.step({"x": ex[x], "y": ey[y], "teach": t})
        return [
            (int(i) - 2, int(j) - 3) for i, j in np.argwhere(_current(sim, "read").reshape(5, 7))
        ]

    assert at(2, 1, teach=(1, 2)) == []  # read before the write
    g = sim.built.map_block("g")
    assert g[3, 3] == 1.0 and g.sum() == 1.0
    assert at(1, 2) == [(2, 1)] and _current(sim, "read").max() == 2.0  # the weight
    assert at(5, 0) == [(-2, 3)]
    at(8, 7, teach=(2, 2))
    assert g[1, 1] == 1.0 and at(0, 0) == [(1, 1)]
    assert np.array_equal(sim.built.map_block("g"), g)  # a live view


def test_both_backends_agree_and_the_map_is_in_the_state(tmp_path):
    rng = np.random.default_rng(3)
    ins = []
    for _ in range(50):
        ins.append({"x": (rng.random(7) < 0.2) * 1.0, "y": (rng.random(6) < 0.2) * 1.0,
                    "teach": (rng.random(15) < 0.2) * 1.0})  # fmt: skip
    sims = [Simulator(_map_net(), backend=b) for b in ("numpy", "numba")]
    for i in ins[:30]:
        for s in sims:
            s.step(i)
    path = sims[1].save(tmp_path / "state.npz")
    again = Simulator.load(path, _map_net(), backend="numba")
    assert np.array_equal(again.built.map_block("g"), sims[1].built.map_block("g"))
    for i in ins[30:]:
        for s in (*sims, again):
            s.step(i)
        assert np.array_equal(_current(sims[0], "read"), _current(sims[1], "read"))
        assert np.array_equal(_current(again, "read"), _current(sims[1], "read"))
    assert np.array_equal(sims[0].built.map_block("g"), sims[1].built.map_block("g"))
    assert sims[1].built.map_block("g").any()


def test_bad_maps_and_conjunctions_are_refused_naming_the_field():
    net = _map_net()
    with pytest.raises(ValidationError, match="teach_window .* larger than the map"):
        MapMemory("h", "read", "x", "y", "teach", (3, 3), (3, 3), (3, 5))
    with pytest.raises(ValidationError, match="window .* larger than the map"):
        MapMemory("h", "read", "x", "y", "teach", (3, 3), (5, 3))
    with pytest.raises(ValidationError, match="post 'read' has 15 neurons; it needs 12"):
        net.add(MapMemory("h", "read", "x", "y", "read", (7, 6), (3, 4)))
    with pytest.raises(ValidationError, match="x_pre 'y' has 6 neurons; it needs 7"):
        net.add(MapMemory("h", "read", "y", "x", "teach", (7, 6), (3, 5)))
    with pytest.raises(ValidationError, match="A must be <= 1"):
        MapMemory("h", "read", "x", "y", "teach", (7, 6), (3, 5), A=2.0)
    with pytest.raises(ValidationError, match="B must be <= 1"):
        MapMemory("h", "read", "x", "y", "teach", (7, 6), (3, 5), clear="teach", B=1.5)
    with pytest.raises(ValidationError, match="clear 'x' has 7 neurons; it needs 15"):
        net.add(MapMemory("h", "read", "x", "y", "teach", (7, 6), (3, 5), clear="x"))
    with pytest.raises(ValidationError, match=r"table shape \(6, 7\) must be \(b_pre 'y' 6, "):
        net.add(Conjunction("c", "read", "y", "y", np.zeros((6, 7), int)))
    with pytest.raises(ValidationError, match="table value 15 is out of range for post"):
        net.add(Conjunction("c", "read", "x", "y", np.full((6, 7), 15)))
    with pytest.raises(ValidationError, match="already used by a map memory"):
        net.add(Population("g", 1))


def test_a_population_fed_by_conjunctions_alone_is_updated_sparsely_and_exactly(tmp_path):
    """The numba kernel updates such a population at the cost of its busy neurons
    (``build.is_sparse``); the numpy backend updates every neuron. Two conjunctions into
    one post, a gain and a threshold that leave many neurons below it (so ``v`` carries
    over ticks), and a restore half way: the same voltages, currents and spikes."""
    import importlib

    build = importlib.import_module("gridbot.engine.build")  # the package exports build()

    def net() -> Network:
        n = Network()
        for name, size in (("a", 12), ("b", 6), ("c", 4)):
            n.add(Population(name, size, threshold=0.5, input_port=True))
        n.add(Population("post", 30, tau_m=0.01, r=0.7, threshold=1.1))
        rng = np.random.default_rng(5)
        n.add(Conjunction("ab", "post", "a", "b", rng.integers(-1, 30, (6, 12)), weight=0.9))
        n.add(Conjunction("ac", "post", "a", "c", rng.integers(-1, 30, (4, 12)), weight=0.45))
        n.add(Population("dense", 30, tau_m=0.01, threshold=0.5))  # a projection: not sparse
        n.add(Conjunction("ab2", "dense", "a", "b", rng.integers(-1, 30, (6, 12))))
        from gridbot.engine import Projection

        n.add(Projection("c_dense", "c", "dense", 0.2))
        return n

    assert build.is_sparse(net(), "post") and not build.is_sparse(net(), "dense")
    rng = np.random.default_rng(6)
    ins = [{k: (rng.random(s) < 0.35) * 1.0 for k, s in (("a", 12), ("b", 6), ("c", 4))}
           for _ in range(80)]  # fmt: skip
    sims = [Simulator(net(), backend=b) for b in ("numpy", "numba")]
    below = 0
    for t, i in enumerate(ins):
        if t == 40:  # a restore rebuilds the busy lists
            sims[1] = Simulator.load(sims[1].save(tmp_path / "s.npz"), net(), backend="numba")
        for s in sims:
            s.step(i)
        for pop in ("post", "dense"):
            assert np.array_equal(sims[0].voltage(pop), sims[1].voltage(pop)), (t, pop)
            assert np.array_equal(sims[0].spikes(pop), sims[1].spikes(pop)), (t, pop)
        assert np.array_equal(_current(sims[0], "post"), _current(sims[1], "post")), t
        below += int((sims[1].voltage("post") > 0).sum())
    assert below > 50  # voltages below threshold carried from tick to tick


def test_a_gated_map_reads_nothing_on_a_tick_its_gate_spiked(backend):
    net = _map_net()
    net.add(Population("shut", 1, threshold=0.5, input_port=True))
    net.maps.pop("g")
    net.add(MapMemory("g", "read", "x", "y", "teach", (7, 6), (3, 5), weight=2.0, gate="shut"))
    sim = Simulator(net, backend=backend)
    x, y, teach = np.eye(7)[3], np.eye(6)[2], np.ones(15)
    sim.step({"x": x, "y": y, "teach": teach, "shut": np.ones(1)})  # written, not read
    assert sim.built.map_block("g").sum() == 15.0 and not _current(sim, "read").any()
    sim.step({"x": x, "y": y, "teach": 0 * teach, "shut": np.ones(1)})
    assert not _current(sim, "read").any()
    sim.step({"x": x, "y": y, "teach": 0 * teach, "shut": np.zeros(1)})
    assert np.array_equal(_current(sim, "read"), np.full(15, 2.0))


def _pooled_net(pool: np.ndarray, clear: bool = False) -> Network:
    net = _map_net()
    net.maps.pop("g")
    net.populations.pop("read")
    net.add(_unit("read", pool.shape[1]))
    if clear:
        net.add(Population("clear", 15, threshold=0.5, input_port=True))
    net.add(MapMemory("g", "read", "x", "y", "teach", (7, 6), (3, 5), weight=2.0, A=0.5,
                      pool=pool, clear="clear" if clear else None, B=0.5))  # fmt: skip
    return net


def test_a_pooled_read_sums_the_window_cells_of_each_post(backend):
    rng = np.random.default_rng(8)
    pool = (rng.random((15, 4)) < 0.4) * rng.choice([0.5, 1.0, 3.0], size=(15, 4))
    sim = Simulator(_pooled_net(pool), backend=backend)
    g = np.zeros((7, 6))
    for t in range(50):
        jx = rng.choice(7, size=rng.choice([1, 1, 2]), replace=False)
        jy = rng.choice(6, size=rng.choice([1, 1, 2]), replace=False)
        teach = np.flatnonzero(rng.random(15) < 0.3)
        sim.step({"x": np.isin(np.arange(7), jx) * 1.0, "y": np.isin(np.arange(6), jy) * 1.0,
                  "teach": np.isin(np.arange(15), teach) * 1.0})  # fmt: skip
        want = np.zeros(4)
        for x in np.sort(jx):  # the definition: pair, window cell, post
            for y in np.sort(jy):
                for o in range(15):
                    ox, oy = divmod(o, 5)
                    v = g[(x + ox - 1) % 7, (y + oy - 2) % 6] * (2.0 * 1 * 1)
                    for i in range(4):
                        want[i] += v * pool[o, i]
        _reference_step(g, np.sort(jx), np.sort(jy), teach, (3, 5), 2.0, 0.5)
        assert np.array_equal(_current(sim, "read"), want), t
    assert want.any()
    with pytest.raises(ValidationError, match="pool has 4 rows; it needs one per window cell"):
        MapMemory("h", "read", "x", "y", "teach", (7, 6), (3, 5), pool=np.ones((4, 2)))


def test_a_pooled_read_held_at_a_place_follows_every_change_of_the_map(tmp_path):
    """The compiled pooled read keeps its last terms while the position holds (blind, the
    map is not written); a write, a state set or a restore must make it read again."""
    rng = np.random.default_rng(9)
    pool = (rng.random((15, 4)) < 0.5) * rng.choice([0.5, 1.0, 3.0], size=(15, 4))
    sims = [Simulator(_pooled_net(pool), backend=b) for b in ("numpy", "numba")]
    ins, hits = [], 0
    for t in range(120):  # a place held 6 ticks at a time; a write 1 tick in 5
        if t % 6 == 0:
            jx = rng.choice(7, size=rng.choice([1, 1, 2]), replace=False)
            jy = rng.choice(6, size=rng.choice([1, 1, 2]), replace=False)
        teach = np.flatnonzero(rng.random(15) < 0.3) if t % 5 == 4 else []
        ins.append({"x": np.isin(np.arange(7), jx) * 1.0, "y": np.isin(np.arange(6), jy) * 1.0,
                    "teach": np.isin(np.arange(15), teach) * 1.0})  # fmt: skip
    for t, i in enumerate(ins[:80]):
        for s in sims:
            s.step(i)
        now = _current(sims[1], "read")
        assert np.array_equal(now, _current(sims[0], "read")), t
        hits += t % 6 > 0 and now.any()
    assert hits > 20  # the held reads were not all empty
    state = sims[1].get_state()
    path = sims[1].save(tmp_path / "state.npz")
    sims[1].built.map_block("g")[...] = 0.25  # written from outside, then taken in
    sims[1].built.refresh_derived()
    sims[0].built.map_block("g")[...] = 0.25
    assert ins[80]["x"].tolist() == ins[79]["x"].tolist() and not ins[80]["teach"].any()
    for s in sims:
        s.step(ins[80])  # the same place as the last read, no write
    assert np.array_equal(_current(sims[1], "read"), _current(sims[0], "read"))
    sims[1].set_state(state)  # back to the saved map, at the same place
    again = Simulator.load(path, _pooled_net(pool), backend="numba")
    ref = Simulator(_pooled_net(pool), backend="numpy")
    ref.set_state(state)
    for t, i in enumerate(ins[80:]):
        for s in (sims[1], again, ref):
            s.step(i)
        assert np.array_equal(_current(sims[1], "read"), _current(ref, "read")), t
        assert np.array_equal(_current(again, "read"), _current(ref, "read")), t


def test_a_pooled_read_held_at_a_place_follows_a_clear():
    """A clear alone (no teach spike) changes the map too: the compiled read's cache must
    go stale then as well, so both backends read the same every tick."""
    rng = np.random.default_rng(11)
    pool = (rng.random((15, 4)) < 0.6) * 1.0
    sims = [Simulator(_pooled_net(pool, clear=True), backend=b) for b in ("numpy", "numba")]
    at = {"x": np.eye(7)[3], "y": np.eye(6)[2]}
    cleared = 0
    for t in range(60):  # one place throughout; teach once, then clears 1 tick in 4
        teach = np.ones(15) if t == 0 else np.zeros(15)
        clear = (rng.random(15) < 0.5) * 1.0 if t % 4 == 3 else np.zeros(15)
        before = sims[1].built.map_block("g").copy()
        for s in sims:
            s.step({**at, "teach": teach, "clear": clear})
        cleared += int((sims[1].built.map_block("g") < before).any())
        assert np.array_equal(_current(sims[1], "read"), _current(sims[0], "read")), t
    assert cleared >= 10 and _current(sims[0], "read").any()


#: the probe's shifts (none, one cell each way along x and y) and a comparator's weights
SHIFTS = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]])
CMP = np.array([[-1.0, -1.0, -1.0, -1.0], [1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0],
                [0, 0, 0, 1.0]])  # fmt: skip


def _probe_net() -> Network:
    net = Network()
    for name, size in (("x", 7), ("y", 6), ("teach", 15), ("probe", 15)):
        net.add(Population(name, size, threshold=0.5, input_port=True))
    net.add(_unit("read", 15))
    net.add(_unit("cmp", 4))
    net.add(MapMemory("g", "read", "x", "y", "teach", (7, 6), (3, 5), weight=2.0, A=0.5,
                      probe="probe", probe_post="cmp", probe_shifts=SHIFTS,
                      probe_weights=CMP))  # fmt: skip
    return net


def test_a_probe_reads_the_map_at_its_spikes_cells_shifted_before_the_write(backend):
    """Post ``i`` of ``probe_post`` gets, for each probe spike and active position, the
    map's weight at the spike's cell moved by each shift, times the position's trace and
    that shift's weight for ``i``; the map as it was before this tick's teach. Checked
    against a plain loop over the definition, with the map written as it goes."""
    rng = np.random.default_rng(11)
    sim = Simulator(_probe_net(), backend=backend)
    g, seen = np.zeros((7, 6)), 0
    for t in range(120):
        jx, jy, spk, inputs = _random_tick(rng, teach=0.3, probe=0.3)
        teach, probe = spk["teach"], spk["probe"]
        sim.step(inputs)
        want = np.zeros(4)
        for o in probe:
            ox, oy = divmod(int(o), 5)
            for x in np.sort(jx):
                for y in np.sort(jy):
                    for (dx, dy), w in zip(SHIFTS, CMP, strict=True):
                        want += g[(x + ox - 1 + dx) % 7, (y + oy - 2 + dy) % 6] * 2.0 * w
        got = _current(sim, "cmp")
        assert np.allclose(got, want, rtol=0, atol=1e-12), t
        seen += bool(np.any(want != 0))
        _reference_step(g, np.sort(jx), np.sort(jy), teach, (3, 5), 2.0, 0.5)
        assert np.array_equal(sim.built.map_block("g"), g), t
    assert seen > 30  # the probe met the map often


def test_both_backends_give_the_probe_bit_for_bit():
    rng = np.random.default_rng(4)
    sims = [Simulator(_probe_net(), backend=b) for b in ("numpy", "numba")]
    for _ in range(80):
        i = {"x": (rng.random(7) < 0.3) * 1.0, "y": (rng.random(6) < 0.3) * 1.0,
             "teach": (rng.random(15) < 0.3) * 1.0,
             "probe": (rng.random(15) < 0.3) * 1.0}  # fmt: skip
        for s in sims:
            s.step(i)
        assert np.array_equal(_current(sims[0], "cmp"), _current(sims[1], "cmp"))


def test_a_probe_needs_all_its_fields_and_the_sizes():
    with pytest.raises(ValidationError, match="probe_post, probe_shifts"):
        MapMemory("g", "read", "x", "y", "teach", (7, 6), (3, 5), probe="probe")
    net = _probe_net()
    net.add(_unit("cmp3", 3))
    with pytest.raises(ValidationError, match="probe_post 'cmp3' has 3 neurons; it needs 4"):
        net.add(MapMemory("g2", "read", "x", "y", "teach", (7, 6), (3, 5), probe="probe",
                          probe_post="cmp3", probe_shifts=SHIFTS, probe_weights=CMP))  # fmt: skip
