"""Odometry counters (speed, CW/CCW rotation) and the head-direction ring (HDC).

- ``speed`` (2: index 0 = forward, 1 = backward): a signed counter pair (below), one
  spike per ``distance_per_spike`` metres, so zero-mean odometry noise does not drift.
- ``rot`` (2: index 0 = CW, 1 = CCW): a *signed* counter built from two counters. The
  encoder gives CCW the signed turn ``+dθ`` and CW ``-dθ`` (degrees); each spike gives its
  partner one threshold back next tick, so ``v_CW + v_CCW`` stays one threshold, both never
  fire together and the HDC cell is always the rounded heading.
- ``hdc`` (360): memoryless ring, one-cell bump held by self-excitation (d1), shifted by
  the multiplicative trees ``HDC[i-1] (d1) x CCW`` / ``HDC[i+1] (d1) x CW`` and left by
  ``HDC[i] (d1) x turn`` (inhibitory).
- ``rot_fine`` (2 (K - 1), K = ``fine_steps``): K - 1 more signed rotation counter pairs
  with the same input, calibrated so that pair ``j`` fires when the residual heading
  ``delta`` (true heading - HDC cell, in cells, in [-0.5, 0.5)) crosses ``o_j = -0.5 + j/K``.
- ``hd_fine`` (K - 1): latch ``j`` = ``delta > o_j``: self (d1) + pair j CCW - pair j CW
  - main CCW + main CW (all d0), threshold 0.5. A main CCW spike wraps delta to -0.5
  (latches clear) unless pair j fired in the same tick (then it crossed o_j after the
  wrap: unchanged), and symmetrically for CW. The residual is then
  ``-1/2 + 1/(2K) + (1/K) sum_j latch_j`` cells, to within 1/(2K).

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.units import counter, identity, threshold_unit
from gridbot.engine import Multiply, Network, Projection

CW, CCW = 0, 1
FWD, BACK = 0, 1


def add_odometry(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt = cfg.dt
    deg = 360.0 / cfg.head_direction.n_cells
    delta = cfg.odometry.distance_per_spike
    net.add(counter("speed", 2, dt, threshold=delta, input_port=True))
    net.add(Projection("speed_partner", "speed", "speed", np.array([[0.0, delta], [delta, 0.0]]),
                       delay=1))  # fmt: skip
    net.add(counter("rot", 2, dt, threshold=deg, input_port=True))
    net.add(Projection("rot_partner", "rot", "rot", np.array([[0.0, deg], [deg, 0.0]]),
                       delay=1))  # fmt: skip
    m = cfg.head_direction.fine_steps - 1
    if m == 0:
        return ["speed", "rot"]
    net.add(counter("rot_fine", 2 * m, dt, threshold=deg, input_port=True))
    pair = np.kron(np.eye(m), np.array([[0.0, deg], [deg, 0.0]]))
    net.add(Projection("rot_fine_partner", "rot_fine", "rot_fine", pair, delay=1))
    return ["speed", "rot", "rot_fine"]


def add_head_direction(net: Network, cfg: ConnectomeConfig) -> list[str]:
    n = cfg.head_direction.n_cells
    net.add(threshold_unit("hdc", n, cfg.dt, input_port=True))
    net.add(Projection("hdc_hold", "hdc", "hdc", identity(n), delay=1))
    i = np.arange(n)
    net.add(Multiply("hdc_shift", "hdc", "hdc", np.stack([(i - 1) % n, (i + 1) % n]),
                     "rot", np.array([CCW, CW]), a_delay=1))  # fmt: skip
    net.add(Multiply("hdc_leave", "hdc", "hdc", np.stack([i, i]), "rot", np.array([CCW, CW]),
                     a_delay=1, sign="inh"))  # fmt: skip
    m = cfg.head_direction.fine_steps - 1
    if m == 0:
        return ["hdc"]
    net.add(threshold_unit("hd_fine", m, cfg.dt, input_port=True))  # port: calibration
    net.add(Projection("hd_fine_hold", "hd_fine", "hd_fine", identity(m), delay=1))
    j = np.arange(m)
    set_, clear = np.zeros((2 * m, m)), np.zeros((2 * m, m))
    set_[2 * j + CCW, j] = 1.0
    clear[2 * j + CW, j] = 1.0
    net.add(Projection("rot_fine_set", "rot_fine", "hd_fine", set_))
    net.add(Projection("rot_fine_clear", "rot_fine", "hd_fine", clear, sign="inh"))
    wrap_ccw, wrap_cw = np.zeros((2, m)), np.zeros((2, m))
    wrap_ccw[CCW], wrap_cw[CW] = 1.0, 1.0
    net.add(Projection("rot_wrap_clear", "rot", "hd_fine", wrap_ccw, sign="inh"))
    net.add(Projection("rot_wrap_set", "rot", "hd_fine", wrap_cw))
    return ["hdc", "hd_fine"]


def fine_offsets(cfg: ConnectomeConfig) -> np.ndarray:
    """Residual (in HDC cells) at which each extra counter pair fires: ``-1/2 + j/K``."""
    k = cfg.head_direction.fine_steps
    return -0.5 + np.arange(1, k) / k
