"""``report.json``, ``report.md`` and the figures a run leaves (paper §6; every figure of
merit is defined in docs/experiment.md). Everything is read through
:class:`~gridbot.experiment.runfolder.rundata.RunData`."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from gridbot.experiment.report.figures import FIGURES
from gridbot.experiment.runfolder.rundata import RunData
from gridbot.experiment.scoring import metrics
from gridbot.experiment.scoring.tallies import BLIND_SAMPLE_M, Counters

#: the report's layout version: 2 made ``goal_recall`` a share per colour (was a bool)
#: and added goal_precision, map_near_recall, map_precision_tol, coverage per PC type,
#: contacts (onsets, events, seconds), stops and boundary_followed per stage; empty
#: denominators became ``null`` (were 1.0); 3 renamed odometry_noise to odometry; 4
#: samples the blind stage every 0.1 m of true path (was every tick / 0.5 s) with the
#: share of samples in contact, adds near-band coverage, field areas, the stall reflexes
#: and standing vs turning in place per stage; 5 adds the wall-follower's laps closed
#: (boundary_laps, obstacle_laps per stage) and measures boundary_followed on the space the
#: robot's centre can reach (the v4 figure: boundary_followed_cells). Changelog:
#: docs/experiment.md; 6 reads the decoded position unwrapped; 7 adds the wall compass's
#: heading corrections per stage (``heading_corrections``: None without ``anchoring``);
#: 8 adds the anchoring's slow term's spikes to them (``drift_cw``, ``drift_ccw``,
#: ``drift_net_deg``); 9 adds the graded comparator's (``fast_*``), counts no rotation
#: charge in the ``heading: false`` ablation, and adds the wall memory's position
#: corrections per stage (``position_corrections``: None without it); 10 adds the blind
#: strategy's search excursions when lost (``lost_searches`` per stage); 11 its escapes
#: from places whose recalled borders block every direction (``jam_escapes`` per stage);
#: 12 adds the load cell to the stall reflex (same fields); 13 adds the stall reflexes
#: that escaped because their way back was blocked (``reflex_escapes``) and the blind
#: reach not counting samples in contact with a wall (``reach_clear``) per stage; 15
#: centres the true border bins on the BCs' directions (they were half a bin off); 16
#: counts the fine map's probe (``fperr``) as the position corrections with
#: ``anchoring.position_from: map``; 17 probes only the wall points nearer than
#: ``anchoring.map_probe_range_m`` (same fields)
REPORT_VERSION = 17
#: the project's target for every goal cell's precision (its localisation)
GOAL_PRECISION_TARGET = 0.9
#: contact onsets closer than this (s) to the previous one belong to the same event
EVENT_GAP_S = 5.0


def contacts(data: RunData, counters: Counters) -> dict:
    """Per stage: contact ``onsets``, ``events`` (onsets more than 5 s after the previous
    one) and ``seconds`` touching a wall."""
    out = {}
    onsets = np.asarray(counters.collision_ticks, dtype=np.int64)
    gap = int(round(EVENT_GAP_S / data.dt))
    for sp in data.stages:
        t = onsets[(onsets >= sp.start) & (onsets < sp.stop)]
        events = int((np.diff(t) > gap).sum() + 1) if t.size else 0
        out[sp.name] = {"onsets": int(t.size), "events": events,
                        "seconds": counters.contact_ticks.get(sp.name, 0) * data.dt}  # fmt: skip
    return out


def _per_stage(data: RunData, parts: list, keys) -> dict:
    """Per stage, the spikes of each signed pair in ``parts`` (``(name, ticks, cells,
    unit per spike)``, cell 0 the negative side): ``keys(name, neg, pos, net)`` gives the
    entries, ``net = (pos - neg) x unit``."""
    out = {}
    for sp in data.stages:
        out[sp.name] = {}
        for name, ticks, cells, g in parts:
            c = cells[(ticks >= sp.start) & (ticks < sp.stop)]
            neg, pos = int((c == 0).sum()), int((c == 1).sum())
            out[sp.name] |= keys(name, neg, pos, (pos - neg) * g)
    return out


def heading_corrections(data: RunData) -> dict:
    """Per stage, the wall compass's comparator spikes (``anchoring``): ``cw``, ``ccw``
    and the net rotation charge they gave (``net_deg``, CCW positive), and the same of
    its graded second comparator (``fast_*``) and of the slow term that learned the
    odometry's drift (``drift_*``; 0 without them); {} without the anchoring."""
    if data.heading_charge is None:
        return {}
    return _per_stage(data, data.heading_charge, lambda k, cw, ccw, net: {
        f"{k}cw": cw, f"{k}ccw": ccw, f"{k}net_deg": net})  # fmt: skip


def position_corrections(data: RunData) -> dict:
    """Per stage, the wall memory's comparator spikes (``anchoring.position``): along x
    and y, ``x_minus``, ``x_plus``, ... and the net position charge they gave
    (``net_x_m``, ``net_y_m``: + is east / north); {} without the wall memory."""
    if data.position_charge is None:
        return {}
    return _per_stage(data, data.position_charge, lambda a, minus, plus, net: {
        f"{a}_minus": minus, f"{a}_plus": plus, f"net_{a}_m": net})  # fmt: skip


def build_report(data: RunData, counters: Counters, status: str, wall_seconds: float,
                 strategies: list | None = None) -> dict:  # fmt: skip
    """All figures of merit of a finished run, as plain JSON-able data (``strategies``:
    the run's live strategies; without them their state is read from the checkpoint)."""
    from gridbot.experiment.scoring.paths import stage_paths

    ticks, herr, perr = data.pose_errors()
    seen = np.zeros(ticks.shape, bool)  # samples in stages with vision
    for st, sp in zip(data.protocol.stages, data.stages, strict=True):
        if st.vision:
            seen |= (ticks >= sp.start) & (ticks < sp.stop)
    types = data.pc_types
    pc0, pc1 = int((types == 0).sum()), int((types == 1).sum())
    maps = metrics.map_quality(data)
    c = counters
    blind = metrics.precision_recall(c.blind_tp, c.blind_fp, c.blind_fn)
    if strategies is not None:
        states = [st.state for st in strategies]
    else:
        states = [st["state"] for st in data.checkpoint["strategies"]]
    robot_s = data.n_ticks * data.dt
    protocol = data.protocol
    corrections, moved = heading_corrections(data), position_corrections(data)
    return {
        "report_version": REPORT_VERSION,
        "status": status,
        "seed": data.seed,
        "stages": [
            {
                "name": st.name,
                "seconds": (sp.stop - sp.start) * data.dt,
                # what ended it, when a stage may end from spikes (protocol: sized)
                **({"ended": sp.ended} if data.protocol.ends_from_spikes else {}),
                "strategy": st.strategy,
                "vision": st.vision,
                **path,
                # the blind strategy's stall reflex (None: the strategy has none)
                "stall_reflexes": state.get("reflexes", 0 if st.strategy == "blind" else None),
                # the blind strategy's search excursions when lost (None: it has none)
                "lost_searches": state.get("searches", 0 if st.strategy == "blind" else None),
                # ... and its escapes from a place blocked all round (None: it has none)
                "jam_escapes": state.get("jam_escapes", 0 if st.strategy == "blind" else None),
                # ... and its stall reflexes that escaped, the way back blocked (None: none)
                "reflex_escapes": state.get(
                    "reflex_escapes", 0 if st.strategy == "blind" else None
                ),  # fmt: skip
                # the wall compass's comparator spikes (None: no anchoring)
                "heading_corrections": corrections.get(sp.name),
                "position_corrections": moved.get(sp.name),
                # the wall-follower's laps closed, read from spikes (None: not a follower)
                **{
                    k: state.get(k, 0 if st.strategy == "wall_follow" else None)
                    for k in ("boundary_laps", "obstacle_laps", "short_laps")
                },  # fmt: skip
            }
            for st, sp, path, state in zip(
                protocol.stages,
                data.stages,
                stage_paths(data, c.blind_samples),
                states,
                strict=True,
            )  # fmt: skip
        ],
        "pc0": pc0,
        "pc1": pc1,
        "pc_unused": int(types.size) - pc0 - pc1,
        "pc_out_of_cells_events": int(data.brain.recruitment.exhausted),
        "collisions": dict(c.collisions),
        "collision_ticks": list(c.collision_ticks),
        "contacts": contacts(data, c),
        **{k: maps[k] for k in maps if k.startswith("coverage")},
        "field_area_m2": maps["field_area_m2"],
        "map_precision": maps["precision"],
        "map_recall": maps["recall"],
        "map_near_recall": maps["near_recall"],
        "map_precision_tol": maps["precision_tol"],
        "map_n": maps["n"],
        "blind_bc_agreement": {
            "precision": blind[0],
            "recall": blind[1],
            "n": len(c.blind_samples),
            "in_contact": metrics.in_contact_share(c.blind_samples),
            "every_m": BLIND_SAMPLE_M,
        },  # fmt: skip
        "blind_path_map": metrics.blind_path_map(
            data.maze,
            c.blind_samples,
            data.brain.conn.config.border.n_directions,
            data.border_near_m,
        ),  # fmt: skip
        "goal_precision": maps["goal_precision"],
        "goal_recall": maps["goal_recall"],
        "goal_precision_target": GOAL_PRECISION_TARGET,
        "heading_error_deg": {
            "final": float(herr[-1]),
            "max": float(herr.max()),
            "max_with_vision": _max(herr[seen]),
        },
        "position_error_m": {
            "final": float(perr[-1]),
            "max": float(perr.max()),
            "max_with_vision": _max(perr[seen]),
        },  # fmt: skip
        "odometry": protocol.odometry.kind,
        "odometry_input": _odometry_input(data.brain.encoder.stats),
        "robot_seconds": robot_s,
        "wall_seconds": wall_seconds,
        "real_time_factor": robot_s / max(wall_seconds, 1e-9),
    }


def _max(x: np.ndarray) -> float | None:
    return float(x.max()) if x.size else None


def _odometry_input(st) -> dict:
    """What the odometry encoder could not take as it came (connectome/encode.py)."""
    return {
        "ticks": int(st.ticks),
        "bad_ticks": int(st.bad_ticks),  # NaN, inf or a spike: the last good reading used
        "speed_clipped_ticks": int(st.speed_clipped),
        "omega_clipped_ticks": int(st.omega_clipped),
        "lost_distance_m": float(st.lost_distance),
        "lost_turn_deg": float(st.lost_turn_deg),
    }


def _f(x, fmt: str = ".3f") -> str:
    """A figure for report.md: ``n/a`` for ``None`` (an empty denominator)."""
    return "n/a" if x is None else format(x, fmt)


def _goals(rep: dict) -> str:
    target = rep.get("goal_precision_target", GOAL_PRECISION_TARGET)
    parts = []
    for k, recall in rep["goal_recall"].items():
        p = rep["goal_precision"][k]
        mark = "" if p is None else (" (met)" if p >= target else " (not met)")
        parts.append(f"{k} {_f(p, '.2f')}{mark} / {_f(recall, '.2f')}")
    return f"precision (target >= {target:g}) / recall: " + ", ".join(parts)


def markdown(rep: dict) -> str:
    """``report.md``: the report as a table and a list."""
    lines = [
        f"# Gridbot run (seed {rep['seed']}, {rep['status']})",
        "",
        "| stage | robot time | path | reach (free space within 0.25 m) / clear of walls "
        "| boundary followed | standing still (longest) | turning in place "
        "| contacts: onsets / events / seconds | stall reflexes (escaped: way back blocked) "
        "| lost searches | escapes (blocked all round) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for st in rep["stages"]:
        c = rep["contacts"][st["name"]]
        reflexes, searches = st.get("stall_reflexes"), st.get("lost_searches")
        jams, esc = st.get("jam_escapes"), st.get("reflex_escapes")
        clear = st.get("reach_clear")
        lines.append(
            f"| {st['name']} | {st['seconds'] / 60:.1f} min | {st['distance_m']:.1f} m | "
            f"{_f(st['reach'], '.2f')}{'' if clear is None else ' / ' + _f(clear, '.2f')} | "
            f"{_f(st['boundary_followed'], '.2f')} | "
            f"{st['standing_s']:.0f} s ({st['longest_standing_s']:.1f} s) | "
            f"{st['turning_in_place_s']:.0f} s | "
            f"{c['onsets']} / {c['events']} / {c['seconds']:.1f} | "
            f"{'–' if reflexes is None else reflexes}"
            f"{'' if esc is None else f' ({esc})'} | "
            f"{'–' if searches is None else searches} | "
            f"{'–' if jams is None else jams} |"
        )
    bp, ba = rep["blind_path_map"], rep["blind_bc_agreement"]
    area = rep["field_area_m2"]
    laps = [f"{st['name']}: {st['boundary_laps']} of the enclosing boundary, "
            f"{st['obstacle_laps']} round obstacles and {st.get('short_laps', 0)} short loops "
            "(each left for the next wall)"
            for st in rep["stages"] if st.get("boundary_laps") is not None]  # fmt: skip
    lines += [
        "",
        f"- place cells: {rep['pc0']} PC0 + {rep['pc1']} PC1 ({rep['pc_unused']} unused); "
        f"mean field area PC0 {_f(area['pc0'], '.2f')} m², PC1 {_f(area['pc1'], '.2f')} m²",
        *([f"- wall-follow laps closed (read from spikes): {'; '.join(laps)}"] if laps else []),
        f"- coverage (share of the reachable free space where some place cell fires): "
        f"{_f(rep['coverage'])} (PC0 {_f(rep['coverage_pc0'])}, PC1 "
        f"{_f(rep['coverage_pc1'])}); of the near-wall band: {_f(rep['coverage_near'])} "
        f"(PC0 {_f(rep['coverage_near_pc0'])})",
        f"- map precision / recall: {_f(rep['map_precision'])} / {_f(rep['map_recall'])}; "
        f"walls within 0.15 m of the body recalled: {_f(rep['map_near_recall'])}; "
        f"precision with 0.2 m tolerance: {_f(rep['map_precision_tol'])}",
        f"- blind stage, sampled every {ba['every_m']:g} m of true path ({ba['n']} samples, "
        f"{_f(ba['in_contact'], '.2f')} of them touching a wall): BC agreement with vision "
        f"(precision / recall) {_f(ba['precision'])} / {_f(ba['recall'])}; map along the "
        f"walk (all directions) {_f(bp['precision'])} / {_f(bp['recall'])}, near recall "
        f"{_f(bp['near_recall'])}",
        f"- goals, {_goals(rep)}",
        f"- heading error: final {rep['heading_error_deg']['final']:.2f}°, "
        f"max {rep['heading_error_deg']['max']:.2f}° (with vision "
        f"{_f(rep['heading_error_deg']['max_with_vision'], '.2f')}°)",
        *(
            [
                "- heading corrections by the wall compass (comparator spikes CW / CCW, net): "
                + "; ".join(
                    f"{st['name']} {st['heading_corrections']['cw']} / "
                    f"{st['heading_corrections']['ccw']}, "
                    f"{st['heading_corrections']['net_deg']:+.1f}°, learned drift "
                    f"{st['heading_corrections']['drift_net_deg']:+.1f}°"
                    for st in rep["stages"]
                    if st.get("heading_corrections")
                )
            ]
            if any(st.get("heading_corrections") for st in rep["stages"])
            else []
        ),
        *(
            [
                "- position corrections by the wall memory (comparator spikes x - / +, "
                "y - / +, net): "
                + "; ".join(
                    f"{st['name']} {pc['x_minus']} / {pc['x_plus']}, {pc['y_minus']} / "
                    f"{pc['y_plus']}, {pc['net_x_m']:+.3f} m / {pc['net_y_m']:+.3f} m"
                    for st in rep["stages"]
                    if (pc := st.get("position_corrections"))
                )
            ]
            if any(st.get("position_corrections") for st in rep["stages"])
            else []
        ),
        f"- position error: final {rep['position_error_m']['final']:.3f} m, "
        f"max {rep['position_error_m']['max']:.3f} m (with vision "
        f"{_f(rep['position_error_m']['max_with_vision'])} m)",
        f"- odometry: {rep['odometry']}; readings replaced (NaN, inf, spikes): "
        f"{rep['odometry_input']['bad_ticks']} of {rep['odometry_input']['ticks']} ticks"
        + (
            "; the blind stall reflex reads the simulator's true velocity, so it is an exact "
            "contact sensor here"
            if rep["odometry"] == "ideal"
            else "; against a wall the wheels slip and keep counting, so the blind stall "
            "reflex feels the wall through the drive's load (the load cell)"
        ),
        f"- {rep['robot_seconds'] / 60:.1f} robot-minutes in "
        f"{rep['wall_seconds']:.1f} s of wall time "
        f"({rep['real_time_factor']:.0f}× real time)",
        "",
        "Figures: " + ", ".join(f"`figures/{n}`" for n in FIGURES),
    ]
    return "\n".join(lines) + "\n"


def done_line(rep: dict, out: Any) -> str:
    """The one-line summary ``gridbot run`` prints when a run (or a resume) finishes."""
    return (
        f"done: {rep['pc0']} PC0 + {rep['pc1']} PC1, contacts (onsets/events/s) "
        + ", ".join(
            f"{k} {c['onsets']}/{c['events']}/{c['seconds']:.0f}"
            for k, c in rep["contacts"].items()
        )  # fmt: skip
        + ", "
        f"coverage {_f(rep['coverage'], '.2f')}, map P/R {_f(rep['map_precision'], '.2f')}/"
        f"{_f(rep['map_recall'], '.2f')}, {rep['real_time_factor']:.0f}x real time; "
        f"see {out}/report.md"
    )


def write_report(run: Any, status: str, figures: bool = True) -> dict:
    """Write ``report.json``, ``report.md`` and (``figures``) the figures of ``run``."""
    data = RunData(run.out, brain=run.agent.brain)
    rep = build_report(data, run.counters, status, run.wall_seconds, run.strategies)
    (run.out / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
    (run.out / "report.md").write_text(markdown(rep))
    if figures:
        from gridbot.experiment.report.figures import all_figures

        all_figures(data)
    return rep
