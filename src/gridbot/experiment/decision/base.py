"""What every strategy shares: the decision, the state and parameter layouts, the helpers.

A strategy's state is an int64 array (``S_*`` indices) and its parameters a float64 array
(``P_*``), so that one compiled rule serves the compiled loop and :meth:`Strategy.decide`
alike. The network activity a rule reads arrives as eight int64 flags (``A_*``, as
``connectome.compiled.activity`` writes them), the SDC and BC spikes, and the decoded
heading (read on a strategy's first decision only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from gridbot.connectome.activity import Activity
from gridbot.errors import ValidationError

#: the paper's 8 step directions (0°, 45°, ..., 315°); ``step.n_directions`` may be any
#: multiple of 4 (the strategies turn by quarter and half turns)
N_DIRECTIONS = 8
#: decision drive of the chosen direction (SDC threshold is 1; leaky SDCs need more)
DRIVE = 1.5

KIND_WALL_FOLLOW, KIND_EXPLORE, KIND_BLIND = 0, 1, 2
# state (int64): presence of "d", d, watch (-1: none), silent, mode, t, lost, seen_t,
# seen_l, seen_r, side, moved, left, out, back, back_left, led_out, stall, reflexes, the
# lap's first PC (-1: none), its turn (rotation spikes), obstacle and boundary laps closed,
# the lap's travel (forward speed-cell spikes), short loops left, ticks without a forward
# speed-cell spike, escapes from a place the follower could not leave, the blind search's
# current excursion (0: not searching) and excursions begun, the SDC direction of the last
# forward step, ticks blocked all round and the blind escapes from it, and the blind stall
# reflexes whose reversal the recalled borders blocked (escaped instead), and the step
# direction of the last wall the reflex felt with the forward ticks it is still avoided
(S_INIT, S_D, S_WATCH, S_SILENT, S_MODE, S_T, S_LOST, S_SEEN_T, S_SEEN_L, S_SEEN_R, S_SIDE,
 S_MOVED, S_LEFT, S_OUT, S_BACK, S_BACK_LEFT, S_LED_OUT, S_STALL, S_REFLEXES, S_LAP_PC,
 S_LAP_TURN, S_OBSTACLE_LAPS, S_BOUNDARY_LAPS, S_LAP_MOVED, S_SHORT_LAPS, S_STILL,
 S_ESCAPES, S_TRIES, S_SEARCHES, S_CAME, S_JAM, S_JAM_ESCAPES,
 S_REFLEX_ESCAPES, S_FELT, S_FELT_LEFT) = range(35)  # fmt: skip
S_SIZE = 35
# parameters (float64)
(P_BLOCKED, P_N, P_RECRUIT, P_PROBE_AFTER, P_OUTER, P_VISION, P_ADAPT_AFTER, P_ADAPT_MIN,
 P_MEAN_RUN, P_RECRUIT_EVERY, P_OUTSIDE, P_AVOID, P_RETRACE, P_AWAY,
 P_STALL, P_HD_CELLS, P_LAP_DEG, P_LEAVE, P_LAP_GIVE_UP, P_SPIKE_M,
 P_LAP_MIN_M, P_BLOCK_DEG, P_STUCK, P_SEARCH, P_JAM, P_ESCAPE_DRIVE,
 P_REFLEX_ESCAPE, P_FELT) = range(28)  # fmt: skip
P_SIZE = 28
# activity (int64): flags, then the turn (CCW - CW rotation spikes) and the first firing PC
A_PC0, A_PC1, A_RECRUITED, A_NEAR, A_LMC, A_LEFT, A_RIGHT, A_MOVED, A_TURN, A_FIRST_PC = range(10)
A_LOADED = 10
A_SIZE = 11

#: the state keys a checkpoint keeps, by name (``Strategy.state``)
_KEYS = {"d": S_D, "silent": S_SILENT, "t": S_T, "lost": S_LOST, "seen_t": S_SEEN_T,
         "seen_l": S_SEEN_L, "seen_r": S_SEEN_R, "side": S_SIDE, "moved": S_MOVED,
         "left": S_LEFT, "out": S_OUT, "back": S_BACK, "back_left": S_BACK_LEFT,
         "led_out": S_LED_OUT, "stall": S_STALL, "reflexes": S_REFLEXES,
         "lap_pc": S_LAP_PC, "lap_turn": S_LAP_TURN, "obstacle_laps": S_OBSTACLE_LAPS,
         "boundary_laps": S_BOUNDARY_LAPS, "lap_moved": S_LAP_MOVED,
         "short_laps": S_SHORT_LAPS, "still": S_STILL, "escapes": S_ESCAPES, "tries": S_TRIES,
         "searches": S_SEARCHES, "came": S_CAME, "jam": S_JAM,
         "jam_escapes": S_JAM_ESCAPES, "reflex_escapes": S_REFLEX_ESCAPES,
         "felt": S_FELT, "felt_left": S_FELT_LEFT}  # fmt: skip


@dataclass
class Decision:
    drive: np.ndarray  # (n_directions,) SDC decision drive
    recruit: float  # PC1 recruitment drive


@dataclass
class Strategy:
    """Base class: ``decide(activity) -> Decision``, by the strategy's compiled ``rule``.

    The fields are the strategy's parameters (``make_strategy`` sets them from a stage's
    ``params``); the state is the int64 array :attr:`st`, plain data in a checkpoint
    (:meth:`get_state`: the named keys of :attr:`state` and the generator's state).
    """

    seed: int = 0
    blocked_ticks: int = 25  # ticks with the driven SDC silent before it counts as blocked
    #: SDC directions (the connectome's ``step.n_directions``; a multiple of 4)
    n_directions: int = N_DIRECTIONS
    #: HDC cells (the connectome's ``head_direction.n_cells``): rotation spikes per full turn
    hd_cells: int = 360
    #: metres per forward speed-cell spike (the connectome's ``odometry.distance_per_spike``)
    spike_m: float = 0.003
    #: the SDC layer's block (the connectome's ``step.block_deg``): a firing BC blocks the
    #: step directions within this angle of its direction
    block_deg: float = 30.0

    #: the compiled rule (``rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear,
    #: scratch) -> recruitment drive``, writing the SDC drive into ``drive``)
    rule: ClassVar = None
    KIND: ClassVar[int] = -1
    #: names of the state's ``mode`` values, and the state keys of this strategy
    MODES: ClassVar[tuple[str, ...]] = ()
    KEYS: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        n = self.n_directions
        if isinstance(n, bool) or not isinstance(n, int) or n < 4 or n % 4:
            raise ValidationError(
                f"step.n_directions: the decision strategies turn by quarter and half turns, "
                f"so it must be a multiple of 4 (got {n!r}); use 8 (the paper's) or 4, 12, 16"
            )
        self.rng = np.random.Generator(np.random.PCG64(self.seed))
        self.st = initial_state(n)
        self._act = np.zeros(A_SIZE, np.int64)
        self._drive, self._clear = np.zeros(n), np.zeros(n)
        self._scratch = np.zeros((3, n), np.int64)

    def params(self) -> np.ndarray:
        """The strategy's fields as the float64 parameter array of its rule."""
        p = np.zeros(P_SIZE)
        p[P_BLOCKED], p[P_N], p[P_RECRUIT] = self.blocked_ticks, self.n_directions, self.recruit
        p[P_HD_CELLS], p[P_SPIKE_M], p[P_BLOCK_DEG] = self.hd_cells, self.spike_m, self.block_deg
        return p

    def decide(self, act: Activity) -> Decision:
        """One decision on this tick's activity (the compiled rule, called from Python)."""
        a = self._act
        a[:] = (act.pc0_active, act.pc1_active, act.pc_recruited, act.border_near, act.lmc,
                act.near_left, act.near_right, act.moved, act.turn, act.first_pc,
                act.loaded)  # fmt: skip
        heading = act.heading_deg if not self.st[S_INIT] and self.KIND != KIND_EXPLORE else 0.0
        recruit = type(self).rule(self.params(), self.st, self.rng, a, act.sdc, act.bc,
                                  heading, act.tick, self._drive, self._clear,
                                  self._scratch)  # fmt: skip
        return Decision(self._drive.copy(), recruit)

    # ---- state --------------------------------------------------------------------------
    @property
    def state(self) -> dict:
        """The state by name (what a checkpoint keeps; empty before the first decision)."""
        a, s = self.st, {}
        if not a[S_INIT]:
            return s
        if a[S_WATCH] >= 0:
            s["watch"], s["silent"] = int(a[S_WATCH]), int(a[S_SILENT])
        if self.MODES:
            s["mode"] = self.MODES[a[S_MODE]]
        for key in self.KEYS:
            s[key] = int(a[_KEYS[key]])
        return s

    def get_state(self) -> dict:
        return {"state": self.state, "rng": self.rng.bit_generator.state}

    def set_state(self, data: dict) -> None:
        s, a = data["state"], initial_state(self.n_directions)
        a[S_WATCH] = -1 if s.get("watch") is None else s["watch"]
        a[S_INIT] = int("d" in s)
        for key, i in _KEYS.items():
            if key in s:
                a[i] = int(s[key])
        if "mode" in s:
            a[S_MODE] = self.MODES.index(s["mode"])
        self.st[:] = a
        self.rng.bit_generator.state = data["rng"]


def initial_state(n_directions: int) -> np.ndarray:
    """A strategy's state before its first decision (no direction watched, the wall on the
    left: ``side`` = +90°, no lap begun)."""
    a = np.zeros(S_SIZE, np.int64)
    a[S_WATCH], a[S_SIDE], a[S_LAP_PC] = -1, n_directions // 4, -1
    return a


def heading_direction(heading_deg: float, n: int = N_DIRECTIONS) -> int:
    """The SDC direction nearest a heading (of ``n`` directions)."""
    return int(_heading_direction(heading_deg, n))


# ---- compiled helpers the rules share ------------------------------------------------------
@njit(cache=True, nogil=True)
def _start(p, drive):  # pragma: no cover
    """The rule's direction count; the drive cleared."""
    n = int(p[P_N])
    for k in range(n):
        drive[k] = 0.0
    return n


@njit(cache=True, nogil=True)
def _silent_for(st, sdc, d):  # pragma: no cover
    """Ticks the SDC of direction ``d`` has been silent while driven."""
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
    """Per direction, degrees to the nearest firing BC (180: none)."""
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
def _new_direction(rng, n, exclude):  # pragma: no cover
    """A random direction other than ``exclude`` (-1: any)."""
    m = n - 1 if 0 <= exclude < n else n
    j = rng.integers(0, m)
    return j if exclude < 0 or j < exclude else j + 1


def check_draws() -> bool:
    """numba's generator draws equal numpy's for the methods the strategies use (a
    guard for the compiled rules; tested)."""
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
