"""Step decision cells (SDC), HD down-sampling, linear and angular motor cells.

- step decision (8 directions ``45 s``), a race re-run every ``race_ticks``:
  ``sdc_clock`` (1) is a counter with bias ``1/race_ticks``; its trace inhibits the race
  cells ``sdc_race`` (8, memoryless, input port ``drive_gain x drive``) by
  ``ramp_gain x exp(-k dt / ramp_tau)`` k ticks after its spike: a descending threshold,
  so the highest drive crosses first; a race spike silences the other race cells for the
  rest of the cycle (d1). ``sdc`` (8, memoryless, input port ``hold_drive x drive``) is
  the output: set by its race cell (d0), cleared by any other race cell (d0), held by
  self-excitation (d1) while its drive lasts, exclusive (d1). ``bc`` d inhibits race and
  output cell s (d0) when the border direction is within ``block_deg`` of s. (Leaky units
  with self-excitation and mutual inhibition, the first design, mis-ranked 20 % of
  drives 0.1 apart and oscillated on near ties: measured, docs/connectome.md.)
- ``hd8`` (8 sectors of 45 deg centred on the SDC directions), ``hd36`` (10-degree bins):
  OR of the HDC cells they pool.
- ``lmc`` (1): ``sum_s hd8[s] x sdc[s]``: forward only when heading's sector is desired.
  With ``motor.lmc_window_deg`` set below the sector (45°) the ``hd8`` cells pool only the
  HDC cells within half the window of their direction (turn before driving).
- ``amc`` (2: CW, CCW): one tree ``hd36[b] x sdc[s]`` per (s, b), on the CCW cell when the
  shortest rotation from bin b to direction s is CCW (``(45 s - 10 b) mod 360`` in
  (0, 180]), on CW when in (180, 360), none when s lies in bin b; mutual inhibition (d1).
- ``load`` (1, input port, **sensory transduction**): the forward drive's force over
  ``motor.load_threshold``; it fires while the drive pushes at least that hard, as
  against a wall (at a steady speed the force is about 0). Nothing in the network reads
  it: the blind strategy's stall reflex does (``experiment/decision/blind.py``). Only
  with ``motor.load_threshold`` in newtons (``auto``: with a real robot's odometry).

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.sensory import sector_members
from gridbot.connectome.units import circular_diff, threshold_unit
from gridbot.engine import Multiply, Network, Population, Projection
from gridbot.errors import ValidationError

AMC_CW, AMC_CCW = 0, 1


def rotation_rule(desired_deg: np.ndarray, bin_deg: np.ndarray, bin_width: float) -> np.ndarray:
    """+1 (CCW), -1 (CW) or 0 (desired inside the bin) for each pair (broadcast)."""
    d = np.asarray(circular_diff(desired_deg, bin_deg))  # in [-180, 180)
    inside = (d >= -bin_width / 2) & (d < bin_width / 2)
    out = np.where(d > 0, 1, -1)
    out = np.where(d == -180.0, 1, out)  # tie at 180 -> CCW
    return np.where(inside, 0, out)


def lmc_window(n_hd: int, n_directions: int, window_deg: float | None) -> np.ndarray:
    """``(n_hd, n_directions)`` 0/1: HDC cell k drives ``hd8[s]`` when its heading is in
    ``[-w/2, w/2)`` of direction s (``None``: ``w = 360 / n_directions``, the plain
    sectors)."""
    sector = 360.0 / n_directions
    if window_deg is not None and window_deg > sector:
        raise ValidationError(
            f"MotorConfig.lmc_window_deg: {window_deg}° is wider than one step direction's "
            f"sector (360 / step.n_directions = {sector:g}°); use at most {sector:g}"
        )
    return sector_members(n_hd, n_directions, window_deg)


def add_motor(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, st, m = cfg.dt, cfg.step, cfg.motor
    ns, n_hd, nb = st.n_directions, cfg.head_direction.n_cells, m.n_fine
    sdc_deg = np.arange(ns) * 360.0 / ns
    bc_deg = np.arange(cfg.border.n_directions) * 360.0 / cfg.border.n_directions
    block = np.abs(circular_diff(bc_deg[:, None], sdc_deg[None, :])) <= st.block_deg
    eye, others = np.eye(ns), 1 - np.eye(ns)
    net.add(Population("sdc_clock", 1, tau_m=dt, threshold=1.0, reset="subtract", leak=False,
                       bias=1.0 / st.race_ticks))  # fmt: skip
    net.add(threshold_unit("sdc_race", ns, dt, threshold=1.0, input_port=True))
    net.add(Projection("sdc_ramp", "sdc_clock", "sdc_race", st.ramp_gain, tau=st.ramp_tau,
                       sign="inh"))  # fmt: skip
    net.add(Projection("sdc_race_block", "bc", "sdc_race", block * st.block_weight, sign="inh"))
    net.add(Projection("sdc_race_lateral", "sdc_race", "sdc_race", others * st.race_inhibit,
                       delay=1, sign="inh"))  # fmt: skip
    net.add(threshold_unit("sdc", ns, dt, threshold=1.0, input_port=True))
    net.add(Projection("sdc_set", "sdc_race", "sdc", eye * 2.0))
    net.add(Projection("sdc_clear", "sdc_race", "sdc", others * 2.0, sign="inh"))
    net.add(Projection("sdc_hold", "sdc", "sdc", eye * st.hold_self, delay=1))
    net.add(Projection("sdc_exclusive", "sdc", "sdc", others * 1.0, delay=1, sign="inh"))
    net.add(Projection("bc_sdc", "bc", "sdc", block * st.block_weight, sign="inh"))
    net.add(threshold_unit("hd8", ns, dt))
    net.add(Projection("hdc_hd8", "hdc", "hd8", lmc_window(n_hd, ns, m.lmc_window_deg)))
    net.add(threshold_unit("hd36", nb, dt))
    net.add(Projection("hdc_hd36", "hdc", "hd36", sector_members(n_hd, nb)))
    net.add(threshold_unit("lmc", 1, dt))
    net.add(Multiply("lmc_trees", "lmc", "hd8", np.arange(ns)[:, None], "sdc", np.arange(ns)))
    net.add(threshold_unit("amc", 2, dt))
    s_idx, b_idx = np.meshgrid(np.arange(ns), np.arange(nb), indexing="ij")
    s_idx, b_idx = s_idx.ravel(), b_idx.ravel()
    rule = rotation_rule(sdc_deg[s_idx], b_idx * 360.0 / nb, 360.0 / nb)
    a_idx = np.full((s_idx.size, 2), -1, np.int64)
    a_idx[rule > 0, AMC_CCW] = b_idx[rule > 0]
    a_idx[rule < 0, AMC_CW] = b_idx[rule < 0]
    keep = rule != 0
    net.add(Multiply("amc_trees", "amc", "hd36", a_idx[keep], "sdc", s_idx[keep]))
    net.add(Projection("amc_compete", "amc", "amc", np.array([[0.0, 2.0], [2.0, 0.0]]),
                       delay=1, sign="inh"))  # fmt: skip
    names = ["sdc_clock", "sdc_race", "sdc", "hd8", "hd36", "lmc", "amc"]
    if m.load_cell:  # None / unresolved auto: no load cell (the layout before report v12)
        net.add(threshold_unit("load", 1, dt, threshold=1.0, input_port=True))
        names.append("load")
    return names
