"""Place cells (PC), the token chain that picks the next free PC, and recruitment relays.

- ``relay0`` (1): border drive = any near SBC (d0); ``relay1`` (1): the decision module's
  recruitment drive (input port). By default (typed recruitment,
  ``place.border_recruit_in_pc1`` / ``place.general_recruit_in_pc0``) ``relay0`` is
  inhibited (d1) by ``pc0_tag`` (fires whenever a PC0 fires) and ``relay1`` by ``pc1_tag``
  (whenever a PC1 fires); with a flag false, by every PC spike of the last tick (the
  paper's text: a relay fires only when a drive is present and no PC fired). ``relay0``
  inhibits ``relay1`` (d0), so at most one relay fires per tick. The tags exist in every
  configuration: the decision module reads "a PC0 / a PC1 fires" from their spikes.
- ``token`` (500): one active cell = the next free PC. Held by self-excitation (d1);
  a relay spike (d1) moves it one cell on (``token[i-1] x relay`` / ``token[i] x relay``
  inhibitory). After the last PC there is no token: the pool is exhausted.
- ``pc`` (500): drive ``token[i] (d1) x relay (d0)``; GC -> PC synapses start empty and
  are created by one-shot STDP (A = 1) on the recruitment tick only (``gc{L}_pc``, gate
  ``relay`` = relay0 OR relay1). A PC recruited by ``relay1`` also learns a synapse from
  the always-firing ``tonic`` cell (``tonic_pc``, gate relay1): a constant excitability
  gain that lowers its GC threshold, so PC1 fields are larger. Type: PC1 = holds a
  ``tonic_pc`` synapse, PC0 = holds GC synapses only. A PC fires where at least
  ``pc0_fraction`` (PC0) or ``pc1_fraction`` (PC1) of the GC cells it learned are active,
  each GC layer counted with its ``layer_weights`` share (a layer of weight 0 has no
  GC -> PC projection).
  (One GC -> PC projection per layer instead of one per type halves the tick's dominant
  cost; see docs/connectome.md.)

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.grid import disc_offsets, gc_names
from gridbot.connectome.units import threshold_unit
from gridbot.engine import STDP, Multiply, Network, Population, Projection
from gridbot.errors import ValidationError

BIG = 100.0


def _scores(cfg: ConnectomeConfig) -> np.ndarray:
    """Every value the weighted learned fraction can take (sorted): layer ``L`` adds
    ``weight[L] * k / n_disc`` for ``k`` of its ``n_disc`` learned cells active."""
    n = len(disc_offsets(cfg.grid.bump_radius))
    vals = np.zeros(1)
    for w in cfg.pc_layer_weights:
        if w > 0:
            vals = (vals[:, None] + w * np.arange(n + 1)[None, :] / n).ravel()
    return np.unique(np.round(vals, 12))


def field_cut(cfg: ConnectomeConfig, fraction: float) -> float:
    """The firing cut for ``fraction``: halfway between the smallest achievable weighted
    fraction >= ``fraction`` and the largest one below it (robust to rounding)."""
    s = _scores(cfg)
    above = s[s >= fraction - 1e-9]
    below = s[s < above[0]] if above.size else s
    hi = above[0] if above.size else s[-1]
    return float((hi + below[-1]) / 2) if below.size else float(hi / 2)


def field_weights(cfg: ConnectomeConfig) -> tuple[tuple[float, ...], float]:
    """(GC -> PC wmax per GC layer, tonic -> PC1 wmax). The GC weights make a weighted
    learned fraction of ``pc0_fraction`` fire a PC0; the tonic weight lowers that to
    ``pc1_fraction`` for a PC1."""
    p = cfg.place
    if p.pc1_fraction > p.pc0_fraction:
        raise ValidationError(
            f"PlaceConfig.pc1_fraction: {p.pc1_fraction} gives PC1 fields smaller "
            f"than PC0 ({p.pc0_fraction}); use pc1_fraction <= pc0_fraction"
        )
    n = len(disc_offsets(cfg.grid.bump_radius))
    c0, c1 = field_cut(cfg, p.pc0_fraction), field_cut(cfg, p.pc1_fraction)
    scale = p.threshold / c0
    return tuple(w * scale / n for w in cfg.pc_layer_weights), p.threshold * (1 - c1 / c0)


def add_place(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, p, s = cfg.dt, cfg.place, cfg.sensory
    n = p.pool
    near = np.zeros((s.n_bands * s.n_offsets, 1))
    near[: s.n_offsets] = 1.0
    net.add(threshold_unit("relay0", 1, dt))
    net.add(Projection("sbc_relay0", "sbc", "relay0", near))
    net.add(threshold_unit("relay1", 1, dt, input_port=True))
    net.add(Projection("relay0_relay1", "relay0", "relay1", BIG, sign="inh"))
    # the token: one cell (the next free PC) holds itself from tick to tick, a one-to-one
    # link written as a single-tree product with the always-on ``tonic`` cell (the same
    # current as an identity projection, but the engine visits only the cell that spiked,
    # not an n x n matrix: the pool's cost follows the cells recruited, docs/engine.md)
    i = np.arange(n)
    if p.token_port:  # the layout of run folders before 2026-12-24 (their checkpoints)
        net.add(threshold_unit("token", n, dt, input_port=True))
        net.add(Projection("token_hold", "token", "token", np.eye(n), delay=1))
    else:
        net.add(Population("tonic", 1, tau_m=dt, threshold=0.5, bias=1.0))  # every tick
        net.add(threshold_unit("token", n, dt))
        net.add(Multiply("token_hold", "token", "token", i[None, :], "tonic", [0], a_delay=1))
    prev = np.where(i > 0, i - 1, -1)[None, :]
    net.add(threshold_unit("pc", n, dt, threshold=p.threshold))
    for r in ("relay0", "relay1"):
        net.add(Multiply(f"token_shift_{r}", "token", "token", prev, r, [0], a_delay=1,
                         b_delay=1))  # fmt: skip
        net.add(Multiply(f"token_leave_{r}", "token", "token", i[None, :], r, [0], a_delay=1,
                         b_delay=1, sign="inh"))  # fmt: skip
        net.add(Multiply(f"pc_drive_{r}", "pc", "token", i[None, :], r, [0], a_delay=1,
                         a_weight=2 * p.threshold))  # fmt: skip
        typed = p.border_recruit_in_pc1 if r == "relay0" else p.general_recruit_in_pc0
        if not typed:
            net.add(Projection(f"pc_{r}", "pc", r, BIG, delay=1, sign="inh"))
    extra = []
    for r, k, typed in (("relay0", 0, p.border_recruit_in_pc1),
                        ("relay1", 1, p.general_recruit_in_pc0)):  # fmt: skip
        # the tag is what the decision module reads ("a PC0 / PC1 fires"), typed or not
        extra += _type_tag(net, cfg, r, k) if typed else add_tag(net, cfg, r, k)
    net.add(threshold_unit("relay", 1, dt))
    net.add(Projection("relay0_relay", "relay0", "relay", 1.0))
    net.add(Projection("relay1_relay", "relay1", "relay", 1.0))
    if p.border_recruit_in_pc1 or p.general_recruit_in_pc0:
        # refractory tick: the token moves one tick after a relay spike, so a relay firing
        # on the next tick would drive the PC just recruited a second time (with typed
        # inhibition the new PC does not block the other relay)
        for r in ("relay0", "relay1"):
            net.add(Projection(f"relay_{r}_refractory", "relay", r, BIG, delay=1, sign="inh"))
    w_gc, w_tonic = field_weights(cfg)
    for gc, w in zip(gc_names(cfg), w_gc, strict=True):
        if w > 0:
            net.add(Projection(f"{gc}_pc", gc, "pc", 1.0, plasticity=STDP(
                A=1.0, wmax=w, tau_pre=0.0, start_empty=True, gate="relay")))  # fmt: skip
    if p.token_port:
        net.add(Population("tonic", 1, tau_m=dt, threshold=0.5, bias=1.0))  # every tick
    net.add(Projection("tonic_pc", "tonic", "pc", 1.0, plasticity=STDP(
        A=1.0, wmax=w_tonic, tau_pre=0.0, start_empty=True, gate="relay1")))  # fmt: skip
    if p.gate_layer is not None:
        extra += add_gate(net, cfg)
    return ["relay0", "relay1", "relay", "token", "pc", "tonic", *extra]


#: the veto cell's threshold and the weight of each gate cell it learns (inhibitory)
VETO_THRESHOLD, VETO_GATE_W = 1.0, 0.4


def add_gate(net: Network, cfg: ConnectomeConfig) -> list[str]:
    """The gate (``place.gate_layer``): a per-PC ``veto`` cell silences PC i wherever
    fewer than ``gate_min`` of the gate module's cells it learned are active.

    On PC i's recruitment tick ``veto[i]`` is driven like ``pc[i]`` (``token[i] (d1) x
    relay``) and learns, one-shot (gate ``relay``), an excitatory synapse from the tonic
    cell (``w_t``) and an inhibitory one from each active cell of the gate module
    (``VETO_GATE_W``); ``relay`` holds every other veto cell below threshold on that tick,
    so none of them learns. Afterwards ``veto[i]`` gets ``w_t - k VETO_GATE_W`` with k of
    its learned cells active: with ``w_t = threshold + (gate_min - 1/2) VETO_GATE_W`` it
    fires exactly when ``k < gate_min``, and inhibits ``pc[i]`` (d0, a single-tree product
    with ``calm``: the tonic cell but on recruitment ticks, so the recruitment drive is
    never vetoed). The place score is unchanged: the gate module has weight 0."""
    p, dt = cfg.place, cfg.dt
    n, theta = p.pool, VETO_THRESHOLD
    gate = gc_names(cfg)[p.gate_layer]
    w_t = theta + (p.gate_min - 0.5) * VETO_GATE_W
    i = np.arange(n)
    net.add(threshold_unit("veto", n, dt, threshold=theta))
    net.add(Projection("tonic_veto", "tonic", "veto", 1.0, plasticity=STDP(
        A=1.0, wmax=w_t, tau_pre=0.0, start_empty=True, gate="relay")))  # fmt: skip
    net.add(Projection(f"{gate}_veto", gate, "veto", 1.0, sign="inh", plasticity=STDP(
        A=1.0, wmax=VETO_GATE_W, tau_pre=0.0, start_empty=True, gate="relay")))  # fmt: skip
    for r in ("relay0", "relay1"):
        net.add(Multiply(f"veto_drive_{r}", "veto", "token", i[None, :], r, [0], a_delay=1,
                         a_weight=2 * theta))  # fmt: skip
    # the recruited cell gets 2 - 0.8 >= 1, every other at most w_t - 0.8 < 1
    net.add(Projection("relay_veto", "relay", "veto", 0.8 * theta, sign="inh"))
    net.add(Population("calm", 1, tau_m=dt, threshold=0.5, bias=1.0))
    net.add(Projection("relay_calm", "relay", "calm", BIG, sign="inh"))
    net.add(Multiply("veto_pc", "pc", "veto", i[None, :], "calm", [0], a_weight=BIG,
                     sign="inh"))  # fmt: skip
    return ["veto", "calm"]


def _type_tag(net: Network, cfg: ConnectomeConfig, relay: str, k: int) -> list[str]:
    """Recruitment of PC``k`` blocked by active PC``k`` only (``border_recruit_in_pc1`` for
    PC0, ``general_recruit_in_pc0`` for PC1).

    ``pc{k}_tag`` (1) learns a synapse from each PC on the tick ``relay`` recruits it
    (one-shot STDP driven and gated by ``relay``), so afterwards it fires whenever a PC of
    that type fires, and it inhibits ``relay`` next tick: a PC0 is recruited where the
    border drive is on and no PC0 fires (also inside a PC1 field), a PC1 where the drive is
    on and no PC1 fires. On that tick ``relay`` silences every other PC (``{relay}_pc``:
    above the largest input a learned field can give, below the recruitment drive), so no
    PC of the other type learns the tag or the GC pattern of that spot.
    """
    p = cfg.place
    w_gc, w_tonic = field_weights(cfg)
    n_disc = len(disc_offsets(cfg.grid.bump_radius))
    most = n_disc * sum(w_gc) + w_tonic  # a PC1 at the full match of its learned cells
    if most >= 2 * p.threshold:
        raise ValidationError(
            f"PlaceConfig: a learned field can drive a PC to {most:.3g} x threshold; typed "
            f"recruitment (border_recruit_in_pc1 / general_recruit_in_pc0) needs less than 2 "
            f"(raise pc0_fraction)"
        )
    added = add_tag(net, cfg, relay, k)
    tag = f"pc{k}_tag"
    net.add(Projection(f"{tag}_{relay}", tag, relay, BIG, delay=1, sign="inh"))
    net.add(Projection(f"{relay}_pc", relay, "pc", most / 2, sign="inh"))
    return added


def add_tag(net: Network, cfg: ConnectomeConfig, relay: str, k: int) -> list[str]:
    """``pc{k}_tag`` (1 cell): learns a synapse from each PC on the tick ``relay``
    recruits it (one-shot STDP driven and gated by ``relay``), so afterwards it fires
    whenever a PC of type ``k`` fires. Made once: returns ``[]`` if it exists already."""
    tag = f"pc{k}_tag"
    if tag in net.populations:
        return []
    net.add(threshold_unit(tag, 1, cfg.dt))
    net.add(Projection(f"{relay}_{tag}", relay, tag, 1.0))
    net.add(Projection(f"pc_{tag}", "pc", tag, 1.0, plasticity=STDP(
        A=1.0, wmax=1.0, tau_pre=0.0, start_empty=True, gate=relay)))  # fmt: skip
    return [tag]
