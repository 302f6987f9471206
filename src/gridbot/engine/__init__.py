"""The spiking engine: descriptions, build, numpy and numba backends, simulator.

The descriptions and the build load with the package (numpy only); the simulator and its
backends load on first use (PEP 562), so importing a submodule such as
``gridbot.engine.bench`` for its command-line arguments stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gridbot._lazy import attach

# eager: ``build`` is also the name of a submodule, which a lazy name cannot shadow
from gridbot.engine.build import build
from gridbot.engine.description import (
    STDP,
    Conjunction,
    MapMemory,
    Multiply,
    Network,
    Population,
    Probe,
    Projection,
)
from gridbot.engine.layout import Built

_LAZY = {
    "SimState": "gridbot.engine.simulator",
    "Simulator": "gridbot.engine.simulator",
    "SpikeRecord": "gridbot.engine.spikes",
}

__all__ = [
    "STDP",
    "Built",
    "Conjunction",
    "MapMemory",
    "Multiply",
    "Network",
    "Population",
    "Probe",
    "Projection",
    "SimState",
    "Simulator",
    "SpikeRecord",
    "build",
]

if TYPE_CHECKING:
    from gridbot.engine.simulator import SimState, Simulator
    from gridbot.engine.spikes import SpikeRecord


__getattr__, __dir__ = attach(__name__, _LAZY)
