"""The navigational connectome of Tang & Michmizos built on :mod:`gridbot.engine`.

``Connectome(config)`` describes every cell type as an engine network; ``Brain`` runs it
in the loop (encoders in, motor decoding out); :mod:`gridbot.connectome.decode` reads
heading, position, place fields and recalled maps from the same arrays the simulator uses.
"""

from gridbot.connectome.brain import Brain
from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.connectome import Connectome, Layer

__all__ = ["Brain", "Connectome", "ConnectomeConfig", "Layer"]
