"""The compiled strategies decide exactly as the Python ones (same drives, recruitment,
state and random draws) on long random activity sequences."""

import numpy as np
import pytest

from gridbot.connectome import Activity
from gridbot.experiment import compiled_decision as cd
from gridbot.experiment.decision import make_strategy


def _activities(seed: int, n_ticks: int, n: int):
    """Random but sticky activity: runs of SDC silence, PCs on and off, BC bursts."""
    rng = np.random.default_rng(seed)
    flags = np.zeros(8, np.int64)
    sdc = np.zeros(n, bool)
    bc = np.zeros(36, bool)
    for t in range(n_ticks):
        if rng.random() < 0.05:
            flags = (rng.random(8) < [0.5, 0.3, 0.02, 0.2, 0.6, 0.1, 0.1, 0.5]).astype(np.int64)
        if rng.random() < 0.1:
            sdc[:] = rng.random(n) < 0.3
        if rng.random() < 0.1:
            bc[:] = rng.random(36) < 0.15
        yield t, flags.copy(), sdc.copy(), bc.copy(), float(rng.uniform(0, 360))


@pytest.mark.parametrize("name, vision, n, params", [
    ("wall_follow", True, 8, {}),
    ("wall_follow", False, 8, {"adapt_after": 300, "adapt_min": 5}),
    ("explore", True, 8, {"recruit_every": 7, "mean_run_ticks": 50.0}),
    ("blind", False, 8, {"mean_run_ticks": 60.0, "outside_ticks": 15}),
    ("blind", False, 16, {"away_steps": 3, "stall_ticks": 4}),
])  # fmt: skip
def test_compiled_strategy_matches_python(name, vision, n, params):
    py = make_strategy(name, 11, vision, params, n_directions=n)
    co = make_strategy(name, 11, vision, params, n_directions=n)
    kind, p, st = cd.kind_of(co), cd.params(co), cd.to_arrays(co)
    drive, clear, scratch = np.zeros(n), np.zeros(n), np.zeros((3, n), np.int64)
    changes = 0
    last = None
    for t, f, sdc, bc, h in _activities(5, 6000, n):
        act = Activity(tick=t, sdc=sdc, bc=bc, pc0_active=bool(f[0]), pc1_active=bool(f[1]),
                       pc_recruited=bool(f[2]), border_near=bool(f[3]), lmc=bool(f[4]),
                       near_left=bool(f[5]), near_right=bool(f[6]), moved=bool(f[7]),
                       heading=lambda h=h: h)  # fmt: skip
        want = py.decide(act)
        rec = cd.decide(kind, p, st, co.rng, f, sdc, bc, h, t, drive, clear, scratch)
        assert np.array_equal(drive, want.drive), t
        assert rec == want.recruit, t
        changes += last is not None and int(np.argmax(drive)) != last
        last = int(np.argmax(drive))
    assert changes > 20  # the sequence exercised the strategy's turns
    cd.from_arrays(co, st)
    assert co.state == py.state
    assert co.rng.bit_generator.state == py.rng.bit_generator.state


def test_numba_draws_equal_numpy():
    assert cd.check_draws()
