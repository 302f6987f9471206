"""Test 4: PC recruitment on a lawn-mower path over a 4 m x 3 m room."""

import numpy as np

from gridbot.connectome import Brain, Connectome, decode
from gridbot.connectome.synthetic import Box, integrate, lawnmower, segments_odometry


def _run(brain, box, spacing=0.5, margin=0.2, recruit_open=True):
    start, segs = lawnmower(box, spacing=spacing, margin=margin)
    vs, ws = segments_odometry(segs, dt=brain.conn.config.dt, v=0.2)
    poses = integrate(start, vs, ws, dt=brain.conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    angles = brain.encoder.ray_angles_deg
    near_edge = brain.conn.config.sensory.band_edges[1]
    zero = np.zeros(brain.n_sdc)
    log = []
    pc_prev = False
    for k in range(len(vs)):
        scan, colour = box.scan(poses[k], angles)
        border = bool(np.any(np.isfinite(scan) & (scan < near_edge)))
        rec = 1.0 if recruit_open and box.wall_distance(poses[k, :2])[0] > 0.45 else 0.0
        brain.step(scan, colour, (vs[k], ws[k]), zero, rec)
        log.append((border, pc_prev, int(brain.spikes("pc").sum())))
        pc_prev = bool(brain.spikes("pc").any())
    return np.array(log), poses


def test_recruitment_one_at_a_time_typed_single_blobs():
    conn = Connectome({"place": {"n_cells": 2000}})
    brain = Brain(conn, backend="numba", seed=0)
    box = Box()
    log, poses = _run(brain, box)
    rec = brain.recruitment
    ticks = np.array([e[0] for e in rec.events])
    assert len(rec.events) > 50 and rec.n_pc0 > 0 and rec.n_pc1 > 0
    assert np.unique(ticks).size == ticks.size, "two PCs recruited in one tick"
    # the log shifts by one: events store the tick index of sim ticks after reset
    k = ticks - 1
    types = np.array([e[2] for e in rec.events])
    assert np.all(log[k[types == 0], 0]), "a PC0 was recruited without border drive"
    assert not np.any(log[k, 1]), "a PC was recruited while another PC fired"
    # the weights agree with the log: one recruited PC per event, typed as logged
    t = decode.pc_types(conn, brain.sim)
    pcs = np.array([e[1] for e in rec.events])
    assert np.count_nonzero(t >= 0) == len(rec.events)
    assert np.array_equal(t[pcs], types)
    assert np.array_equal(brain.pc_types, t)
    xs, ys = np.arange(0.0, 4.0, 0.01), np.arange(0.0, 3.0, 0.01)
    f = decode.place_fields(conn, brain.sim, xs, ys)
    print(
        f"recruited PC0 {rec.n_pc0}, PC1 {rec.n_pc1}; field area PC0 "
        f"{np.median(f['area'][f['type'] == 0]) * 1e4:.0f} cm², PC1 "
        f"{np.median(f['area'][f['type'] == 1]) * 1e4:.0f} cm²; blobs max {f['blobs'].max()}"
    )
    assert np.all(f["blobs"] <= 1), f"fields with several blobs: {np.sum(f['blobs'] > 1)}"
    # a field narrower than the 1 cm analysis grid shows no blob at all; few do
    assert np.mean(f["blobs"] == 1) >= 0.9
    assert np.median(f["area"][f["type"] == 1]) >= np.median(f["area"][f["type"] == 0])


def test_running_out_of_pcs_is_reported():
    conn = Connectome({"place": {"n_cells": 20}})
    brain = Brain(conn, backend="numba", seed=0)
    _run(brain, Box(0, 0, 2.0, 1.5), spacing=0.5)
    assert len(brain.recruitment.events) == 20
    assert brain.recruitment.exhausted > 0
    assert np.count_nonzero(decode.pc_types(conn, brain.sim) >= 0) == 20
