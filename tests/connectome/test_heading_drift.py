"""The anchoring's slow term (``connectome/heading_drift.py``): the comparator's net
corrections set and clear the levels of a thermometer of latches, one level per
``drift_count`` corrections one way, and the levels set turn into rotation charge per
metre driven."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.connectome import Connectome, ConnectomeConfig
from gridbot.connectome.heading_drift import CCW, CW, FWD, add_heading_drift, drift_rates
from gridbot.connectome.units import threshold_unit
from gridbot.engine import Network, Simulator

K, N = 5, 4  # levels per side, corrections per level


@pytest.fixture
def drift():
    """The drift term alone, its comparator and speed cell as input ports."""
    cfg = ConnectomeConfig.from_dict(
        {"anchoring": {"enabled": True, "drift_levels": K, "drift_count": N,
                       "drift_step": 0.5, "drift_correction_deg": 0.05}})  # fmt: skip
    net = Network()
    net.add(threshold_unit("hd_cmp", 2, cfg.dt, input_port=True))
    net.add(threshold_unit("speed", 2, cfg.dt, input_port=True))
    add_heading_drift(net, cfg)
    return Simulator(net, backend="numba"), cfg


def _level(sim) -> int:
    """The signed level: CCW levels set minus CW levels set (checked to be a thermometer)."""
    sim.step()  # the latches hold without input
    on = sim.spikes("hdd").astype(bool)
    ccw, cw = on[:K], on[K:]
    for side in (ccw, cw):  # set levels are the lowest ones, no gap
        assert not (side[1:] & ~side[:-1]).any(), on.astype(int)
    assert not (ccw.any() and cw.any()), on.astype(int)
    return int(ccw.sum()) - int(cw.sum())


def _corrections(sim, cell: int, n: int) -> None:
    for _ in range(n):
        sim.step({"hd_cmp": np.eye(2)[cell]})
        sim.step()


def test_net_corrections_set_and_clear_levels(drift):
    sim, _cfg = drift
    assert _level(sim) == 0
    _corrections(sim, CCW, N - 1)
    assert _level(sim) == 0  # fewer than drift_count: nothing learned yet
    _corrections(sim, CCW, 1)
    assert _level(sim) == 1
    _corrections(sim, CCW, 2 * N)
    assert _level(sim) == 3
    _corrections(sim, CW, 1)  # a correction the other way is counted against the net
    _corrections(sim, CCW, 1)
    assert _level(sim) == 3
    _corrections(sim, CW, 4 * N)  # three levels cleared, one the other way set
    assert _level(sim) == -1
    _corrections(sim, CW, 10 * N)  # saturates at K
    assert _level(sim) == -K
    _corrections(sim, CCW, N)
    assert _level(sim) == -K + 1


def test_levels_set_give_their_rate_per_metre(drift):
    sim, cfg = drift
    _corrections(sim, CCW, 2 * N)
    assert _level(sim) == 2
    delta = cfg.odometry.distance_per_spike
    metres = 3.0
    n_spikes = round(metres / delta)
    out = np.zeros(2)
    for _ in range(n_spikes):
        sim.step({"speed": np.eye(2)[FWD]})
        out += sim.spikes("hdd_out")
    for _ in range(3):
        sim.step()
        out += sim.spikes("hdd_out")
    want = drift_rates(cfg)[:2].sum() * metres / cfg.anchoring.drift_correction_deg
    assert out[CW] == 0
    assert abs(out[CCW] - want) <= 1, (out, want)


def test_the_drift_term_is_in_the_anchoring_by_default_and_can_be_left_out():
    on = Connectome({"anchoring": {"enabled": True}})
    assert {"hdd_count", "hdd", "hdd_out"} <= set(on.layers["anchoring"].populations)
    assert on.network.populations["hdd"].size == 2 * ConnectomeConfig().anchoring.drift_levels
    assert "hdd_out_rot" in on.network.projections
    off = Connectome({"anchoring": {"enabled": True, "drift_levels": 0}})
    assert "hdd" not in off.network.populations
    assert off.network.n_neurons == on.network.n_neurons - 2 - 2 - on.network.populations[
        "hdd"].size  # fmt: skip
    # the heading ablation keeps neither the comparator's nor the drift term's charge
    no_heading = Connectome({"anchoring": {"enabled": True, "heading": False}})
    assert "hdd" not in no_heading.network.populations
    rates = drift_rates(
        ConnectomeConfig.from_dict({"anchoring": {"drift_levels": 3, "drift_growth": 2.0}})
    )
    np.testing.assert_allclose(rates, [0.05, 0.1, 0.2])
