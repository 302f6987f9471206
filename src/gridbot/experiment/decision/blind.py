"""Blind (paper §6.2, stage 3): explore with vision off, kept to the map by recalled BCs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from gridbot.experiment.decision.base import (
    A_LMC,
    A_LOADED,
    A_MOVED,
    A_PC0,
    A_PC1,
    DRIVE,
    KIND_BLIND,
    P_AVOID,
    P_AWAY,
    P_BLOCK_DEG,
    P_BLOCKED,
    P_ESCAPE_DRIVE,
    P_FELT,
    P_JAM,
    P_MEAN_RUN,
    P_OUTSIDE,
    P_RECRUIT,
    P_REFLEX_ESCAPE,
    P_RETRACE,
    P_SEARCH,
    P_STALL,
    S_BACK,
    S_BACK_LEFT,
    S_CAME,
    S_D,
    S_FELT,
    S_FELT_LEFT,
    S_INIT,
    S_JAM,
    S_JAM_ESCAPES,
    S_LED_OUT,
    S_LEFT,
    S_MODE,
    S_OUT,
    S_REFLEX_ESCAPES,
    S_REFLEXES,
    S_SEARCHES,
    S_STALL,
    S_TRIES,
    _heading_direction,
    _silent_for,
    _start,
)
from gridbot.experiment.decision.choice import _blocked, _felt_clearance, _pick
from gridbot.experiment.decision.explore import Explore

#: the modes; REFLEX: backing out of a stall whose way back a recalled border blocks
GO, BACK, LOST, ESCAPE, REFLEX = 0, 1, 2, 3, 4


@njit(cache=True, nogil=True)
def blind_rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear,
               scratch):  # fmt: skip  # pragma: no cover
    """One decision of :class:`Blind` (``heading``: read on the first call only)."""
    n = _start(p, drive)
    blocked = p[P_BLOCKED]
    pc_active = act[A_PC0] or act[A_PC1]
    if not st[S_INIT]:
        st[S_INIT] = 1
        st[S_D] = _heading_direction(heading, n)
        st[S_MODE], st[S_OUT], st[S_TRIES] = GO, 0, 0
        st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
        st[S_CAME] = st[S_D]
    stalled = _stalled(p, st, act)
    if st[S_FELT_LEFT] > 0:
        st[S_FELT_LEFT] -= act[A_LMC]
    if stalled:
        st[S_REFLEXES] += 1
        # the wall felt lies the way the robot last stepped forward: avoid it a while
        st[S_FELT], st[S_FELT_LEFT] = st[S_CAME], int(p[P_FELT])
    if pc_active:
        st[S_TRIES] = 0  # the map found: a search is over
    if act[A_MOVED]:  # the way the robot came: the SDC firing on a forward step
        for k in range(n):
            if sdc[k]:
                st[S_CAME] = k
                break
    escaping = st[S_MODE] == ESCAPE or st[S_MODE] == REFLEX
    if not escaping and _jammed(p, st, sdc, bc, n):
        # recalled borders block every direction: back out the way the robot came in,
        # with a drive above the block (it came that way, so the way is open)
        st[S_JAM_ESCAPES] += 1
        _begin_escape(p, st, ESCAPE, st[S_CAME], (st[S_CAME] + n // 2) % n)
    if st[S_MODE] == ESCAPE or st[S_MODE] == REFLEX:
        st[S_BACK_LEFT] -= act[A_LMC]
        if not stalled and st[S_BACK_LEFT] > 0:
            drive[st[S_BACK] % n] = p[P_ESCAPE_DRIVE]
            return p[P_RECRUIT]
        # backed out (or met a wall); after a reflex, on away from the wall it met (the
        # clearest direction within away_steps of the way back), not along it
        _go_on(p, st, rng, bc, n, clear, scratch, st[S_BACK] if st[S_MODE] == REFLEX else -1)
        stalled = False
    if st[S_MODE] == GO:
        st[S_LEFT] -= 1
        if pc_active:
            st[S_OUT] = 0
        elif act[A_LMC]:
            st[S_OUT] += 1
        if st[S_OUT] >= _reach(p, st) or (stalled and st[S_OUT] > 0):
            # left the map (or met a wall outside it): retrace the excursion
            st[S_BACK_LEFT] = int(p[P_RETRACE] * st[S_OUT]) + 5
            st[S_BACK] = (st[S_D] + n // 2) % n
            st[S_MODE], st[S_LED_OUT] = BACK, st[S_D]
            stalled = False
        else:
            _felt_clearance(p, st, bc, n, clear)
            near_wall = clear[st[S_D]] < p[P_AVOID]
            if stalled:  # an obstacle the map lacks: back off the way we came (a reflex)
                rev = (st[S_D] + n // 2) % n
                if p[P_REFLEX_ESCAPE] and _blocked(bc, bc.size, rev * 360.0 / n,
                                                   p[P_BLOCK_DEG]):  # fmt: skip
                    # the recalled borders block the way back (the coarse recall): the
                    # robot came that way, so it is open; back out with the escape drive
                    st[S_REFLEX_ESCAPES] += 1
                    _begin_escape(p, st, REFLEX, st[S_D], rev)
                    drive[rev] = p[P_ESCAPE_DRIVE]
                    return p[P_RECRUIT]
                st[S_D] = rev
                st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
            elif (st[S_LEFT] <= 0 or near_wall
                  or _silent_for(st, sdc, st[S_D]) >= blocked):  # fmt: skip
                st[S_D] = _pick(rng, clear, p[P_AVOID], st[S_D], st[S_D], p[P_AWAY], scratch,
                                bc, p[P_BLOCK_DEG])  # fmt: skip
                st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
    if st[S_MODE] == BACK:
        st[S_BACK_LEFT] -= act[A_LMC]
        if stalled:  # a wall the map lacks on the way back: this way is closed
            st[S_BACK_LEFT] = 0
        is_blocked = _silent_for(st, sdc, st[S_BACK]) >= blocked
        if st[S_BACK_LEFT] <= 0 and not pc_active:
            if p[P_SEARCH] < 0:
                st[S_MODE] = LOST  # retraced without finding the map: stay put
            else:  # search: the next excursion, 3/8 of a turn on, twice as long
                st[S_TRIES] += 1
                st[S_SEARCHES] += 1
                st[S_D] = (st[S_BACK] + (3 * n) // 8) % n
                st[S_MODE], st[S_OUT] = GO, 0
                st[S_LEFT] = int(10.0 * _reach(p, st))
        elif pc_active or st[S_BACK_LEFT] <= 0 or is_blocked:
            _go_on(p, st, rng, bc, n, clear, scratch, -1)
        else:
            drive[st[S_BACK] % n] = DRIVE
            return p[P_RECRUIT]
    if st[S_MODE] == LOST:
        if pc_active:  # a PC fires again (e.g. drift back into a field)
            st[S_MODE], st[S_OUT] = GO, 0
        else:
            return p[P_RECRUIT]
    drive[st[S_D] % n] = DRIVE
    return p[P_RECRUIT]


@njit(cache=True, nogil=True)
def _begin_escape(p, st, mode, led_out, back):  # pragma: no cover
    """Back out along ``back`` with the escape drive for ``outside_ticks`` forward ticks
    (``mode``: ESCAPE, blocked all round, or REFLEX, a reflex's way back blocked), then go
    on not along ``led_out``."""
    st[S_LED_OUT], st[S_BACK] = led_out, back
    st[S_BACK_LEFT] = int(p[P_OUTSIDE])
    st[S_MODE] = mode


@njit(cache=True, nogil=True)
def _go_on(p, st, rng, bc, n, clear, scratch, near):  # pragma: no cover
    """The end of a retrace or an escape: go on in a new direction, not the one that led
    out (``led_out``; with ``near`` >= 0, the clearest within ``away_steps`` of it), with
    a new run length."""
    _felt_clearance(p, st, bc, n, clear)
    st[S_MODE], st[S_OUT] = GO, 0
    st[S_D] = _pick(rng, clear, p[P_AVOID], st[S_LED_OUT], near, p[P_AWAY], scratch, bc,
                    p[P_BLOCK_DEG])  # fmt: skip
    st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1


@njit(cache=True, nogil=True)
def _reach(p, st):  # pragma: no cover
    """How far (forward-drive ticks) an excursion out of the map goes: ``outside_ticks``,
    doubled for each search excursion up to ``search_doublings`` times."""
    return p[P_OUTSIDE] * 2.0 ** min(st[S_TRIES], max(p[P_SEARCH], 0.0))


@njit(cache=True, nogil=True)
def _jammed(p, st, sdc, bc, n):  # pragma: no cover
    """Blocked all round: ``jam_ticks`` ticks in a row with no SDC firing and a firing BC
    within ``block_deg`` of every step direction (the count then starts again; 0: never)."""
    if p[P_JAM] <= 0:
        return False
    all_blocked = True
    for k in range(n):
        if sdc[k]:
            all_blocked = False
            break
    if all_blocked:
        nb = bc.size
        for k in range(n):
            if not _blocked(bc, nb, k * 360.0 / n, p[P_BLOCK_DEG]):
                all_blocked = False
                break
    st[S_JAM] = st[S_JAM] + 1 if all_blocked else 0
    if st[S_JAM] >= p[P_JAM]:
        st[S_JAM] = 0
        return True
    return False


@njit(cache=True, nogil=True)
def _stalled(p, st, act):  # pragma: no cover
    """The stall reflex: ``stall_ticks`` ticks of forward motor drive (LMC) without a
    forward speed-cell spike, or with the load cell firing (the count then starts again;
    ``stall_ticks`` 0: never). A speed spike without load starts the count again. The
    load cell tells a wall pushed against where slipping wheels keep the speed cell
    firing (``--odometry wheel``)."""
    free = act[A_MOVED] and not act[A_LOADED]
    if free or not act[A_LMC]:
        if free:
            st[S_STALL] = 0
        return False
    st[S_STALL] += 1
    if 0 < p[P_STALL] <= st[S_STALL]:
        st[S_STALL] = 0
        return True
    return False


@dataclass
class Blind(Explore):
    """Exploration with vision off, using only recalled BCs; no recruitment.

    The robot keeps to its map: it goes along ``d`` while PCs of the learned map fire
    (recalled BCs block the directions of learned walls in the SDC layer). Once it has
    moved ``outside_ticks`` ticks (LMC spikes, i.e. forward motion, not turning in place)
    with no PC firing, it is outside its map: it turns back (``d + 180°``) and retraces
    until a PC fires again (at most ``retrace`` x the excursion), then tries another
    direction (not the one that led out). Excursions into unmapped space are therefore at most
    ``outside_ticks`` ticks of travel long (~8 cm at 0.2 m/s); one that meets a wall
    (the stall reflex) is retraced at once. If the retrace ends without any PC firing the
    robot is lost, in a hole of its map: it searches, as a desert ant that misses its nest
    searches in loops of growing size about where it expected it (Wehner & Srinivasan
    1981): the next excursion goes 3/8 of a turn on from the retrace and twice as far
    (up to ``2 ** search_doublings x outside_ticks``), and is retraced in turn, until a PC
    fires (``searches`` in the state counts the excursions). ``search_doublings: -1``
    stops instead, as before 2026-12-24; it stood still for up to the whole blind stage
    (docs/results.md).

    Where the recalled borders block every step direction (``jam_ticks`` ticks with a BC
    within ``step.block_deg`` of each and no SDC firing: the coarse recall, as a field
    recalls every wall seen anywhere in it) the robot backs out the way it came
    in: it drives the step direction opposite the last one that fired on a forward step
    with ``escape_drive``, a drive above the block, for ``outside_ticks`` forward ticks
    (``jam_escapes`` in the state counts them), then goes on as at a recalled border but
    not the way in. ``jam_ticks: 0`` stands still instead (the rule before report v11).
    A stall reflex whose way back the recalled borders block escapes the same way
    (``reflex_escapes`` counts them; mode ``reflex``): the robot came that way, so it is
    open; then it goes on away from the wall it met (the clearest direction within
    ``away_steps`` of the way back). Without it the SDC layer kept the blocked reversal
    from firing and the robot pressed the wall again, for up to 516 s
    (``reflex_escape: false``: the rule before report v13). After any stall reflex the
    wall felt (the step direction of the last forward step) counts as a recalled border
    in the choice of direction for ``felt_ticks`` forward ticks (``felt``, ``felt_left``
    in the state; 0: forgotten at once, as before report v13).

    A direction is left when a recalled border comes within ``avoid_deg`` of it, when its
    SDC stays silent (blocked); the new one is the clearest direction at most
    ``away_steps`` steps (2 of 45°: 90°) from the old (0: the nearest clear one), so
    the robot turns away from the border and runs along
    corridors instead of spinning between the borders recalled by neighbouring place
    fields (measured: docs/results.md). When the robot stalls (forward motor drive
    without forward speed-cell spikes, or with the load cell firing: an obstacle the map
    does not hold) it reverses.
    """

    outside_ticks: int = 40
    #: leave / never pick a direction within this angle of a recalled border (the SDC
    #: layer blocks only within ``step.block_deg``; a disc robot passing a wall end at
    #: its side needs more: measured, docs/experiment.md)
    avoid_deg: float = 45.0
    recruit: float = 0.0
    #: a retrace goes back at most ``retrace`` x the excursion (+ 5 ticks) looking for a PC
    retrace: float = 2.0
    #: when a recalled border turns the robot, take the clearest direction at most this
    #: many steps (of 360° / n_directions) from the old one (turn away from the recalled
    #: border, not along it; 0: the nearest clear direction)
    away_steps: int = 2
    #: stalled: this many ticks of forward motor drive (LMC) without a forward speed-cell
    #: spike (or with the load cell firing: ``motor.load_threshold``) means an unrecalled
    #: obstacle ahead; the direction counts as blocked (0: off). The speed cell counts
    #: odometry, so with ``ideal`` odometry (the simulator's true velocity) it is an exact
    #: contact sensor; with ``wheel`` odometry slipping wheels keep counting against a
    #: wall and the load cell tells it; the state counts its ``reflexes``
    stall_ticks: int = 12
    #: lost (a retrace found no PC): search excursions, each twice as long as the last up
    #: to ``2 ** search_doublings x outside_ticks`` (-1: stand still instead)
    search_doublings: int = 4
    #: blocked all round for this many ticks (a BC within ``block_deg`` of every step
    #: direction, no SDC firing): back out the way the robot came (0: stand still)
    jam_ticks: int = 100
    #: the escape's SDC drive: above the block of the 7 BCs of a ``block_deg`` 30° window
    #: at ``step.block_weight`` 10 on the SDC output, where the drive counts at
    #: ``step.hold_drive`` 0.5 (0.5 x 200 > 70); raise it with a stronger block
    escape_drive: float = 200.0
    #: a stall reflex whose reversal a recalled border blocks backs out with
    #: ``escape_drive`` for ``outside_ticks`` forward ticks (false: it asks the blocked
    #: reversal with the plain drive, as before report v13)
    reflex_escape: bool = True
    #: a wall the stall reflex felt counts as a recalled border in the step direction it
    #: was met for this many forward ticks (400: 0.8 m, about a place field; 0: off, as
    #: before report v13): the robot turns away from it instead of back into it
    felt_ticks: int = 400

    rule: ClassVar = staticmethod(blind_rule)
    KIND: ClassVar[int] = KIND_BLIND
    MODES: ClassVar[tuple[str, ...]] = ("go", "back", "lost", "escape", "reflex")
    KEYS: ClassVar[tuple[str, ...]] = ("d", "out", "left", "back", "back_left", "led_out",
                                       "stall", "reflexes", "tries", "searches", "came", "jam",
                                       "jam_escapes", "reflex_escapes", "felt",
                                       "felt_left")  # fmt: skip

    def params(self) -> np.ndarray:
        p = super().params()
        p[P_OUTSIDE], p[P_AVOID], p[P_RETRACE] = self.outside_ticks, self.avoid_deg, self.retrace
        p[P_AWAY], p[P_STALL] = self.away_steps, self.stall_ticks
        p[P_SEARCH], p[P_JAM] = self.search_doublings, self.jam_ticks
        p[P_ESCAPE_DRIVE], p[P_REFLEX_ESCAPE] = self.escape_drive, float(self.reflex_escape)
        p[P_FELT] = self.felt_ticks
        return p
