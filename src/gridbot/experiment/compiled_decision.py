"""The decision strategies of :mod:`gridbot.experiment.decision`, compiled.

:func:`decide` runs ``WallFollow.decide``, ``Explore.decide`` or ``Blind.decide`` on a
strategy's state held in an int64 array and its parameters in a float64 array, drawing
from the strategy's own ``numpy.random.Generator`` (numba's generator methods give the
same draws as numpy's). The Python classes stay the readable reference and the form a
checkpoint keeps: :func:`to_arrays` and :func:`from_arrays` convert a strategy's state
dict, and tests check that both forms decide the same on the same activity.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gridbot.experiment.decision import DRIVE, Blind, Explore, Strategy, WallFollow

KIND_WALL_FOLLOW, KIND_EXPLORE, KIND_BLIND = 0, 1, 2

# state (int64): presence of "d", d, watch (-1: none), silent, mode, t, lost, seen_t,
# seen_l, seen_r, side, moved, left, out, back, back_left, led_out, stall
(S_INIT, S_D, S_WATCH, S_SILENT, S_MODE, S_T, S_LOST, S_SEEN_T, S_SEEN_L, S_SEEN_R, S_SIDE,
 S_MOVED, S_LEFT, S_OUT, S_BACK, S_BACK_LEFT, S_LED_OUT, S_STALL) = range(18)  # fmt: skip
S_SIZE = 18
# parameters (float64)
(P_BLOCKED, P_N, P_RECRUIT, P_PROBE_AFTER, P_OUTER, P_VISION, P_ADAPT_AFTER, P_ADAPT_MIN,
 P_MEAN_RUN, P_RECRUIT_EVERY, P_OUTSIDE, P_AVOID, P_RETRACE, P_AWAY,
 P_STALL) = range(15)  # fmt: skip
P_SIZE = 15
# activity flags (int64), as connectome.compiled.activity writes them
A_PC0, A_PC1, A_RECRUITED, A_NEAR, A_LMC, A_LEFT, A_RIGHT, A_MOVED = range(8)

_WF_MODES = ("seek", "follow", "probe")
_BLIND_MODES = ("go", "back", "lost")
_KEYS = {"d": S_D, "silent": S_SILENT, "t": S_T, "lost": S_LOST, "seen_t": S_SEEN_T,
         "seen_l": S_SEEN_L, "seen_r": S_SEEN_R, "side": S_SIDE, "moved": S_MOVED,
         "left": S_LEFT, "out": S_OUT, "back": S_BACK, "back_left": S_BACK_LEFT,
         "led_out": S_LED_OUT, "stall": S_STALL}  # fmt: skip


def kind_of(strategy: Strategy) -> int:
    if isinstance(strategy, WallFollow):
        return KIND_WALL_FOLLOW
    if isinstance(strategy, Blind):
        return KIND_BLIND
    if isinstance(strategy, Explore):
        return KIND_EXPLORE
    raise ValueError(f"no compiled form of strategy {type(strategy).__name__}")


def params(strategy: Strategy) -> np.ndarray:
    """The strategy's fields as the float64 parameter array."""
    p = np.zeros(P_SIZE)
    p[P_BLOCKED], p[P_N], p[P_RECRUIT] = (strategy.blocked_ticks, strategy.n_directions,
                                          strategy.recruit)  # fmt: skip
    if isinstance(strategy, WallFollow):
        p[P_PROBE_AFTER], p[P_OUTER] = strategy.probe_after, strategy.outer_corner_ticks
        p[P_VISION] = float(strategy.vision)
        p[P_ADAPT_AFTER], p[P_ADAPT_MIN] = strategy.adapt_after, strategy.adapt_min
    if isinstance(strategy, Explore):
        p[P_MEAN_RUN], p[P_RECRUIT_EVERY] = strategy.mean_run_ticks, strategy.recruit_every
    if isinstance(strategy, Blind):
        p[P_OUTSIDE], p[P_AVOID], p[P_RETRACE] = (strategy.outside_ticks, strategy.avoid_deg,
                                                  strategy.retrace)  # fmt: skip
        p[P_AWAY], p[P_STALL] = strategy.away_steps, strategy.stall_ticks
    return p


def to_arrays(strategy: Strategy) -> np.ndarray:
    """The strategy's state dict as the int64 state array."""
    s, a = strategy.state, np.zeros(S_SIZE, np.int64)
    a[S_WATCH] = -1 if s.get("watch") is None else s["watch"]
    a[S_INIT] = int("d" in s)
    a[S_SIDE] = strategy.n_directions // 4  # the default side (wall on the left)
    for key, i in _KEYS.items():
        if key in s:
            a[i] = int(s[key])
    if "mode" in s:
        modes = _WF_MODES if isinstance(strategy, WallFollow) else _BLIND_MODES
        a[S_MODE] = modes.index(s["mode"])
    return a


def from_arrays(strategy: Strategy, a: np.ndarray) -> None:
    """Write the state array back into ``strategy.state`` (the keys its class uses)."""
    if not a[S_INIT]:
        return
    s = strategy.state
    if a[S_WATCH] >= 0:
        s["watch"], s["silent"] = int(a[S_WATCH]), int(a[S_SILENT])
    if isinstance(strategy, WallFollow):
        keys = ("d", "t", "lost", "seen_t", "seen_l", "seen_r", "side", "moved")
        s["mode"] = _WF_MODES[a[S_MODE]]
    elif isinstance(strategy, Blind):
        keys = ("d", "out", "left", "back", "back_left", "led_out", "stall")
        s["mode"] = _BLIND_MODES[a[S_MODE]]
    else:
        keys = ("d", "left")
    for key in keys:
        s[key] = int(a[_KEYS[key]])


@njit(cache=True, nogil=True)
def _silent_for(st, sdc, d):  # pragma: no cover
    if st[S_WATCH] != d:
        st[S_WATCH], st[S_SILENT] = d, 0
    st[S_SILENT] = 0 if sdc[d] else st[S_SILENT] + 1
    return st[S_SILENT]


@njit(cache=True, nogil=True)
def _heading_direction(heading, n):  # pragma: no cover
    if not np.isfinite(heading):
        return 0
    return int(np.rint(heading / (360.0 / n))) % n


@njit(cache=True, nogil=True)
def _clearance(bc, m, out):  # pragma: no cover
    """``Strategy._clearance``: per direction, degrees to the nearest firing BC (180: none)."""
    n = bc.size
    for k in range(m):
        out[k] = 180.0
    first = True
    for i in range(n):
        if not bc[i]:
            continue
        b = (i + 0.5) * 360.0 / n
        for k in range(m):
            diff = abs((k * 360.0 / m - b + 180.0) % 360.0 - 180.0)
            if first or diff < out[k]:
                out[k] = diff
        first = False


@njit(cache=True, nogil=True)
def _pick(rng, clear, avoid, exclude, near, away, scratch):  # pragma: no cover
    """``decision._pick`` (``exclude``/``near`` of -1: none)."""
    n = clear.size
    ok = scratch[0]
    n_ok = 0
    for k in range(n):
        if k != exclude and clear[k] >= avoid:
            ok[n_ok] = k
            n_ok += 1
    if n_ok and near >= 0:
        steps = scratch[1]
        lo = n
        for u in range(n_ok):
            k = ok[u]
            steps[u] = min((k - near) % n, (near - k) % n)
            lo = min(lo, steps[u])
        within = scratch[2]
        n_w = 0
        best = -np.inf
        for u in range(n_ok):
            if steps[u] <= away:
                within[n_w] = ok[u]
                n_w += 1
                best = max(best, clear[ok[u]])
        m = 0
        if n_w:
            for u in range(n_w):
                if clear[within[u]] == best:
                    ok[m] = within[u]
                    m += 1
        else:
            for u in range(n_ok):
                if steps[u] == lo:
                    ok[m] = ok[u]
                    m += 1
        n_ok = m
    if n_ok:
        return ok[rng.integers(0, n_ok)]
    return int(np.argmax(clear))


@njit(cache=True, nogil=True)
def _new_direction(rng, n, exclude):  # pragma: no cover
    """``Explore._new_direction``: a random direction other than ``exclude``."""
    m = n - 1 if 0 <= exclude < n else n
    j = rng.integers(0, m)
    return j if exclude < 0 or j < exclude else j + 1


@njit(cache=True, nogil=True)
def decide(kind, p, st, rng, act, sdc, bc, heading, tick, drive, clear,
           scratch):  # fmt: skip  # pragma: no cover
    """One decision (``heading`` is read only on the first call, while ``st[S_INIT]`` is
    0); writes the SDC drive into ``drive`` and returns the recruitment drive."""
    n = int(p[P_N])
    for k in range(n):
        drive[k] = 0.0
    blocked = p[P_BLOCKED]
    if kind == KIND_EXPLORE:
        if not st[S_INIT]:
            st[S_INIT] = 1
            st[S_D] = _new_direction(rng, n, -1)
            st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN]))
        st[S_LEFT] -= 1
        if st[S_LEFT] <= 0 or _silent_for(st, sdc, st[S_D]) >= blocked:
            st[S_D] = _new_direction(rng, n, st[S_D])
            st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
        drive[st[S_D] % n] = DRIVE
        every = max(1, int(p[P_RECRUIT_EVERY]))
        return p[P_RECRUIT] if tick % every == 0 else 0.0
    if kind == KIND_WALL_FOLLOW:
        if not st[S_INIT]:
            st[S_INIT] = 1
            st[S_D] = _heading_direction(heading, n)
            st[S_MODE], st[S_T], st[S_LOST], st[S_SEEN_T] = 0, 0, 0, 0
        st[S_T] += 1
        st[S_SEEN_T] += 1
        st[S_SEEN_L] += act[A_LEFT]
        st[S_SEEN_R] += act[A_RIGHT]
        side = st[S_SIDE]
        if st[S_SEEN_T] == p[P_ADAPT_AFTER]:
            if side > 0:
                wall, other = st[S_SEEN_L], st[S_SEEN_R]
            else:
                wall, other = st[S_SEEN_R], st[S_SEEN_L]
            if wall == 0 and other >= p[P_ADAPT_MIN]:
                side = -side
        st[S_SIDE] = side
        d = st[S_D]
        if st[S_MODE] == 0:  # seek
            if _silent_for(st, sdc, d) >= blocked:
                st[S_D], st[S_MODE], st[S_T], st[S_LOST] = (d - side) % n, 1, 0, 0
        elif st[S_MODE] == 1:  # follow
            st[S_LOST] = 0 if act[A_PC0] else st[S_LOST] + 1
            if _silent_for(st, sdc, d) >= blocked:
                st[S_D], st[S_T], st[S_LOST] = (d - side) % n, 0, 0
            elif st[S_LOST] >= p[P_PROBE_AFTER]:
                st[S_MODE], st[S_T], st[S_MOVED] = 2, 0, 0
        else:  # probe towards the wall side
            w = (d + side) % n
            st[S_MOVED] += act[A_LMC]
            if act[A_NEAR] or (p[P_VISION] == 0.0 and act[A_PC0]):
                st[S_MODE], st[S_T], st[S_LOST] = 1, 0, 0
            elif st[S_MOVED] >= p[P_OUTER]:
                st[S_D], st[S_MODE], st[S_T], st[S_LOST] = w, 1, 0, 0
            elif _silent_for(st, sdc, w) >= blocked:
                st[S_MODE], st[S_T], st[S_LOST] = 1, 0, 0
            drive[w % n] = DRIVE
            return p[P_RECRUIT]
        drive[st[S_D] % n] = DRIVE
        return p[P_RECRUIT]
    # blind
    pc_active = act[A_PC0] or act[A_PC1]
    if not st[S_INIT]:
        st[S_INIT] = 1
        st[S_D] = _heading_direction(heading, n)
        st[S_MODE], st[S_OUT] = 0, 0
        st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
    if st[S_MODE] == 0:  # go
        st[S_LEFT] -= 1
        if pc_active:
            st[S_OUT] = 0
        elif act[A_LMC]:
            st[S_OUT] += 1
        if st[S_OUT] >= p[P_OUTSIDE]:  # left the map: retrace the excursion
            st[S_BACK_LEFT] = int(p[P_RETRACE] * st[S_OUT]) + 5
            st[S_BACK] = (st[S_D] + n // 2) % n
            st[S_MODE], st[S_LED_OUT] = 1, st[S_D]
        else:
            _clearance(bc, n, clear)
            near_wall = clear[st[S_D]] < p[P_AVOID]
            stalled = False  # Blind._stalled
            if act[A_MOVED] or not act[A_LMC]:
                st[S_STALL] = 0 if act[A_MOVED] else st[S_STALL]
            else:
                st[S_STALL] += 1
                stalled = 0 < p[P_STALL] <= st[S_STALL]
            if stalled:  # an obstacle the map lacks: back off the way we came
                st[S_STALL] = 0
                st[S_D] = (st[S_D] + n // 2) % n
                st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
            elif (st[S_LEFT] <= 0 or near_wall
                  or _silent_for(st, sdc, st[S_D]) >= blocked):  # fmt: skip
                st[S_D] = _pick(rng, clear, p[P_AVOID], st[S_D], st[S_D], p[P_AWAY], scratch)
                st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
    if st[S_MODE] == 1:  # back
        st[S_BACK_LEFT] -= act[A_LMC]
        is_blocked = _silent_for(st, sdc, st[S_BACK]) >= blocked
        if st[S_BACK_LEFT] <= 0 and not pc_active:
            st[S_MODE] = 2  # retraced without finding the map: stay put
        elif pc_active or st[S_BACK_LEFT] <= 0 or is_blocked:
            _clearance(bc, n, clear)
            st[S_MODE], st[S_OUT] = 0, 0
            st[S_D] = _pick(rng, clear, p[P_AVOID], st[S_LED_OUT], -1, p[P_AWAY], scratch)
            st[S_LEFT] = int(rng.exponential(p[P_MEAN_RUN])) + 1
        else:
            drive[st[S_BACK] % n] = DRIVE
            return p[P_RECRUIT]
    if st[S_MODE] == 2:  # lost
        if pc_active:
            st[S_MODE], st[S_OUT] = 0, 0
        else:
            return p[P_RECRUIT]
    drive[st[S_D] % n] = DRIVE
    return p[P_RECRUIT]


def check_draws() -> bool:
    """numba's generator draws equal numpy's for the methods the strategies use (a
    guard for the compiled path; tested)."""
    a, b = np.random.default_rng(12345), np.random.default_rng(12345)
    got = _draws(a, 64)
    want = np.array([[b.exponential(800.0), b.integers(0, 7), b.standard_normal()]
                     for _ in range(64)])  # fmt: skip
    return bool(np.array_equal(got, want)) and not math.isnan(got.sum())


@njit(cache=True)
def _draws(rng, n):  # pragma: no cover
    out = np.empty((n, 3))
    for i in range(n):
        out[i, 0] = rng.exponential(800.0)
        out[i, 1] = rng.integers(0, 7)
        out[i, 2] = rng.standard_normal()
    return out
