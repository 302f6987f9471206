"""One reader for a run folder: :class:`RunData`.

A run folder holds ``config.yaml`` (seed, protocol, connectome), ``world.yaml``,
``recording.h5``, ``checkpoint.npz``, ``report.json`` / ``report.md`` and ``figures/``.
This module is the one place that knows the recording's layout (:data:`LAYOUT`; the
writer, :mod:`gridbot.experiment.recording`, declares exactly these names): the report,
the figures and ``scripts/`` read a run through :class:`RunData`, never by dataset paths.

    data = RunData("runs/latest")
    data.report["map_precision"]
    data.trajectory("blind")             # (n, 3) true x, y (m), heading (deg)
    ticks, cells = data.spikes("pc")     # spikes of one layer (cell index in the layer)
    fields = data.place_fields()         # from the learned weights
    points, recalled = data.border_maps()

The learned network is restored from the run's last checkpoint (no MuJoCo needed).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gridbot.errors import ValidationError

#: dataset and attribute names of ``recording.h5``
LAYOUT = {
    "tick": "tick",  # (n_ticks, len(TICK_COLUMNS)) float64, one row per tick
    "decoded_tick": "decoded/tick",  # (m,) int64: ticks of the decoded-pose samples
    "decoded_pose": "decoded/pose",  # (m, 3): decoded x, y (m), heading (deg)
    "spikes": "spikes",  # group: tick (int64) + index (int32, into the whole network)
    "collisions": "collisions",  # (k,) int64: ticks of contact onsets
    "weights": "weights",  # group: "<projection>@<tick>" float32 snapshots, attr tick
    # with protocol.record_scan: every camera frame as the network received it (faults
    # applied; LaserScan semantics: NaN invalid, inf no return)
    "scan_tick": "scan/tick",  # (f,) int64: the tick of each frame
    "scan_range": "scan/range",  # (f, n_rays) float32, metres
    "scan_colour": "scan/colour",  # (f, n_rays) int8: goal colour id or -1
}
#: columns of the per-tick table: true pose, odometry as measured, motor command, stage
TICK_COLUMNS = ["x", "y", "heading_deg", "odo_v", "odo_omega", "cmd_v", "cmd_omega", "stage"]
RECORDING = "recording.h5"
#: spikes read per chunk when filtering one layer out of the whole network's spikes
_CHUNK = 1 << 22


@dataclass(frozen=True)
class StageSpan:
    """One stage of a run: ticks ``[start, stop)`` of the recording."""

    name: str
    start: int
    stop: int
    vision: bool
    strategy: str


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


class RunData:
    """A run folder, read (see the module docstring).

    ``brain``: a live :class:`~gridbot.connectome.Brain` to read the learned network
    from instead of the checkpoint (what a run does when it writes its own report).
    """

    def __init__(self, out: str | Path, *, brain: Any = None) -> None:
        self.out = Path(out)
        if not (self.out / "config.yaml").is_file():
            raise ValidationError(
                f"RunData: {self.out} is not a run folder (no config.yaml); give the folder "
                f"`gridbot run` wrote (e.g. runs/latest)"
            )
        self._brain = brain

    def __repr__(self) -> str:
        return f"RunData({str(self.out)!r})"

    # ---- what the run was -----------------------------------------------------------------
    @cached_property
    def config(self) -> dict:
        """``config.yaml``: ``seed``, ``protocol`` and (when not the default) ``connectome``."""
        return yaml.safe_load((self.out / "config.yaml").read_text())

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    @cached_property
    def protocol(self):
        from gridbot.experiment.protocol import Protocol

        return Protocol.from_dict(self.config["protocol"], where=f"{self.out}/config.yaml")

    @cached_property
    def connectome_config(self):
        from gridbot.connectome.config import ConnectomeConfig

        return ConnectomeConfig.from_dict(self.config.get("connectome"))

    @cached_property
    def maze(self):
        from gridbot.world import Maze

        return Maze.from_yaml(self.out / "world.yaml", max_extent=math.inf)  # accepted by the run

    @property
    def report(self) -> dict | None:
        """``report.json`` (None while the run has not finished)."""
        path = self.out / "report.json"
        return json.loads(path.read_text()) if path.exists() else None

    @property
    def border_near_m(self) -> float:
        """A border nearer than this (m) is "near": the outer edge of SBC band 0."""
        return float(self.connectome_config.sensory.band_edges[1])

    @property
    def dt(self) -> float:
        return float(self._attrs["dt"])

    # ---- the recording --------------------------------------------------------------------
    @property
    def recording(self) -> Path:
        return self.out / RECORDING

    def _file(self):
        import h5py

        if not self.recording.exists():
            raise ValidationError(f"RunData: {self.out} has no {RECORDING}")
        return h5py.File(self.recording, "r")

    @cached_property
    def _attrs(self) -> dict:
        with self._file() as f:
            return dict(f.attrs)

    @cached_property
    def layers(self) -> dict[str, tuple[int, int]]:
        """``population -> (start, stop)`` in the network's spike index."""
        return {k: (int(a), int(b)) for k, (a, b) in json.loads(self._attrs["layers"]).items()}

    @cached_property
    def stages(self) -> list[StageSpan]:
        """The stages as recorded (ticks planned per stage; the last may be cut short)."""
        spans, start = [], 0
        by_name = {s.name: s for s in self.protocol.stages}
        for s in json.loads(self._attrs["stages"]):
            st = by_name[s["name"]]
            spans.append(StageSpan(s["name"], start, start + int(s["ticks"]), st.vision,
                                   st.strategy))  # fmt: skip
            start += int(s["ticks"])
        return spans

    def stage(self, name: str) -> StageSpan:
        for s in self.stages:
            if s.name == name:
                return s
        names = [s.name for s in self.stages]
        from gridbot.errors import suggest

        raise ValidationError(
            f"RunData.stage: no stage {name!r} in this run{suggest(name, names)}; "
            f"stages are {names}"
        )

    @cached_property
    def table(self) -> np.ndarray:
        """The per-tick table, ``(n_ticks, len(TICK_COLUMNS))`` (read once, then cached)."""
        with self._file() as f:
            return f[LAYOUT["tick"]][()]

    @property
    def n_ticks(self) -> int:
        return int(self.table.shape[0])

    def column(self, name: str, stage: str | None = None) -> np.ndarray:
        """One column of the per-tick table by name (``TICK_COLUMNS``), optionally of one
        stage."""
        if name not in TICK_COLUMNS:
            from gridbot.errors import suggest

            raise ValidationError(
                f"RunData.column: no column {name!r}{suggest(name, TICK_COLUMNS)}; "
                f"columns are {TICK_COLUMNS}"
            )
        col = self.table[:, TICK_COLUMNS.index(name)]
        return col if stage is None else col[self._span(stage)]

    def _span(self, stage: str) -> slice:
        s = self.stage(stage)
        return slice(s.start, min(s.stop, self.n_ticks))

    @cached_property
    def stage_index(self) -> np.ndarray:
        """Per tick, the index of its stage in :attr:`stages`."""
        return self.column("stage").astype(np.int64)

    def trajectory(self, stage: str | None = None) -> np.ndarray:
        """True pose ``(n, 3)``: x, y (m), heading (degrees in [0, 360)), per tick."""
        pose = self.table[:, :3]
        return pose if stage is None else pose[self._span(stage)]

    def decoded(self) -> tuple[np.ndarray, np.ndarray]:
        """``(ticks (m,), pose (m, 3))``: the network's decoded x, y (m), heading (deg)."""
        with self._file() as f:
            return f[LAYOUT["decoded_tick"]][()], f[LAYOUT["decoded_pose"]][()]

    def pose_errors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ticks, heading error (deg), position error (m))`` at the decoded samples."""
        ticks, dec = self.decoded()
        true = self.table[ticks, :3]
        herr = np.abs((dec[:, 2] - true[:, 2] + 180.0) % 360.0 - 180.0)
        perr = np.hypot(dec[:, 0] - true[:, 0], dec[:, 1] - true[:, 1])
        return ticks, herr, perr

    def collisions(self) -> np.ndarray:
        """Ticks of the contact onsets (robot touching a wall)."""
        with self._file() as f:
            return f[LAYOUT["collisions"]][()]

    def spikes(
        self, layer: str | None = None, start: int = 0, stop: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(ticks, cells)`` of the spikes in ticks ``[start, stop)``: of population
        ``layer`` (cells indexed within it), or of the whole network (``None``). Read in
        chunks: a 3-hour run holds ~10^8 spikes."""
        if layer is not None and layer not in self.layers:
            from gridbot.errors import suggest

            raise ValidationError(
                f"RunData.spikes: no layer {layer!r}{suggest(layer, self.layers)}; "
                f"layers are {list(self.layers)}"
            )
        lo, hi = self.layers[layer] if layer is not None else (0, None)
        ticks, cells = [], []
        with self._file() as f:
            t_ds = f[LAYOUT["spikes"] + "/tick"]
            i_ds = f[LAYOUT["spikes"] + "/index"]
            a = _first_at_least(t_ds, start)
            b = t_ds.shape[0] if stop is None else _first_at_least(t_ds, stop)
            for c in range(a, b, _CHUNK):
                t = t_ds[c : min(c + _CHUNK, b)]
                i = i_ds[c : min(c + _CHUNK, b)]
                if layer is not None:
                    keep = (i >= lo) & (i < hi)
                    t, i = t[keep], i[keep] - lo
                ticks.append(t)
                cells.append(i)
        if not ticks:
            return np.zeros(0, np.int64), np.zeros(0, np.int32)
        return np.concatenate(ticks), np.concatenate(cells)

    def scans(self, start: int = 0, stop: int | None = None):
        """``(ticks (f,), ranges (f, n_rays) float32, colours (f, n_rays) int8)`` of the
        camera frames in ticks ``[start, stop)`` as the network received them (recorded
        with ``protocol.record_scan``); ray angles in :attr:`ray_angles_deg`."""
        with self._file() as f:
            if LAYOUT["scan_tick"] not in f:
                raise ValidationError(
                    f"RunData.scans: {self.out} recorded no scans; run with "
                    f"protocol.record_scan: true (gridbot run --record-scan)"
                )
            t = f[LAYOUT["scan_tick"]]
            a = _first_at_least(t, start)
            b = t.shape[0] if stop is None else _first_at_least(t, stop)
            return t[a:b], f[LAYOUT["scan_range"]][a:b], f[LAYOUT["scan_colour"]][a:b]

    @property
    def has_scans(self) -> bool:
        """The recording holds the camera frames (``protocol.record_scan``)."""
        with self._file() as f:
            return LAYOUT["scan_tick"] in f

    @property
    def scan_range(self) -> tuple[float, float]:
        """``(range_min, range_max)`` of the scan (m): the recording's attributes when it
        has them (a run folder of ``gridbot map``), else the closed loop's camera
        (``experiment.agent.scan_for`` of the run's field of view and camera rate)."""
        a = self._attrs
        if "scan_range_min" in a:
            return float(a["scan_range_min"]), float(a["scan_range_max"])
        from gridbot.experiment.agent import scan_for

        cfg = scan_for(self.connectome_config.sensory.fov_deg, self.protocol.camera_hz)
        return float(cfg.range_min), float(cfg.range_max)

    @property
    def ray_angles_deg(self) -> np.ndarray:
        """The scan's ray angles (degrees, CCW positive, relative to the heading)."""
        return np.asarray(json.loads(self._attrs["ray_angles_deg"]), float)

    def weight_ticks(self, projection: str) -> list[int]:
        """Ticks at which the weights of ``projection`` were snapshotted."""
        with self._file() as f:
            if LAYOUT["weights"] not in f:
                return []
            keys = [k for k in f[LAYOUT["weights"]] if k.split("@")[0] == projection]
        return sorted(int(k.split("@")[1]) for k in keys)

    def weights(self, projection: str, tick: int | None = None) -> np.ndarray:
        """The ``(n_pre, n_post)`` weights of a plastic projection at a snapshot tick
        (default: the last)."""
        ticks = self.weight_ticks(projection)
        if not ticks:
            raise ValidationError(
                f"RunData.weights: no snapshots of {projection!r} in {self.recording}"
            )
        t = ticks[-1] if tick is None else int(tick)
        if t not in ticks:
            raise ValidationError(
                f"RunData.weights: no snapshot of {projection!r} at tick {t}; "
                f"snapshots are at {ticks}"
            )
        with self._file() as f:
            return f[f"{LAYOUT['weights']}/{projection}@{t}"][()]

    # ---- the learned network --------------------------------------------------------------
    @cached_property
    def checkpoint(self) -> dict:
        """The run's last checkpoint (network, world and strategy state, counters)."""
        from gridbot.experiment import checkpoint

        return checkpoint.read(self.out, what="RunData")

    @property
    def brain(self):
        """The connectome with the weights learned by the end of the run (restored from
        the last checkpoint, or the live brain given to the constructor)."""
        if self._brain is None:
            from gridbot.connectome import Brain, Connectome
            from gridbot.seeding import derive_int

            brain = Brain(Connectome(self.connectome_config), backend=self.protocol.backend,
                          seed=derive_int(self.seed, "brain"))  # fmt: skip
            brain.set_state(self.checkpoint["agent"]["brain"])
            self._brain = brain
        return self._brain

    @property
    def pc_types(self) -> np.ndarray:
        """Per PC: -1 free, 0 PC0, 1 PC1."""
        return self.brain.pc_types

    def place_cells_at(self, points: np.ndarray) -> np.ndarray:
        """``(k, n_pc)`` bool: which PCs fire at each point (learned GC -> PC weights)."""
        from gridbot.connectome import decode

        return decode.pc_firing(self.brain.conn, self.brain.sim, points)

    def border_cells_at(self, points: np.ndarray) -> np.ndarray:
        """``(k, n_bc)`` bool: the BCs recalled at each point, vision off (PC -> BC)."""
        from gridbot.connectome import decode

        return decode.bc_recall(self.brain.conn, self.brain.sim, points)

    def goal_cells_at(self, points: np.ndarray) -> np.ndarray:
        """``(k, n_goal)`` bool: the GoalCs recalled at each point, vision off."""
        from gridbot.connectome import decode

        return decode.goal_recall(self.brain.conn, self.brain.sim, points)

    def free_points(self, resolution: float = 0.05) -> np.ndarray:
        """Cell centres of the reachable free space (where the robot's centre can be)."""
        from gridbot.experiment.metrics import free_points

        return free_points(self.maze, resolution)

    def place_fields(self, resolution: float = 0.025) -> PlaceFields:
        """Every recruited PC's field (see :class:`PlaceFields`)."""
        from gridbot.experiment.metrics import field_blobs
        from gridbot.world import geometry

        fs = geometry.free_space_mask(self.maze, resolution, 0.0)
        types = self.pc_types
        cells = np.flatnonzero(types >= 0)
        gx, gy = np.meshgrid(fs.xs, fs.ys)
        fire = self.place_cells_at(np.stack([gx[fs.mask], gy[fs.mask]], axis=1))[:, cells]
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


def _first_at_least(ds, value: int) -> int:
    """Index of the first entry ``>= value`` of a sorted 1-d dataset (binary search,
    reading one entry per step)."""
    lo, hi = 0, int(ds.shape[0])
    while lo < hi:
        mid = (lo + hi) // 2
        if int(ds[mid]) < value:
            lo = mid + 1
        else:
            hi = mid
    return lo
