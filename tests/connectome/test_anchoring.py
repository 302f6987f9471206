"""The wall compass (``anchoring``): off by default and then the network of before, byte
for byte; on, the compiled loop equals the Python one, and it holds a drifting gyro's
heading where the paper's network drifts with it."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.connectome import Connectome, ConnectomeConfig
from gridbot.errors import ConfigTypeError, ValidationError

ON = {"anchoring": {"enabled": True}}


def test_auto_by_default_and_off_is_the_network_of_before():
    """``auto`` (the default) is resolved by a run from its odometry; a Connectome built
    alone from it, or from ``enabled: false``, is the paper's network exactly."""
    from tests.connectome.test_wide_fov import DEFAULT_NETWORK_SHA256, network_digest

    a = ConnectomeConfig().anchoring
    assert a.enabled == "auto" and not a.on
    assert a.resolved(True).on and not a.resolved(False).on
    assert network_digest(Connectome()) == DEFAULT_NETWORK_SHA256
    with pytest.raises(ConfigTypeError, match="true, false or 'auto'"):
        Connectome({"anchoring": {"enabled": "yes"}})
    off = Connectome({"anchoring": {"enabled": False, "window": 9}})
    assert network_digest(off) == DEFAULT_NETWORK_SHA256
    on = Connectome(ON)
    pops = on.layers["anchoring"].populations
    assert pops[:5] == ("wnb", "abn", "wom_count", "wom", "hd_cmp")
    assert {"ewd", "awd", "theta", "perr_x", "perr_y", "wmem_E", "wmem_S"} <= set(pops)
    heading_only = Connectome({"anchoring": {"enabled": True, "position": False}})
    drift = ("hdd_count", "hdd", "hdd_out")  # the slow term (test_heading_drift.py)
    boot = ("wom_boot", "wom_boot_timer", "wom_boot_off")
    assert heading_only.layers["anchoring"].populations == pops[:5] + boot + drift
    k = ConnectomeConfig().anchoring.drift_levels
    compass = 4 * 360 + 2 + 3
    assert heading_only.network.n_neurons == off.network.n_neurons + compass + 2 + 2 * k + 2
    # the ablation keeps the comparator but not its path to the rotation counters
    no_heading = Connectome({"anchoring": {"enabled": True, "heading": False}})
    assert "hd_cmp_rot" in on.network.projections
    assert "hd_cmp_rot" not in no_heading.network.projections
    # the graded comparator (off by default): a second pair at a higher threshold
    graded = Connectome({"anchoring": {"enabled": True, "fast_imbalance": 3}})
    assert graded.network.populations["hd_cmp_fast"].threshold == 3
    assert graded.network.projections["hd_cmp_fast_rot"].weights[1, 1] == 0.05
    assert "hd_cmp_fast" not in on.network.populations
    # the boot (3 s by default): every bearing seen in the first boot_s is counted 20x
    # faster (boot_gain; 0: it latches at once)
    boot = Connectome({"anchoring": {"enabled": True, "boot_s": 2.0}})
    assert boot.network.populations["wom_boot_timer"].threshold == 200  # ticks
    assert on.network.populations["wom_boot_timer"].threshold == 300
    assert on.network.multiplies["wom_boot_latch"].post == "wom_count"
    at_once = Connectome({"anchoring": {"enabled": True, "boot_gain": 0}})
    assert at_once.network.multiplies["wom_boot_latch"].post == "wom"
    no_boot = Connectome({"anchoring": {"enabled": True, "boot_s": 0}})
    assert "wom_boot" not in no_boot.network.populations


def test_bad_settings_name_the_field():
    with pytest.raises(ConfigTypeError, match="AnchoringConfig.enabled"):
        ConnectomeConfig.from_dict({"anchoring": {"enabled": "yes"}})
    with pytest.raises(ValidationError, match="AnchoringConfig.window"):
        ConnectomeConfig.from_dict({"anchoring": {"window": 0}})
    with pytest.raises(ValidationError, match="ConnectomeConfig.anchoring: unknown key"):
        ConnectomeConfig.from_dict({"anchoring": {"windw": 3}})


def test_the_wall_normal_cells_read_a_wall_ahead():
    """A wall 1 m ahead, square to the heading: every chord votes for the bearing 180
    (the normal points back at the robot), and nothing else."""
    from gridbot.connectome import Brain

    brain = Brain(Connectome(ON))
    ang = np.radians(brain.encoder.ray_angles_deg)
    scan = 1.0 / np.cos(ang)
    ports = brain.port_values(scan, np.full(scan.size, -1), (0.0, 0.0))
    wnb = ports["wnb"]
    votes = scan.size - brain.conn.config.anchoring.span
    assert wnb[180] == votes and wnb.sum() == wnb[180]
    # and the wall's distance: sector 180 / 10, 1 m in 2.5 cm bins (the finest GC cell;
    # 41 of them, to position_range = 1 m)
    ewd = ports["ewd"].reshape(36, -1)
    assert ewd[18, 40] == votes and ewd.sum() == votes
    assert not brain.port_values(np.full(scan.size, np.nan), -np.ones(64, int), (0, 0))["wnb"].any()


def test_the_boot_latch_remembers_the_first_view_at_once():
    """With boot_s, the wall seen on the first ticks after reset is remembered at once
    (square ahead at heading 90: its normal points south, 270); without it, three ticks
    remember nothing (a bearing must be seen for about two seconds)."""
    from gridbot.connectome import Brain

    for boot, expect in ((0.05, [270]), (0.0, [])):
        cfg = {"anchoring": {"enabled": True, "boot_s": boot, "boot_gain": 0.0}}
        brain = Brain(Connectome(cfg))
        ang = np.radians(brain.encoder.ray_angles_deg)
        scan = 1.0 / np.cos(ang)
        brain.reset(90.0, (0.0, 0.0))
        for _ in range(3):
            brain.step(scan, np.full(scan.size, -1), (0.0, 0.0))
        assert np.flatnonzero(brain.spikes("wom")).tolist() == expect


def _frames_to_latch(cfg: dict, frames: int = 400) -> int | None:
    """Ticks of a wall seen square ahead (heading 90: its normal 270) until 270 latches."""
    from gridbot.connectome import Brain

    brain = Brain(Connectome(cfg))
    ang = np.radians(brain.encoder.ray_angles_deg)
    scan = 1.0 / np.cos(ang)
    brain.reset(90.0, (0.0, 0.0))
    for t in range(frames):
        brain.step(scan, np.full(scan.size, -1), (0.0, 0.0))
        if brain.spikes("wom")[270]:
            return t + 1
    return None


def test_the_boot_counts_the_first_views_faster():
    """The default boot (3 s, gain 20): a wall seen from the first tick is remembered
    after about a tenth of the frames the count needs later (tau 10 s, rate 0.2: ~220
    frames of a bearing seen in every frame), and not at once."""
    slow = _frames_to_latch({"anchoring": {"enabled": True, "boot_s": 0.0}})
    fast = _frames_to_latch({"anchoring": {"enabled": True}})
    assert slow is not None and 180 <= slow <= 260
    assert fast is not None and 5 <= fast <= slow / 10
