"""One reader for a run folder: :class:`RunData`.

A run folder holds ``config.yaml`` (seed, protocol, connectome), ``world.yaml``,
``recording.h5``, ``checkpoint.npz``, ``report.json`` / ``report.md`` and ``figures/``.
This module is the one place that knows the recording's layout (:data:`LAYOUT`; the
writer, :mod:`gridbot.experiment.runfolder.recording`, declares exactly these names): the report,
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
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from gridbot.errors import ValidationError, read_yaml
from gridbot.experiment.runfolder.layout import LAYOUT, RECORDING, TICK_COLUMNS
from gridbot.experiment.runfolder.learned import LearnedNetwork

#: spikes read per chunk when filtering one layer out of the whole network's spikes
_CHUNK = 1 << 22
#: the anchoring's populations whose spikes are rotation charge: (report key prefix,
#: population, the anchoring field giving its degrees per spike)
HEADING_CHARGE = (("", "hd_cmp", "correction_deg"), ("fast_", "hd_cmp_fast", "fast_correction_deg"),
                  ("drift_", "hdd_out", "drift_correction_deg"))  # fmt: skip
#: the wall memory's populations whose spikes are position charge (cell 0: -, 1: +), by
#: axis; each spike is ``anchoring.correction_m`` metres
POSITION_CHARGE = (("x", "perr_x"), ("y", "perr_y"))

#: the GC spacings of the default network before the gate module (2026-12-24)
FOUR_MODULES = (0.25, 0.7, 1.0, 7.0)


@dataclass(frozen=True)
class StageSpan:
    """One stage of a run: ticks ``[start, stop)`` of the recording."""

    name: str
    start: int
    stop: int
    vision: bool
    strategy: str
    #: what ended it: ``time`` or the stage's ``until``, read from spikes (None: not said,
    #: a run whose stages all end on time; or not ended yet)
    ended: str | None = None


class RunData(LearnedNetwork):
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
        path = self.out / "config.yaml"
        data = read_yaml(path, "RunData:")
        if not isinstance(data, dict) or "protocol" not in data or "seed" not in data:
            raise ValidationError(
                f"RunData: {path} is not a run's config.yaml (a mapping with seed and "
                f"protocol); give the folder `gridbot run` wrote"
            )
        return data

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    @cached_property
    def protocol(self):
        from gridbot.experiment.protocol import Protocol

        return Protocol.from_dict(
            self.config["protocol"], where=f"{self.out / 'config.yaml'}: protocol"
        )

    @cached_property
    def connectome_config(self):
        from gridbot.connectome.config import ConnectomeConfig

        # a run records the network it builds (always since the gate module, 2026-12-24;
        # before, whenever it was not the default): a folder without a connectome section
        # ran the default of before, four GC modules, no gate, no anchoring (and no load
        # cell: a section without motor.load_threshold was written before report v12; one
        # GDC per colour: a section without goal.pairing was written before report v13; a
        # fine map without fine_map.carve, before v15, did not carve; an anchoring without
        # anchoring.position_from, before v16, corrected the position from the wall memory; and
        # without anchoring.map_probe_range_m, before v17, probed every point taught)
        section = self.config.get("connectome")
        if section is None:
            section = {"grid": {"spacings": list(FOUR_MODULES)}, "anchoring": {"enabled": False}}
        place = section.get("place") if isinstance(section.get("place"), dict) else {}
        if "gate_layer" not in place:  # written before 2026-12-24: the token chain of then
            section = {**section, "place": {**place, "token_port": True}}
        motor = section.get("motor") if isinstance(section.get("motor"), dict) else {}
        if "load_threshold" not in motor:  # written before report v12: no load cell
            section = {**section, "motor": {**motor, "load_threshold": None}}
        goal = section.get("goal") if isinstance(section.get("goal"), dict) else {}
        if "pairing" not in goal:  # written before report v13: one GDC per colour
            section = {**section, "goal": {**goal, "pairing": "any"}}
        fine = section.get("fine_map") if isinstance(section.get("fine_map"), dict) else {}
        if fine and "carve" not in fine:  # written before report v15: no carving
            section = {**section, "fine_map": {**fine, "carve": 0}}
        anc = section.get("anchoring") if isinstance(section.get("anchoring"), dict) else {}
        if anc and "position_from" not in anc:  # written before report v16: the wall memory
            anc = {**anc, "position_from": "walls"}
        if anc and "map_probe_range_m" not in anc:  # before report v17: every point taught
            anc = {**anc, "map_probe_range_m": fine.get("teach_range_m", 1.0)}
        if anc:
            section = {**section, "anchoring": anc}
        return ConnectomeConfig.from_dict(section, where=f"{self.out / 'config.yaml'}: connectome")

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

    @contextmanager
    def _file(self) -> Iterator[Any]:
        """The recording, open for reading; a file HDF5 cannot open or read (cut short by
        a full disk or a broken copy) raises a :class:`ValidationError` that names it and
        what of the folder still reads (:meth:`_damaged`)."""
        import h5py

        if not self.recording.exists():
            raise ValidationError(f"RunData: {self.out} has no {RECORDING}")
        try:
            f = h5py.File(self.recording, "r")
        except OSError as exc:
            raise self._damaged(exc) from None
        try:
            with f:
                yield f
        except OSError as exc:  # a chunk HDF5 cannot read
            raise self._damaged(exc) from None

    def check_recording(self) -> None:
        """Raise the error of :meth:`_file` now if ``recording.h5`` cannot be opened."""
        with self._file():
            pass

    def _damaged(self, exc: OSError) -> ValidationError:
        """The error for a recording HDF5 cannot read: the file, HDF5's reason, and what
        can still be read (config, world, report, the checkpoint's learned network, the
        saved maps a new run can start from)."""
        import re

        from gridbot.constants import TICK_S
        from gridbot.errors import GridbotError
        from gridbot.experiment.runfolder import checkpoint

        text = str(exc)
        cut = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", text)
        if cut:
            have, want = int(cut.group(1)), int(cut.group(2))
            reason = f"it is cut short: {have:,} of its {want:,} bytes are there"
        else:
            reason = f"HDF5 says: {text}"
        readable = []
        try:
            names = [s.name for s in self.protocol.stages]
            self.maze  # noqa: B018 (read, to know that it reads)
            readable.append("config.yaml and world.yaml (.config, .protocol, .maze)")
        except GridbotError:
            names = []
        if (self.out / "report.json").is_file():
            readable.append("report.json (.report)")
        try:
            state = checkpoint.read(self.out, what="RunData")
        except ValidationError:
            state = None
        if state is not None:
            minute = int(state.get("tick", 0)) * TICK_S / 60
            readable.append(
                f"the learned network of checkpoint.npz, robot minute {minute:.1f} "
                f"(.place_fields(), .border_maps())"
            )
        maps = [n for n in names if (self.out / "maps" / f"{n}.npz").is_file()]
        if maps:
            readable.append(
                f"the saved maps of stages {', '.join(maps)} (a new run can start from "
                f"them: gridbot run --load-map {self.out}[:STAGE])"
            )
        return ValidationError(
            f"RunData: {self.recording} cannot be read: {reason} (e.g. a full disk or a "
            f"broken copy). Still readable: {'; '.join(readable) or 'nothing'}. Not readable: "
            f"all that needs the recording (trajectory, spikes, weights, figures, exports, "
            f"--resume); restore {RECORDING} from a copy, or run the seed again"
        )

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
                                   st.strategy, s.get("ended")))  # fmt: skip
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

    @cached_property
    def heading_charge(self) -> list[tuple[str, np.ndarray, np.ndarray, float]] | None:
        """The anchoring's spikes that are rotation charge (0 CW, 1 CCW), read once for
        the report and its figure: ``(key, ticks, cells, degrees per spike)`` for the
        compass's comparator (``hd_cmp``, key ``""``), its graded second comparator
        (``hd_cmp_fast``, key ``"fast_"``) and the slow term (``hdd_out``, key ``"drift_"``;
        no spikes when the connectome has none); None without anchoring."""
        if "hd_cmp" not in self.layers:
            return None
        a = self.connectome_config.anchoring
        none = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        # with ``heading: false`` (the ablation) the comparator's spikes reach no counter
        return [(key, *(self.spikes(pop) if pop in self.layers else none),
                 getattr(a, g) if a.heading else 0.0)
                for key, pop, g in HEADING_CHARGE]  # fmt: skip

    @cached_property
    def position_charge(self) -> list[tuple[str, np.ndarray, np.ndarray, float]] | None:
        """The position comparator's spikes, position charge along x and y (cell 0 -,
        1 +): ``(axis, ticks, cells, metres per spike)``, of the wall memory or, with
        ``anchoring.position_from: map``, of the fine map's probe (``fperr``: x-, x+, y-,
        y+); None without either."""
        a = self.connectome_config.anchoring
        if "fperr" in self.layers:
            ticks, cells = self.spikes("fperr")
            return [(axis, ticks[(cells // 2) == k], cells[(cells // 2) == k] % 2,
                     a.map_correction_m) for k, axis in enumerate("xy")]  # fmt: skip
        if not all(pop in self.layers for _axis, pop in POSITION_CHARGE):
            return None
        return [(axis, *self.spikes(pop), a.correction_m) for axis, pop in POSITION_CHARGE]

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
        return self.spikes_of([layer], start, stop)[layer]

    def spikes_of(
        self, layers: Sequence[str | None], start: int = 0, stop: int | None = None
    ) -> dict[str | None, tuple[np.ndarray, np.ndarray]]:
        """:meth:`spikes` of several ``layers`` in one pass over the recording (a long
        run's spikes take seconds to read)."""
        for layer in layers:
            if layer is not None and layer not in self.layers:
                from gridbot.errors import suggest

                raise ValidationError(
                    f"RunData.spikes: no layer {layer!r}{suggest(layer, self.layers)}; "
                    f"layers are {list(self.layers)}"
                )
        spans = {layer: self.layers[layer] if layer is not None else None for layer in layers}
        parts: dict = {layer: ([], []) for layer in layers}
        with self._file() as f:
            t_ds = f[LAYOUT["spikes"] + "/tick"]
            i_ds = f[LAYOUT["spikes"] + "/index"]
            a = _first_at_least(t_ds, start)
            b = t_ds.shape[0] if stop is None else _first_at_least(t_ds, stop)
            for c in range(a, b, _CHUNK):
                t = t_ds[c : min(c + _CHUNK, b)]
                i = i_ds[c : min(c + _CHUNK, b)]
                for layer, span in spans.items():
                    if span is None:
                        parts[layer][0].append(t)
                        parts[layer][1].append(i)
                        continue
                    lo, hi = span
                    keep = (i >= lo) & (i < hi)
                    parts[layer][0].append(t[keep])
                    parts[layer][1].append(i[keep] - lo)
        out = {}
        for layer, (ticks, cells) in parts.items():
            if not ticks:
                out[layer] = (np.zeros(0, np.int64), np.zeros(0, np.int32))
            else:
                out[layer] = (np.concatenate(ticks), np.concatenate(cells))
        return out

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
        (``experiment.protocol.scan_for`` of the run's field of view and camera rate)."""
        a = self._attrs
        if "scan_range_min" in a:
            return float(a["scan_range_min"]), float(a["scan_range_max"])
        from gridbot.experiment.protocol import scan_for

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
