"""The navigational connectome of Tang & Michmizos built on :mod:`gridbot.engine`.

``Connectome(config)`` describes every cell type as an engine network; ``Brain`` runs it
in the loop (encoders in, motor decoding out); :mod:`gridbot.connectome.decode` reads
heading, position, place fields and recalled maps from the same arrays the simulator uses.
Cell-type abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC):
``docs/glossary.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gridbot._lazy import attach

#: name -> defining module, imported on first use (PEP 562: the package itself stays light,
#: so ``gridbot --help`` and the world-only tools do not load numba)
_LAZY = {
    "Activity": "gridbot.connectome.activity",
    "Brain": "gridbot.connectome.brain",
    "ConnectomeConfig": "gridbot.connectome.config",
    "Connectome": "gridbot.connectome.connectome",
    "Layer": "gridbot.connectome.connectome",
}

__all__ = ["Activity", "Brain", "Connectome", "ConnectomeConfig", "Layer"]

if TYPE_CHECKING:
    from gridbot.connectome.activity import Activity
    from gridbot.connectome.brain import Brain
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.connectome.connectome import Connectome, Layer


__getattr__, __dir__ = attach(__name__, _LAZY)
