"""Test 6: motor cells follow the shortest-rotation rule for every heading and direction."""

import numpy as np

from gridbot.connectome.motor import AMC_CCW, AMC_CW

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
            for _ in range(4):
                brain.step(BLIND, NONE, (0.0, 0.0), zero, 0.0)
            brain.motor_trace[:] = 0.0
            drive = np.eye(sdc_deg.size)[s]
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


def test_wta_highest_unblocked_drive_wins(brain):
    brain.reset(heading_deg=0.0)
    drive = np.array([0.9, 0.2, 0.6, 0.1, 0.0, 0.3, 0.7, 0.8])
    for _ in range(12):
        brain.step(BLIND, NONE, (0.0, 0.0), drive, 0.0)
    assert np.flatnonzero(brain.spikes("sdc")).tolist() == [0]
    # a near wall straight ahead (heading 0) fires BC 0 and blocks direction 0
    scan = np.full(64, np.inf)
    scan[25:39] = 0.2
    fired = np.zeros(8, int)
    for k in range(10):
        brain.step(scan, NONE, (0.0, 0.0), drive, 0.0)
        if k >= 5:
            fired += brain.spikes("sdc")
    assert brain.spikes("bc")[0]
    assert fired.tolist() == [0, 0, 0, 0, 0, 0, 0, 5]  # the blocked winner never fires
