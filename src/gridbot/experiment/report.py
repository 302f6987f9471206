"""``report.json``, ``report.md`` and the figures a run leaves (paper §6, DESIGN.md §7)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from gridbot.experiment import metrics


def pose_errors(rec: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ticks, heading error in degrees, position error in m) at the decoded samples."""
    with h5py.File(rec, "r") as f:
        table = f["tick"][()]
        ticks = f["decoded/tick"][()]
        dec = f["decoded/pose"][()]
    true = table[ticks, :3]
    herr = np.abs((dec[:, 2] - true[:, 2] + 180.0) % 360.0 - 180.0)
    perr = np.hypot(dec[:, 0] - true[:, 0], dec[:, 1] - true[:, 1])
    return ticks, herr, perr


def stage_paths(rec: Path, maze: Any, n_stages: int) -> tuple[list[float], list[float]]:
    """Per stage, from the true pose of the per-tick table: the path length (m) and the
    fraction of the free space within 0.25 m of the path (``metrics.path_reach``, on
    every 10th tick)."""
    with h5py.File(rec, "r") as f:
        table = f["tick"][()]
    step = np.hypot(np.diff(table[:, 0]), np.diff(table[:, 1]))
    stage = table[:, 7].astype(np.int64)
    dist = [float(step[stage[1:] == k].sum()) for k in range(n_stages)]
    free = metrics.free_points(maze)
    reach = [metrics.path_reach(free, table[stage == k][::10, :2]) for k in range(n_stages)]
    return dist, reach


def build_report(run: Any, status: str) -> dict:
    """All figures of merit of a finished run, as plain JSON-able data."""
    agent = run.agent
    _, herr, perr = pose_errors(run.out / "recording.h5")
    pc0, pc1 = agent.pc_counts()
    maps = metrics.map_quality(agent)
    c = run.counters
    blind = metrics.precision_recall(c.blind_tp, c.blind_fp, c.blind_fn)
    robot_s = run.tick * run.dt
    dist, reach = stage_paths(run.out / "recording.h5", agent.maze, len(run.protocol.stages))
    return {
        "status": status,
        "seed": run.seed,
        "stages": [
            {
                "name": st.name,
                "seconds": n * run.dt,
                "strategy": st.strategy,
                "vision": st.vision,
                "distance_m": d,
                "reach": r,
            }
            for st, n, d, r in zip(run.protocol.stages, run.stage_ticks, dist, reach, strict=True)
        ],
        "pc0": pc0,
        "pc1": pc1,
        "pc_unused": agent.n_pc - pc0 - pc1,
        "pc_out_of_cells_events": agent.out_of_cells_events(),
        "collisions": dict(c.collisions),
        "collision_ticks": list(c.collision_ticks),
        "coverage": maps["coverage"],
        "map_precision": maps["precision"],
        "map_recall": maps["recall"],
        "blind_bc_agreement": {"precision": blind[0], "recall": blind[1]},
        "blind_path_map": metrics.blind_path_map(
            agent.maze, c.blind_samples, agent.n_bc, agent.border_near_m
        ),
        "goal_recall": maps["goal_recall"],
        "heading_error_deg": {"final": float(herr[-1]), "max": float(herr.max())},
        "position_error_m": {"final": float(perr[-1]), "max": float(perr.max())},
        "odometry_noise": run.protocol.odometry.kind,
        "robot_seconds": robot_s,
        "wall_seconds": run.wall_seconds,
        "real_time_factor": robot_s / max(run.wall_seconds, 1e-9),
    }


def _markdown(rep: dict) -> str:
    lines = [
        f"# Gridbot run (seed {rep['seed']}, {rep['status']})",
        "",
        "| stage | robot time | path | free space within 0.25 m of the path | collisions |",
        "|---|---|---|---|---|",
    ]
    for st in rep["stages"]:
        lines.append(
            f"| {st['name']} | {st['seconds'] / 60:.1f} min | {st['distance_m']:.1f} m | "
            f"{st['reach']:.2f} | {rep['collisions'][st['name']]} |"
        )
    g = ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in rep["goal_recall"].items())
    lines += [
        "",
        f"- place cells: {rep['pc0']} PC0 + {rep['pc1']} PC1 ({rep['pc_unused']} unused)",
        f"- coverage of reachable free space: {rep['coverage']:.3f}",
        f"- map precision / recall: {rep['map_precision']:.3f} / {rep['map_recall']:.3f}",
        f"- blind-stage BC agreement (precision / recall): "
        f"{rep['blind_bc_agreement']['precision']:.3f} / {rep['blind_bc_agreement']['recall']:.3f}",
        f"- map along the blind walk (BCs that fired vs the true borders, "
        f"{rep['blind_path_map']['n']} samples) precision / recall: "
        f"{rep['blind_path_map']['precision']:.3f} / {rep['blind_path_map']['recall']:.3f}",
        f"- goals recalled: {g}",
        f"- heading error: final {rep['heading_error_deg']['final']:.2f}°, "
        f"max {rep['heading_error_deg']['max']:.2f}°",
        f"- position error: final {rep['position_error_m']['final']:.3f} m, "
        f"max {rep['position_error_m']['max']:.3f} m",
        f"- {rep['robot_seconds'] / 60:.1f} robot-minutes in "
        f"{rep['wall_seconds']:.1f} s of wall time "
        f"({rep['real_time_factor']:.0f}× real time)",
        "",
        "Figures: " + ", ".join(f"`figures/{n}`" for n in FIGURES),
    ]
    return "\n".join(lines) + "\n"


FIGURES = (
    "trajectory.png",
    "place_fields.png",
    "border_maps.png",
    "goal_maps.png",
    "raster.png",
    "recruitment.png",
    "errors.png",
)


def write_report(run: Any, status: str, figures: bool = True) -> dict:
    rep = build_report(run, status)
    (run.out / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
    (run.out / "report.md").write_text(_markdown(rep))
    if figures:
        from gridbot.plots import experiment as fig

        fig.all_figures(run, rep)
    return rep
