"""The decision strategies as plain Python: the independent reference of the tests.

The strategies Gridbot runs are the compiled rules of :mod:`gridbot.experiment.decision`
(one function each, called from the compiled loop and from Python alike). This file keeps
the same rules written a second way, readably and without numba, so that
``test_compiled_decision.py`` can check the shipped rules against them on long random
activity sequences (same drives, recruitment, state and random draws). Nothing in
``src/`` imports it.

Each strategy reads only network activity (an :class:`~gridbot.connectome.Activity`
from ``Brain.activity``: this tick's spikes of SDC, BC, PC, the near SBCs, LMC and the
forward speed cell, the decoded heading on demand) plus the stage's mode, and writes the
SDC decision drive (one value per step direction, 8 by default: 0°, 45°, ..., 315°) and
the PC1 recruitment drive. None of them ever sees the true pose or the true map.
Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from gridbot.connectome.activity import Activity
from gridbot.errors import ValidationError, check_keys

__all__ = ["Activity", "Blind", "Decision", "Explore", "Strategy", "WallFollow", "make_strategy"]

#: the paper's 8 step directions (0°, 45°, ..., 315°); ``step.n_directions`` may be any
#: multiple of 4 (the strategies turn by quarter and half turns)
N_DIRECTIONS = 8
#: decision drive of the chosen direction (SDC threshold is 1; leaky SDCs need more)
DRIVE = 1.5


@dataclass
class Decision:
    drive: np.ndarray  # (n_directions,) SDC decision drive
    recruit: float  # PC1 recruitment drive


def _one_hot(d: int, n: int = N_DIRECTIONS, strength: float = DRIVE) -> np.ndarray:
    out = np.zeros(n)
    out[d % n] = strength
    return out


def ranked_drive(
    order: list[int], top: float = 1.0, step: float = 0.05, n: int = N_DIRECTIONS
) -> np.ndarray:
    """Graded drive: ``order[0]`` strongest, then the others, for the SDC WTA."""
    out = np.zeros(n)
    for rank, d in enumerate(order):
        out[d % n] = max(top - rank * step, 0.0)
    return out


def heading_direction(heading_deg: float, n: int = N_DIRECTIONS) -> int:
    """The SDC direction nearest a heading (of ``n`` directions)."""
    if not np.isfinite(heading_deg):
        return 0
    return int(np.round(heading_deg / (360.0 / n))) % n


@dataclass
class Strategy:
    """Base class: ``decide(activity) -> Decision``; state is plain data (checkpointable)."""

    seed: int = 0
    blocked_ticks: int = 25  # ticks with the driven SDC silent before it counts as blocked
    state: dict = field(default_factory=dict)
    n_directions: int = N_DIRECTIONS
    hd_cells: int = 360
    spike_m: float = 0.003
    block_deg: float = 30.0

    def __post_init__(self) -> None:
        n = self.n_directions
        if isinstance(n, bool) or not isinstance(n, int) or n < 4 or n % 4:
            raise ValidationError(
                f"step.n_directions: the decision strategies turn by quarter and half turns, "
                f"so it must be a multiple of 4 (got {n!r}); use 8 (the paper's) or 4, 12, 16"
            )
        self.rng = np.random.Generator(np.random.PCG64(self.seed))

    def get_state(self) -> dict:
        return {"state": dict(self.state), "rng": self.rng.bit_generator.state}

    def set_state(self, data: dict) -> None:
        self.state = dict(data["state"])
        self.rng.bit_generator.state = data["rng"]

    def decide(self, act: Activity) -> Decision:  # pragma: no cover - abstract
        raise NotImplementedError

    # helpers shared by the strategies
    def _clearance(self, act: Activity) -> np.ndarray:
        """Per SDC direction, the angle (degrees) to the nearest firing BC (180: none)."""
        n, m = act.bc.size, self.n_directions
        if not act.bc.any():
            return np.full(m, 180.0)
        bc_deg = (np.flatnonzero(act.bc) + 0.5) * 360.0 / n  # bin centres
        d_deg = np.arange(m) * 360.0 / m
        diff = np.abs((d_deg[:, None] - bc_deg[None, :] + 180.0) % 360.0 - 180.0)
        return diff.min(axis=1)

    def _silent_for(self, act: Activity, d: int) -> int:
        """Ticks the SDC of direction ``d`` has been silent while driven."""
        s = self.state
        if s.get("watch") != d:
            s["watch"], s["silent"] = d, 0
        s["silent"] = 0 if act.sdc[d] else s["silent"] + 1
        return s["silent"]


@dataclass
class WallFollow(Strategy):
    """The reference form of ``gridbot.experiment.decision.WallFollow``."""

    probe_after: int = 60
    outer_corner_ticks: int = 250
    recruit: float = 1.0
    vision: bool = True
    adapt_after: int = 3000
    adapt_min: int = 50
    leave_obstacles: bool = True
    lap_turn_deg: float = 300.0
    lap_give_up_deg: float = 720.0
    lap_min_m: float = 3.0
    stuck_ticks: int = 1000

    def _lap(self, act: Activity, side: int) -> bool:
        """Whether a lap round an obstacle closed and the robot leaves it."""
        s, n = self.state, self.n_directions
        if s["mode"] == "seek":
            s["lap_pc"] = -1
            return False
        if s["lap_pc"] < 0:
            if act.first_pc >= 0:
                s["lap_pc"], s["lap_turn"], s["lap_moved"] = act.first_pc, 0, 0
            return False
        s["lap_turn"] += act.turn
        s["lap_moved"] += int(act.moved)
        turn = s["lap_turn"] if side > 0 else -s["lap_turn"]
        spikes_per_deg = self.hd_cells / 360.0
        if abs(turn) >= self.lap_give_up_deg * spikes_per_deg:
            s["lap_pc"] = -1
            return False
        if abs(turn) < self.lap_turn_deg * spikes_per_deg or not (
                0 <= act.first_pc <= s["lap_pc"]):  # fmt: skip
            return False
        s["lap_pc"] = -1
        if turn < 0:
            if s["lap_moved"] * self.spike_m >= self.lap_min_m:
                s["boundary_laps"] += 1
                return False
            s["short_laps"] += 1
        else:
            s["obstacle_laps"] += 1
        s.update(d=(s["d"] - side + int(self.rng.integers(0, 3)) - 1) % n, mode="seek", t=0,
                 lost=0)  # fmt: skip
        return True

    def _adapt_side(self, act: Activity) -> int:
        s = self.state
        s["seen_l"] = s.get("seen_l", 0) + int(act.near_left)
        s["seen_r"] = s.get("seen_r", 0) + int(act.near_right)
        side = s.get("side", self.n_directions // 4)  # +: the wall on the left, 90°
        if s["seen_t"] == self.adapt_after:
            seen_wall, seen_other = (s["seen_l"], s["seen_r"]) if side > 0 else (
                s["seen_r"], s["seen_l"])  # fmt: skip
            if seen_wall == 0 and seen_other >= self.adapt_min:
                side = -side
        s["side"] = side
        return side

    def decide(self, act: Activity) -> Decision:
        s = self.state
        if "d" not in s:
            d0 = heading_direction(act.heading_deg, self.n_directions)
            s.update(d=d0, mode="seek", t=0, lost=0, seen_t=0, lap_pc=-1, lap_turn=0,
                     obstacle_laps=0, boundary_laps=0, lap_moved=0, short_laps=0, still=0,
                     escapes=0)  # fmt: skip
        s["t"] += 1
        s["seen_t"] += 1
        side = self._adapt_side(act)
        d, n = s["d"], self.n_directions
        s["still"] = 0 if act.moved else s["still"] + 1
        if 0 < self.stuck_ticks <= s["still"]:  # no forward step for long: turn away
            s.update(d=(d - side) % n, mode="follow", t=0, lost=0, still=0)
            s["escapes"] += 1
            return Decision(_one_hot(s["d"], n), self.recruit)
        if s["mode"] == "seek":  # go straight until a wall blocks, then put it on the side
            if self._silent_for(act, d) >= self.blocked_ticks:
                s.update(d=(d - side) % n, mode="follow", t=0, lost=0)
        elif s["mode"] == "follow":
            s["lost"] = 0 if act.pc0_active else s["lost"] + 1
            if self._silent_for(act, d) >= self.blocked_ticks:
                s.update(d=(d - side) % n, t=0, lost=0)  # inner corner: turn away
            elif s["lost"] >= self.probe_after:
                s.update(mode="probe", t=0, moved=0)
        else:  # probe towards the wall side
            w = (d + side) % n
            s["moved"] = s.get("moved", 0) + int(act.lmc)
            # the wall is seen (a PC0 is recruited there if none fires); blind, a PC0 of
            # the learned route is as good as seeing the wall
            if act.border_near or (not self.vision and act.pc0_active):
                s.update(mode="follow", t=0, lost=0)
            elif s["moved"] >= self.outer_corner_ticks:
                s.update(d=w, mode="follow", t=0, lost=0)  # outer corner: turn towards
            elif self._silent_for(act, w) >= self.blocked_ticks:
                s.update(mode="follow", t=0, lost=0)
            if not (self.leave_obstacles and self._lap(act, side)):
                return Decision(_one_hot(w, n), self.recruit)
            return Decision(_one_hot(s["d"], n), self.recruit)
        if self.leave_obstacles:
            self._lap(act, side)
        return Decision(_one_hot(s["d"], n), self.recruit)


@dataclass
class Explore(Strategy):
    """The reference form of ``gridbot.experiment.decision.Explore``."""

    mean_run_ticks: float = 800.0
    recruit: float = 1.0
    recruit_every: int = 1

    def _new_direction(self, exclude: int | None = None) -> int:
        choices = [k for k in range(self.n_directions) if k != exclude]
        return int(self.rng.choice(choices))

    def decide(self, act: Activity) -> Decision:
        s = self.state
        if "d" not in s:
            s.update(d=self._new_direction(), left=int(self.rng.exponential(self.mean_run_ticks)))
        s["left"] -= 1
        if s["left"] <= 0 or self._silent_for(act, s["d"]) >= self.blocked_ticks:
            s.update(
                d=self._new_direction(exclude=s["d"]),
                left=int(self.rng.exponential(self.mean_run_ticks)) + 1,
            )
        return Decision(_one_hot(s["d"], self.n_directions), self._recruit_drive(act))

    def _recruit_drive(self, act: Activity) -> float:
        every = max(1, int(self.recruit_every))
        return self.recruit if act.tick % every == 0 else 0.0


@dataclass
class Blind(Explore):
    """The reference form of ``gridbot.experiment.decision.Blind``."""

    outside_ticks: int = 40
    avoid_deg: float = 45.0
    recruit: float = 0.0
    retrace: float = 2.0
    away_steps: int = 2
    stall_ticks: int = 12
    search_doublings: int = 4
    jam_ticks: int = 100
    escape_drive: float = 200.0
    reflex_escape: bool = True
    felt_ticks: int = 400

    def _felt_clear(self, act: Activity) -> np.ndarray:
        """The clearance, with the wall the last stall reflex felt as a border in its step
        direction while felt_ticks forward ticks have not passed."""
        clear = self._clearance(act)
        if self.state.get("felt_left", 0) > 0:
            n = self.n_directions
            d = np.arange(n) * 360.0 / n
            f = self.state["felt"] * 360.0 / n
            clear = np.minimum(clear, np.abs((d - f + 180.0) % 360.0 - 180.0))
        return clear

    def _open(self, bc: np.ndarray) -> np.ndarray:
        """Per direction, whether no firing BC lies within block_deg (the SDC block)."""
        n = self.n_directions
        if not bc.any():
            return np.ones(n, bool)
        bc_deg = np.flatnonzero(bc) * 360.0 / bc.size
        d_deg = np.arange(n) * 360.0 / n
        diff = np.abs((bc_deg[None, :] - d_deg[:, None] + 180.0) % 360.0 - 180.0)
        return ~(diff <= self.block_deg).any(axis=1)

    def _jammed(self, act: Activity) -> bool:
        """jam_ticks ticks in a row with no SDC firing and every direction blocked."""
        s = self.state
        if self.jam_ticks <= 0:
            return False
        jam = not act.sdc.any() and not self._open(act.bc).any()
        s["jam"] = s.get("jam", 0) + 1 if jam else 0
        if s["jam"] >= self.jam_ticks:
            s["jam"] = 0
            return True
        return False

    def _stalled(self, act: Activity) -> bool:
        """Forward drive without forward speed spikes, or with the load cell firing, for
        ``stall_ticks`` ticks, in any mode; the count starts again after each reflex."""
        s = self.state
        free = act.moved and not act.loaded  # a speed spike while the drive does not push
        if free or not act.lmc:
            s["stall"] = 0 if free else s.get("stall", 0)
            return False
        s["stall"] = s.get("stall", 0) + 1
        if 0 < self.stall_ticks <= s["stall"]:
            s["stall"] = 0
            return True
        return False

    def _clear_direction(
        self, clear: np.ndarray, exclude: int | None = None, near: int | None = None,
        bc: np.ndarray | None = None,
    ) -> int:  # fmt: skip
        n = clear.size
        open_ = np.ones(n, bool) if bc is None else self._open(bc)
        return _pick(self.rng, clear, self.avoid_deg, exclude, near, self.away_steps, open_)

    def _reach(self) -> float:
        """How far (LMC ticks) an excursion out of the map goes: doubled per search."""
        k = min(self.state.get("tries", 0), max(self.search_doublings, 0))
        return self.outside_ticks * 2.0**k

    def decide(self, act: Activity) -> Decision:
        s, n = self.state, self.n_directions
        if "d" not in s:
            s.update(
                d=heading_direction(act.heading_deg, n),
                mode="go",
                out=0,
                left=int(self.rng.exponential(self.mean_run_ticks)) + 1,
                reflexes=0,
                tries=0,
                searches=0,
                jam_escapes=0,
                jam=0,
                reflex_escapes=0,
                felt=0,
                felt_left=0,
            )
            s["came"] = s["d"]
        stalled = self._stalled(act)
        if s["felt_left"] > 0:
            s["felt_left"] -= int(act.lmc)
        if stalled:
            s["reflexes"] += 1
            s.update(felt=s["came"], felt_left=self.felt_ticks)  # the wall felt: avoid it
        if act.pc_active:
            s["tries"] = 0
        if act.moved and act.sdc.any():  # the way the robot came
            s["came"] = int(np.flatnonzero(act.sdc)[0])
        # blocked all round: back out
        if s["mode"] not in ("escape", "reflex") and self._jammed(act):
            s["jam_escapes"] += 1
            s.update(mode="escape", led_out=s["came"], back=(s["came"] + n // 2) % n,
                     back_left=self.outside_ticks)  # fmt: skip
        if s["mode"] in ("escape", "reflex"):
            s["back_left"] -= int(act.lmc)
            if not stalled and s["back_left"] > 0:
                return Decision(_one_hot(s["back"], n, self.escape_drive), self.recruit)
            near = s["back"] if s["mode"] == "reflex" else None  # away from the wall met
            s.update(
                mode="go",
                out=0,
                d=self._clear_direction(
                    self._felt_clear(act), exclude=s["led_out"], near=near, bc=act.bc
                ),  # fmt: skip
                left=int(self.rng.exponential(self.mean_run_ticks)) + 1,
            )
            stalled = False
        if s["mode"] == "go":
            s["left"] -= 1
            if act.pc_active:
                s["out"] = 0
            elif act.lmc:
                s["out"] += 1
            if s["out"] >= self._reach() or (stalled and s["out"] > 0):  # retrace
                back_left = int(self.retrace * s["out"]) + 5
                back = (s["d"] + n // 2) % n
                s.update(mode="back", back=back, back_left=back_left, led_out=s["d"])
                stalled = False
            else:
                clear = self._felt_clear(act)
                near_wall = clear[s["d"]] < self.avoid_deg
                rev = (s["d"] + n // 2) % n
                if stalled and self.reflex_escape and not self._open(act.bc)[rev]:
                    # the way back blocked by recalled borders: escape along it
                    s["reflex_escapes"] += 1
                    s.update(mode="reflex", led_out=s["d"], back=rev,
                             back_left=self.outside_ticks)  # fmt: skip
                    return Decision(_one_hot(rev, n, self.escape_drive), self.recruit)
                if stalled:  # an obstacle the map lacks: back off the way we came
                    s.update(d=rev, left=int(self.rng.exponential(self.mean_run_ticks)) + 1)
                elif (s["left"] <= 0 or near_wall
                        or self._silent_for(act, s["d"]) >= self.blocked_ticks):  # fmt: skip
                    s.update(
                        d=self._clear_direction(clear, exclude=s["d"], near=s["d"], bc=act.bc),
                        left=int(self.rng.exponential(self.mean_run_ticks)) + 1,
                    )
        if s["mode"] == "back":
            s["back_left"] -= int(act.lmc)
            if stalled:  # a wall on the way back
                s["back_left"] = 0
            blocked = self._silent_for(act, s["back"]) >= self.blocked_ticks
            if s["back_left"] <= 0 and not act.pc_active:
                if self.search_doublings < 0:
                    s["mode"] = "lost"  # retraced without finding the map: stay put
                else:  # the next search excursion
                    s["tries"] += 1
                    s["searches"] += 1
                    s.update(mode="go", out=0, d=(s["back"] + (3 * n) // 8) % n)
                    s["left"] = int(10.0 * self._reach())
            elif act.pc_active or s["back_left"] <= 0 or blocked:
                s.update(
                    mode="go",
                    out=0,
                    d=self._clear_direction(self._felt_clear(act), exclude=s["led_out"], bc=act.bc),
                    left=int(self.rng.exponential(self.mean_run_ticks)) + 1,
                )
            else:
                return Decision(_one_hot(s["back"], n), self.recruit)
        if s["mode"] == "lost":
            if act.pc_active:  # a PC fires again (e.g. drift back into a field)
                s.update(mode="go", out=0)
            else:
                return Decision(np.zeros(n), self.recruit)
        return Decision(_one_hot(s["d"], n), self.recruit)


def _pick(rng: np.random.Generator, clear: np.ndarray, avoid: float, exclude,
          near: int | None = None, away: int = 0,
          open_: np.ndarray | None = None) -> int:  # fmt: skip
    """A random direction at least ``avoid`` degrees from every recalled border (not
    ``exclude``; with ``near``, one of those the fewest steps from ``near``, or with
    ``away`` > 0 the clearest of those at most ``away`` steps from it); if there is none,
    the clearest one."""
    n = clear.size
    ok = [k for k in range(n) if k != exclude and clear[k] >= avoid]
    if ok and near is not None:
        steps = [min((k - near) % n, (near - k) % n) for k in ok]
        within = [k for k, st in zip(ok, steps, strict=True) if st <= away]
        if within:
            best = max(clear[k] for k in within)
            ok = [k for k in within if clear[k] == best]
        else:
            ok = [k for k, st in zip(ok, steps, strict=True) if st == min(steps)]
    if ok:
        return int(rng.choice(ok))
    if open_ is not None and open_.any():  # the clearest the SDC layer does not block
        return int(np.flatnonzero(open_)[np.argmax(clear[open_])])
    return int(np.argmax(clear))


def make_strategy(
    name: str,
    seed: int,
    vision: bool = True,
    params: dict | None = None,
    where: str = "",
    n_directions: int = N_DIRECTIONS,
    hd_cells: int = 360,
    spike_m: float = 0.003,
) -> Strategy:
    """The strategy ``name``; without vision it never asks for recruitment (the map is
    what was learned with vision). ``params`` set its fields (checked: unknown names are
    an error naming ``where`` and the valid ones); ``n_directions`` is the connectome's
    ``step.n_directions``."""
    table = {"wall_follow": WallFollow, "explore": Explore, "blind": Blind}
    cls = table[name]
    kw: dict = {} if vision else {"recruit": 0.0}
    if cls is WallFollow:
        kw["vision"] = vision
    if params:
        fixed = ("seed", "state", "vision", "n_directions", "hd_cells", "spike_m", "block_deg")
        allowed = [f.name for f in fields(cls) if f.name not in fixed]
        check_keys(f"{where or name}.params", params, allowed)
        kw.update(params)
    return cls(seed=seed, n_directions=n_directions, hd_cells=hd_cells, spike_m=spike_m, **kw)
