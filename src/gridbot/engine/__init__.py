"""The spiking engine: descriptions, build, numpy and numba backends, simulator."""

from gridbot.engine.build import Built, build
from gridbot.engine.description import STDP, Multiply, Network, Population, Probe, Projection
from gridbot.engine.simulator import SimState, Simulator, SpikeRecord

__all__ = [
    "STDP",
    "Built",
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
