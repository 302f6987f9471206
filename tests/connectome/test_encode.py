"""Encoders: scan -> SBC, colour -> GDC, odometry -> counters, with clipping counted."""

import numpy as np
import pytest

from gridbot.connectome import Brain
from gridbot.connectome.encode import Encoder
from gridbot.connectome.sensory import sbc_index
from gridbot.errors import ValidationError


def test_scan_bins_by_offset_and_band(conn):
    enc = Encoder(conn)
    scan = np.full(64, np.inf)
    scan[0], scan[63], scan[31] = 0.2, 1.0, 3.9  # -29 deg near, +29 deg band 2, ~0 band 3
    scan[10] = np.nan  # invalid
    scan[20] = 0.05  # below range_min
    out = enc.scan(scan)
    cfg = conn.config
    want = {int(sbc_index(0, -29, cfg)), int(sbc_index(2, 29, cfg)),
            int(sbc_index(3, round(enc.ray_angles_deg[31]), cfg))}  # fmt: skip
    assert set(np.flatnonzero(out).tolist()) == want
    assert not enc.scan(np.full(64, np.nan)).any()  # vision off
    with pytest.raises(ValidationError, match="expected 64 rays"):
        enc.scan(np.zeros(10))


def test_colour_needs_a_valid_ray(conn):
    """GDC (colour, SBC offset): the colour of the nearest valid ray of each offset, in the
    cell of that offset, the one its SBCs have (``goal.pairing: nearest``); ``ray``: every
    valid ray's colour; ``any``: one cell per colour."""
    from dataclasses import replace

    from gridbot.connectome import Connectome

    enc = Encoder(conn)
    colour = np.full(64, -1)
    colour[5], colour[6] = 2, 3
    scan = np.full(64, 1.0)
    scan[6] = np.nan
    n_off = conn.config.sensory.n_offsets
    cell = {c: c * n_off + int(sbc_index(0, round(enc.ray_angles_deg[i]), conn.config))
            for i, c in ((5, 2), (6, 3))}  # fmt: skip
    assert enc.colour(colour, scan).size == 4 * n_off
    assert np.flatnonzero(enc.colour(colour, scan)).tolist() == [cell[2]]
    assert np.flatnonzero(enc.colour(colour)).tolist() == [cell[2], cell[3]]
    cfg = conn.config
    old = Encoder(Connectome(replace(cfg, goal=replace(cfg.goal, pairing="any"))))
    assert old.colour(colour, scan).tolist() == [0, 0, 1, 0]
    assert old.colour(colour).tolist() == [0, 0, 1, 1]
    with pytest.raises(ValidationError, match="GoalConfig.pairing"):
        replace(cfg.goal, pairing="near")
    # two rays of one offset: a wall's corner 0.2 m away, the next ray a goal 2 m beyond
    off = np.rint(enc.ray_angles_deg)
    i = int(np.flatnonzero(off[1:] == off[:-1])[0])  # rays i, i + 1 share an offset
    colour, scan = np.full(64, -1), np.full(64, 3.0)
    colour[i + 1], scan[i], scan[i + 1] = 1, 0.2, 2.2
    cell = 1 * n_off + int(sbc_index(0, off[i], conn.config))
    assert enc.colour_nearest and not enc.colour(colour, scan).any()  # the corner in front
    v13 = Encoder(Connectome(replace(cfg, goal=replace(cfg.goal, pairing="ray"))))
    assert np.flatnonzero(v13.colour(colour, scan)).tolist() == [cell]  # report v13 paired
    scan[i] = 2.5  # the goal now in front of the wall behind it
    assert np.flatnonzero(enc.colour(colour, scan)).tolist() == [cell]


def test_odometry_clips_and_counts(conn):
    enc = Encoder(conn)
    d, rot = enc.odometry(0.1, np.deg2rad(50.0))
    assert np.allclose(d, [0.001, -0.001]) and np.allclose(rot, [-0.5, 0.5])
    d, _ = enc.odometry(1.0, 0.0)  # 1 m/s: the speed cells count 0.3 m/s
    assert d[0] == conn.config.odometry.distance_per_spike
    d, _ = enc.odometry(-0.2, 0.0)  # backwards is counted by the backward cell
    assert np.allclose(d, [-0.002, 0.002])
    st = enc.stats
    assert (st.speed_clipped, st.speed_negative, st.ticks) == (1, 1, 3)
    assert np.isclose(st.lost_distance, 0.007)
    # not a reading (NaN, inf, a 100x spike): the last good one, counted
    for bad in ((np.nan, 0.0), (0.1, np.inf), (30.0, 0.0), (0.1, 100 * 1.5)):
        d, rot = enc.odometry(*bad)
        assert np.allclose(d, [-0.002, 0.002]) and np.allclose(rot, [0.0, 0.0]), bad
    assert enc.stats.bad_ticks == 4 and enc.stats.ticks == 7
    assert enc.stats.speed_clipped == 1  # the spikes were not counted as clipped


def test_wta_switches_when_the_drive_moves(brain):
    blind, none = np.full(64, np.nan), np.full(64, -1)
    brain.reset(heading_deg=0.0)
    for a, b in ((2, 5), (5, 1), (1, 0)):
        for _ in range(45):
            brain.step(blind, none, (0.0, 0.0), np.eye(8)[a], 0.0)
        assert np.flatnonzero(brain.spikes("sdc")).tolist() == [a]
        # the new direction gets the top drive, the old one keeps the second
        drive = np.eye(8)[b] + 0.95 * np.eye(8)[a]
        seen = []
        for _ in range(45):
            brain.step(blind, none, (0.0, 0.0), drive, 0.0)
            seen.append(np.flatnonzero(brain.spikes("sdc")).tolist())
        assert seen[-1] == [b] and all(len(s) <= 1 for s in seen)


def test_reset_forgets_the_last_drive(brain):
    blind, none = np.full(64, np.nan), np.full(64, -1)
    brain.reset(heading_deg=0.0)
    for _ in range(5):
        brain.step(blind, none, (0.1, 0.0), np.eye(8)[3], 1.0)
    brain.reset(heading_deg=0.0)
    assert not brain.sim.voltage("sdc").any() and not brain.spikes("sdc").any()
    assert not brain.spikes("relay1").any() and brain.position().tolist() == [0.0, 0.0]


def test_step_writes_the_same_ports_as_port_values(conn):
    """``Brain.step`` (currents written straight into the ports) and
    ``step_ports(port_values(...))`` give the same network, tick by tick."""
    from gridbot.connectome.synthetic import Box

    a, b = Brain(conn, seed=3), Brain(conn, seed=3)
    a.reset(30.0, (0.5, 1.0))
    b.reset(30.0, (0.5, 1.0))
    rng = np.random.default_rng(1)
    box = Box(goals=((0.0, 1.0, 0.0, 2.0, 0), (4.0, 1.0, 4.0, 2.0, 1)))
    angles = a.encoder.ray_angles_deg
    for k in range(400):
        pose = np.array([1 + 2 * rng.random(), 0.5 + 2 * rng.random(), 360 * rng.random()])
        scan, colour = box.scan(pose, angles)
        scan = np.where(rng.random(scan.size) < 0.1, np.nan, scan)
        args = (scan, colour, (0.25 * rng.random(), 0.8 * rng.normal()), rng.random(8),
                float(rng.random() < 0.3), 10.0 * rng.random())  # fmt: skip
        assert a.step_ports(a.port_values(*args)) == b.step(*args), k
        assert np.array_equal(a.sim.built.spiked, b.sim.built.spiked), k
        assert np.array_equal(a.sim.built.v, b.sim.built.v), k


def test_compiled_odometry_encoder_equals_encoder(brain):
    """The compiled loop's encoder (connectome/compiled.py) reads odometry as Encoder does,
    bad readings included, and hands its counts back to the Python brain."""
    from gridbot.connectome.compiled import BI_EXT, CompiledBrain, encode

    brain.reset(heading_deg=0.0)
    cb = CompiledBrain(brain)
    ref = Encoder(brain.conn)
    sl = brain.sim.built.pop_slices
    scan, colour = np.full(64, np.nan), np.full(64, -1, np.int64)
    readings = [(0.1, 0.2), (np.nan, 0.0), (1.0, -0.5), (0.05, np.inf), (40.0, 0.0), (-0.1, 0.0)]
    for v, w in readings:
        d_ref, rot_ref = ref.odometry(v, w)
        encode(cb.fb, cb.bi, cb.bf, cb.search, cb.in_fov, cb.offset, cb.stats, cb.drive, scan,
               colour, v, w, 0.0, cb.anchor, 0.0)  # fmt: skip
        e = int(cb.bi[BI_EXT])
        got_d = cb.fb[e + sl["speed"].start : e + sl["speed"].start + 2]
        got_rot = cb.fb[e + sl["rot"].start : e + sl["rot"].start + 2]
        np.testing.assert_array_equal(got_d, d_ref)
        np.testing.assert_array_equal(got_rot, rot_ref)
    cb.push()
    assert brain.encoder.stats.bad_ticks == ref.stats.bad_ticks == 3
    assert brain.encoder.stats.speed_clipped == ref.stats.speed_clipped == 1


def test_the_load_cell_fires_at_the_drive_load_threshold(conn):
    """The load cell fires on a tick whose drive load (newtons) reaches
    ``motor.load_threshold``, never for a reading that is not finite; the compiled
    encoder writes the same current as ``Brain.step``; ``load_threshold: null`` builds
    the network without it."""
    from dataclasses import replace

    from gridbot.connectome import Connectome
    from gridbot.connectome.compiled import BI_EXT, CompiledBrain, encode

    cfg = conn.config
    assert cfg.motor.load_threshold == "auto" and not cfg.motor.load_cell  # unresolved: none
    assert cfg.motor.resolved(False).load_threshold is None  # ideal odometry: none
    wheel = Connectome(replace(cfg, motor=cfg.motor.resolved(True)))  # a real robot's: 5 N
    thr = wheel.config.motor.load_threshold
    assert thr == 5.0
    brain = Brain(wheel, seed=0)
    brain.reset(heading_deg=0.0)
    scan, colour = np.full(64, np.nan), np.full(64, -1, np.int64)
    loads = [0.0, 4.9, thr, 13.3, np.nan, np.inf, -20.0, 0.9 * thr, 2 * thr]
    fired = []
    for load in loads:
        brain.step(scan, colour, (0.0, 0.0), None, 0.0, load)
        fired.append(brain.activity(0).loaded)
    assert fired == [False, False, True, True, False, False, False, False, True]
    cb = CompiledBrain(brain)
    at = int(cb.bi[BI_EXT]) + brain.sim.built.pop_slices["load"].start
    for load in loads:
        encode(cb.fb, cb.bi, cb.bf, cb.search, cb.in_fov, cb.offset, cb.stats, cb.drive, scan,
               colour, 0.0, 0.0, 0.0, cb.anchor, load)  # fmt: skip
        assert cb.fb[at] == brain.port_values(scan, colour, (0.0, 0.0), load=load)["load"]
    off = Brain(Connectome(replace(cfg, motor=replace(cfg.motor, load_threshold=None))))
    assert "load" not in off.sim.built.pop_slices  # the network before report v12
    off.reset(heading_deg=0.0)
    off.step(scan, colour, (0.0, 0.0), None, 0.0, 1e6)
    assert not off.activity(0).loaded
    cb = CompiledBrain(off)  # and the compiled encoder writes no load port there
    before = cb.fb.copy()
    encode(cb.fb, cb.bi, cb.bf, cb.search, cb.in_fov, cb.offset, cb.stats, cb.drive, scan,
           colour, 0.0, 0.0, 0.0, cb.anchor, 1e6)  # fmt: skip
    ext = int(cb.bi[BI_EXT])
    assert np.array_equal(cb.fb[ext + off.sim.built.pop_slices["lmc"].start :],
                          before[ext + off.sim.built.pop_slices["lmc"].start :])  # fmt: skip


def test_the_load_threshold_is_newtons_null_or_auto():
    """``motor.load_threshold`` from a config file: newtons, null or ``auto``; anything
    else is refused naming the field."""
    from gridbot.connectome import ConnectomeConfig

    def motor(value):
        return ConnectomeConfig.from_dict({"motor": {"load_threshold": value}}).motor

    assert not motor("auto").load_cell and not motor(None).load_cell and motor(8).load_cell
    for bad in ("often", -1.0, 0.0):
        with pytest.raises(ValidationError, match="MotorConfig.load_threshold"):
            motor(bad)
