"""Anchoring, the slow term: the network learns its odometry's heading drift per metre
driven from the compass's own corrections, and cancels it (part of the anchoring;
``anchoring.drift_levels: 0`` leaves it out).

A robot without an IMU (``--odometry wheel-poor``) takes its heading from the difference
of its wheel speeds over the nominal track: a 0.5 % mismatch of the two wheel radii turns
the ring by a fixed angle per metre driven (2.5-3 degrees per metre on some seeds), a
drift the compass can only chase. A gyro's bias drifts it per second, which at the
robot's near-constant cruise speed is also nearly per metre. The compass's comparator
says which way the ring drifts each time it corrects; counting its corrections, the
network learns the drift's rate and adds the opposite turn to every metre it drives, so
that the compass is left only the noise (and the blind ring, with no compass, drifts
less). This is an integral term (the proportional one is the comparator), learned by
cells and held by latches, as the compass's memory is:

- ``hdd_count`` (2: CW, CCW): a signed counter pair of the comparator's spikes (a CCW
  correction +1 to CCW and -1 to CW, and the reverse), firing every ``drift_count`` net
  corrections one way; each spike gives its partner one threshold back, as the
  rotation counters do, so the pair holds the net count since its last spike.
- ``hdd`` (2 K, K = ``drift_levels``: K CCW levels, then K CW levels): a thermometer of
  latches (self-excitation d1), the learned drift. A CCW count spike sets the next CCW
  level (``hdd[i-1] (d1) x hdd_count[CCW]`` trees into ``hdd[i]``; the first level from
  the spike alone unless a CW level is set) or, if CW levels are set, clears the highest
  of them (``hdd[j] (d1) x hdd_count[CCW]`` inhibits ``hdd[j]``; each level is held up
  by the one above it, so only the top one falls); a CW count spike the mirror.
- ``hdd_out`` (2: CW, CCW): counters of the forward speed cell's spikes, one tree per
  level (``speed[FWD] x hdd[i]``, weight: level ``i``'s share of a spike), so that with
  levels set they fire at the learned rate per metre; backward speed spikes count the
  other way. Each spike is ``drift_correction_deg`` of rotation charge on ``rot`` and
  every ``rot_fine`` pair, given as the comparator's are.

Level ``i`` (0-based) adds ``drift_step * drift_growth**i`` degrees per metre: with growth
above 1 the first levels are fine (a gyro's bias is small) and the last coarse (a wheel
mismatch is large), so few latches span both.

Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gridbot.connectome.units import counter, identity, threshold_unit
from gridbot.engine import Multiply, Network, Projection

if TYPE_CHECKING:
    from gridbot.connectome.config import ConnectomeConfig

CW, CCW = 0, 1
FWD, BACK = 0, 1
#: a set level's hold, the support the level above gives it, and a count spike's
#: inhibition of the top level (support + hold - clear >= 0.5 > hold - clear)
HOLD, SUPPORT, CLEAR = 1.0, 1.0, 1.2


def drift_rates(cfg: ConnectomeConfig) -> np.ndarray:
    """Degrees per metre each level adds (``drift_levels`` values)."""
    a = cfg.anchoring
    return a.drift_step * a.drift_growth ** np.arange(a.drift_levels)


def add_heading_drift(net: Network, cfg: ConnectomeConfig) -> tuple[list[str], str]:
    """The drift term (module docstring); returns its populations and the one whose
    spikes are rotation charge (``hdd_out``)."""
    a, dt = cfg.anchoring, cfg.dt
    k, n = a.drift_levels, a.drift_count
    net.add(counter("hdd_count", 2, dt, threshold=float(n)))
    net.add(Projection("hdd_count_partner", "hdd_count", "hdd_count",
                       np.array([[0.0, n], [n, 0.0]], dtype=float), delay=1))  # fmt: skip
    net.add(Projection("hd_cmp_hdd_count", "hd_cmp", "hdd_count", identity(2), delay=1))
    net.add(Projection("hd_cmp_hdd_count_partner", "hd_cmp", "hdd_count",
                       np.ones((2, 2)) - identity(2), delay=1, sign="inh"))  # fmt: skip
    # the latches: CCW levels 0..k-1, then CW levels k..2k-1
    net.add(threshold_unit("hdd", 2 * k, dt))
    net.add(Projection("hdd_hold", "hdd", "hdd", identity(2 * k, HOLD), delay=1))
    sup = np.zeros((2 * k, 2 * k))
    for s in (0, k):  # level i+1 holds level i up
        sup[s + 1 : s + k, s : s + k - 1] = identity(k - 1, SUPPORT)
    net.add(Projection("hdd_support", "hdd", "hdd", sup, delay=1))
    first = np.zeros((2, 2 * k))
    first[CCW, 0], first[CW, k] = 1.0, 1.0  # a count spike sets its side's first level
    net.add(Projection("hdd_count_first", "hdd_count", "hdd", first, delay=1))
    other = np.zeros((2 * k, 2 * k))
    other[k, 0], other[0, k] = 2.0, 2.0  # ... unless the other side has a level set
    net.add(Projection("hdd_first_block", "hdd", "hdd", other, delay=1, sign="inh"))
    # set the next level: tree 0 with the CCW count (CCW posts), tree 1 with the CW count
    up = -np.ones((2, 2 * k), dtype=np.int64)
    up[0, 1:k] = np.arange(0, k - 1)
    up[1, k + 1 :] = np.arange(k, 2 * k - 1)
    net.add(Multiply("hdd_up", "hdd", "hdd", up, "hdd_count", np.array([CCW, CW]),
                     a_delay=1, b_delay=1))  # fmt: skip
    # clear the top level of the other side: a CCW count inhibits the set CW levels
    down = -np.ones((2, 2 * k), dtype=np.int64)
    down[0, k:] = np.arange(k, 2 * k)
    down[1, :k] = np.arange(0, k)
    net.add(Multiply("hdd_down", "hdd", "hdd", down, "hdd_count", np.array([CCW, CW]),
                     a_weight=CLEAR, a_delay=1, b_delay=1, sign="inh"))  # fmt: skip
    # the output: per speed spike, each set level's share of a correction spike
    share = drift_rates(cfg) * cfg.odometry.distance_per_spike / a.drift_correction_deg
    out = np.empty((2 * k, 2), dtype=np.int64)  # trees 0..k-1 forward, k..2k-1 backward
    out[:k, CCW], out[:k, CW] = np.arange(k), np.arange(k, 2 * k)
    out[k:, CCW], out[k:, CW] = np.arange(k, 2 * k), np.arange(k)
    weight = np.tile(share, 2)[:, None] * np.ones((1, 2))
    net.add(counter("hdd_out", 2, dt))
    net.add(Multiply("hdd_out_from_speed", "hdd_out", "hdd", out, "speed",
                     np.repeat([FWD, BACK], k), a_weight=weight, a_delay=1))  # fmt: skip
    return ["hdd_count", "hdd", "hdd_out"], "hdd_out"
