"""Wall-follow (paper §6.2, stage 1): keep the wall on one side and recruit PC0s along it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from gridbot.experiment.decision.base import (
    A_FIRST_PC,
    A_LEFT,
    A_LMC,
    A_MOVED,
    A_NEAR,
    A_PC0,
    A_RIGHT,
    A_TURN,
    DRIVE,
    KIND_WALL_FOLLOW,
    P_ADAPT_AFTER,
    P_ADAPT_MIN,
    P_BLOCKED,
    P_HD_CELLS,
    P_LAP_DEG,
    P_LAP_GIVE_UP,
    P_LAP_MIN_M,
    P_LEAVE,
    P_OUTER,
    P_PROBE_AFTER,
    P_RECRUIT,
    P_SPIKE_M,
    P_STUCK,
    P_VISION,
    S_BOUNDARY_LAPS,
    S_D,
    S_ESCAPES,
    S_INIT,
    S_LAP_MOVED,
    S_LAP_PC,
    S_LAP_TURN,
    S_LOST,
    S_MODE,
    S_MOVED,
    S_OBSTACLE_LAPS,
    S_SEEN_L,
    S_SEEN_R,
    S_SEEN_T,
    S_SHORT_LAPS,
    S_SIDE,
    S_STILL,
    S_T,
    Strategy,
    _heading_direction,
    _silent_for,
    _start,
)

SEEK, FOLLOW, PROBE = 0, 1, 2


@njit(cache=True, nogil=True)
def wall_follow_rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear,
                     scratch):  # fmt: skip  # pragma: no cover
    """One decision of :class:`WallFollow` (``heading``: read on the first call only)."""
    n = _start(p, drive)
    blocked = p[P_BLOCKED]
    if not st[S_INIT]:
        st[S_INIT] = 1
        st[S_D] = _heading_direction(heading, n)
        st[S_MODE], st[S_T], st[S_LOST], st[S_SEEN_T] = SEEK, 0, 0, 0
    st[S_T] += 1
    st[S_SEEN_T] += 1
    st[S_SEEN_L] += act[A_LEFT]
    st[S_SEEN_R] += act[A_RIGHT]
    side = st[S_SIDE]  # +: the wall on the left (+90°)
    if st[S_SEEN_T] == p[P_ADAPT_AFTER]:  # one half of the view never saw a wall: dead
        if side > 0:
            wall, other = st[S_SEEN_L], st[S_SEEN_R]
        else:
            wall, other = st[S_SEEN_R], st[S_SEEN_L]
        if wall == 0 and other >= p[P_ADAPT_MIN]:
            side = -side
    st[S_SIDE] = side
    d = st[S_D]
    st[S_STILL] = 0 if act[A_MOVED] else st[S_STILL] + 1
    if 0 < p[P_STUCK] <= st[S_STILL]:  # no forward step for long: turn away, as at a corner
        st[S_D], st[S_MODE], st[S_T], st[S_LOST], st[S_STILL] = (d - side) % n, FOLLOW, 0, 0, 0
        st[S_ESCAPES] += 1
        drive[st[S_D] % n] = DRIVE
        return p[P_RECRUIT]
    if st[S_MODE] == SEEK:  # go straight until a wall blocks, then put it on the side
        if _silent_for(st, sdc, d) >= blocked:
            st[S_D], st[S_MODE], st[S_T], st[S_LOST] = (d - side) % n, FOLLOW, 0, 0
    elif st[S_MODE] == FOLLOW:
        st[S_LOST] = 0 if act[A_PC0] else st[S_LOST] + 1
        if _silent_for(st, sdc, d) >= blocked:  # inner corner: turn away
            st[S_D], st[S_T], st[S_LOST] = (d - side) % n, 0, 0
        elif st[S_LOST] >= p[P_PROBE_AFTER]:
            st[S_MODE], st[S_T], st[S_MOVED] = PROBE, 0, 0
    else:  # probe towards the wall side
        w = (d + side) % n
        st[S_MOVED] += act[A_LMC]
        # the wall is seen (a PC0 is recruited there if none fires); blind, a PC0 of the
        # learned route is as good as seeing the wall
        if act[A_NEAR] or (p[P_VISION] == 0.0 and act[A_PC0]):
            st[S_MODE], st[S_T], st[S_LOST] = FOLLOW, 0, 0
        elif st[S_MOVED] >= p[P_OUTER]:  # outer corner: turn towards the wall side
            st[S_D], st[S_MODE], st[S_T], st[S_LOST] = w, FOLLOW, 0, 0
        elif _silent_for(st, sdc, w) >= blocked:
            st[S_MODE], st[S_T], st[S_LOST] = FOLLOW, 0, 0
        if not (p[P_LEAVE] != 0.0 and _lap(p, st, rng, act, n, side)):
            drive[w % n] = DRIVE
            return p[P_RECRUIT]
        drive[st[S_D] % n] = DRIVE  # a lap round an obstacle closed: leave it
        return p[P_RECRUIT]
    if p[P_LEAVE] != 0.0:
        _lap(p, st, rng, act, n, side)
    drive[st[S_D] % n] = DRIVE
    return p[P_RECRUIT]


@njit(cache=True, nogil=True)
def _lap(p, st, rng, act, n, side):  # pragma: no cover
    """The lap being followed, from spikes: it begins at the oldest PC firing (the lowest
    index: PCs are recruited in index order) and counts the rotation cells' spikes; it is
    closed when that PC (or an older one) is the oldest firing again after a turn of
    ``lap_turn_deg``. Following a wall on the left, a lap round a free-standing obstacle
    turns the heading ring +360 degrees and a lap of the enclosing boundary -360 (the
    reverse with the wall on the right). An obstacle lap is left for the next wall: SEEK
    in a direction away from the wall side (one of three, drawn); so is a lap the other
    way shorter than ``lap_min_m`` of travel (counted by the forward speed cell): a loop
    the follower is trapped in (stray cells of a SLAM map), not the enclosing boundary.
    Returns whether the robot left (the drive is then along the new direction)."""
    if st[S_MODE] == SEEK:
        st[S_LAP_PC] = -1
        return False
    if st[S_LAP_PC] < 0:
        if act[A_FIRST_PC] >= 0:
            st[S_LAP_PC], st[S_LAP_TURN], st[S_LAP_MOVED] = act[A_FIRST_PC], 0, 0
        return False
    st[S_LAP_TURN] += act[A_TURN]
    st[S_LAP_MOVED] += act[A_MOVED]
    turn = st[S_LAP_TURN] if side > 0 else -st[S_LAP_TURN]  # +: round the wall side
    full = p[P_LAP_DEG] / 360.0 * p[P_HD_CELLS]
    if abs(turn) >= p[P_LAP_GIVE_UP] / 360.0 * p[P_HD_CELLS]:  # lost count: begin again
        st[S_LAP_PC] = -1
        return False
    if abs(turn) < full or not 0 <= act[A_FIRST_PC] <= st[S_LAP_PC]:
        return False
    st[S_LAP_PC] = -1  # the lap is closed
    if turn < 0:
        if st[S_LAP_MOVED] * p[P_SPIKE_M] >= p[P_LAP_MIN_M]:
            st[S_BOUNDARY_LAPS] += 1
            return False
        st[S_SHORT_LAPS] += 1  # a short loop the wrong way: trapped (by stray cells), leave
    else:
        st[S_OBSTACLE_LAPS] += 1
    st[S_D] = (st[S_D] - side + rng.integers(0, 3) - 1) % n
    st[S_MODE], st[S_T], st[S_LOST] = SEEK, 0, 0
    return True


@dataclass
class WallFollow(Strategy):
    """Keep the wall on one side, the left by default (paper §6.2).

    SEEK: go straight until a wall blocks, then put it on the wall side. FOLLOW: go along
    ``d`` while a PC0 is active; blocked ahead -> turn away from the wall side (d - 90°
    with the wall on the left). With no PC0 active for ``probe_after`` ticks: PROBE, i.e.
    turn towards the wall side (d + 90°): seeing the wall near recruits a PC0 (the border
    drive) and FOLLOW resumes; moving ``outer_corner_ticks`` towards the wall side without
    finding it means an outer corner: the wall side becomes the new direction.

    Partial loss of vision: if after ``adapt_after`` ticks the near sensory border cells of
    the wall side have never fired while those of the other side have (``adapt_min``
    ticks), that half of the view is taken to be dead and the wall is kept on the side
    that still sees (read from SBC activity, not from the fault).

    Free-standing obstacles (``leave_obstacles``): the follower counts each lap it follows
    (:func:`_lap`: the heading ring's turn, from the rotation cells' spikes, since the
    lap's first place cell, until that place cell fires again). A lap that turned the
    wall side's way (+360 degrees with the wall on the left) went round an obstacle: the
    robot leaves it for the next wall; one that turned the other way (-360) was a lap of
    the enclosing boundary, which it keeps following (``obstacle_laps``,
    ``boundary_laps`` in the state); a lap the other way shorter than ``lap_min_m`` is a
    loop it is trapped in (``short_laps``), left like an obstacle.
    """

    probe_after: int = 60
    outer_corner_ticks: int = 250
    #: PC1 recruitment drive (paper §6.2: "a PC1 was generated when the robot entered a
    #: location where no PC was activated", in every stage with vision)
    recruit: float = 1.0
    #: the stage has vision (blind, a probe also ends where a PC0 fires)
    vision: bool = True
    adapt_after: int = 3000
    adapt_min: int = 50
    #: leave a free-standing obstacle once a lap round it has closed, for the next wall, so
    #: that the follower ends up on the enclosing boundary (False: follow whatever it meets)
    leave_obstacles: bool = True
    #: a lap is closed after this much turn (degrees; a full lap turns 360)
    lap_turn_deg: float = 300.0
    #: a lap not closed by this much turn is begun again (degrees)
    lap_give_up_deg: float = 720.0
    #: a lap of the enclosing boundary is at least this long (m); a shorter one is a loop
    #: the follower is trapped in, and is left like an obstacle's
    lap_min_m: float = 3.0
    #: this many ticks without a forward speed-cell spike (the robot turning in place
    #: between two step directions, or blocked all round) and the follower turns away
    #: from the wall side, as at an inner corner (``escapes`` in the state; 0: never).
    #: A corner takes under 5 s; in the 30 m warehouse the follower once turned in place
    #: for 4.6 hours
    stuck_ticks: int = 1000

    rule: ClassVar = staticmethod(wall_follow_rule)
    KIND: ClassVar[int] = KIND_WALL_FOLLOW
    MODES: ClassVar[tuple[str, ...]] = ("seek", "follow", "probe")
    KEYS: ClassVar[tuple[str, ...]] = ("d", "t", "lost", "seen_t", "seen_l", "seen_r", "side",
                                       "moved", "lap_pc", "lap_turn", "obstacle_laps",
                                       "boundary_laps", "lap_moved", "short_laps",
                                       "still", "escapes")  # fmt: skip

    def params(self) -> np.ndarray:
        p = super().params()
        p[P_PROBE_AFTER], p[P_OUTER] = self.probe_after, self.outer_corner_ticks
        p[P_VISION] = float(self.vision)
        p[P_ADAPT_AFTER], p[P_ADAPT_MIN] = self.adapt_after, self.adapt_min
        p[P_LEAVE], p[P_LAP_DEG] = float(self.leave_obstacles), self.lap_turn_deg
        p[P_LAP_GIVE_UP], p[P_LAP_MIN_M] = self.lap_give_up_deg, self.lap_min_m
        p[P_STUCK] = self.stuck_ticks
        return p
