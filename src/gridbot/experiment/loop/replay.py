"""The connectome open loop: recorded (scan, odometry) streams -> a run folder.

:func:`resample` puts a sensor log (scans and odometry at their own stamps and rates) on
the 10 ms tick: every tick holds the last scan (as the camera does between frames) and
the odometry interpolated at the tick; gaps longer than ``max_gap_s`` are bridged (the
scan invalid, i.e. no vision, and the velocity zero) or refused. :func:`run_open_loop`
then drives the network tick by tick — the odometry and the scan from the log, the PC1
recruitment drive on every tick that has vision (as the explore stage asks for it; the
PC0 border drive comes from the near SBCs inside the network), no decision drive, the
motor output recorded but never used — and leaves the same kind of run folder as
``gridbot run``: ``config.yaml``, ``world.yaml``, ``recording.h5`` (RunData's layout,
with the scans), ``checkpoint.npz``, ``report.json`` / ``report.md`` and the figures,
read back through :class:`~gridbot.experiment.runfolder.rundata.RunData`.

The tick table's "true pose" columns hold the log's reference pose (its odometry pose,
put in the world frame by the start transform): a log has no ground truth. The world is
the log's map when it has one (then map precision and recall are scored), else a box
around the path, for drawing only.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gridbot.constants import TICK_S
from gridbot.errors import ValidationError

#: a gap between two messages longer than this (s) is bridged (or refused)
MAX_GAP_S = 0.5
#: the open-loop run's one stage (RunData.stages)
STAGE = "bag"


@dataclass
class TickStreams:
    """A log on the tick: ``frame`` (T,) index into ``frames`` (-1: no valid scan),
    ``odometry`` (T, 2) v (m/s), omega (rad/s), ``reference`` (T, 3) x, y, yaw (rad) in
    the odometry frame, ``new_frame`` (T,) bool, and what was bridged."""

    frame: np.ndarray
    frames: np.ndarray
    colours: np.ndarray
    odometry: np.ndarray
    reference: np.ndarray
    new_frame: np.ndarray
    bridged: dict = field(default_factory=dict)
    t0_ns: int = 0


def _gaps(stamps: np.ndarray, max_gap_ns: int, topic: str) -> list[dict]:
    d = np.diff(stamps)
    k = np.flatnonzero(d > max_gap_ns)
    return [
        {
            "topic": topic,
            "from_s": float(stamps[i] - stamps[0]) / 1e9,
            "to_s": float(stamps[i + 1] - stamps[0]) / 1e9,
        }
        for i in k
    ]


def resample(
    scan_stamps: np.ndarray,
    scans: np.ndarray,
    colours: np.ndarray,
    odom_stamps: np.ndarray,
    twist: np.ndarray,
    pose: np.ndarray,
    *,
    use_twist: bool,
    max_gap_s: float = MAX_GAP_S,
    on_gap: str = "bridge",
    dt: float = TICK_S,
) -> TickStreams:
    """Put the streams on ticks ``t0 + k dt`` from the first to the last odometry stamp
    (``t0`` = the first odometry stamp). ``use_twist``: the odometry is the messages'
    twist, interpolated linearly at each tick; else the velocity between consecutive poses
    (each tick gets that of the pose interval it ends in)."""
    step = int(round(dt * 1e9))
    gap = int(round(max_gap_s * 1e9))
    t0 = int(odom_stamps[0])
    n = int((int(odom_stamps[-1]) - t0) // step) + 1
    t = t0 + np.arange(n, dtype=np.int64) * step
    gaps = _gaps(odom_stamps, gap, "odometry") + _gaps(scan_stamps, gap, "scan")
    if gaps and on_gap == "refuse":
        g = gaps[0]
        raise ValidationError(
            f"gridbot map: the {g['topic']} stream has a gap from {g['from_s']:.3f} s to "
            f"{g['to_s']:.3f} s, longer than --max-gap {max_gap_s:g} s; --on-gap bridge "
            f"bridges it (scan invalid, velocity zero)"
        )
    # odometry: the messages bracketing each tick
    j = np.searchsorted(odom_stamps, t, side="left")  # first message at or after the tick
    lo = np.clip(j - 1, 0, odom_stamps.size - 1)
    hi = np.clip(j, 0, odom_stamps.size - 1)
    at = odom_stamps[hi] == t
    span = odom_stamps[hi] - odom_stamps[lo]
    odo_gap = ~at & (span > gap)
    ts, os_ = t.astype(np.float64), odom_stamps.astype(np.float64)
    if use_twist:
        odo = np.stack([np.interp(ts, os_, twist[:, 0]), np.interp(ts, os_, twist[:, 1])], 1)
    else:
        dyaw = np.diff(np.unwrap(pose[:, 2]))
        mid = pose[:-1, 2] + dyaw / 2
        d = np.diff(pose[:, :2], axis=0)
        dts = np.diff(os_) / 1e9
        v = (d[:, 0] * np.cos(mid) + d[:, 1] * np.sin(mid)) / dts
        w = dyaw / dts
        k = np.clip(j - 1, 0, v.size - 1)  # the interval (stamp j-1, stamp j] holds the tick
        odo = np.stack([v[k], w[k]], axis=1)
        odo[j == 0] = 0.0
    odo[odo_gap] = 0.0
    yaw = np.unwrap(pose[:, 2])
    ref = np.stack(
        [np.interp(ts, os_, pose[:, 0]), np.interp(ts, os_, pose[:, 1]), np.interp(ts, os_, yaw)],
        axis=1,
    )
    # scans: the last one at or before each tick, while it is at most max_gap old
    i = np.searchsorted(scan_stamps, t, side="right") - 1
    have = i >= 0
    age = np.where(have, t - scan_stamps[np.maximum(i, 0)], np.iinfo(np.int64).max)
    stale = have & (age > gap)
    frame = np.where(have & ~stale, i, -1)
    new = np.zeros(n, bool)
    new[0] = frame[0] >= 0
    new[1:] = (frame[1:] != frame[:-1]) & (frame[1:] >= 0)
    bridged = {
        "max_gap_s": float(max_gap_s),
        "odometry_ticks": int(odo_gap.sum()),
        "scan_ticks": int(stale.sum()),
        "ticks_before_first_scan": int((~have).sum()),
        "gaps": gaps[:20],
        "n_gaps": len(gaps),
    }
    return TickStreams(frame.astype(np.int64), scans, colours, odo, ref, new, bridged, t0)


def is_open_loop(folder: str | Path) -> bool:
    """``folder`` holds a run of :func:`run_open_loop` (its config names the source)."""
    path = Path(folder) / "config.yaml"
    try:
        return path.is_file() and "source" in (yaml.safe_load(path.read_text()) or {})
    except yaml.YAMLError:
        return False


class _Pose:
    """What RunRecording.tick reads of an agent: the reference pose and the command."""

    def __init__(self, brain: Any) -> None:
        self.brain = brain
        self.pose = np.zeros(3)
        self.v = self.omega = 0.0

    def true_pose(self) -> np.ndarray:
        return self.pose


@dataclass
class _Obs:
    scan: np.ndarray
    colour: np.ndarray
    odometry: tuple
    new_frame: bool
    new_collisions: int = 0


def run_open_loop(
    streams: TickStreams,
    out: str | Path,
    maze: Any,
    connectome_config: Any,
    ray_angles_deg: np.ndarray,
    scan_range: tuple[float, float],
    start: tuple[float, float, float],
    *,
    seed: int = 1,
    scored: bool,
    source: dict,
    figures: bool = True,
    weight_snapshot_every_s: float = 300.0,
    scan_hz: float = 100.0,
) -> dict:
    """Drive the connectome with ``streams`` into the run folder ``out`` (which the caller
    has claimed); returns the report. ``start``: x, y (m), heading (rad) of the first tick
    in the world frame; ``source`` is written to ``config.yaml`` and the report;
    ``scan_hz`` (the log's scan rate, at most 100) is kept as the protocol's ``camera_hz``."""
    from gridbot.connectome import Brain, Connectome
    from gridbot.experiment.protocol import Protocol, Stage
    from gridbot.experiment.runfolder import checkpoint
    from gridbot.experiment.runfolder.layout import RECORDING
    from gridbot.experiment.runfolder.recorder import Recorder
    from gridbot.experiment.runfolder.recording import RunRecording
    from gridbot.seeding import derive_int

    out = Path(out)
    n = int(streams.frame.size)
    protocol = Protocol(
        stages=(Stage(STAGE, n * TICK_S, "explore", vision=True),),
        checkpoint_every_s=n * TICK_S,
        progress_every_s=n * TICK_S,
        weight_snapshot_every_s=weight_snapshot_every_s,
        record_scan=True,
        camera_hz=float(min(100.0, max(scan_hz, 1e-3))),
    )
    conn = Connectome(connectome_config)
    from gridbot.experiment.loop.agent import check_world_size

    check_world_size(maze, conn.config)
    out.mkdir(parents=True, exist_ok=True)
    cfg = {
        "seed": int(seed),
        "protocol": protocol.to_dict(),
        "connectome": conn.config.to_dict(),
        "source": source,
    }
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    maze.to_yaml(out / "world.yaml")
    angles = np.asarray(ray_angles_deg, float)
    brain = Brain(
        conn,
        backend=protocol.backend,
        seed=derive_int(seed, "brain"),
        n_rays=angles.size,
        ray_angles_deg=angles,
    )
    xmin, ymin, xmax, ymax = maze.bounds()
    brain.reset(
        heading_deg=math.degrees(start[2]),
        position=start[:2],
        decode_centre=((xmin + xmax) / 2, (ymin + ymax) / 2),
    )
    rec = RunRecording(Recorder(out / RECORDING, "w"), scans=True)
    attrs = {
        "seed": int(seed),
        "dt": TICK_S,
        "stages": json.dumps([{"name": STAGE, "ticks": n}]),
        "ray_angles_deg": json.dumps(angles.tolist()),
        "scan_range_min": scan_range[0],
        "scan_range_max": scan_range[1],
        "source": "gridbot map (open loop)",
    }
    rec.declare(brain, attrs, n_rays=angles.size)
    agent = _Pose(brain)
    ref = streams.reference
    every_w = max(1, int(round(weight_snapshot_every_s / TICK_S)))
    nan = np.full(angles.size, np.nan)
    none = np.full(angles.size, -1, np.int64)
    frames = [np.asarray(f, np.float64) for f in streams.frames]
    cols = [np.asarray(c, np.int64) for c in streams.colours]
    vision_ticks = 0
    for tick in range(n):
        k = int(streams.frame[tick])
        scan, colour = (frames[k], cols[k]) if k >= 0 else (nan, none)
        vision = k >= 0 and not np.isnan(scan).all()
        vision_ticks += vision
        odo = (float(streams.odometry[tick, 0]), float(streams.odometry[tick, 1]))
        agent.v, agent.omega = brain.step(scan, colour, odo, None, 1.0 if vision else 0.0)
        agent.pose = ref[tick]
        rec.tick(tick, agent, _Obs(scan, colour, odo, bool(streams.new_frame[tick])), 0)
        if (tick + 1) % every_w == 0:
            rec.snapshot_weights(brain, tick + 1)
    rec.snapshot_weights(brain, n)
    rec.rec.flush()
    rec.rec.close()
    checkpoint.write(out, {"tick": n, "agent": {"brain": brain.get_state()}, "open_loop": True})
    from gridbot.experiment.runfolder.rundata import RunData

    data = RunData(out, brain=brain)
    report = open_loop_report(
        data, scored=scored, source=source, bridged=streams.bridged, vision_ticks=vision_ticks
    )
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "report.md").write_text(markdown(report))
    if figures:
        from gridbot.experiment.report.figures import all_figures

        all_figures(data)
    return report


def open_loop_report(
    data: Any, *, scored: bool, source: dict, bridged: dict, vision_ticks: int
) -> dict:
    """What can be scored of an open-loop run: without a map only what needs no ground
    truth (PC counts, the visited path covered by place fields, how well the network
    integrated the log's odometry); with the log's map also coverage, map precision and
    recall against it."""
    from gridbot.experiment.scoring import metrics

    types = data.pc_types
    pc0, pc1 = int((types == 0).sum()), int((types == 1).sum())
    path = data.trajectory()[::10, :2]
    on_path = data.place_cells_at(path).any(axis=1) if len(path) else np.zeros(0, bool)
    _, herr, perr = data.pose_errors()
    step = np.hypot(*np.diff(data.trajectory()[:, :2], axis=0).T)
    rep = {
        "status": "complete",
        "kind": "open loop (gridbot map)",
        "seed": data.seed,
        "source": source,
        "ticks": data.n_ticks,
        "robot_seconds": data.n_ticks * data.dt,
        "vision_ticks": int(vision_ticks),
        "bridged": bridged,
        "pc0": pc0,
        "pc1": pc1,
        "pc_unused": int(types.size) - pc0 - pc1,
        "pc_out_of_cells_events": int(data.brain.recruitment.exhausted),
        "distance_m": float(step.sum()),
        "path_coverage": float(on_path.mean()) if on_path.size else 0.0,
        "odometry_integration_error": {
            "heading_deg_final": float(herr[-1]),
            "heading_deg_max": float(herr.max()),
            "position_m_final": float(perr[-1]),
            "position_m_max": float(perr.max()),
        },
        "encoder": data.brain.stats.as_dict(),
        "scored_against_map": bool(scored),
    }
    if scored:
        maps = metrics.map_quality(data)
        rep.update(
            coverage=maps["coverage"], map_precision=maps["precision"], map_recall=maps["recall"]
        )
    return rep


def markdown(rep: dict) -> str:
    src = rep["source"]
    b = rep["bridged"]
    lines = [
        f"# Gridbot open loop on {src.get('bag', 'a log')} (seed {rep['seed']})",
        "",
        f"- {rep['robot_seconds']:.1f} s of log, {rep['ticks']} ticks, "
        f"{rep['vision_ticks']} with a scan; path {rep['distance_m']:.1f} m",
        f"- scan: {src.get('scan_topic')} ({src.get('n_rays')} rays, "
        f"{src.get('fov_deg')}° field of view); odometry: {src.get('odom_topic')} "
        f"({src.get('odometry_from')})",
        f"- bridged gaps > {b['max_gap_s']:g} s: {b['n_gaps']} ({b['odometry_ticks']} ticks "
        f"of zero velocity, {b['scan_ticks']} ticks without a scan)",
        f"- place cells: {rep['pc0']} PC0 + {rep['pc1']} PC1 ({rep['pc_unused']} unused)",
        f"- visited path inside some place field: {rep['path_coverage']:.3f}",
        f"- odometry integration (decoded vs the log's pose): position "
        f"{rep['odometry_integration_error']['position_m_final']:.3f} m, heading "
        f"{rep['odometry_integration_error']['heading_deg_final']:.2f}° at the end",
    ]
    if rep["scored_against_map"]:
        lines += [
            f"- against the log's map: coverage {rep['coverage']:.3f}, map precision / "
            f"recall {rep['map_precision']:.3f} / {rep['map_recall']:.3f}",
        ]
    else:
        lines += ["- no map in the log: map precision and recall are not scored"]
    return "\n".join(lines) + "\n"
