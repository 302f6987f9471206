"""The gate: a 35 m GC module that vetoes place cells away from where they were learned,
so the place code is unique over 35 m (worlds up to 30 m) without changing the score."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.connectome import Brain, Connectome, ConnectomeConfig, decode
from gridbot.connectome.synthetic import Box, integrate, lawnmower, segments_odometry


def _map_a_30_m_square(conn: Connectome) -> tuple[Brain, dict, np.ndarray]:
    """Drive the network open loop along a lawn-mower (rows 3 m apart) over an open
    30 m x 30 m room, recruiting as the closed loop does; returns the brain, each learned
    PC's learning point (the true pose of its recruitment tick) and the poses."""
    brain = Brain(conn, seed=0)
    box = Box(0.0, 0.0, 30.0, 30.0)
    start, segs = lawnmower(box, spacing=3.0, margin=0.3)
    vs, ws = segments_odometry(segs, dt=conn.config.dt, v=0.25)
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2], decode_centre=(15.0, 15.0))
    angles = brain.encoder.ray_angles_deg
    for k in range(len(vs)):
        scan, colour = box.scan(poses[k], angles)
        recruit = 1.0 if box.wall_distance(poses[k][:2])[0] > 0.5 else 0.0
        drive = np.cos(np.deg2rad(conn.sdc_deg - poses[k][2])).clip(0, None)
        brain.step(scan, colour, (vs[k], ws[k]), drive, recruit)
    learned = {int(pc): poses[int(t)][:2] for t, pc, _ in brain.recruitment.events}
    return brain, learned, poses


def _farthest_firing(conn: Connectome, brain: Brain, learned: dict) -> np.ndarray:
    """Per learned PC, the farthest point of a 10 cm grid over the room where it fires
    (its GC current and the gate, ``decode.pc_firing``) from its learning point."""
    xs = np.arange(0.05, 30.0, 0.1)
    gx, gy = np.meshgrid(xs, xs)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    cells = np.array(sorted(learned))
    out = np.zeros(cells.size)
    for lo in range(0, cells.size, 100):
        part = cells[lo : lo + 100]
        fire = decode.pc_firing(conn, brain.sim, pts, part)
        for j, c in enumerate(part):
            d = np.hypot(*(pts[fire[:, j]] - learned[c]).T)
            out[lo + j] = d.max() if d.size else 0.0
    return out


def test_no_place_cell_fires_more_than_2_m_from_where_it_was_learned_in_a_30_m_room():
    """The default connectome (the gate on): of the 200 or more PCs a 30 m room recruits,
    none fires more than 2 m from its learning point; without the gate (the same modules,
    ``place.gate_layer: null``) the place code repeats every 7 m and every PC fires again
    far away. The decoder follows the robot over the whole room."""
    conn = Connectome()
    assert conn.place_range() == pytest.approx(35.0)
    brain, learned, poses = _map_a_30_m_square(conn)
    assert len(learned) >= 200
    far = _farthest_firing(conn, brain, learned)
    assert far.max() <= 2.0, f"{np.count_nonzero(far > 2)} PCs fire up to {far.max():.1f} m away"
    assert np.hypot(*(brain.position() - poses[-1][:2])) < 0.1
    open_gate = Connectome(ConnectomeConfig.from_dict({"place": {"gate_layer": None}}))
    assert open_gate.place_range() == pytest.approx(7.0)
    brain, learned, _ = _map_a_30_m_square(open_gate)
    far = _farthest_firing(open_gate, brain, learned)
    assert np.mean(far > 2.0) > 0.9 and far.max() > 20.0  # the 7 m copies, up to ~28 m off


def test_the_gate_must_be_a_module_of_weight_0():
    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match=r"gate_layer: module 3 counts in the place score"):
        ConnectomeConfig.from_dict({"place": {"gate_layer": 3}})
    with pytest.raises(ValidationError, match=r"gate_layer: 7 is not a GC module"):
        ConnectomeConfig.from_dict({"place": {"gate_layer": 7}})
