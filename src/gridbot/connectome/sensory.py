"""Sensory border cells (SBC), allocentric border cells (ABC) and border cells (BC).

- ``sbc`` (n_bands x n_offsets, band-major): egocentric; cell ``band*n_offsets + o`` fires
  when a scan point lies at angle offset ``o + offset_min`` degrees (1-degree bins,
  ``[a-0.5, a+0.5)``; ``offset_min = -half_fov``) in distance band ``band``. Input port
  (see ``encode``).
- ``abc`` (360): ``ABC[k] = sum_h HDC[h] (d0) x SBC_near[k - h] (d0)``: one multiplicative
  tree per head direction (eq. 4 with the shared synapse B = HDC[h], A = the near SBC at
  offset ``k - h``, absent outside the field of view).
- ``bcv`` (36): visual border cells, ABC pooled in 10-degree sectors (fixed, OR).
- ``bc`` (36): ``bcv`` (fixed) + ``pc`` (STDP, starts empty, gated by ``bcv``: a PC -> BC
  synapse is only created or strengthened while vision reports that border). With
  ``border.vision_overrides_recall`` (default) the recalled input counts only while
  vision is silent (``seeing`` = any SBC, inhibits the recall): with vision the BCs say
  what the camera sees, blind they say what the PCs recall.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.place import add_tag
from gridbot.connectome.units import circular_diff, threshold_unit
from gridbot.engine import STDP, Multiply, Network, Projection

#: with ``border.vision_overrides_recall``: the hold on recalled BC input while vision
#: reports scan points, in BC thresholds (recall from one PC is at most wmax / threshold = 2)
RECALL_HOLD = 40.0


def sbc_index(band, offset_deg, cfg: ConnectomeConfig):
    """Flat SBC index of (band, integer offset in degrees)."""
    s = cfg.sensory
    return np.asarray(band) * s.n_offsets + np.asarray(offset_deg) - s.offset_min


def sector_members(n_fine: int, n_sectors: int, width: float | None = None) -> np.ndarray:
    """``(n_fine, n_sectors)`` 0/1 pooling: fine cell k belongs to sector s when its angle
    is in ``[-width/2, width/2)`` of the centre ``360 s / n_sectors``; ``width`` defaults
    to the sector spacing, so each cell joins the sector whose centre is nearest (ties go
    to the higher sector)."""
    half = (360.0 / n_sectors if width is None else width) / 2
    ang = np.arange(n_fine) * 360.0 / n_fine
    centre = np.arange(n_sectors) * 360.0 / n_sectors
    d = circular_diff(ang[:, None], centre[None, :])
    return ((d >= -half) & (d < half)).astype(float)


def add_sensory(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, s = cfg.dt, cfg.sensory
    n_hd = cfg.head_direction.n_cells
    net.add(threshold_unit("sbc", s.n_bands * s.n_offsets, dt, input_port=True))
    net.add(threshold_unit("abc", n_hd, dt))
    deg = 360.0 / n_hd
    h = np.arange(n_hd)[:, None]
    k = np.arange(n_hd)[None, :]
    off = s.wrap_offsets(np.rint(circular_diff(k * deg, h * deg)))  # (tree h, post k)
    inside = (off >= s.offset_min) & (off <= s.offset_max)
    a_idx = np.where(inside, sbc_index(0, np.clip(off, s.offset_min, s.offset_max), cfg), -1)
    net.add(Multiply("abc_from_sbc", "abc", "sbc", a_idx, "hdc", np.arange(n_hd)))
    b = cfg.border
    net.add(threshold_unit("bcv", b.n_directions, dt))
    net.add(Projection("abc_bcv", "abc", "bcv", sector_members(n_hd, b.n_directions)))
    net.add(threshold_unit("bc", b.n_directions, dt, threshold=b.threshold))
    if not b.vision_overrides_recall:
        net.add(Projection("bcv_bc", "bcv", "bc", np.eye(b.n_directions) * 2 * b.threshold))
        return ["sbc", "abc", "bcv", "bc"]
    # "seeing" fires while any SBC reports a scan point: it holds the recalled input below
    # threshold (RECALL_HOLD > the most that the active PCs can give), and the visual
    # border cells come through with the same margin on top
    net.add(threshold_unit("seeing", 1, dt))
    net.add(Projection("sbc_seeing", "sbc", "seeing", 1.0))
    net.add(Projection("seeing_bc", "seeing", "bc", RECALL_HOLD * b.threshold, sign="inh"))
    w = (2 + RECALL_HOLD) * b.threshold
    net.add(Projection("bcv_bc", "bcv", "bc", np.eye(b.n_directions) * w))
    return ["sbc", "abc", "bcv", "bc", "seeing"]


def add_border_learning(net: Network, cfg: ConnectomeConfig) -> list[str]:
    """PC -> BC plastic synapses (call after the PC layer exists).

    With ``border.pc0_anchor`` (paper §6.3: "When a PC0 was generated, it also served as
    an anchor neuron for episodic memories") only PC0s learn borders: ``pc1_tag`` (1)
    learns a synapse from each PC on the tick it is recruited as a PC1 (one-shot STDP,
    driven and gated by ``relay1``), so afterwards it fires whenever a PC1 fires; the
    learning gate ``bc_gate`` (n_bc) = ``bcv`` (d0) and not ``pc1_tag`` (d0). Returns
    the populations added.
    """
    b, dt = cfg.border, cfg.dt
    if not b.pc0_anchor:
        net.add(Projection("pc_bc", "pc", "bc", 1.0, plasticity=STDP(
            A=b.A, wmax=b.wmax, tau_pre=b.tau_pre, start_empty=True, gate="bcv")))  # fmt: skip
        return []
    added = add_tag(net, cfg, "relay1", 1)  # (typed PC1 recruitment made it already)
    net.add(threshold_unit("bc_gate", b.n_directions, dt))
    net.add(Projection("bcv_bc_gate", "bcv", "bc_gate", np.eye(b.n_directions)))
    net.add(Projection("pc1_tag_bc_gate", "pc1_tag", "bc_gate", 100.0, sign="inh"))
    net.add(Projection("pc_bc", "pc", "bc", 1.0, plasticity=STDP(
        A=b.A, wmax=b.wmax, tau_pre=b.tau_pre, start_empty=True, gate="bc_gate")))  # fmt: skip
    return [*added, "bc_gate"]
