"""Gridbot: a spiking neural network of the brain's navigational system (Tang & Michmizos,
ICONS 2018) that maps an unknown world and then walks it with vision off.

The mental model::

    import gridbot
    result = gridbot.run(gridbot.Maze.default(), gridbot.Connectome(), protocol="quick")
    result.report["map_precision"], result.out

``import gridbot`` is light: the names below load their modules (MuJoCo, numba,
matplotlib) on first use. It also registers the Gymnasium environment
``GridbotMaze-v0`` (``gymnasium.make("GridbotMaze-v0")``; Gymnasium 1.x's
``gym.register_envs(gridbot)`` works too).

Subpackages, with imports flowing one way (checked by import-linter, ``make lint``):

- ``gridbot.engine``: populations, projections, dendritic trees, STDP; build; simulate.
- ``gridbot.world``: the maze model, MuJoCo backend, sensor faults, Gymnasium env.
- ``gridbot.connectome``: every cell type of the paper, built on the engine.
- ``gridbot.plots``: figures drawn from arrays.
- ``gridbot.experiment``: decision strategies, the closed loop, recordings, reports.
- ``gridbot.export``: a finished run as an NWB file or a NIR graph (``gridbot export``).

Cell-type abbreviations: ``docs/glossary.md``. Where the model departs from the paper:
``docs/connectome.md``, "Departures from the paper".
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gridbot._lazy import attach
from gridbot._numba_cache import use_source_keyed_cache

use_source_keyed_cache()  # before anything imports numba: a changed source compiles afresh

__version__ = "0.1.0"

#: name -> module that defines it (imported on first use, PEP 562)
_LAZY = {
    "run": "gridbot.experiment.api",
    "load": "gridbot.experiment.api",
    "RunData": "gridbot.experiment.runfolder.rundata",
    "Protocol": "gridbot.experiment.protocol",
    "Stage": "gridbot.experiment.protocol",
    "Connectome": "gridbot.connectome",
    "ConnectomeConfig": "gridbot.connectome.config",
    "Brain": "gridbot.connectome",
    "Maze": "gridbot.world.model",
    "GridbotError": "gridbot.errors",
}

__all__ = [
    "Brain",
    "Connectome",
    "ConnectomeConfig",
    "GridbotError",
    "Maze",
    "Protocol",
    "RunData",
    "Stage",
    "__version__",
    "load",
    "run",
]

if TYPE_CHECKING:
    from gridbot.connectome import Brain, Connectome
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.errors import GridbotError
    from gridbot.experiment.api import load, run
    from gridbot.experiment.protocol import Protocol, Stage
    from gridbot.experiment.runfolder.rundata import RunData
    from gridbot.world.model import Maze


__getattr__, __dir__ = attach(__name__, _LAZY)


# Register GridbotMaze-v0 with Gymnasium (its entry point is a string: the env's module
# loads Gymnasium and the world model, MuJoCo only at gymnasium.make).
from gridbot.world import gym_env as _gym_env  # noqa: E402, F401
