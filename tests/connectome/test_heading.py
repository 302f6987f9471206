"""Test 1: the HDC ring integrates exact rotations; excess turn rate is clipped and reported."""

import numpy as np

from gridbot.seeding import derive


def test_hundred_random_rotations(brain, drive):
    rng = derive(1, "tests", "heading")
    dt = brain.conn.config.dt
    brain.reset(heading_deg=37.0)
    true = 37.0
    total = 0.0
    errors = []
    for _ in range(100):
        angle = rng.uniform(20, 150) * rng.choice([-1, 1])
        rate = rng.uniform(0.05, 1.0)  # degrees per tick, within what the cells count
        n = int(abs(angle) / rate)
        ws = np.full(n, np.sign(angle) * np.deg2rad(rate) / dt)
        drive(brain, np.zeros(n), ws)
        true += np.rad2deg(ws.sum() * dt)
        total += abs(np.rad2deg(ws.sum() * dt))
        errors.append(abs((brain.heading_deg() - true + 180) % 360 - 180))
    assert total >= 3600, "at least 10 full turns in total"
    assert brain.stats.omega_clipped == 0
    print(f"heading error: final {errors[-1]:.2e} deg, max {max(errors):.2e} deg")
    assert errors[-1] <= 1.0
    assert max(errors) <= 1.0
    # the HDC cell alone (no sub-degree correction) is the rounded heading
    cell = np.flatnonzero(brain.spikes("hdc"))
    assert cell.size == 1
    assert abs((cell[0] - true + 180) % 360 - 180) <= 0.5 + 1e-9


def test_too_fast_rotation_is_clipped_and_counted(brain, drive):
    dt = brain.conn.config.dt
    brain.reset(heading_deg=0.0)
    omega = np.deg2rad(3.0) / dt  # 3 degrees per tick: the cells count at most 1
    drive(brain, np.zeros(30), np.full(30, omega))
    st = brain.stats
    assert st.omega_clipped == 30
    assert np.isclose(st.lost_turn_deg, 60.0)
    # what was counted is exact: true heading (90) minus what was reported lost (60)
    assert abs(brain.heading_deg() - (90.0 - st.lost_turn_deg)) < 1e-6
