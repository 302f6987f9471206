"""Test 2: 200 m of exact odometry; the 3 GC layers decode the position within one cell."""

import numpy as np
import pytest

from gridbot.connectome import Brain, Connectome, decode
from gridbot.connectome.synthetic import integrate, segments_odometry
from gridbot.seeding import derive


def _random_walk(rng, length: float, box=(0.0, 0.0, 4.0, 3.0)):
    """Segments (whole-degree turn, run) that stay inside ``box``."""
    x, y, h = 2.0, 1.5, 90.0
    segs, total = [], 0.0
    while total < length:
        turn = float(rng.integers(-180, 181))
        nh = np.deg2rad(h + turn)
        dx, dy = np.cos(nh), np.sin(nh)
        lim = []
        for p, d, lo, hi in ((x, dx, box[0], box[2]), (y, dy, box[1], box[3])):
            if d > 1e-9:
                lim.append((hi - 0.1 - p) / d)
            elif d < -1e-9:
                lim.append((lo + 0.1 - p) / d)
        run = float(rng.uniform(0.2, 1.0) * min(lim))
        segs.append((turn, run))
        x, y, h, total = x + run * dx, y + run * dy, h + turn, total + run
    return segs


def test_200_m_path_integration(brain, drive):
    conn = brain.conn
    rng = derive(2, "tests", "position")
    segs = _random_walk(rng, 200.0)
    vs, ws = segments_odometry(segs, dt=conn.config.dt, v=0.25, turn_deg_per_tick=0.5)
    start = (2.0, 1.5, 90.0)
    truth = integrate(start, vs, ws, dt=conn.config.dt)
    assert vs.sum() * conn.config.dt >= 200.0
    brain.reset(heading_deg=start[2], position=start[:2])
    errs = []
    for lo in range(0, len(vs), 5000):
        drive(brain, vs[lo : lo + 5000], ws[lo : lo + 5000])
        k = min(lo + 5000, len(vs)) - 1
        errs.append(np.hypot(*(brain.position() - truth[k, :2])))
    print(f"position error: final {errs[-1] * 100:.3f} cm, max {max(errs) * 100:.3f} cm")
    assert brain.stats.speed_clipped == 0
    assert errs[-1] <= conn.gc_width[0]  # one finest GC cell (2.5 cm)
    assert max(errs) <= conn.gc_width[0]
    # the GC bumps are still intact discs of the calibrated size
    for name in conn.gc_layers:
        assert brain.spikes(name).sum() == len(conn.disc)


def test_code_is_unique_over_the_stated_range(conn):
    R = conn.unique_range()
    assert R >= 30.0  # worlds up to 30 m (the gate module: 35 m)
    x = np.arange(-R / 2 + 0.02, R / 2 - 0.02, 0.001)  # the code is periodic in R
    cells = np.stack([np.floor(x / w + 0.5).astype(int) % n
                      for w, n in zip(conn.gc_width, conn.n_sides, strict=True)], 1)  # fmt: skip
    code = cells @ np.cumprod(np.r_[1, conn.n_sides[:-1]])
    order = np.argsort(code, kind="stable")
    sc, sx = code[order], x[order]
    starts = np.flatnonzero(np.r_[True, sc[1:] != sc[:-1]])
    ends = np.r_[starts[1:], sc.size]
    for a, b in zip(starts, ends, strict=True):  # every code word: one interval, <= 1 cell
        xs = np.sort(sx[a:b])
        assert np.all(np.diff(xs) < 0.0015), f"code {sc[a]} occurs in two places"
        assert xs[-1] - xs[0] <= conn.gc_width[0] + 1e-9
    # and the decoder inverts it: phases of a position -> the position
    for p in (-16.9, -8.2, -3.3, -1.234, 0.0, 2.5, 3.4, 11.7, 17.2):
        ph = np.array([[p / w, p / w] for w in conn.gc_width]) % conn.n_sides[:, None]
        assert np.allclose(decode.combine_phases(conn, ph), [p, p], atol=1e-9)


def test_calibration_on_cell_boundaries_is_stable(brain, drive):
    # y = 0.25 is a cell boundary of the 0.1 m-wide cells, 0.5 deg one of the HDC cells
    brain.reset(heading_deg=0.5, position=(0.0125, 0.25))
    n = 0
    for _ in range(200):
        drive(brain, [0.0], [0.0])
        n += brain.spikes("gc_vx").sum() + brain.spikes("gc_vy").sum() + brain.spikes("rot").sum()
    assert n == 0, "a counter pair fires while the robot stands still"
    assert np.hypot(*(brain.position() - [0.0125, 0.25])) < 1e-9
    assert abs(brain.heading_deg() - 0.5) < 1e-6


def test_decode_window_follows_decode_centre(brain, drive):
    # start near the bottom of a 5 m tall world; decode around the world's centre
    brain.reset(heading_deg=90.0, position=(0.0, 0.3), decode_centre=(0.0, 2.5))
    drive(brain, np.full(1800, 0.25), np.zeros(1800))  # 4.5 m north: y = 4.8
    assert np.allclose(brain.position(), [0.0, 4.8], atol=0.01)
    import pytest

    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match="outside the decoding window"):
        brain.reset(heading_deg=0.0, position=(0.0, 0.3), decode_centre=(0.0, 20.0))


def test_zero_mean_speed_noise_does_not_drift(brain, drive):
    """Noisy odometry while turning in place: the signed speed pair counts backward
    noise too, so the decoded position follows the integral of the noisy v exactly."""
    from gridbot.seeding import derive as _derive

    rng = _derive(3, "tests", "noise")
    dt = brain.conn.config.dt
    n = 3000
    vs = rng.normal(0.0, 0.03, n)
    ws = np.full(n, np.deg2rad(0.5) / dt)
    brain.reset(heading_deg=0.0, position=(1.0, 1.0))
    drive(brain, vs, ws)
    truth = integrate((1.0, 1.0, 0.0), vs, ws, dt=dt)[-1, :2]
    assert brain.stats.speed_negative > n / 3 and brain.stats.speed_clipped == 0
    assert np.hypot(*(brain.position() - truth)) < brain.conn.config.odometry.distance_per_spike


@pytest.mark.parametrize("heading", [0.3, -0.2, 45.45, 179.9, 270.05])
def test_sub_degree_heading_reaches_the_velocity_integrators(heading):
    """Driving 4 m straight at a heading between two HDC cells: with the fine latches
    (``fine_steps`` 8, the default, or 32) the sideways error is that of half a fine step,
    not of the rounding."""
    errs = {}
    for k in (1, 8, 32):
        conn = Connectome({"head_direction": {"fine_steps": k}})
        brain = Brain(conn, backend="numba", seed=0)
        h = np.deg2rad(heading)
        brain.reset(heading_deg=heading, position=(0.0, 0.0),
                    decode_centre=(2 * np.cos(h), 2 * np.sin(h)))  # fmt: skip
        zero, blind, none = np.zeros(brain.n_sdc), np.full(64, np.nan), np.full(64, -1)
        for _ in range(2000):  # 0.2 m/s for 20 s
            brain.step(blind, none, (0.2, 0.0), zero, 0.0)
        truth = 4.0 * np.array([np.cos(h), np.sin(h)])
        d = brain.position() - truth
        errs[k] = abs(-d[0] * np.sin(h) + d[1] * np.cos(h))  # sideways
    rounding = 4.0 * abs(np.deg2rad(heading - np.round(heading)))
    assert errs[1] == pytest.approx(rounding, abs=0.004)
    assert errs[8] <= 4.0 * np.deg2rad(1 / 16) + 0.004  # half a fine step, + one GC cell/6
    assert errs[32] <= 4.0 * np.deg2rad(1 / 64) + 0.004


def test_a_tracked_decode_reads_the_path_unwrapped(brain, drive):
    """The GC code repeats every unique_range(): a fixed decoding window reads an
    estimate that leaves it 7 m off (the wheel seed-3 run's 6.5 m "error" while seeing,
    whose own dead reckoning was 1.3 m off); ``position(track=True)``, as a run's
    recording decodes, follows the estimate and reads it unwrapped."""
    conn = brain.conn
    half = conn.unique_range() / 2
    start = (half - 0.3, 0.0)
    vs = np.full(int(0.6 / (0.25 * conn.config.dt)), 0.25)  # 0.6 m east: past the window
    ws = np.zeros_like(vs)
    ends = {}
    for track in (False, True):
        brain.reset(heading_deg=0.0, position=start, decode_centre=(0.0, 0.0))
        for lo in range(0, len(vs), 20):  # a decode every 5 cm
            drive(brain, vs[lo : lo + 20], ws[lo : lo + 20])
            xy = brain.position(track=track)
        ends[track] = xy
    truth = start[0] + vs.sum() * conn.config.dt
    assert abs(ends[True][0] - truth) <= conn.gc_width[0]
    assert abs(ends[False][0] - (truth - conn.unique_range())) <= conn.gc_width[0]
    assert brain.centre == (float(ends[True][0]), float(ends[True][1]))


def test_a_module_on_its_own_torus_size_decodes_over_35_m():
    """``grid.n_side`` per module: a 35 m module on a 20 x 20 torus (1.75 m cells) beside
    the four 10 x 10 ones widens the decoder's unique range to 35 m; the phases of a
    position decode to it anywhere in that range, and a closed path integrates on every
    module (each bump an intact disc on its own torus)."""
    from gridbot.connectome import ConnectomeConfig

    cfg = ConnectomeConfig.from_dict({
        "grid": {"spacings": [0.25, 0.7, 1.0, 7.0, 35.0], "n_side": [10, 10, 10, 10, 20]},
        "place": {"layer_weights": [0.0, 0.2, 0.2, 0.6, 0.0]},
    })  # fmt: skip
    conn = Connectome(cfg)
    assert conn.n_sides.tolist() == [10, 10, 10, 10, 20]
    assert conn.unique_range() == pytest.approx(35.0) and conn.gc_width[-1] == 1.75
    assert conn.network.populations["gc4"].size == 400
    for p in (-17.2, -9.01, -3.3, 0.0, 6.99, 13.4, 17.3):
        ph = np.array([[p / w, p / w] for w in conn.gc_width]) % conn.n_sides[:, None]
        assert np.allclose(decode.combine_phases(conn, ph), [p, p], atol=1e-9), p
    brain = Brain(conn)
    brain.reset(heading_deg=0.0, position=(1.0, 1.0))
    vs, ws = segments_odometry([(0.0, 3.0), (90.0, 2.0)], dt=cfg.dt, v=0.25,
                               turn_deg_per_tick=0.5)  # fmt: skip
    truth = integrate((1.0, 1.0, 0.0), vs, ws, dt=cfg.dt)
    for v, w in zip(vs, ws, strict=True):
        brain.step(
            np.full(len(brain.encoder.ray_angles_deg), np.nan),
            np.full(len(brain.encoder.ray_angles_deg), -1),
            (v, w),
            np.zeros(8),
            0.0,
        )
    assert np.hypot(*(brain.position() - truth[-1, :2])) <= conn.gc_width[0]
    for name in conn.gc_layers:
        assert brain.spikes(name).sum() == len(conn.disc)


def test_a_torus_side_per_module_must_match_the_spacings():
    from gridbot.connectome import ConnectomeConfig
    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match=r"GridConfig.n_side: 2 torus sides for 5 spacings"):
        ConnectomeConfig.from_dict({"grid": {"n_side": [10, 20]}})
    with pytest.raises(ValidationError, match=r"GridConfig.n_side: must be >= 3"):
        ConnectomeConfig.from_dict({"grid": {"n_side": [10, 10, 2, 10]}})
