"""Decision strategies on synthetic activity (no network, no MuJoCo)."""

import numpy as np

from gridbot.experiment.decision import Activity, Blind, Explore


def _act(tick, *, pc=False, lmc=True, sdc_dir=None, heading=90.0):
    sdc = np.zeros(8, bool)
    if sdc_dir is not None:
        sdc[sdc_dir] = True
    return Activity(tick=tick, sdc=sdc, bc=np.zeros(36, bool), pc0_active=pc,
                    pc1_active=False, pc_recruited=False, border_near=False, lmc=lmc,
                    heading=lambda: heading)  # fmt: skip


def _dir(dec):
    assert dec.drive.max() > 0
    return int(np.argmax(dec.drive))


def test_blind_retraces_an_excursion_out_of_the_map():
    b = Blind(seed=3, outside_ticks=10, retrace=1.0)
    d0 = _dir(b.decide(_act(0, pc=True, sdc_dir=2)))
    assert d0 == 2  # keeps the current heading (90°) to start with
    t = 1
    for _ in range(5):  # inside the map
        assert _dir(b.decide(_act(t, pc=True, sdc_dir=d0))) == d0
        t += 1
    for _ in range(20):  # turning in place outside the map does not count as travel
        assert _dir(b.decide(_act(t, lmc=False, sdc_dir=d0))) == d0
        t += 1
    for _ in range(9):
        assert _dir(b.decide(_act(t, sdc_dir=d0))) == d0
        t += 1
    back = _dir(b.decide(_act(t, sdc_dir=d0)))  # 10th tick of travel outside: turn back
    assert back == (d0 + 4) % 8
    t += 1
    for _ in range(5):
        assert _dir(b.decide(_act(t, sdc_dir=back))) == back
        t += 1
    new = b.decide(_act(t, pc=True, sdc_dir=back))  # back in the map: another direction
    assert _dir(new) != d0
    assert new.recruit == 0.0


def test_blind_stops_when_a_retrace_finds_no_map():
    b = Blind(seed=1, outside_ticks=10, retrace=1.0)
    b.decide(_act(0, pc=True, sdc_dir=2))
    for t in range(1, 11):
        dec = b.decide(_act(t, sdc_dir=2))
    back = _dir(dec)
    assert back == 6
    decs = [b.decide(_act(t, sdc_dir=back)) for t in range(11, 11 + 20)]
    assert [_dir(d) for d in decs[:13]] == [
        back
    ] * 13  # budget 10 + 5 ticks from the turn-back tick
    assert all(d.drive.max() == 0 for d in decs[13:])  # lost: no drive, the robot stops
    again = b.decide(_act(40, pc=True, lmc=False))  # a PC fires again: go on
    assert again.drive.max() > 0
    wander = Blind(seed=1, outside_ticks=10, retrace=1.0, stop_when_lost=False)
    wander.decide(_act(0, pc=True, sdc_dir=2))
    for t in range(1, 11 + 20):
        dec = wander.decide(_act(t, sdc_dir=2 if t <= 10 else 6))
    assert dec.drive.max() > 0  # without stop_when_lost: a new excursion


def test_explore_recruit_drive_pulses():
    e = Explore(seed=0, recruit_every=50)
    drives = [e.decide(_act(t, sdc_dir=None)).recruit for t in range(500)]
    assert sum(r > 0 for r in drives) == 10
    assert all(r == 1.0 for t, r in enumerate(drives) if t % 50 == 0)
    assert Explore(seed=0, recruit_every=1).decide(_act(7)).recruit == 1.0  # always on
