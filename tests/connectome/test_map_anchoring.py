"""The anchoring's position from the fine map's cells (``anchoring.position_from: map``):
what is seen now is matched against the map one cell off each way, and the comparator's
spikes move every GC module, so an odometry error is held at a cell or two where the
walls are in view (open loop, a 4 m x 2 m box)."""

import numpy as np
import pytest

from gridbot.connectome import Brain, Connectome, decode
from gridbot.connectome.synthetic import Box, integrate, segments_odometry
from gridbot.errors import ConfigTypeError

LAP = [(0.0, 3.4), (90.0, 1.4), (90.0, 3.4), (90.0, 1.4), (90.0, 0.0)]


def _laps(cfg: dict, laps: int = 5, scale: float = 1.01) -> tuple[np.ndarray, int]:
    """Laps round the box 0.3 m from its walls, the first with exact odometry, the others
    with the forward speed read ``scale`` times too large on the eastward legs (a wheel
    that slips one way: the error grows along x, seen only as the east wall comes within
    the map's 1 m at each leg's end); the decoded position error of each tick after the first lap,
    and the comparator's spike count."""
    conn = Connectome(cfg)
    brain = Brain(conn, backend="numba", seed=0)
    box, start = Box(0.0, 0.0, 4.0, 2.0), (0.3, 0.3, 0.0)
    vs, ws = segments_odometry(LAP * laps, dt=conn.config.dt, v=0.2, turn_deg_per_tick=1.0)
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    lap = len(vs) // laps
    zero, err, spikes = np.zeros(brain.n_sdc), [], 0
    for k in range(len(vs)):
        scan, colour = box.scan(poses[k], brain.encoder.ray_angles_deg)
        east = np.cos(np.radians(poses[k][2])) > 0.9
        v = vs[k] * (scale if k >= lap and east else 1.0)
        brain.step(scan, colour, (v, ws[k]), zero, 0.0)
        if "fperr" in brain.sim.built.pop_slices:
            spikes += int(brain.spikes("fperr").sum())
        if k >= lap:
            xy = decode.position(conn, brain.sim, brain.centre)
            err.append(np.hypot(*(np.asarray(xy) - np.asarray(poses[k][:2]))))
    return np.array(err), spikes


def test_the_map_slows_the_drift_where_odometry_slips():
    """Measured 2026-12-25: uncorrected 0.139 m max (median 0.071), the map's probe with
    its default range (0.9 m) 0.092 m (0.047; sixteenth session), probing every point to
    1 m 0.067 m (imbalance 1; fourteenth), the wall memory 0.043 m: in this box of four
    axis walls seen only near the leg ends, the probe cuts the drift by a third."""
    off, _ = _laps({"anchoring": {"enabled": True, "position": False}})
    on, spikes = _laps({"anchoring": {"enabled": True, "position_from": "map"}})
    assert off.max() > 0.1  # 1 % of four 3.4 m legs, uncorrected
    assert on.max() < 0.8 * off.max() and np.median(on) < 0.8 * np.median(off)
    assert spikes > 20


def test_with_exact_odometry_the_probe_adds_no_error():
    """The frontier drag: a wall cell first seen at the far edge of the taught 1 m is
    matched before it is in the map while its neighbour on the seen side is, so a probe of
    every point taught pushes the estimate back each time a new cell comes into view.
    Measured 2026-12-25 (sixteenth session), exact odometry: no correction 0.004 m, the
    probe to 1 m 0.020 m on 500 spikes, the default (0.9 m) 0.005 m on 48."""
    off, _ = _laps({"anchoring": {"enabled": True, "position": False}}, scale=1.0)
    on, spikes = _laps({"anchoring": {"enabled": True, "position_from": "map"}}, scale=1.0)
    assert off.max() < 0.01  # the decoder's own error
    assert on.max() < 0.01 and spikes < 200


def test_the_map_is_built_without_its_recall_and_settings_are_checked():
    conn = Connectome({"anchoring": {"enabled": True, "position_from": "map"}})
    pops = conn.network.populations
    assert {"fperr", "fteach", "fwp", "fread"} <= set(pops) and "fbc" not in pops
    assert "perr_x" not in pops and "fclear" not in pops  # no wall memory, no carving
    assert conn.layers["fine_map"].paper.startswith("fine map, probed by the anchoring")
    recall = Connectome({"fine_map": {"enabled": True}}).layers["fine_map"]
    assert recall.paper.startswith("fine recalled map")
    assert "fperr" not in Connectome({"anchoring": {"enabled": True}}).network.populations
    with pytest.raises(ConfigTypeError, match="position_from"):
        Connectome({"anchoring": {"enabled": True, "position_from": "maps"}})


def test_the_probe_matches_only_the_points_nearer_than_its_range():
    """``map_probe_range_m`` below the teach range: a window ``fprobe`` holding the teach
    table's cells of the range bins whose centre is nearer, the others left out; at or
    beyond it the probe reads the teach window itself."""
    from gridbot.connectome import fine_map as fm

    conn = Connectome({"anchoring": {"enabled": True, "position_from": "map",
                                     "map_probe_range_m": 0.6}})  # fmt: skip
    cfg, n_k = conn.config, fm.wall_point_bins(conn.config)
    table, _ = fm.teach_table(cfg)
    probe = fm.probe_table(cfg, table)
    near = (np.arange(n_k) + 0.5) * cfg.fine_map.cell_m < 0.6
    t, p = table.reshape(table.shape[0], -1, n_k), probe.reshape(table.shape[0], -1, n_k)
    assert near.sum() == 24 and (p[:, :, near] == t[:, :, near]).all()
    assert (p[:, :, ~near] == -1).all()
    assert "fprobe_from_fwp" in conn.network.conjunctions
    full = Connectome({"anchoring": {"enabled": True, "position_from": "map",
                                     "map_probe_range_m": 1.0}})  # fmt: skip
    assert "fprobe" not in full.network.populations
