"""Decision strategies on synthetic activity (no network, no MuJoCo)."""

import numpy as np

from gridbot.experiment.decision import Activity, Blind, Explore


def _act(tick, *, pc=False, lmc=True, sdc_dir=None, heading=90.0, moved=None, bc=None,
         loaded=False):  # fmt: skip
    sdc = np.zeros(8, bool)
    if sdc_dir is not None:
        sdc[sdc_dir] = True
    return Activity(tick=tick, sdc=sdc, bc=np.zeros(36, bool) if bc is None else bc,
                    pc0_active=pc, pc1_active=False, pc_recruited=False, border_near=False,
                    lmc=lmc, moved=lmc if moved is None else moved, loaded=loaded,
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


def test_blind_stops_when_a_retrace_finds_no_map_with_the_search_off():
    b = Blind(seed=1, outside_ticks=10, retrace=1.0, search_doublings=-1)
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


def _travel(b, t, d, ticks, **kw):
    """``ticks`` ticks of forward travel along ``d`` outside the map; the directions."""
    return [_dir(b.decide(_act(t + i, sdc_dir=d, **kw))) for i in range(ticks)]


def test_blind_searches_when_a_retrace_finds_no_map():
    """Lost, the robot does not stand: each excursion goes 3/8 of a turn on from the
    retrace and twice as far as the last (up to 2 ** search_doublings), until a PC fires."""
    b = Blind(seed=1, outside_ticks=10, retrace=1.0, search_doublings=2)
    b.decide(_act(0, pc=True, sdc_dir=2))
    assert _travel(b, 1, 2, 10)[-1] == 6  # the 10th tick outside: retrace
    t, back, reach = 11, 6, 10
    for k in range(1, 5):
        dirs = _travel(b, t, back, reach + 4)  # the retrace: reach + 5 ticks, this included
        out = dirs[-1]
        assert dirs[:-1] == [back] * (reach + 3) and out == (back + 3) % 8
        assert b.state["searches"] == k and b.state["mode"] == "go"
        t += reach + 4
        reach = 10 * 2 ** min(k, 2)  # twice as far, up to 2 ** 2
        dirs = _travel(b, t, out, reach)
        assert dirs[:-1] == [out] * (reach - 1) and dirs[-1] == (out + 4) % 8
        t, back = t + reach, (out + 4) % 8
    # a PC fires: the search is over, the next excursion is the first again
    b.decide(_act(t, pc=True, sdc_dir=back))
    assert b.state["mode"] == "go" and b.state["tries"] == 0


def test_blind_retraces_at_once_when_it_meets_a_wall_outside_the_map():
    """A stall (forward drive, no speed spike) outside the map is a wall the map lacks:
    the excursion is retraced from there, not driven into again."""
    b = Blind(seed=2, outside_ticks=40, retrace=1.0, stall_ticks=5)
    b.decide(_act(0, pc=True, sdc_dir=2))
    _travel(b, 1, 2, 8)  # 8 ticks out
    dirs = _travel(b, 9, 2, 5, moved=False)  # pressing: the 5th tick is the reflex
    assert dirs == [2] * 4 + [6]
    assert b.state["mode"] == "back" and b.state["back_left"] == 13 + 5 - 1
    assert b.state["reflexes"] == 1


def test_blind_backs_out_of_a_place_blocked_all_round():
    """Recalled borders blocking every step direction (a BC within block_deg of each, no
    SDC firing) for jam_ticks ticks: the robot backs out the way it came, with a drive
    above the block, for outside_ticks forward ticks; then on, not the way in. With
    jam_ticks 0 it stands blocked."""
    every = np.zeros(36, bool)
    every[::3] = True  # a BC each 30 degrees: every direction blocked
    for jam in (50, 0):
        b = Blind(seed=4, outside_ticks=10, jam_ticks=jam)
        b.decide(_act(0, pc=True, sdc_dir=3))
        for t in range(1, 6):  # forward steps along 3: the way the robot came
            b.decide(_act(t, pc=True, sdc_dir=3))
        n_jam = jam or 300  # blocked: no SDC, no forward drive
        decs = [b.decide(_act(t, pc=True, lmc=False, bc=every)) for t in range(6, 6 + n_jam)]
        assert all(d.drive.max() <= 1.5 for d in decs[:-1])
        if not jam:
            assert b.state["jam_escapes"] == 0 and decs[-1].drive.max() <= 1.5
            continue
        esc = decs[-1]
        assert _dir(esc) == 7 and esc.drive.max() == b.escape_drive  # back the way it came
        assert b.state["mode"] == "escape" and b.state["jam_escapes"] == 1
        t = 6 + n_jam
        dirs = [_dir(b.decide(_act(t + i, pc=True, sdc_dir=7, bc=every))) for i in range(10)]
        assert dirs[:9] == [7] * 9 and dirs[9] != 3  # 10 forward ticks back, then on
        assert b.state["mode"] == "go"


def test_a_stall_reflex_whose_way_back_is_blocked_escapes():
    """Pressing a wall the map lacks (inside the map) with a recalled border behind: the
    reflex backs out along the way it came with the escape drive (above the block) for
    outside_ticks forward ticks, then goes on, not into the wall. With reflex_escape off it
    asks the blocked reversal with the plain drive (the rule before report v13)."""
    behind = np.zeros(36, bool)
    behind[27] = True  # a recalled border at 270 degrees: south, behind a robot going north
    for escape in (True, False):
        b = Blind(seed=5, outside_ticks=10, stall_ticks=4, reflex_escape=escape)
        b.decide(_act(0, pc=True, sdc_dir=2))
        decs = [b.decide(_act(t, pc=True, sdc_dir=2, moved=False, bc=behind))
                for t in range(1, 5)]  # fmt: skip
        assert b.state["reflexes"] == 1 and _dir(decs[-1]) == 6  # the reversal: south
        if not escape:
            assert decs[-1].drive.max() == 1.5 and b.state["reflex_escapes"] == 0
            continue
        assert decs[-1].drive.max() == b.escape_drive
        assert b.state["mode"] == "reflex" and b.state["reflex_escapes"] == 1
        dirs = [_dir(b.decide(_act(t, pc=True, sdc_dir=6, bc=behind))) for t in range(5, 15)]
        # 10 forward ticks back, then on away from the wall met (north): within 90° of south
        assert dirs[:9] == [6] * 9 and dirs[9] in (4, 5, 7, 0)
        assert b.state["mode"] == "go"
    free = Blind(seed=5, outside_ticks=10, stall_ticks=4)  # the way back open: plain
    free.decide(_act(0, pc=True, sdc_dir=2))
    decs = [free.decide(_act(t, pc=True, sdc_dir=2, moved=False)) for t in range(1, 5)]
    assert _dir(decs[-1]) == 6 and decs[-1].drive.max() == 1.5
    assert free.state["reflex_escapes"] == 0 and free.state["mode"] == "go"


def test_a_wall_the_reflex_felt_is_avoided_for_felt_ticks():
    """After a stall reflex the wall felt (the step direction of the last forward step)
    counts as a recalled border for felt_ticks forward ticks: a new direction is not
    picked within avoid_deg of it. With felt_ticks 0 it is forgotten at once."""
    for felt in (400, 0):
        picked = []
        for seed in range(30):
            b = Blind(seed=seed, stall_ticks=3, mean_run_ticks=2.0, felt_ticks=felt)
            b.decide(_act(0, pc=True, sdc_dir=0))  # going east, heading 0
            for t in range(1, 4):  # pressing a wall to the east: the 3rd tick is the reflex
                b.decide(_act(t, pc=True, sdc_dir=0, moved=False, heading=0.0))
            assert b.state["reflexes"] == 1
            assert (b.state["felt"], b.state["felt_left"]) == (0, felt)
            for t in range(4, 40):  # runs of ~2 ticks: many new directions, none blocked
                picked.append(_dir(b.decide(_act(t, pc=True, sdc_dir=None, lmc=False))))
        near_east = sum(d == 0 for d in picked)  # 1 and 7 are avoid_deg (45) from it
        if felt:
            assert near_east == 0  # never nearer the wall felt than avoid_deg
        else:
            assert near_east > 0
    b = Blind(seed=1, stall_ticks=3, felt_ticks=5)
    b.decide(_act(0, pc=True, sdc_dir=0))
    for t in range(1, 4):
        b.decide(_act(t, pc=True, sdc_dir=0, moved=False))
    for t in range(4, 9):  # 5 forward ticks: the felt wall is forgotten
        b.decide(_act(t, pc=True, sdc_dir=4))
    assert b.state["felt_left"] == 0


def test_explore_recruit_drive_pulses():
    e = Explore(seed=0, recruit_every=50)
    drives = [e.decide(_act(t, sdc_dir=None)).recruit for t in range(500)]
    assert sum(r > 0 for r in drives) == 10
    assert all(r == 1.0 for t, r in enumerate(drives) if t % 50 == 0)
    assert Explore(seed=0, recruit_every=1).decide(_act(7)).recruit == 1.0  # always on


def _wf_act(tick, *, sdc_dir, near_left=False, near_right=False, pc0=True, moved=False):
    sdc = np.zeros(8, bool)
    sdc[sdc_dir] = True
    return Activity(tick=tick, sdc=sdc, bc=np.zeros(36, bool), pc0_active=pc0,
                    pc1_active=False, pc_recruited=False, border_near=near_left or near_right,
                    lmc=True, near_left=near_left, near_right=near_right, moved=moved,
                    heading=lambda: 90.0)  # fmt: skip


def _probe_direction(wf, t0, d):
    """Run WallFollow with no PC0 until it probes; return the direction it probes."""
    for t in range(t0, t0 + wf.probe_after + 2):
        dec = wf.decide(_wf_act(t, sdc_dir=d, pc0=False))
    return _dir(dec)


def test_wall_follow_keeps_the_wall_on_the_side_that_still_sees():
    from gridbot.experiment.decision import WallFollow

    for left_dead, expected_side in ((True, -2), (False, 2)):
        wf = WallFollow(seed=0, adapt_after=100, adapt_min=10, probe_after=30)
        d = _dir(wf.decide(_wf_act(0, sdc_dir=2)))
        for t in range(1, 101):  # the wall seen on one side only (or on both)
            wf.decide(_wf_act(t, sdc_dir=d, near_left=not left_dead, near_right=True))
        assert wf.state["side"] == expected_side
        s = wf.get_state()
        s["state"].update(mode="follow", d=0)  # following east
        wf.set_state(s)
        assert _probe_direction(wf, 101, 0) == expected_side % 8  # probe towards the wall


def test_blind_keeps_away_from_recalled_borders():
    """A recalled border within ``avoid_deg`` of the current direction makes Blind pick a
    direction at least that far from every firing BC (the SDC layer alone blocks 30°)."""
    for seed in range(20):
        b = Blind(seed=seed, avoid_deg=60.0)
        act = _act(0, pc=True, sdc_dir=2, heading=90.0)  # going north
        assert _dir(b.decide(act)) == 2
        bc = np.zeros(36, bool)
        bc[13:17] = True  # a wall at 130-170° (north-west): 40° from north
        act = Activity(tick=1, sdc=act.sdc, bc=bc, pc0_active=True, pc1_active=False,
                       pc_recruited=False, border_near=False, lmc=True,
                       heading=lambda: 90.0)  # fmt: skip
        d = _dir(b.decide(act))
        away = np.abs((d * 45.0 - (np.arange(13, 17) + 0.5) * 10 + 180) % 360 - 180)
        assert d != 2 and away.min() >= 60.0
    # with borders all round, the clearest direction
    b = Blind(seed=0, avoid_deg=60.0)
    b.decide(_act(0, pc=True, sdc_dir=2))
    bc = np.ones(36, bool)
    bc[0:2] = False  # only east (0-20°) is open
    act = Activity(tick=1, sdc=np.zeros(8, bool), bc=bc, pc0_active=True, pc1_active=False,
                   pc_recruited=False, border_near=False, lmc=True,
                   heading=lambda: 90.0)  # fmt: skip
    assert _dir(b.decide(act)) in (0, 7)


def test_blind_never_drives_a_direction_the_sdc_layer_blocks_while_one_is_open():
    """Recalled borders round three sides (the BCs of a blind robot between the hexagonal
    arena's pillars, `hex_pillars` seed 1): no direction is ``avoid_deg`` clear, and the
    clearest of all, east, is one the SDC layer blocks (BC 3, at 30°, is within its 30°),
    so its SDC never fires; the rule takes the clearest open one (north) instead. Before,
    it drove east and the robot stood still for 7170 s of its 7200 blind seconds."""
    from gridbot.experiment.decision.base import _clearance

    bc = np.zeros(36, bool)
    bc[[3, 4, 5, 15, 21, 22, 23, 24, 25, 26, 27, 28]] = True
    clear = np.zeros(8)
    _clearance(bc, 8, clear)
    bc_deg = np.flatnonzero(bc) * 10.0
    blocked = [
        bool((np.abs((bc_deg - k * 45.0 + 180) % 360 - 180) <= 30.0).any()) for k in range(8)
    ]
    assert clear.max() < 45.0 and blocked[int(np.argmax(clear))]  # the old pick was blocked
    for seed in range(5):
        b = Blind(seed=seed)
        b.decide(_act(0, pc=True, sdc_dir=0, heading=0.0))  # going east
        act = Activity(tick=1, sdc=np.zeros(8, bool), bc=bc, pc0_active=True,
                       pc1_active=False, pc_recruited=False, border_near=False, lmc=False,
                       heading=lambda: 0.0)  # fmt: skip
        d = _dir(b.decide(act))
        assert not blocked[d] and d == 2  # north: the clearest open direction


def test_blind_turns_away_when_stalled():
    """Forward drive without forward speed spikes (an obstacle the map lacks) for
    ``stall_ticks`` ticks: the robot backs off the way it came."""
    b = Blind(seed=0, stall_ticks=12)
    d0 = _dir(b.decide(_act(0, pc=True, sdc_dir=2)))
    for t in range(1, 12):  # stalled, not yet long enough
        assert _dir(b.decide(_act(t, pc=True, sdc_dir=d0, moved=False))) == d0
    assert _dir(b.decide(_act(12, pc=True, sdc_dir=d0, moved=False))) == (d0 + 4) % 8
    moving = Blind(seed=0, stall_ticks=12)  # the same drive while moving: keeps going
    moving.decide(_act(0, pc=True, sdc_dir=2))
    assert all(_dir(moving.decide(_act(t, pc=True, sdc_dir=2))) == 2 for t in range(1, 40))


def test_blind_feels_a_wall_by_the_drive_load_while_the_wheels_slip():
    """With slipping wheels the speed cell keeps firing against a wall; the load cell
    firing with it for ``stall_ticks`` ticks is the same stall: the robot backs off."""
    b = Blind(seed=0, stall_ticks=12)
    d0 = _dir(b.decide(_act(0, pc=True, sdc_dir=2)))
    for t in range(1, 12):
        assert _dir(b.decide(_act(t, pc=True, sdc_dir=d0, loaded=True))) == d0
    assert _dir(b.decide(_act(12, pc=True, sdc_dir=d0, loaded=True))) == (d0 + 4) % 8
    assert b.state["reflexes"] == 1
    brief = Blind(seed=0, stall_ticks=12)  # loaded for 11 ticks, then moving freely
    brief.decide(_act(0, pc=True, sdc_dir=2))
    for t in range(1, 12):
        brief.decide(_act(t, pc=True, sdc_dir=2, loaded=True))
    assert all(_dir(brief.decide(_act(t, pc=True, sdc_dir=2))) == 2 for t in range(12, 60))
    assert brief.state["reflexes"] == 0


def test_blind_turns_by_the_smallest_clear_step():
    """A border recalled ahead (350°-10°) while going east: the new direction is the
    nearest clear one (45° is within ``avoid_deg`` of the bin centred at 5°; 90° is not),
    on either side, never a reversal."""
    bc = np.zeros(36, bool)
    bc[0] = bc[35] = True  # a wall recalled at 0-10° and 350-360°
    picks = set()
    for seed in range(10):
        b = Blind(seed=seed)
        b.decide(_act(0, pc=True, sdc_dir=0, heading=0.0))
        picks.add(_dir(b.decide(_act(1, pc=True, sdc_dir=0, heading=0.0, bc=bc))))
    assert picks == {2, 6}


def test_blind_turns_away_from_the_recalled_border():
    """Going NE with the east wall recalled: N would run along the wall, NW leaves it;
    ``away_steps`` = 2 takes NW, ``away_steps`` = 0 the nearest clear direction (N)."""
    bc = np.zeros(36, bool)
    bc[[34, 35, 0, 1]] = True  # a wall recalled at 340-20°
    for away, expected in ((2, {3}), (0, {2})):
        picks = set()
        for seed in range(6):
            b = Blind(seed=seed, away_steps=away)
            b.decide(_act(0, pc=True, sdc_dir=1, heading=45.0))
            picks.add(_dir(b.decide(_act(1, pc=True, sdc_dir=1, heading=45.0, bc=bc))))
        assert picks == expected, away


def test_retired_blind_flags_are_unknown_params():
    """``small_turns`` and ``stop_when_lost`` kept earlier designs alive; they are retired
    (docs/connectome.md "Configuration flags"), so asking for them is a named error."""
    import pytest

    from gridbot.errors import ValidationError
    from gridbot.experiment.decision import make_strategy

    for name in ("small_turns", "stop_when_lost"):
        with pytest.raises(ValidationError, match=name):
            make_strategy("blind", 0, False, {name: False}, where="protocol.stages['blind']")


def test_strategies_take_the_connectomes_step_directions():
    """``step.n_directions`` reaches the strategies: 16 directions turn back by 8 steps;
    a count that is not a multiple of 4 is an error naming the field."""
    import pytest

    from gridbot.errors import ValidationError
    from gridbot.experiment.decision import make_strategy

    b = make_strategy("blind", 3, False, n_directions=16)
    sdc = np.zeros(16, bool)
    sdc[4] = True
    act = Activity(tick=0, sdc=sdc, bc=np.zeros(36, bool), pc0_active=True, pc1_active=False,
                   pc_recruited=False, border_near=False, lmc=True, moved=True,
                   heading=lambda: 90.0)  # fmt: skip
    dec = b.decide(act)
    assert dec.drive.shape == (16,) and int(np.argmax(dec.drive)) == 4  # 90° = step 4 of 16
    with pytest.raises(ValidationError, match="step.n_directions"):
        make_strategy("explore", 0, n_directions=6)


def test_wall_follow_turns_away_when_it_has_not_stepped_forward_for_long():
    """A follower whose driven direction keeps firing but that never steps forward (no
    forward speed-cell spike: turning in place between two directions, as once for
    4.6 hours in the warehouse) turns away from the wall side after ``stuck_ticks``,
    as at an inner corner; a robot that moves never does."""
    from gridbot.experiment.decision import WallFollow

    wf = WallFollow(seed=0, stuck_ticks=200)
    d = _dir(wf.decide(_wf_act(0, sdc_dir=2)))
    side = wf.state["side"]
    for t in range(1, 199):
        assert _dir(wf.decide(_wf_act(t, sdc_dir=d))) == d
    assert _dir(wf.decide(_wf_act(199, sdc_dir=d))) == (d - side) % 8
    assert wf.state["escapes"] == 1 and wf.state["mode"] == "follow"
    moving = WallFollow(seed=0, stuck_ticks=200)
    d = _dir(moving.decide(_wf_act(0, sdc_dir=2)))
    for t in range(1, 400):
        moving.decide(_wf_act(t, sdc_dir=d, moved=True))
    assert moving.state["escapes"] == 0
