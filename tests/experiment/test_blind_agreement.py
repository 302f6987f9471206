"""The blind-stage BC agreement kernel against a direct numpy statement of the rule."""

import numpy as np

from gridbot.experiment.scoring.tallies import _blind_agreement


def _reference(heading_deg, ray_deg, scan, near_m, bc):
    n = bc.size
    width = 360.0 / n  # bins centred on the BCs' directions
    bins = (((heading_deg + ray_deg + width / 2) % 360.0) // width).astype(np.int64) % n
    seen = np.zeros(n, bool)
    seen[bins] = True
    truth = np.zeros(n, bool)
    truth[bins[scan < near_m]] = True
    rec = bc & seen
    return int((rec & truth).sum()), int((rec & ~truth).sum()), int((~rec & truth).sum())


def test_blind_agreement_matches_the_rule():
    rng = np.random.default_rng(0)
    ray_deg = np.linspace(-30, 30, 64)
    totals = np.zeros(3, int)
    for _ in range(500):
        scan = rng.uniform(0.05, 1.5, 64)
        scan[rng.random(64) < 0.2] = np.nan
        scan[rng.random(64) < 0.1] = np.inf
        bc = rng.random(36) < 0.2
        h = rng.uniform(0, 360)
        got = _blind_agreement(h, ray_deg, scan, 0.35, bc)
        assert got == _reference(h, ray_deg, scan, 0.35, bc)
        totals += got
    assert np.all(totals > 0)  # every count was exercised


def test_a_wall_a_few_degrees_either_side_of_a_bc_is_that_bc_s():
    """Heading 90 deg, walls near at ray angles -3 and +3 deg (87 and 93 deg): both BC 9's
    (the BCs are centred on 10 d); a bin from 10 d to 10 d + 10 would split them. The ray
    at -12 deg (78 deg) sees no wall near: BC 8's bin."""
    ray_deg, scan = np.array([-3.0, 3.0, -12.0]), np.array([0.2, 0.2, 1.0])
    bc = np.zeros(36, bool)
    bc[9] = True
    assert _blind_agreement(90.0, ray_deg, scan, 0.35, bc) == (1, 0, 0)
    bc[8] = True  # a wall at 87 deg is not BC 8's
    assert _blind_agreement(90.0, ray_deg, scan, 0.35, bc) == (1, 1, 0)
