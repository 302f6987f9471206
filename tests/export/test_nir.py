"""`gridbot export --nir`: the connectome as a NIR graph that nir.read reads back, with the
run's learned weights and an honest list of what NIR cannot express."""

from __future__ import annotations

import json

import nir
import numpy as np
import pytest

from gridbot.connectome import Connectome
from gridbot.connectome.census import synapse_counts
from gridbot.experiment.runfolder.rundata import RunData
from gridbot.export import export
from gridbot.export.nir import graph


@pytest.fixture(scope="module")
def data(finished_run):
    return RunData(finished_run)


@pytest.fixture(scope="module")
def read(finished_run, tmp_path_factory):
    path = tmp_path_factory.mktemp("nir") / "run.nir"
    done = export(finished_run, {"nir": path})["nir"]
    g = nir.read(path)
    assert done["nodes"] == len(g.nodes)
    return g


def test_every_population_is_a_neuron_node_of_its_size_and_kind(read, data):
    net = data.brain.conn.network
    for name, pop in net.populations.items():
        node = read.nodes[name]
        if pop.leak:  # memoryless threshold units: LIF with tau = dt
            assert isinstance(node, nir.LIF)
            np.testing.assert_array_equal(node.tau, np.full(pop.size, net.dt))
        else:  # exact counters: IF, r = r / tau_m (the Euler step adds dt * r * I / tau_m)
            assert isinstance(node, nir.IF)
            np.testing.assert_array_equal(node.r, np.full(pop.size, pop.r / pop.tau_m))
            assert node.metadata["reset"] == "subtract"
        np.testing.assert_array_equal(node.v_threshold, np.full(pop.size, pop.threshold))
    kinds = {n for n, p in net.populations.items() if not p.leak}
    assert kinds == {"speed", "rot", "rot_fine", "gc_vx", "gc_vy", "sdc_clock"}


def test_node_count_and_no_node_added_on_reading(read, data):
    net = data.brain.conn.network
    delays = {(p.pre, p.delay) for p in net.projections.values() if p.delay}
    traces = {(p.pre, p.delay, p.tau) for p in net.projections.values() if p.tau}
    ports = [n for n in read.nodes if isinstance(read.nodes[n], nir.Input | nir.Output)]
    expected = len(net.populations) + len(net.projections) + len(delays) + len(traces)
    assert len(read.nodes) == expected + len(ports)
    linear = [n for n, v in read.nodes.items() if isinstance(v, nir.Linear)]
    assert sorted(linear) == sorted(net.projections)
    # every input port is an Input node; the motor cells are Outputs
    for name, pop in net.populations.items():
        assert (f"input_{name}" in read.nodes) == (pop.input_port or name in ("tonic",))
    assert {"output_lmc", "output_amc"} <= set(read.nodes)


def test_plastic_projections_hold_the_runs_learned_weights(read, data):
    plastic = data.brain.plastic_projections()
    assert "gc1_pc" in plastic and "pc_bc" in plastic
    net = data.brain.conn.network
    for name in plastic:
        learned = data.weights(name)  # the last snapshot (float32), at the run's end
        assert data.weight_ticks(name)[-1] == data.n_ticks
        w = read.nodes[name].weight
        assert w.shape == learned.T.shape
        sign = -1.0 if net.projections[name].sign == "inh" else 1.0  # the gate's veto synapses
        np.testing.assert_array_equal(w.T.astype(np.float32), sign * learned)
    assert np.count_nonzero(read.nodes["gc1_pc"].weight) > 0  # something was learned


def test_signs_and_delays(read, data):
    net = data.brain.conn.network
    p = net.projections["seeing_bc"]  # inhibitory, zero delay
    assert p.sign == "inh" and p.delay == 0
    np.testing.assert_array_equal(read.nodes["seeing_bc"].weight, -data.brain.sim.weights(p.name).T)
    assert ("seeing", "seeing_bc") in read.edges
    q = net.projections["hdc_hold"]  # delay 1: hdc -> Delay(dt) -> Linear -> hdc
    delay = read.nodes[f"delay_hdc_{q.delay}"]
    np.testing.assert_array_equal(delay.delay, np.full(360, net.dt))
    assert {("hdc", "delay_hdc_1"), ("delay_hdc_1", "hdc_hold"), ("hdc_hold", "hdc")} <= set(
        read.edges
    )
    trace = [n for n in read.nodes if n.startswith("trace_sdc_clock")]  # sdc_ramp, tau 0.2 s
    assert len(trace) == 1 and isinstance(read.nodes[trace[0]], nir.LI)
    np.testing.assert_array_equal(read.nodes[trace[0]].tau, [0.2])


def test_what_nir_cannot_express_is_listed_with_counts(read, data):
    conn = data.brain.conn
    left = json.loads(read.metadata["left_out"])
    counts = json.loads(read.metadata["left_out_counts"])
    mult = [x["name"] for x in left if x["kind"] == "Multiply"]
    assert (
        sorted(mult) == sorted(conn.network.multiplies) and len(mult) == 44
    )  # + token_hold, the gate
    assert counts["Multiply"] == len(conn.network.multiplies)
    assert counts["Multiply trees"] == synapse_counts(conn, data.brain.sim)["total_trees"]
    assert counts["STDP"] == len(data.brain.plastic_projections())
    assert [x["name"] for x in left if x["kind"] == "bias of a non-leaky unit"] == ["sdc_clock"]
    # the trees' full description travels in the metadata
    tree = read.metadata["multiply"]["abc_from_sbc"]
    np.testing.assert_array_equal(tree["a_index"], conn.network.multiplies["abc_from_sbc"].a_index)
    assert "subtractive reset" in json.loads(read.metadata["differences"])


def test_the_default_connectome_builds_without_a_run():
    conn = Connectome()
    net = conn.network
    g = graph(conn, {n: p.weight_matrix(net.populations[p.pre].size, net.populations[p.post].size)
                     for n, p in net.projections.items()})  # fmt: skip
    kinds = {}
    for node in g.nodes.values():
        kinds[type(node).__name__] = kinds.get(type(node).__name__, 0) + 1
    assert kinds["LIF"] + kinds["IF"] == len(net.populations) == 37  # + gc4, veto, calm
    assert kinds["Linear"] == len(net.projections)
