"""Place cells (PC), the token chain that picks the next free PC, and recruitment relays.

- ``relay0`` (1): border drive = any near SBC (d0); ``relay1`` (1): the decision module's
  recruitment drive (input port). Both are inhibited by every PC spike of the last tick
  (d1): a relay fires only when a drive is present and no PC fired. ``relay0`` inhibits
  ``relay1`` (d0), so at most one relay fires per tick.
- ``token`` (500): one active cell = the next free PC. Held by self-excitation (d1);
  a relay spike (d1) moves it one cell on (``token[i-1] x relay`` / ``token[i] x relay``
  inhibitory). After the last PC there is no token: the pool is exhausted.
- ``pc`` (500): drive ``token[i] (d1) x relay (d0)``; GC -> PC synapses start empty and
  are created by one-shot STDP (A = 1) on the recruitment tick only (``gc{L}_pc``, gate
  ``relay`` = relay0 OR relay1). A PC recruited by ``relay1`` also learns a synapse from
  the always-firing ``tonic`` cell (``tonic_pc``, gate relay1): a constant excitability
  gain that lowers its GC threshold, so PC1 fields are larger. Type: PC1 = holds a
  ``tonic_pc`` synapse, PC0 = holds GC synapses only. A PC fires where at least
  ``pc0_fraction`` (PC0) or ``pc1_fraction`` (PC1) of the GC cells it learned are active.
  (One GC -> PC projection per layer instead of one per type halves the tick's dominant
  cost; see docs/connectome.md.)
"""

from __future__ import annotations

import math

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.grid import disc_offsets, gc_names
from gridbot.connectome.units import identity, threshold_unit
from gridbot.engine import STDP, Multiply, Network, Population, Projection
from gridbot.errors import ValidationError

BIG = 100.0


def field_counts(cfg: ConnectomeConfig) -> tuple[int, int]:
    """Active learned GC cells a PC0 / PC1 needs to fire."""
    n_learned = len(cfg.grid.spacings) * len(disc_offsets(cfg.grid.bump_radius))
    p = cfg.place
    return tuple(max(1, math.ceil(f * n_learned - 1e-9))
                 for f in (p.pc0_fraction, p.pc1_fraction))  # fmt: skip


def field_weights(cfg: ConnectomeConfig) -> tuple[float, float]:
    """(GC -> PC wmax, tonic -> PC1 wmax): the GC weight ``threshold / (c0 - 1/2)`` makes
    ``c0`` active cells fire a PC0; the tonic weight lowers that to ``c1`` for a PC1."""
    c0, c1 = field_counts(cfg)
    if c1 > c0:
        raise ValidationError(
            f"PlaceConfig.pc1_fraction: {cfg.place.pc1_fraction} gives PC1 fields smaller "
            f"than PC0 ({cfg.place.pc0_fraction}); use pc1_fraction <= pc0_fraction"
        )
    w = cfg.place.threshold / (c0 - 0.5)
    return w, cfg.place.threshold - (c1 - 0.5) * w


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
    net.add(threshold_unit("relay", 1, dt))
    net.add(Projection("relay0_relay", "relay0", "relay", 1.0))
    net.add(Projection("relay1_relay", "relay1", "relay", 1.0))
    w_gc, w_tonic = field_weights(cfg)
    for gc in gc_names(cfg):
        net.add(Projection(f"{gc}_pc", gc, "pc", 1.0, plasticity=STDP(
            A=1.0, wmax=w_gc, tau_pre=0.0, start_empty=True, gate="relay")))  # fmt: skip
    net.add(Population("tonic", 1, tau_m=dt, threshold=0.5, bias=1.0))  # fires every tick
    net.add(Projection("tonic_pc", "tonic", "pc", 1.0, plasticity=STDP(
        A=1.0, wmax=w_tonic, tau_pre=0.0, start_empty=True, gate="relay1")))  # fmt: skip
    return ["relay0", "relay1", "relay", "token", "pc", "tonic"]
