"""Place cells (PC), the token chain that picks the next free PC, and recruitment relays.

- ``relay0`` (1): border drive = any near SBC (d0); ``relay1`` (1): the decision module's
  recruitment drive (input port). Both are inhibited by every PC spike of the last tick
  (d1): a relay fires only when a drive is present and no PC fired. ``relay0`` inhibits
  ``relay1`` (d0), so at most one relay fires per tick.
- ``token`` (500): one active cell = the next free PC. Held by self-excitation (d1);
  a relay spike (d1) moves it one cell on (``token[i-1] x relay`` / ``token[i] x relay``
  inhibitory). After the last PC there is no token: the pool is exhausted.
- ``pc`` (500): drive ``token[i] (d1) x relay (d0)``; GC -> PC synapses start empty and
  are created by one-shot STDP (A = 1) on the recruitment tick only (gate = the relay
  that recruited): ``gc{L}_pc0`` (gate relay0, PC0, small field) and ``gc{L}_pc1`` (gate
  relay1, PC1, larger field). A PC's type is the projection that holds its synapses.
  A PC fires where at least ``pc{0,1}_fraction`` of the GC cells it learned are active.
"""

from __future__ import annotations

import math

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.grid import disc_offsets, gc_names
from gridbot.connectome.units import identity, threshold_unit
from gridbot.engine import STDP, Multiply, Network, Projection

BIG = 100.0


def field_weights(cfg: ConnectomeConfig) -> tuple[float, float]:
    """(wmax PC0, wmax PC1): ``threshold / (c - 1/2)`` with ``c`` active learned cells."""
    n_learned = len(cfg.grid.spacings) * len(disc_offsets(cfg.grid.bump_radius))
    p = cfg.place
    out = []
    for frac in (p.pc0_fraction, p.pc1_fraction):
        c = max(1, math.ceil(frac * n_learned - 1e-9))
        out.append(p.threshold / (c - 0.5))
    return out[0], out[1]


def add_place(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, p, s = cfg.dt, cfg.place, cfg.sensory
    n = p.n_cells
    near = np.zeros((s.n_bands * s.n_offsets, 1))
    near[: s.n_offsets] = 1.0
    net.add(threshold_unit("relay0", 1, dt))
    net.add(Projection("sbc_relay0", "sbc", "relay0", near))
    net.add(threshold_unit("relay1", 1, dt, input_port=True))
    net.add(Projection("relay0_relay1", "relay0", "relay1", BIG, sign="inh"))
    net.add(threshold_unit("token", n, dt, input_port=True))
    net.add(Projection("token_hold", "token", "token", identity(n), delay=1))
    i = np.arange(n)
    prev = np.where(i > 0, i - 1, -1)[None, :]
    net.add(threshold_unit("pc", n, dt, threshold=p.threshold))
    for r in ("relay0", "relay1"):
        net.add(Multiply(f"token_shift_{r}", "token", "token", prev, r, [0], a_delay=1,
                         b_delay=1))  # fmt: skip
        net.add(Multiply(f"token_leave_{r}", "token", "token", i[None, :], r, [0], a_delay=1,
                         b_delay=1, sign="inh"))  # fmt: skip
        net.add(Multiply(f"pc_drive_{r}", "pc", "token", i[None, :], r, [0], a_delay=1,
                         a_weight=2 * p.threshold))  # fmt: skip
        net.add(Projection(f"pc_{r}", "pc", r, BIG, delay=1, sign="inh"))
    w0, w1 = field_weights(cfg)
    for gc in gc_names(cfg):
        for kind, gate, w in (("pc0", "relay0", w0), ("pc1", "relay1", w1)):
            net.add(Projection(f"{gc}_{kind}", gc, "pc", 1.0, plasticity=STDP(
                A=1.0, wmax=w, tau_pre=0.0, start_empty=True, gate=gate)))  # fmt: skip
    return ["relay0", "relay1", "token", "pc"]
