"""``gridbot bench engine --vs brian2``: the benchmark network in Brian2 gives our spikes.

The comparison runs end to end on a short run. Brian2 uses its numpy runtime target
here, for the open loop instead of cpp_standalone and for the stepped loop instead of
cython (the command's defaults): a standalone build of this network compiles ~250 C++
files and a cold cython cache ~230 extension modules, each many minutes on the project
machine (measured in ``docs/performance.md``). The network, the schedule, the inputs,
the worker subprocess and the JSON are the same.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),  # Brian2's pyparsing use
    pytest.mark.filterwarnings("ignore::UserWarning"),
]
b2 = pytest.importorskip("brian2")

FIELDS = {
    "network", "seed", "ticks", "n_neurons", "n_synapses", "left_out", "ours_ticks_per_s",
    "brian2_ticks_per_s", "ratio", "ratio_stepped", "spikes_identical", "open_loop",
    "stepped", "timing", "machine",
}  # fmt: skip
MODE_FIELDS = {
    "ticks", "ours", "brian2_target", "ours_ticks_per_s", "brian2_ticks_per_s",
    "spikes_identical", "spikes_ours", "spikes_brian2", "spikes_in_both", "first_difference",
    "weights_identical", "weights_max_abs_diff",
}  # fmt: skip


@pytest.mark.slow
def test_vs_brian2_short_run_agrees_and_reports_every_field():
    from gridbot.engine import bench_brian2

    res = bench_brian2.run(
        n_ticks=60, stepped_ticks=30, repeats=1, open_target="numpy", runtime="numpy"
    )
    assert res.keys() >= FIELDS, FIELDS - res.keys()
    for mode in ("open_loop", "stepped"):
        assert res[mode].keys() >= MODE_FIELDS, (mode, MODE_FIELDS - res[mode].keys())
        assert res[mode]["spikes_identical"] is True, res[mode]["first_difference"]
        assert res[mode]["spikes_ours"] == res[mode]["spikes_brian2"] > 500
        assert res[mode]["weights_identical"] is True
    assert res["spikes_identical"] is True
    assert {"ratio", "brian2_build_s", "brian2_loop_cpu_s", "ours_compile_s"} <= set(
        res["open_loop"]
    )
    assert res["stepped"]["brian2_target"] == "runtime (numpy)"
    assert "ratio_stepped" in res["stepped"]
    for key in ("ours_ticks_per_s", "brian2_ticks_per_s", "ratio", "ratio_stepped"):
        assert res[key] > 0, key
    assert res["n_neurons"] == 1626
    assert res["left_out"] == []
    syn = res["n_synapses"]
    assert syn["ours_end"]["plastic"] > 0  # learning happened in the 60 ticks
    assert syn["brian2"]["tree_terms"] + syn["brian2"]["zero_terms_not_created"] == (_tree_slots())
    assert {"python", "brian2", "numba"} <= res["machine"].keys()


def _tree_slots() -> int:
    from gridbot.engine.bench_network import bench_network

    return sum(m.a_index.size for m in bench_network().multiplies.values())


def _replaced(net, new):
    """``net`` with the item named ``new.name`` replaced by ``new`` (same order)."""
    from gridbot.engine import Network

    out = Network(dt=net.dt, trace_floor=net.trace_floor)
    for table in (net.populations, net.projections, net.multiplies):
        for name, item in table.items():
            out.add(new if name == new.name else item)
    return out


def _brian2_spikes(net, n_ticks: int, seed: int = 0):
    """Run ``net`` in Brian2 (numpy runtime) on the benchmark inputs."""
    from gridbot.engine.bench_brian2 import _brian2_prefs
    from gridbot.engine.bench_network import BenchDriver, seed_bumps
    from gridbot.engine.brian2_net import to_brian2
    from gridbot.engine.simulator import Simulator

    b2.set_device("runtime")
    b2.prefs.codegen.target = "numpy"
    _brian2_prefs(b2, fast_math=False)
    sim = Simulator(net, backend="numpy", seed=seed)
    seed_bumps(sim)
    bn = to_brian2(sim, BenchDriver(n_ticks, seed).arrays())
    bn.net.run(n_ticks * b2.defaultclock.dt, namespace={})
    return bn.spikes()


def test_the_comparison_sees_a_changed_tree():
    """Brian2 on the benchmark network with the B weight of the HDC clockwise shift tree
    changed (1.0 -> 0.9: the bump no longer moves on a clockwise rotation spike) must
    disagree with our spikes (that the unchanged network agrees is the test above)."""
    from gridbot.engine.bench_brian2 import agreement
    from gridbot.engine.bench_network import BenchDriver, bench_network, seed_bumps
    from gridbot.engine.simulator import Simulator

    n = 40
    sim = Simulator(bench_network(), backend="numba", seed=0)
    seed_bumps(sim)
    rec = sim.run_inputs(BenchDriver(n, 0).arrays())
    tree = bench_network().multiplies["hdc_cw"]
    changed = _replaced(bench_network(), dataclasses.replace(tree, b_weight=np.array([0.9])))
    diff = agreement(rec.ticks, rec.indices, *_brian2_spikes(changed, n), {}, {})
    assert diff["spikes_identical"] is False and diff["spikes_ours"] > 500
    assert diff["first_difference"]["tick"] > 0


def test_translation_refuses_what_it_does_not_cover():
    from gridbot.engine import Network, Population, Projection, Simulator
    from gridbot.engine.brian2_net import check_translatable
    from gridbot.errors import BuildError

    net = Network()
    net.add(Population("a", 2, noise_std=0.1))
    with pytest.raises(BuildError, match="noise_std"):
        check_translatable(Simulator(net, backend="numpy"))
    net = Network()
    net.add(Population("a", 2))
    net.add(Population("b", 2))
    net.add(Projection("ab", "a", "b", delay=2))
    with pytest.raises(BuildError, match="delay 2"):
        check_translatable(Simulator(net, backend="numpy"))


def test_gridbot_help_does_not_import_brian2():
    code = (
        "import sys, gridbot.cli as c\n"
        "p = c.build_parser()\n"
        "p.parse_args(['bench', 'engine', '--vs', 'brian2', '--json'])\n"
        "print('brian2' in sys.modules, 'numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


def test_agreement_measure():
    from gridbot.engine.bench_brian2 import agreement

    t, i = np.array([0, 0, 1, 2]), np.array([3, 5, 1, 2])
    w = {"p": np.array([[0.5]])}
    same = agreement(t, i, t.copy(), i.copy(), w, {"p": np.array([[0.5]])})
    assert same["spikes_identical"] and same["weights_identical"]
    other = agreement(t, i, np.array([0, 0, 1, 3]), np.array([3, 5, 1, 2]), w,
                      {"p": np.array([[0.25]])})  # fmt: skip
    assert not other["spikes_identical"] and other["spikes_in_both"] == 3
    assert other["first_difference"] == {"spike": 3, "tick": 2}
    assert other["weights_max_abs_diff"] == 0.25 and not other["weights_identical"]
