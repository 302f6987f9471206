"""The shipped strategies (compiled rules, :mod:`gridbot.experiment.decision`) decide
exactly as the independent Python reference (``reference_strategies.py``): same drives,
recruitment, state and random draws, on long random activity sequences; and the compiled
loop's entry (``decide`` by kind) is the same rule as ``Strategy.decide``."""

import numpy as np
import pytest
import reference_strategies as ref

from gridbot.connectome import Activity
from gridbot.experiment.decision import decide, make_strategy
from gridbot.experiment.decision.base import check_draws


def _activities(seed: int, n_ticks: int, n: int, bc_rate: float = 0.15):
    """Random but sticky activity: runs of SDC silence, PCs on and off, BC bursts (each BC
    firing with ``bc_rate``: at 0.6 nearly every burst blocks all round)."""
    rng = np.random.default_rng(seed)
    load_rng = np.random.default_rng(seed + 1000)  # its own stream: the others as before
    flags = np.zeros(11, np.int64)
    sdc = np.zeros(n, bool)
    bc = np.zeros(36, bool)
    spin = 0
    for t in range(n_ticks):
        if rng.random() < 0.05:
            flags[:8] = rng.random(8) < [0.5, 0.3, 0.02, 0.2, 0.6, 0.1, 0.1, 0.5]
            flags[9] = rng.integers(-1, 12)  # the oldest PC firing (-1: none)
            flags[10] = load_rng.random() < 0.2  # the load cell (pushing against a wall)
        if rng.random() < 0.01:
            spin = int(rng.integers(-1, 2))  # turning one way for a while: laps close
        flags[8] = spin if rng.random() < 0.8 else 0
        if rng.random() < 0.1:
            sdc[:] = rng.random(n) < 0.3
        if rng.random() < 0.1:
            bc[:] = rng.random(36) < bc_rate
        yield t, flags.copy(), sdc.copy(), bc.copy(), float(rng.uniform(0, 360))


CASES = [  # (strategy, vision, n_directions, params, BC firing rate)
    ("wall_follow", True, 8, {}, 0.15),
    ("wall_follow", True, 8, {"leave_obstacles": False, "probe_after": 20}, 0.15),
    (
        "wall_follow",
        True,
        16,
        {"lap_turn_deg": 90.0, "lap_give_up_deg": 200.0, "lap_min_m": 0.3},
        0.15,
    ),
    ("wall_follow", False, 8, {"adapt_after": 300, "adapt_min": 5}, 0.15),
    ("explore", True, 8, {"recruit_every": 7, "mean_run_ticks": 50.0}, 0.15),
    ("blind", False, 8, {"mean_run_ticks": 60.0, "outside_ticks": 15}, 0.15),
    ("blind", False, 16, {"away_steps": 3, "stall_ticks": 4}, 0.15),
    ("blind", False, 8, {"outside_ticks": 5, "retrace": 1.0, "search_doublings": 1}, 0.15),
    ("blind", False, 8, {"outside_ticks": 5, "search_doublings": -1}, 0.15),
    ("blind", False, 8, {"outside_ticks": 5, "jam_ticks": 3}, 0.6),  # blocked all round
    ("blind", False, 8, {"outside_ticks": 5, "jam_ticks": 0}, 0.6),  # ... and standing
    ("blind", False, 8, {"reflex_escape": False}, 0.15),  # a blocked reversal asked plainly
]


def _activity(t, f, sdc, bc, h):
    return Activity(tick=t, sdc=sdc, bc=bc, pc0_active=bool(f[0]), pc1_active=bool(f[1]),
                    pc_recruited=bool(f[2]), border_near=bool(f[3]), lmc=bool(f[4]),
                    near_left=bool(f[5]), near_right=bool(f[6]), moved=bool(f[7]),
                    turn=int(f[8]), first_pc=int(f[9]), loaded=bool(f[10]),
                    heading=lambda h=h: h)  # fmt: skip


@pytest.mark.parametrize("name, vision, n, params, bc_rate", CASES)
def test_shipped_strategy_matches_the_python_reference(name, vision, n, params, bc_rate):
    want_s = ref.make_strategy(name, 11, vision, params, n_directions=n)
    got_s = make_strategy(name, 11, vision, params, n_directions=n)
    changes, last = 0, None
    for t, f, sdc, bc, h in _activities(5, 6000, n, bc_rate):
        act = _activity(t, f, sdc, bc, h)
        want, got = want_s.decide(act), got_s.decide(act)
        assert np.array_equal(got.drive, want.drive), t
        assert got.recruit == want.recruit, t
        changes += last is not None and int(np.argmax(got.drive)) != last
        last = int(np.argmax(got.drive))
    assert changes > 20  # the sequence exercised the strategy's turns
    if name == "wall_follow" and params.get("leave_obstacles", True):  # and closed laps
        st = got_s.state
        assert st["obstacle_laps"] > 0 and st["boundary_laps"] + st["short_laps"] > 0
    if name == "blind":  # and lost: searched, or stood with the search off
        assert (got_s.state["searches"] > 0) == (params.get("search_doublings", 4) >= 0)
        if bc_rate > 0.5:  # blocked all round: escaped, or stood with the escape off
            assert (got_s.state["jam_escapes"] > 0) == (params["jam_ticks"] > 0)
        # stall reflexes whose way back was blocked: escaped, or asked plainly with it off
        assert (got_s.state["reflex_escapes"] > 0) == params.get("reflex_escape", True)
    assert got_s.state == want_s.state
    assert got_s.rng.bit_generator.state == want_s.rng.bit_generator.state


@pytest.mark.parametrize("name, vision, n, params, bc_rate", CASES)
def test_the_compiled_loops_entry_is_the_same_rule(name, vision, n, params, bc_rate):
    """``decide(kind, ...)`` (what the compiled loop calls) on a strategy's own arrays
    steps it exactly as ``Strategy.decide``, and a checkpoint round trip of the state
    (``get_state`` / ``set_state``) continues it exactly."""
    a = make_strategy(name, 11, vision, params, n_directions=n)
    b = make_strategy(name, 11, vision, params, n_directions=n)
    drive, clear, scratch = np.zeros(n), np.zeros(n), np.zeros((3, n), np.int64)
    for t, f, sdc, bc, h in _activities(7, 3000, n, bc_rate):
        want = a.decide(_activity(t, f, sdc, bc, h))
        rec = decide(b.KIND, b.params(), b.st, b.rng, f, sdc, bc, h, t, drive, clear, scratch)
        assert np.array_equal(drive, want.drive) and rec == want.recruit, t
        if t == 1500:  # a checkpoint of b, restored into a fresh strategy
            c = make_strategy(name, 11, vision, params, n_directions=n)
            c.set_state(b.get_state())
            assert np.array_equal(c.st, b.st) and c.state == b.state
            b = c
    assert a.state == b.state and a.rng.bit_generator.state == b.rng.bit_generator.state


def test_numba_draws_equal_numpy():
    assert check_draws()
