"""Run the paper's protocol for several seeds and conditions and tabulate the reports.

Research tool, not part of the ``gridbot`` command line (tests/test_scripts.py runs
``--table-only`` as a smoke test). A condition whose folder already holds a run is
refused by ``gridbot run`` (nothing is overwritten): tabulate it with ``--table-only``.

    .venv/bin/python scripts/paper_runs.py --out runs/paper [--quick] [--jobs 2]
    .venv/bin/python scripts/paper_runs.py --out runs/paper --table-only
    .venv/bin/python scripts/paper_runs.py --out runs/var --config var.yaml --only seed1 seed2
    .venv/bin/python scripts/paper_runs.py --out runs/more --seeds 4 5 6 --only seed4 seed5 seed6

Conditions: noiseless odometry (seeds 1, 2, 3), wheel odometry (`--odometry wheel`, seed 1) and half
of the field of view dead during the stages with vision (seed 1). Each run is a
``gridbot run`` subprocess (one core each); the table goes to ``OUT/summary.md``.
``--table-only`` tabulates the run folders already in ``OUT`` without running anything;
``--config`` passes a ``gridbot run --config`` file (a variant) to every run.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from gridbot.experiment.rundata import RunData

CONDITIONS = [
    ("seed1", ["--seed", "1"]),
    ("seed2", ["--seed", "2"]),
    ("seed3", ["--seed", "3"]),
    ("wheel", ["--seed", "1", "--odometry", "wheel"]),
    ("dead_fov", ["--seed", "1", "--dead-fov"]),
]


def run(out: Path, name: str, args: list[str], quick: bool, config: str | None = None) -> dict:
    folder = out / name
    cmd = [sys.executable, "-m", "gridbot.cli", "run", "--out", str(folder), "--no-progress"]
    cmd += args + (["--quick"] if quick else []) + (["--config", config] if config else [])
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return RunData(folder).report


def _f(x, fmt: str = ".3f") -> str:
    return "–" if x is None else format(x, fmt)


def _pr(m: dict | None) -> str:
    return "–" if not m else f"{_f(m['precision'])} / {_f(m['recall'])}"


def _goals(r: dict) -> str:
    """Goal recall per colour: a share since report version 2, a bool before."""
    return " / ".join(
        _f(float(v), ".2f") if v is not None else "–" for v in r["goal_recall"].values()
    )


def row(name: str, r: dict) -> str:
    c = r["collisions"]
    goals = _goals(r)
    path = " / ".join(f"{s['distance_m']:.0f}" for s in r["stages"])
    reach = " / ".join(f"{s['reach']:.2f}" if "reach" in s else "–" for s in r["stages"])
    return (
        f"| {name} | {r['pc0']} | {r['pc1']} | {' / '.join(str(v) for v in c.values())} | "
        f"{path} | {reach} | "
        f"{_f(r['coverage'])} | {_f(r['map_precision'])} / {_f(r['map_recall'])} | "
        f"{_pr(r['blind_bc_agreement'])} | {_pr(r.get('blind_path_map'))} | "
        f"{goals} | {r['heading_error_deg']['final']:.2f} | "
        f"{r['position_error_m']['final']:.3f} / {r['position_error_m']['max']:.3f} | "
        f"{r['wall_seconds']:.0f} s ({r['real_time_factor']:.0f}×) |"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/paper")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", nargs="*", help="condition names to run")
    ap.add_argument("--table-only", action="store_true", help="tabulate existing runs in OUT")
    ap.add_argument("--config", help="gridbot run --config file for every run (a variant)")
    ap.add_argument("--seeds", nargs="*", type=int, default=[],
                    help="more noiseless seeds, run as conditions seedN")  # fmt: skip
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    conditions = CONDITIONS + [(f"seed{n}", ["--seed", str(n)]) for n in a.seeds]
    todo = [c for c in conditions if not a.only or c[0] in a.only]
    if a.table_only:
        todo = [c for c in todo if (out / c[0] / "report.json").exists()]
        reports = [RunData(out / c[0]).report for c in todo]
    else:
        with ThreadPoolExecutor(a.jobs) as pool:
            reports = list(pool.map(lambda c: run(out, c[0], c[1], a.quick, a.config), todo))
    lines = [
        "| run | PC0 | PC1 | collisions (per stage) | path per stage (m) | reach per stage "
        "| coverage | map P / R "
        "| blind BC P / R | blind-path map P / R | goal recall | heading err final (°) "
        "| position err final / max (m) | wall time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [row(name, r) for (name, _), r in zip(todo, reports, strict=True)]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
