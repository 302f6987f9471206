"""One markdown table of finished runs: a row per run folder, from its ``report.json``.

    gridbot analyse table RUN_DIR [RUN_DIR ...] [--out summary.md]

Runs are made with ``gridbot run`` (``--seeds 1-10`` for a batch, one folder per seed)
or ``gridbot sweep``; this only reads what they left.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gridbot.errors import ValidationError
from gridbot.experiment.runfolder.rundata import RunData


def _f(x, fmt: str = ".3f") -> str:
    return "–" if x is None else format(x, fmt)


def _pair(a, b, fmt: str = ".2f") -> str:
    return f"{_f(a, fmt)} / {_f(b, fmt)}"


def _stage(r: dict, *, vision: bool) -> dict | None:
    """The last stage with (or without) vision."""
    found = [s for s in r["stages"] if s.get("vision", True) == vision]
    return found[-1] if found else None


def _wall_follow(r: dict) -> str:
    """``boundary_followed`` of the first wall-follow stage and its laps (report v5)."""
    found = [s for s in r["stages"] if s.get("strategy") == "wall_follow"]
    if not found:
        return "–"
    st = found[0]
    laps = ""
    if st.get("boundary_laps") is not None:
        laps = f" ({st['boundary_laps']} / {st['obstacle_laps']})"
    return _f(st.get("boundary_followed"), ".2f") + laps


def _contacts(r: dict, stage: dict | None) -> str:
    """Onsets / events / seconds (report v2+), onsets alone before."""
    if stage is None:
        return "–"
    c = r.get("contacts", {}).get(stage["name"])
    if c is None:
        return f"{r['collisions'].get(stage['name'], 0)} / – / –"
    return f"{c['onsets']} / {c['events']} / {c['seconds']:.0f}"


def _goals(r: dict) -> str:
    """Each goal cell's precision / recall (recall alone, a bool, before report v2)."""
    prec = r.get("goal_precision") or {}
    if not r["goal_recall"]:
        return "– (no goals)"
    out = []
    for k, v in r["goal_recall"].items():
        recall = _f(float(v), ".2f") if v is not None else "–"
        out.append(f"{_f(prec.get(k), '.2f')}/{recall}")
    return ", ".join(out)


def _errors(r: dict, key: str, fmt: str) -> str:
    e = r[key]
    return _pair(e.get("max_with_vision"), e["final"], fmt)


#: (header, cell) of every column: what a reader needs to judge a run, ideal or not
COLUMNS = [
    ("run", None),
    ("world", None),
    ("odometry", lambda r: r.get("odometry", r.get("odometry_noise", "–"))),
    ("PC0 / PC1", lambda r: f"{r['pc0']} / {r['pc1']}"),
    ("coverage: all / near-wall band / band by PC0",
     lambda r: f"{_pair(r['coverage'], r.get('coverage_near'))} / "
               f"{_f(r.get('coverage_near_pc0'), '.2f')}"),
    ("map P / R (strict)", lambda r: _pair(r["map_precision"], r["map_recall"], ".3f")),
    ("map P tolerant / near recall",
     lambda r: _pair(r.get("map_precision_tol"), r.get("map_near_recall"))),
    ("goals P/R (red, green, blue, yellow; target P >= 0.9)", _goals),
    ("wall-follow: boundary followed (laps of it / round obstacles)", lambda r: _wall_follow(r)),
    ("blind contacts: onsets / events / s",
     lambda r: _contacts(r, _stage(r, vision=False))),
    ("blind stall reflexes (escaped)",
     lambda r: (lambda st: _f(st.get("stall_reflexes"), "d") + (
         "" if st.get("reflex_escapes") is None else f" ({st['reflex_escapes']})"))(
             _stage(r, vision=False) or {})),
    ("blind reach / clear of walls / longest standstill (s)",
     lambda r: (lambda st: "–" if st is None else
                f"{_f(st.get('reach'), '.2f')} / {_f(st.get('reach_clear'), '.2f')} / "
                f"{_f(st.get('longest_standing_s', st.get('longest_stop_s')), '.0f')}")(
                    _stage(r, vision=False))),
    ("heading error, max with vision / final (°)",
     lambda r: _errors(r, "heading_error_deg", ".2g")),
    ("position error, max with vision / final (m)",
     lambda r: _errors(r, "position_error_m", ".3f")),
    ("real-time factor", lambda r: f"{r['real_time_factor']:.0f}×"),
]  # fmt: skip
HEADER = [
    "| " + " | ".join(h for h, _ in COLUMNS) + " |",
    "|" + "---|" * len(COLUMNS),
]


def row(name: str, r: dict, world: str = "–") -> str:
    """One run's row (``r``: its report.json; older report versions show what they hold)."""
    return "| " + " | ".join([name, world] + [cell(r) for _, cell in COLUMNS[2:]]) + " |"


def table(folders: list[Path]) -> list[str]:
    """The table's lines for the finished runs in ``folders`` (named by folder)."""
    rows = []
    for folder in folders:
        rep = RunData(folder).report
        if rep is None:
            raise ValidationError(
                f"gridbot analyse table: {folder} has no report.json (the run has not "
                f"finished); finish it with `gridbot run --resume {folder}` or leave it out"
            )
        rows.append(row(Path(folder).name, rep, RunData(folder).maze.name))
    return HEADER + rows


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR", help="finished run folders")
    parser.add_argument("--out", metavar="FILE", help="also write the table to FILE (markdown)")


def main(args: argparse.Namespace) -> int:
    lines = table([Path(r) for r in args.runs])
    if args.out:
        out = Path(args.out)
        if out.exists():
            raise ValidationError(f"--out {out}: exists; nothing was changed. Give a new file")
        out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0
