"""Gridbot: a spiking neural network of the brain's navigational system.

The mental model::

    world = Maze.default(); brain = Connectome(); run(brain, world, protocol)

Subpackages, with imports flowing one way (engine <- connectome <- experiment; world is
independent of the engine; plots read results):

- ``gridbot.engine``: populations, projections, dendritic trees, STDP; build; simulate.
- ``gridbot.world``: the maze model, MuJoCo backend, sensor faults, Gymnasium env.
- ``gridbot.connectome``: every cell type of the paper, built on the engine.
- ``gridbot.experiment``: decision strategies, the closed loop, recordings, reports.
"""

__version__ = "0.1.0"
