"""What a run takes from the size of its world: the pool of place cells
(``place.n_cells: auto``) and the length of a sized protocol's stages (``s_per_m2``,
``s_per_m``), both from the reachable free space and its outline."""

from __future__ import annotations

import dataclasses
import math
from typing import Any


def reachable_size(maze: Any) -> tuple[float, float]:
    """``(area m², outline m)`` of ``maze``'s reachable free space (the robot's centre, on
    5 cm cells) and of its outline (its cells next to a wall)."""
    from scipy import ndimage

    res = 0.05
    free = maze.free_space_mask(res, 0.0).mask
    area = float(free.sum()) * res * res
    outline = float((free & ~ndimage.binary_erosion(free, border_value=0)).sum()) * res
    return area, outline


def sized_for(protocol: Any, maze: Any):
    """``protocol`` with every stage's ``seconds`` at least ``s_per_m2`` x the reachable
    area and ``s_per_m`` x its outline (:func:`reachable_size`); a protocol without such
    stages (or no world) is returned as it is. Resolving twice gives the same protocol."""
    if maze is None or not any(s.s_per_m2 or s.s_per_m for s in protocol.stages):
        return protocol
    area, outline = reachable_size(maze)
    stages = tuple(
        dataclasses.replace(s, seconds=float(max(s.seconds, round(s.s_per_m2 * area),
                                                  round(s.s_per_m * outline))))
        for s in protocol.stages
    )  # fmt: skip
    return dataclasses.replace(protocol, stages=stages)


#: ``place.n_cells: auto``: place cells per metre of the reachable space's outline and per
#: square metre of its area, and the margin over them (measured on the worlds suite, see
#: docs/experiment.md: at most 6.5 PC0 per metre of outline but 10 round pillars, and 2.8
#: PC1 per square metre)
POOL_PER_M, POOL_PER_M2, POOL_MARGIN = 8.0, 3.0, 1.5


def pool_for(maze: Any) -> tuple[int, float, float]:
    """``(place cells, area m², outline m)``: the pool ``place.n_cells: auto`` gives a run
    in ``maze``: max(the paper's 500, POOL_MARGIN x (POOL_PER_M x outline + POOL_PER_M2 x
    area)), from the reachable free space (the robot's centre, 5 cm cells) and its outline
    (its cells next to a wall), rounded up to a multiple of 100."""
    from gridbot.connectome.sections import PAPER_POOL

    area, outline = reachable_size(maze)
    need = POOL_MARGIN * (POOL_PER_M * outline + POOL_PER_M2 * area)
    return max(PAPER_POOL, int(math.ceil(need / 100.0)) * 100), area, outline


def place_cells_for(connectome_config: Any, maze: Any):
    """``connectome_config`` (None: the default) with ``place.n_cells: auto`` resolved for
    ``maze`` (:func:`pool_for`); a pool of the paper's 500 stays ``auto`` (None stays
    None), so the default maze's run is the paper's network as it was."""
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.connectome.sections import PAPER_POOL

    cfg = connectome_config if connectome_config is not None else ConnectomeConfig()
    if cfg.place.n_cells != "auto" or maze is None:
        return connectome_config
    n = pool_for(maze)[0]
    if n == PAPER_POOL:
        return connectome_config
    return dataclasses.replace(cfg, place=dataclasses.replace(cfg.place, n_cells=n))
