"""Test 3: an obstacle at egocentric offset a with heading h fires ABC at h + a (±1°)."""

import numpy as np

NO_COLOUR = np.full(64, -1)


def test_abc_is_heading_plus_offset(brain):
    angles = brain.encoder.ray_angles_deg
    zero = np.zeros(brain.n_sdc)
    checked = 0
    for h in range(0, 360, 7):
        brain.reset(heading_deg=float(h))
        for ray in (0, 9, 20, 31, 32, 47, 63):
            scan = np.full(angles.size, np.inf)
            scan[ray] = 0.2
            brain.step(scan, NO_COLOUR, (0.0, 0.0), zero, 0.0)
            fired = np.flatnonzero(brain.spikes("abc"))
            want = h + angles[ray]
            assert fired.size >= 1, (h, ray)
            err = (fired - want + 180) % 360 - 180
            assert np.all(np.abs(err) <= 1.0), (h, ray, fired, want)
            checked += 1
    assert checked == 52 * 7
    # far returns do not fire ABC, and neither does blindness
    scan = np.full(angles.size, 2.0)
    brain.step(scan, NO_COLOUR, (0.0, 0.0), zero, 0.0)
    assert not brain.spikes("abc").any()
