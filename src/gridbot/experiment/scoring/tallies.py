"""Ground-truth tallies while a run goes: what accumulates tick by tick for the report.

:class:`Scorer` counts contact onsets and contact ticks per stage and, in stages without
vision, samples the blind walk every :data:`BLIND_SAMPLE_M` of true path: at each sample
the recalled border cells are compared with what vision would have reported (the
world's unfaulted scan at the true heading) and kept with the true position (the map in
use along the walk) and whether the robot was touching a wall. Sampling by distance, not
by time, keeps a robot that stands still (or presses against a wall) from scoring its
one view over and over. Nothing here is shown to the network or the decision module;
its state is checkpointed with the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

#: the blind walk is sampled every this much true path (m)
BLIND_SAMPLE_M = 0.1


@dataclass
class Counters:
    """Everything the report needs that accumulates tick by tick (checkpointed)."""

    collisions: dict[str, int] = field(default_factory=dict)
    collision_ticks: list[int] = field(default_factory=list)
    #: ticks spent touching a wall, per stage
    contact_ticks: dict[str, int] = field(default_factory=dict)
    #: blind-stage BC agreement, summed over the blind samples
    blind_tp: int = 0
    blind_fp: int = 0
    blind_fn: int = 0
    #: ``(tick, true x, true y, firing BC indices, in contact, tp, fp, fn)`` every
    #: ``BLIND_SAMPLE_M`` of true path in stages without vision: the recalled map the
    #: robot used, scored against the walls where it was
    blind_samples: list = field(default_factory=list)
    #: true path (m) since the last blind sample, and the true position a tick ago
    blind_travel_m: float = 0.0
    last_xy: tuple | None = None


class Scorer:
    """Per-tick ground-truth scoring of one run (see the module docstring)."""

    def __init__(self, stage_names: list[str], ray_angles_deg: np.ndarray, border_near_m: float,
                 blind_sample_m: float = BLIND_SAMPLE_M) -> None:  # fmt: skip
        self.counters = Counters(collisions={name: 0 for name in stage_names},
                                 contact_ticks={name: 0 for name in stage_names})  # fmt: skip
        self.ray_deg = np.asarray(ray_angles_deg, dtype=float)
        self.border_near_m = float(border_near_m)
        self.blind_sample_m = float(blind_sample_m)

    def tick(self, tick: int, stage: Any, agent: Any, obs: Any, act: Any) -> None:
        c = self.counters
        if obs.new_collisions:
            c.collisions[stage.name] += 1
            c.collision_ticks.append(tick)
        contact = bool(agent.base.in_contact)
        if contact:
            c.contact_ticks[stage.name] += 1
        true = agent.true_pose()
        x, y = float(true[0]), float(true[1])
        step = path_step(c.last_xy, x, y)
        c.last_xy = (x, y)
        if stage.vision:
            return
        c.blind_travel_m += step
        if c.blind_travel_m >= self.blind_sample_m:  # the recalled map where the robot is
            c.blind_travel_m = 0.0
            raw = agent.unfaulted_observation()
            tp, fp, fn = _blind_agreement(math.degrees(true[2]), self.ray_deg, raw.scan,
                                          self.border_near_m, act.bc)  # fmt: skip
            c.blind_tp += tp
            c.blind_fp += fp
            c.blind_fn += fn
            bc = tuple(np.flatnonzero(act.bc).tolist())
            c.blind_samples.append((tick, x, y, bc, contact, tp, fp, fn))


def path_step(last: tuple | None, x: float, y: float) -> float:
    """The true path since ``last`` (0 on the first tick); the compiled loop does the same
    arithmetic (no ``hypot``: its last bit differs between libraries)."""
    if last is None:
        return 0.0
    dx, dy = x - last[0], y - last[1]
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True, nogil=True)
def _blind_agreement(heading_deg, ray_deg, scan, near_m, bc):  # pragma: no cover
    """``(tp, fp, fn)`` of the BC spikes ``bc`` against the walls the scan sees nearer
    than ``near_m``, over the BC directions the rays cover (10° bins of true heading +
    ray angle, centred on the BCs' directions as ``groundtruth.true_border_directions``;
    report v14 and before: from the BC's direction to the next)."""
    n = bc.size
    width = 360.0 / n
    seen = np.zeros(n, np.bool_)
    truth = np.zeros(n, np.bool_)
    for i in range(ray_deg.size):
        b = int(((heading_deg + ray_deg[i] + width / 2) % 360.0) // width) % n
        seen[b] = True
        if scan[i] < near_m:
            truth[b] = True
    tp = fp = fn = 0
    for b in range(n):
        if not seen[b]:
            continue
        if bc[b]:
            if truth[b]:
                tp += 1
            else:
                fp += 1
        elif truth[b]:
            fn += 1
    return tp, fp, fn
