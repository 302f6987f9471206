"""Goal detection cells (GDC) and goal cells (GoalC).

- ``gdc`` (4 x 59 SBC offsets; ``goal.pairing: any``: 4): input port, 1 while the nearest
  ray of that SBC offset sees goal colour c (``ray``: some ray of the offset; ``any``: on
  some ray).
- ``goal_vis`` (4): ``GDC[c, o] (d0) x SBC_near[o] (d0)``, one tree per near offset: the
  goal colour and a near border on the same ray, the goal close (paper §5: "the sensory
  border information was integrated into GDC outputs to determine whether the goal was
  close"); ``any``: ``GDC[c] x SBC_near[o]``, the colour seen while some border is near,
  which along a corridor's side walls is anywhere the patch is in view.
- ``goalc`` (4): ``goal_vis`` (fixed) + ``pc`` (STDP, starts empty, gated by ``goal_vis``),
  so after learning GC -> PC -> GoalC recalls the goal with vision off.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.sensory import sbc_index
from gridbot.connectome.units import threshold_unit
from gridbot.engine import STDP, Multiply, Network, Projection


def add_goal(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, g, s = cfg.dt, cfg.goal, cfg.sensory
    n = g.n_colours
    offs = s.offsets_deg
    if g.pairing != "any":  # GDC cell (c, o) = c * n_offsets + o: tree o pairs it with SBC o
        net.add(threshold_unit("gdc", n * s.n_offsets, dt, input_port=True))
        a_idx = np.arange(n)[None, :] * s.n_offsets + (offs - s.offset_min)[:, None]
    else:
        net.add(threshold_unit("gdc", n, dt, input_port=True))
        a_idx = np.tile(np.arange(n), (offs.size, 1))
    net.add(threshold_unit("goal_vis", n, dt))
    net.add(Multiply("goal_from_gdc", "goal_vis", "gdc", a_idx, "sbc", sbc_index(0, offs, cfg)))
    net.add(threshold_unit("goalc", n, dt, threshold=g.threshold))
    net.add(Projection("goal_vis_goalc", "goal_vis", "goalc", np.eye(n) * 2 * g.threshold))
    net.add(Projection("pc_goalc", "pc", "goalc", 1.0, plasticity=STDP(
        A=g.A, wmax=g.wmax, tau_pre=g.tau_pre, start_empty=True, gate="goal_vis")))  # fmt: skip
    return ["gdc", "goal_vis", "goalc"]
