"""The fine recalled map (``fine_map.enabled``): its position code, the walls it learns
while seeing, the BCs it recalls blind, and nothing changed while seeing."""

from dataclasses import replace

import numpy as np
import pytest

from gridbot.connectome import Brain, Connectome, decode
from gridbot.connectome import fine_map as fm
from gridbot.connectome.synthetic import Box, integrate, segments_odometry
from gridbot.errors import ValidationError

ON = {"fine_map": {"enabled": True}}


def _drive(brain, box, poses, vs, ws, vision=True, record=("bc",)):
    zero = np.zeros(brain.n_sdc)
    out = {k: [] for k in record}
    for k in range(len(vs)):
        if vision:
            scan, colour = box.scan(poses[k], brain.encoder.ray_angles_deg)
        else:
            scan, colour = np.full(64, np.nan), np.full(64, -1)
        brain.step(scan, colour, (vs[k], ws[k]), zero, 0.0)
        for name in record:
            out[name].append(brain.spikes(name).copy())
    return {k: np.array(v) for k, v in out.items()}


def test_the_position_code_is_one_cell_per_axis_at_the_decoded_position():
    conn = Connectome(ON)
    brain = Brain(conn, backend="numba", seed=0)
    brain.reset(heading_deg=35.0, position=(-1.3, 0.7))
    scan, colour = np.full(64, np.inf), np.full(64, -1)
    off = []
    for _ in range(300):  # 0.75 m of travel: every module crosses cells
        brain.step(scan, colour, (0.25, 0.2), np.zeros(brain.n_sdc), 0.0)
        fx, fy = np.flatnonzero(brain.spikes("fx")), np.flatnonzero(brain.spikes("fy"))
        assert fx.size == 1 and fy.size == 1
        want = fm.position_cells(conn.config, decode.position(conn, brain.sim, brain.centre)[None])
        n = brain.spikes("fx").size
        off.append(max(abs((fx[0] - want[0, 0] + n // 2) % n - n // 2),
                       abs((fy[0] - want[0, 1] + n // 2) % n - n // 2)))  # fmt: skip
    assert max(off) <= 1 and np.mean(np.array(off) == 0) > 0.9  # a cell's edge: a tick apart


def test_walls_seen_are_held_and_recalled_blind_as_lines():
    """Walking along a 4 m x 2 m box's south wall (0.3 m from it) with vision, the map
    holds that wall's cells; blind, back at the start, the BCs pointing south fire and
    those pointing north (1.7 m away) do not, and the PC -> BC recall is held off."""
    conn = Connectome(ON)
    brain = Brain(conn, backend="numba", seed=0)
    box = Box(0.0, 0.0, 4.0, 2.0)
    start = (0.8, 0.3, 0.0)
    vs, ws = segments_odometry([(0.0, 2.0), (180.0, 2.0), (0.0, 0.0)], dt=conn.config.dt,
                               v=0.2, turn_deg_per_tick=1.0)  # fmt: skip
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    seen = _drive(brain, box, poses, vs, ws, vision=True, record=("bc", "fbc"))
    assert not seen["fbc"].any()  # nothing read while seeing
    g = brain.sim.built.map_block("fine_map")
    held = np.argwhere(g >= conn.config.fine_map.recall)
    centre = fm.cell_centre(conn.config, held)
    # the held cells lie on the walls the camera saw (within a cell and a half), most on
    # the south wall (y = 0) the robot walked along
    c = conn.config.fine_map.cell_m
    x, y = ((centre + 3.5) % 7.0 - 3.5).T  # the 7 m torus round the box
    on_wall = (
        (np.abs(y) <= 1.5 * c)
        | (np.abs(y - 2.0) <= 1.5 * c)
        | (np.abs(x) <= 1.5 * c)
        | (np.abs(x - 4.0) <= 1.5 * c)
    )
    assert held.shape[0] > 100 and on_wall.mean() > 0.97
    assert (np.abs(y) <= 1.5 * c).sum() > 0.5 * held.shape[0]
    # blind: along the wall again (from where the walk ended), the BCs recall it
    vs, ws = segments_odometry([(180.0, 2.0), (180.0, 2.0)], dt=conn.config.dt, v=0.2,
                               turn_deg_per_tick=1.0)  # fmt: skip
    poses = integrate(tuple(poses[-1]), vs, ws, dt=conn.config.dt)
    blind = _drive(brain, box, poses, vs, ws, vision=False, record=("bc", "fbc", "fblind"))
    assert blind["fblind"].all()
    bc_deg = conn.bc_deg
    south = np.abs(((bc_deg - 270.0) + 180) % 360 - 180) <= 30
    north = np.abs(((bc_deg - 90.0) + 180) % 360 - 180) <= 60
    assert blind["bc"][:, south].any(axis=1).mean() > 0.9
    assert not blind["bc"][:, north].any()
    recalled = decode.bc_recall(conn, brain.sim, poses[::20, :2])  # what the report scores
    assert np.array_equal(recalled, fm_recall_check(conn, brain, poses[::20, :2]))


def _box_walk_map(fine: dict):
    """The map held after the south-wall walk of the test above, as (x, y) of held cells
    on the 7 m torus round the box, and each one's distance to the nearest wall."""
    conn = Connectome({"fine_map": {"enabled": True, **fine}})
    brain = Brain(conn, backend="numba", seed=0)
    box, start = Box(0.0, 0.0, 4.0, 2.0), (0.8, 0.3, 0.0)
    vs, ws = segments_odometry([(0.0, 2.0), (180.0, 2.0), (0.0, 0.0)], dt=conn.config.dt,
                               v=0.2, turn_deg_per_tick=1.0)  # fmt: skip
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    _drive(brain, box, poses, vs, ws, vision=True, record=())
    g = brain.sim.built.map_block("fine_map")
    held = np.argwhere(g >= conn.config.fine_map.recall)
    x, y = ((fm.cell_centre(conn.config, held) + 3.5) % 7.0 - 3.5).T
    d = np.minimum.reduce([np.abs(y), np.abs(y - 2.0), np.abs(x), np.abs(x - 4.0)])
    inside = (x > 0) & (x < 4) & (y > 0) & (y < 2)
    return d, inside, g


def test_carving_clears_the_cells_the_camera_saw_through():
    """With ``carve`` the bins each ray crossed just before its wall point are cleared: the
    cells one rounding put on the free side of a wall (a cell or more from it) go, the
    wall's own cells stay."""
    cell = Connectome().config.fine_map.cell_m
    d0, in0, g0 = _box_walk_map({"carve": 0})
    d3, in3, g3 = _box_walk_map({})  # the default: carve 3, B 0.5
    stray0, stray3 = (in0 & (d0 >= cell / 2)).sum(), (in3 & (d3 >= cell / 2)).sum()
    assert stray0 >= 10 and stray3 <= 0.2 * stray0
    assert (d3 < cell / 2).sum() >= 0.85 * (d0 < cell / 2).sum()
    assert set(np.unique(g0)) <= {0.0, 1.0} and ((g3 > 0) & (g3 < 1)).any()  # B = 0.5


def test_the_carve_tables_point_at_the_cells_before_each_wall_point():
    """Table ``j`` sends the wall point of range bin ``k`` to the teach cell of bin ``k - j``
    on the same ray (same offset and head direction), none below bin 0."""
    conn = Connectome({"fine_map": {"enabled": True, "carve": 3}})
    cfg = conn.config
    table, _ = fm.teach_table(cfg)
    n_k = fm.wall_point_bins(cfg)
    tabs = fm.carve_tables(cfg, table)
    assert len(tabs) == 3 and all(t.shape == table.shape for t in tabs)
    for h, o, k in ((0, 0, 10), (123, 30, 39), (359, 58, 2)):
        for j, t in enumerate(tabs, start=1):
            want = table[h, o * n_k + k - j] if k >= j else -1
            assert t[h, o * n_k + k] == want
    names = set(conn.network.conjunctions)
    assert {"fclear_from_fwp1", "fclear_from_fwp3"} <= names and "fclear_from_fwp4" not in names


def fm_recall_check(conn, brain, pts):
    """The fine recall computed from its definition, cell by cell (for the test above)."""
    g = brain.sim.built.map_block("fine_map") >= conn.config.fine_map.recall
    members, J = fm.read_sectors(conn.config)
    n = g.shape[0]
    out = np.zeros((len(pts), members.shape[1]), bool)
    for i, c in enumerate(fm.position_cells(conn.config, pts)):
        win = np.array([g[(c[0] + ox - J) % n, (c[1] + oy - J) % n]
                        for ox in range(2 * J + 1) for oy in range(2 * J + 1)])  # fmt: skip
        out[i] = (win[:, None] * members).any(axis=0)
    return out


def test_with_vision_the_network_is_the_paper_s():
    """Seeing, the fine map only learns: every other population spikes as without it."""
    conn_off, conn_on = Connectome(), Connectome(ON)
    box = Box(0.0, 0.0, 3.0, 2.0)
    start = (1.0, 0.5, 30.0)
    vs, ws = segments_odometry([(30.0, 1.0), (120.0, 0.6)], dt=0.01, v=0.2, turn_deg_per_tick=1.0)
    poses = integrate(start, vs, ws, dt=0.01)
    names = [p for p in conn_off.network.populations]
    runs = []
    for conn in (conn_off, conn_on):
        brain = Brain(conn, backend="numba", seed=3)
        brain.reset(heading_deg=start[2], position=start[:2])
        runs.append(_drive(brain, box, poses, vs, ws, record=names))
    for name in names:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_bad_settings_are_refused():
    with pytest.raises(ValidationError, match="cell_m: must be 0.025, 0.05 or 0.1"):
        Connectome({"fine_map": {"enabled": True, "cell_m": 0.03}})
    with pytest.raises(ValidationError, match="carve"):
        Connectome({"fine_map": {"enabled": True, "carve": -1}})
    with pytest.raises(ValidationError, match="B"):
        Connectome({"fine_map": {"enabled": True, "carve": 3, "B": 0.0}})
    cfg = Connectome().config
    four = replace(cfg, grid=replace(cfg.grid, spacings=(0.25, 0.7, 2.0, 7.0, 35.0)),
                   fine_map=replace(cfg.fine_map, enabled=True))  # fmt: skip
    with pytest.raises(ValidationError, match="needs a GC module of 1 m"):
        Connectome(four)
