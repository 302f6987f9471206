"""What the decision module may read of the network: :class:`Activity`.

:meth:`gridbot.connectome.Brain.activity` fills one per tick from the simulator's spike
vector; nothing outside :mod:`gridbot.connectome` indexes populations in the
simulator's arrays. Cell-type abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass
class Activity:
    """The network's activity as of the last tick (spikes only, never the true pose)."""

    tick: int
    sdc: np.ndarray  # bool (n_directions,) step decision cells
    bc: np.ndarray  # bool (n_bc,) border cells (vision and/or recall)
    pc0_active: bool
    pc1_active: bool
    pc_recruited: bool  # a PC was recruited this tick (a relay fired with a free PC)
    border_near: bool  # some near sensory border cell fired (vision)
    lmc: bool = False
    #: near SBCs fired on the left (positive offsets) / right (negative offsets) of the view
    near_left: bool = False
    near_right: bool = False
    #: the forward speed cell fired (3 mm of odometry travel)
    moved: bool = False
    #: rotation cell spikes this tick, CCW minus CW (one per HDC cell of turn: 1 degree)
    turn: int = 0
    #: the lowest index of a PC that fired (-1: none); PCs are recruited in index order
    first_pc: int = -1
    #: the load cell fired: the forward drive pushes at least ``motor.load_threshold``
    loaded: bool = False
    #: decodes the heading from the HDC bump on demand (degrees; NaN with no bump)
    heading: Callable[[], float] = lambda: float("nan")

    @property
    def heading_deg(self) -> float:
        return self.heading()

    @property
    def pc_active(self) -> bool:
        return self.pc0_active or self.pc1_active
