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
    return ["speed", "rot"]


def add_head_direction(net: Network, cfg: ConnectomeConfig) -> list[str]:
    n = cfg.head_direction.n_cells
    net.add(threshold_unit("hdc", n, cfg.dt, input_port=True))
    net.add(Projection("hdc_hold", "hdc", "hdc", identity(n), delay=1))
    i = np.arange(n)
    net.add(Multiply("hdc_shift", "hdc", "hdc", np.stack([(i - 1) % n, (i + 1) % n]),
                     "rot", np.array([CCW, CW]), a_delay=1))  # fmt: skip
    net.add(Multiply("hdc_leave", "hdc", "hdc", np.stack([i, i]), "rot", np.array([CCW, CW]),
                     a_delay=1, sign="inh"))  # fmt: skip
    return ["hdc"]
