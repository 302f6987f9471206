"""What a run learned, read from its folder: the network at the end of the run and the
maps drawn from it (place fields, recalled borders and goals over the free space).

:class:`~.rundata.RunData` has these methods; the network is restored from the run's
last checkpoint (no MuJoCo needed), or is the live brain a finishing run hands over.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np


@dataclass(frozen=True)
class PlaceFields:
    """Per recruited PC: centre (k, 2) and equivalent radius (k,) of its largest field
    blob in the reachable free space (NaN centre: no field), type (k,) 0 = PC0, 1 = PC1,
    recruitment tick (k,) and index in the PC layer (k,)."""

    centres: np.ndarray
    radii: np.ndarray
    types: np.ndarray
    recruit_ticks: np.ndarray
    cells: np.ndarray


class LearnedNetwork:
    """The learned-network half of :class:`~.rundata.RunData` (it supplies ``out``,
    ``seed``, ``protocol``, ``connectome_config``, ``maze`` and ``_brain``)."""

    _brain: Any

    # ---- the learned network --------------------------------------------------------------
    @cached_property
    def checkpoint(self) -> dict:
        """The run's last checkpoint (network, world and strategy state, counters)."""
        from gridbot.experiment.runfolder import checkpoint

        return checkpoint.read(self.out, what="RunData")

    @property
    def brain(self):
        """The connectome with the weights learned by the end of the run (restored from
        the last checkpoint, or the live brain given to the constructor)."""
        if self._brain is None:
            from gridbot.connectome import Brain, Connectome
            from gridbot.errors import SimulationError
            from gridbot.seeding import derive_int

            cfg, state = self.connectome_config, self.checkpoint["agent"]["brain"]

            def restored(cfg):
                brain = Brain(Connectome(cfg), backend=self.protocol.backend,
                              seed=derive_int(self.seed, "brain"))  # fmt: skip
                brain.set_state(state)
                return brain

            try:
                self._brain = restored(cfg)
            except SimulationError:
                a = cfg.anchoring
                if not (a.on and cfg.place.token_port and not a.dense_links):
                    raise
                # an anchoring folder from before 66752e8: its compass links were dense
                self._brain = restored(
                    dataclasses.replace(cfg, anchoring=dataclasses.replace(a, dense_links=True))
                )
        return self._brain

    @property
    def pc_types(self) -> np.ndarray:
        """Per PC: -1 free, 0 PC0, 1 PC1."""
        return self.brain.pc_types

    def place_cells_at(self, points: np.ndarray, cells=None) -> np.ndarray:
        """``(k, n_pc)`` bool: which PCs fire at each point (learned GC -> PC weights);
        ``(k, len(cells))`` for the PCs ``cells`` only."""
        from gridbot.connectome import decode

        return decode.pc_firing(self.brain.conn, self.brain.sim, points, cells)

    def border_cells_at(self, points: np.ndarray) -> np.ndarray:
        """``(k, n_bc)`` bool: the BCs recalled at each point, vision off (PC -> BC)."""
        from gridbot.connectome import decode

        return decode.bc_recall(self.brain.conn, self.brain.sim, points)

    def goal_cells_at(self, points: np.ndarray) -> np.ndarray:
        """``(k, n_goal)`` bool: the GoalCs recalled at each point, vision off."""
        from gridbot.connectome import decode

        return decode.goal_recall(self.brain.conn, self.brain.sim, points)

    def recalled_at(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(border_cells_at, goal_cells_at)`` of ``points``, the PCs' firing computed
        once (a large world's grid is costly)."""
        from gridbot.connectome import decode

        return decode.recall(self.brain.conn, self.brain.sim, points)

    def free_points(self, resolution: float = 0.05) -> np.ndarray:
        """Cell centres of the reachable free space (where the robot's centre can be)."""
        from gridbot.experiment.scoring.metrics import free_points

        return free_points(self.maze, resolution)

    def place_fields(self, resolution: float = 0.025) -> PlaceFields:
        """Every recruited PC's field (see :class:`PlaceFields`)."""
        from gridbot.experiment.scoring.metrics import field_blobs
        from gridbot.world import geometry

        fs = geometry.free_space_mask(self.maze, resolution, 0.0)
        types = self.pc_types
        cells = np.flatnonzero(types >= 0)
        gx, gy = np.meshgrid(fs.xs, fs.ys)
        fire = self.place_cells_at(np.stack([gx[fs.mask], gy[fs.mask]], axis=1), cells)
        centres, radii = field_blobs(fs, fire)
        recruit = np.full(types.size, -1, np.int64)
        for t, pc, _ in self.brain.recruitment.events:  # analysis only, once per call
            recruit[pc] = t
        return PlaceFields(centres, radii, types[cells], recruit[cells], cells)

    def border_maps(self, resolution: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
        """``(points (k, 2), recalled (k, n_bc))``: the recalled border map over the free
        space (vision off, from the learned weights)."""
        pts = self.free_points(resolution)
        return pts, self.border_cells_at(pts)

    def goal_maps(self, resolution: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
        """``(points (k, 2), recalled (k, n_goal))``: the recalled goal cells over the free
        space (vision off, from the learned weights)."""
        pts = self.free_points(resolution)
        return pts, self.goal_cells_at(pts)
