"""Census, benchmark, backends and state: the tools around the connectome."""

import argparse
import json

import numpy as np

from gridbot.cli import main as cli_main
from gridbot.connectome import Brain, Connectome, bench, census, decode
from gridbot.connectome.bench import synthetic_episode


def test_census_counts_and_learned_synapses(tmp_path, capsys):
    conn = Connectome()
    brain = Brain(conn, backend="numba", seed=0)
    brain.reset(heading_deg=0.0, position=(0.25, 0.25))
    for obs in synthetic_episode(brain, 3000):
        brain.step(*obs)
    path = brain.save(tmp_path / "state.npz")
    assert cli_main(["census", "--json", "--state", str(path), "--ticks", "300"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["total_neurons"] == conn.n_neurons == sum(out["neurons"].values())
    assert out["synapses_start"]["total_plastic"] == 0
    learned = out["synapses_learned"]
    n_pc = np.count_nonzero(decode.pc_types(conn, brain.sim) >= 0)
    for proj in conn.gc_pc:  # one 5-cell disc per weighted layer and PC
        assert learned[proj] == 5 * n_pc > 0
    assert "gc0_pc" not in learned  # the 0.25 m layer has weight 0: no GC -> PC synapses
    assert learned["pc_bc"] > 0
    assert 0 < out["activity"]["mean_active_fraction"] < 0.1


def test_bench_reports_us_per_tick():
    out = bench.run(ticks=300, warmup=100)
    assert out["us_per_tick"] > 0 and out["total_neurons"] > 2000
    ns = argparse.Namespace(json=True, ticks=10, warmup=0, backend="numba", seed=0)
    import pytest

    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match="--ticks must be >= 10000"):
        bench.main(ns)


def test_numpy_and_numba_give_the_same_run():
    conn = Connectome()
    runs = []
    for backend in ("numpy", "numba"):
        brain = Brain(conn, backend=backend, seed=3)
        brain.reset(heading_deg=0.0, position=(0.25, 0.25))
        spikes, cmds = [], []
        for obs in synthetic_episode(brain, 600):
            cmds.append(brain.step(*obs))
            spikes.append(brain.sim.built.spiked.copy())
        runs.append((np.array(spikes), np.array(cmds), brain.sim.weights(conn.gc_pc[0]).copy()))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][1], runs[1][1])
    assert np.array_equal(runs[0][2], runs[1][2])


def test_state_round_trip_continues_identically():
    brain = Brain(Connectome(), backend="numba", seed=0)
    brain.reset(heading_deg=0.0, position=(0.25, 0.25))
    obs = list(synthetic_episode(brain, 2600))
    for o in obs[:1900]:
        brain.step(*o)
    state = brain.get_state()
    a = [brain.step(*o) for o in obs[1900:]]
    pa = brain.position()
    brain.set_state(state)
    b = [brain.step(*o) for o in obs[1900:]]
    assert a == b and np.array_equal(pa, brain.position())
    assert census.synapse_counts(brain.conn, brain.sim)["total_plastic"] > 0


def test_save_and_restore_continue_identically(tmp_path):
    conn = Connectome()
    brain = Brain(conn, backend="numba", seed=0)
    brain.reset(heading_deg=0.0, position=(0.25, 0.25))
    obs = list(synthetic_episode(brain, 2600))
    for o in obs[:1900]:
        brain.step(*o)
    path = brain.save(tmp_path / "b")
    a = [brain.step(*o) for o in obs[1900:]]
    other = Brain(conn, backend="numba", seed=0)
    other.restore(path)
    assert other.recruitment.events == brain.recruitment.events[: len(other.recruitment.events)]
    b = [other.step(*o) for o in obs[1900:]]
    assert a == b
    assert np.array_equal(other.pc_types, brain.pc_types)
    assert other.recruitment.events == brain.recruitment.events


def test_wiring_diagram_draws_every_population():
    import matplotlib

    matplotlib.use("Agg")
    from gridbot.connectome.plot import edges, wiring_diagram

    conn = Connectome()
    ax = wiring_diagram(conn)
    labels = {t.get_text().split("\n")[0] for t in ax.texts}
    assert labels == set(conn.network.populations)
    assert {(a, b) for a, b, _, _ in edges(conn.network)} >= {("hdc", "abc"), ("gc1", "pc")}
