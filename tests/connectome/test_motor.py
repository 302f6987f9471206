"""Test 6: motor cells follow the shortest-rotation rule for every heading and direction."""

import numpy as np

from gridbot.connectome.motor import AMC_CCW, AMC_CW
from gridbot.seeding import derive

BLIND = np.full(64, np.nan)
NONE = np.full(64, -1)


def test_every_heading_and_direction(brain):
    conn = brain.conn
    sdc_deg = conn.sdc_deg
    zero = np.zeros(brain.n_sdc)
    bad = []
    for h in range(360):
        brain.reset(heading_deg=float(h))
        for s in range(sdc_deg.size):
            for _ in range(2):  # without drive the SDC lets go at once
                brain.step(BLIND, NONE, (0.0, 0.0), zero, 0.0)
            assert not brain.spikes("sdc").any()
            brain.motor_trace = np.zeros(3)
            drive = 1.5 * np.eye(sdc_deg.size)[s]  # the decision module's one-hot drive
            for _ in range(40):
                v, w = brain.step(BLIND, NONE, (0.0, 0.0), drive, 0.0)
                if brain.spikes("sdc")[s]:
                    break
            for _ in range(3):
                v, w = brain.step(BLIND, NONE, (0.0, 0.0), drive, 0.0)
            assert np.flatnonzero(brain.spikes("sdc")).tolist() == [s]
            hb = (h + 5) // 10 % 36  # the 10-degree bin holding the heading
            # shortest rotation from the bin (the cells' resolution), CCW positive; it is
            # the true shortest rotation except within 5 degrees of a half turn
            d = (sdc_deg[s] - hb * 10 + 180) % 360 - 180
            true_d = (sdc_deg[s] - h + 180) % 360 - 180
            if abs(true_d) < 175 and not -5 <= d < 5:
                assert np.sign(d) == np.sign(true_d)
            aligned = -5 <= (sdc_deg[s] - hb * 10 + 180) % 360 - 180 < 5
            amc = brain.spikes("amc")
            sector = ((h + 22.5) // 45) % 8
            want = {
                "ccw": (not aligned) and (d > 0 or d == -180),
                "cw": (not aligned) and d < 0 and d != -180,
                "lmc": sector == s,
            }
            got = {"ccw": bool(amc[AMC_CCW]), "cw": bool(amc[AMC_CW]),
                   "lmc": bool(brain.spikes("lmc")[0])}  # fmt: skip
            signs_ok = (v > 0) == want["lmc"] and np.sign(w) == int(want["ccw"]) - int(want["cw"])
            if got != want or not signs_ok:
                bad.append((h, s, got, want, v, w))
    assert not bad, bad[:5]


def _winner_after(brain, drive, ticks, scan=BLIND):
    seen = []
    for _ in range(ticks):
        brain.step(scan, NONE, (0.0, 0.0), drive, 0.0)
        seen.append(np.flatnonzero(brain.spikes("sdc")).tolist())
    return seen


def test_wta_highest_unblocked_drive_wins(brain):
    rng = derive(5, "tests", "wta")
    for _ in range(20):  # ranked drives 0.05 apart, the decision module's graded form
        order = rng.permutation(8)
        drive = np.zeros(8)
        drive[order] = 1.0 - 0.05 * np.arange(8)
        brain.reset(heading_deg=0.0)
        seen = _winner_after(brain, drive, 100)
        assert all(s == [order[0]] for s in seen[-40:]), (order, seen)
    brain.reset(heading_deg=0.0)
    drive = np.array([0.9, 0.2, 0.6, 0.1, 0.0, 0.3, 0.7, 0.8])
    assert _winner_after(brain, drive, 80)[-1] == [0]
    # a near wall straight ahead (heading 0) fires BC 0 and blocks direction 0
    scan = np.full(64, np.inf)
    scan[25:39] = 0.2
    seen = _winner_after(brain, drive, 60, scan)
    assert brain.spikes("bc")[0]
    assert seen[0] == [] and all(0 not in s for s in seen)  # the blocked winner never fires
    assert all(s == [7] for s in seen[-20:])  # the best unblocked one wins
    assert not any(_winner_after(brain, np.zeros(8), 50)[1:])  # no drive, no step


def test_a_narrow_lmc_window_drives_only_near_the_desired_direction():
    import pytest

    from gridbot.connectome import Brain, Connectome
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.connectome.motor import lmc_window
    from gridbot.connectome.sensory import sector_members
    from gridbot.errors import ValidationError

    for default in (None, 45.0):  # None: one sector, whatever the number of directions
        assert np.array_equal(lmc_window(360, 8, default), sector_members(360, 8))
    assert np.array_equal(lmc_window(360, 12, None), sector_members(360, 12))
    with pytest.raises(ValidationError, match="lmc_window_deg.*at least 20"):
        ConnectomeConfig.from_dict({"motor": {"lmc_window_deg": 15}})
    with pytest.raises(ValidationError, match="lmc_window_deg.*at most 45"):
        lmc_window(360, 8, 60.0)
    brain = Brain(Connectome(ConnectomeConfig.from_dict({"motor": {"lmc_window_deg": 20}})),
                  backend="numba", seed=0)  # fmt: skip
    zero, bad = np.zeros(brain.n_sdc), []
    for s in (0, 1):  # 0° (a bin centre) and 45° (a bin edge)
        for off in range(-30, 31, 3):
            h = (45 * s + off) % 360
            brain.reset(heading_deg=float(h))
            for _ in range(2):
                brain.step(BLIND, NONE, (0.0, 0.0), zero, 0.0)
            drive = 1.5 * np.eye(brain.n_sdc)[s]
            for _ in range(45):
                brain.step(BLIND, NONE, (0.0, 0.0), drive, 0.0)
            lmc = bool(brain.spikes("lmc")[0])
            if lmc != (-10 <= off < 10):
                bad.append((s, off, lmc))
    assert not bad, bad


def test_the_blind_escape_drive_passes_the_block_of_a_wall_ahead(brain):
    """The blind strategy backs out of a place blocked all round with ``escape_drive``:
    in the shipped connectome it passes the block of every BC a wall straight ahead
    fires, where the ordinary drive does not."""
    from gridbot.experiment.decision import DRIVE, Blind

    scan = np.full(64, 0.2)  # a wall 0.2 m ahead across the whole view
    brain.reset(heading_deg=0.0)
    assert not any(_winner_after(brain, DRIVE * np.eye(8)[0], 60, scan))
    bc = np.flatnonzero(brain.spikes("bc"))
    in_window = np.abs((bc * 10.0 + 180.0) % 360.0 - 180.0) <= brain.conn.config.step.block_deg
    assert in_window.sum() >= 6  # most of the 7 BCs of the block window fire
    seen = _winner_after(brain, Blind().escape_drive * np.eye(8)[0], 60, scan)
    assert all(s == [0] for s in seen[-40:])
