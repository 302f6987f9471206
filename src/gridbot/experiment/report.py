"""``report.json``, ``report.md`` and the figures a run leaves (paper §6; every figure of
merit is defined in docs/experiment.md). Everything is read through
:class:`~gridbot.experiment.rundata.RunData`."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from gridbot.experiment import metrics
from gridbot.experiment.rundata import RunData
from gridbot.experiment.scoring import Counters


def stage_paths(data: RunData) -> tuple[list[float], list[float]]:
    """Per stage, from the true pose of the per-tick table: the path length (m) and the
    fraction of the free space within 0.25 m of the path (``metrics.path_reach``, on
    every 10th tick)."""
    table, stage = data.table, data.stage_index
    step = np.hypot(np.diff(table[:, 0]), np.diff(table[:, 1]))
    n_stages = len(data.stages)
    dist = [float(step[stage[1:] == k].sum()) for k in range(n_stages)]
    free = metrics.free_points(data.maze)
    reach = [metrics.path_reach(free, table[stage == k][::10, :2]) for k in range(n_stages)]
    return dist, reach


def build_report(data: RunData, counters: Counters, status: str, wall_seconds: float) -> dict:
    """All figures of merit of a finished run, as plain JSON-able data."""
    _, herr, perr = data.pose_errors()
    types = data.pc_types
    pc0, pc1 = int((types == 0).sum()), int((types == 1).sum())
    maps = metrics.map_quality(data)
    c = counters
    blind = metrics.precision_recall(c.blind_tp, c.blind_fp, c.blind_fn)
    robot_s = data.n_ticks * data.dt
    dist, reach = stage_paths(data)
    protocol = data.protocol
    return {
        "status": status,
        "seed": data.seed,
        "stages": [
            {
                "name": st.name,
                "seconds": (sp.stop - sp.start) * data.dt,
                "strategy": st.strategy,
                "vision": st.vision,
                "distance_m": d,
                "reach": r,
            }
            for st, sp, d, r in zip(protocol.stages, data.stages, dist, reach, strict=True)
        ],
        "pc0": pc0,
        "pc1": pc1,
        "pc_unused": int(types.size) - pc0 - pc1,
        "pc_out_of_cells_events": int(data.brain.recruitment.exhausted),
        "collisions": dict(c.collisions),
        "collision_ticks": list(c.collision_ticks),
        "coverage": maps["coverage"],
        "map_precision": maps["precision"],
        "map_recall": maps["recall"],
        "blind_bc_agreement": {"precision": blind[0], "recall": blind[1]},
        "blind_path_map": metrics.blind_path_map(
            data.maze,
            c.blind_samples,
            data.brain.conn.config.border.n_directions,
            data.border_near_m,
        ),  # fmt: skip
        "goal_recall": maps["goal_recall"],
        "heading_error_deg": {"final": float(herr[-1]), "max": float(herr.max())},
        "position_error_m": {"final": float(perr[-1]), "max": float(perr.max())},
        "odometry_noise": protocol.odometry.kind,
        "robot_seconds": robot_s,
        "wall_seconds": wall_seconds,
        "real_time_factor": robot_s / max(wall_seconds, 1e-9),
    }


def markdown(rep: dict) -> str:
    """``report.md``: the report as a table and a list."""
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


def done_line(rep: dict, out: Any) -> str:
    """The one-line summary ``gridbot run`` prints when a run (or a resume) finishes."""
    return (
        f"done: {rep['pc0']} PC0 + {rep['pc1']} PC1, collisions {rep['collisions']}, "
        f"coverage {rep['coverage']:.2f}, map P/R {rep['map_precision']:.2f}/"
        f"{rep['map_recall']:.2f}, {rep['real_time_factor']:.0f}x real time; "
        f"see {out}/report.md"
    )


def write_report(run: Any, status: str, figures: bool = True) -> dict:
    """Write ``report.json``, ``report.md`` and (``figures``) the figures of ``run``."""
    data = RunData(run.out, brain=run.agent.brain)
    rep = build_report(data, run.counters, status, run.wall_seconds)
    (run.out / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
    (run.out / "report.md").write_text(markdown(rep))
    if figures:
        from gridbot.experiment.figures import all_figures

        all_figures(data)
    return rep
