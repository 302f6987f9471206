"""`gridbot sweep`: the spec and its grid (no Dask), and sweeps of a tiny protocol on real
Dask clusters of 2 worker processes: one run folder and one table row per point, failures
reported and retried, finished points skipped and stopped ones resumed on a second call."""

from __future__ import annotations

import hashlib
import json
import math
import pickle
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from gridbot.cli import main
from gridbot.errors import ValidationError

TINY = {  # 10 robot-seconds over the paper's three stages, a checkpoint every 3 s
    "stages": [
        {"name": "wall_follow", "seconds": 4, "strategy": "wall_follow"},
        {"name": "explore", "seconds": 3, "strategy": "explore"},
        {"name": "blind", "seconds": 3, "strategy": "blind", "vision": False},
    ],
    "checkpoint_every_s": 3,
    "weight_snapshot_every_s": 5,
    "progress_every_s": 5,
}
AVOID = "protocol.stages.blind.params.avoid_deg"


def _write_spec(tmp_path, spec) -> str:
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return str(path)


ROOMS = {  # two small worlds besides the default maze (cheaper to score than the maze)
    "box": "start: {x: 1.0, y: 1.0, heading: 0.0}\n"
    "outline: {points: [[0, 0], [2, 0], [2, 2], [0, 2]]}\n"
    "goals: [{colour: red, at: [2.0, 1.0], width: 0.6}]\n",
    "hall": "start: {x: 0.6, y: 0.6, heading: 0.0}\n"
    "outline: {points: [[0, 0], [3, 0], [3, 1.2], [0, 1.2]]}\n"
    "goals: [{colour: blue, at: [3.0, 0.6], width: 0.6}]\n",
}


def _rooms(tmp_path) -> None:
    for name, text in ROOMS.items():
        (tmp_path / f"{name}.yaml").write_text(text)


# ---- the spec, without Dask -------------------------------------------------------------------
def test_spec_expands_to_every_combination_with_stable_names(tmp_path):
    from gridbot.experiment.sweeps.spec import load_spec, parse_spec

    _rooms(tmp_path)
    spec = load_spec(_write_spec(tmp_path, {
        "protocol": "quick",
        "worlds": ["default", "box.yaml"],
        "seeds": "1-2,7",
        "axes": {
            "connectome.place.n_cells": [300, 500],
            "protocol.odometry": {"ideal": {"kind": "none"},
                                  "noisy": {"kind": "gaussian", "sigma_v": 0.01}},
        },
    }))  # fmt: skip
    points = spec.points()
    assert len(points) == 2 * 2 * 2 * 3
    assert points[0].name == "world=default,n_cells=300,odometry=ideal,seed=1"
    assert points[-1].name == "world=box,n_cells=500,odometry=noisy,seed=7"
    assert len({p.name for p in points}) == len(points)
    last = points[-1]
    assert last.world_file == str((tmp_path / "box.yaml").resolve()) and last.seed == 7
    assert last.connectome["place"]["n_cells"] == 500
    assert last.protocol["odometry"]["kind"] == "gaussian"
    assert last.protocol["odometry"]["sigma_v"] == 0.01
    assert last.protocol["stages"][2]["seconds"] == 240.0  # the quick preset underneath
    assert dict(last.axes) == {"connectome.place.n_cells": 500, "protocol.odometry": "noisy"}
    # the canonical form a sweep folder stores is itself a spec, with the same grid
    again = parse_spec(
        yaml.safe_load(yaml.safe_dump(spec.canonical(), sort_keys=False)), "stored", "/"
    )
    assert again.canonical() == spec.canonical()
    assert [p.name for p in again.points()] == [p.name for p in points]
    # no connectome axis and no connectome section: the default connectome, as `gridbot run`
    plain = parse_spec({"seeds": 3, "axes": {AVOID: [45, 60.5]}}).points()
    assert [p.name for p in plain] == ["world=default,avoid_deg=45,seed=3",
                                       "world=default,avoid_deg=60.5,seed=3"]  # fmt: skip
    assert plain[0].connectome is None and plain[1].protocol["stages"][2]["params"] == {
        "avoid_deg": 60.5
    }
    # two axes that end alike are told apart by the shortest distinct suffix
    both = parse_spec({"axes": {AVOID: [45], "protocol.stages.explore.seconds": [60],
                                "protocol.stages.blind.seconds": [60]}}).points()  # fmt: skip
    assert both[0].name == ("world=default,avoid_deg=45,explore.seconds=60,"
                            "blind.seconds=60,seed=1")  # fmt: skip


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"protocl": "quick"}, "unknown key 'protocl' (did you mean 'protocol'?)"),
        ({"protocol": "quik"}, "did you mean 'quick'"),
        ({"axes": {"connectome.place.n_cels": [300]}}, "did you mean 'n_cells'"),
        ({"axes": {"protocol.stages.blnd.params.avoid_deg": [45]}}, "did you mean 'blind'"),
        ({"axes": {"protocol.stages.blind.params.avoid_dg": [45]}}, "did you mean 'avoid_deg'"),
        ({"axes": {"protocol.odometri.sigma_v": [0.1]}}, "did you mean 'odometry'"),
        ({"axes": {"protocl.checkpoint_every_s": [1]}}, "did you mean 'protocol'"),
        ({"axes": {"protocol.checkpoint_every_s": [-1]}}, "checkpoint_every_s: must be > 0"),
        ({"axes": {"protocol.odometry.kind": ["gaus"]}}, "'gaus'"),
        ({"axes": {"seed": [1, 2]}}, "seeds are set by seeds:"),
        ({"axes": {"protocol.odometry": [{"kind": "none"}]}}, "give such values labels"),
        ({"axes": {AVOID: [45, 45]}}, "appears twice"),
        ({"axes": {AVOID: []}}, "at least one value"),
        ({"seeds": "3-1"}, "range '3-1' is empty"),
        ({"seeds": [1, "x"]}, "seeds: 'x' is not a seed"),
        ({"worlds": ["missing.yaml"]}, "cannot read the world file"),
    ],
)
def test_bad_spec_is_a_clear_error_and_makes_no_folder(tmp_path, capsys, spec, message):
    out = tmp_path / "sweep"
    assert main(["sweep", _write_spec(tmp_path, spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "spec.yaml" in err, err
    assert not out.exists()


def test_another_spec_or_a_folder_that_is_no_sweep_is_refused(tmp_path, capsys):
    from gridbot.experiment.sweeps.spec import parse_spec
    from gridbot.experiment.sweeps.sweep import claim

    out = tmp_path / "sweep"
    claim(parse_spec({"protocol": {"stages": TINY["stages"]}, "seeds": "1-2"}), out)
    stored = (out / "sweep.yaml").read_bytes()
    other = _write_spec(tmp_path, {"protocol": {"stages": TINY["stages"]}, "seeds": "1-3"})
    assert main(["sweep", other, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--out {out}" in err and "another spec" in err and "['seeds']" in err
    assert sorted(p.name for p in out.iterdir()) == ["sweep.yaml"]
    assert (out / "sweep.yaml").read_bytes() == stored
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    assert main(["sweep", other, "--out", str(mine)]) == 2
    assert "not a sweep folder" in capsys.readouterr().err
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    with pytest.raises(ValidationError, match="--workers sizes the local cluster"):
        from gridbot.experiment.sweeps.sweep import run_sweep

        run_sweep(parse_spec({}), tmp_path / "x", scheduler="tcp://nowhere:1", workers=2)


def test_a_point_whose_world_outgrows_its_place_code_is_refused_before_any_folder(tmp_path, capsys):
    """The 8.4 m office fits the default place code (35 m, kept unique by the gate
    module) but not one without the gate (7 m): the sweep names that point and the
    setting, and makes no folder at all."""
    from pathlib import Path

    from gridbot.experiment.sweeps.spec import load_spec

    office = Path(__file__).resolve().parents[2] / "worlds" / "office.yaml"
    spec = {"protocol": {"stages": TINY["stages"]}, "worlds": {"office": str(office)},
            "axes": {"connectome.place.gate_layer": {"gate": 4, "none": None}}}  # fmt: skip
    out = tmp_path / "sweep"
    assert main(["sweep", _write_spec(tmp_path, spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "point world=office,gate_layer=none,seed=1" in err
    assert "larger than max_extent = 7.0 m" in err and "place fields repeat every 7 m" in err
    assert not out.exists()
    spec["axes"]["connectome.place.gate_layer"].pop("none")  # the default's range: it fits
    points = load_spec(_write_spec(tmp_path, spec)).points()
    assert [p.name for p in points] == ["world=office,gate_layer=gate,seed=1"]


def test_summary_plots_take_every_axis_and_leave_out_unfinished_runs(tmp_path):
    from gridbot.experiment.sweeps.spec import parse_spec
    from gridbot.experiment.sweeps.table import summary_plots
    from gridbot.plots.sweep import metrics_by_value

    _rooms(tmp_path)
    spec = parse_spec({"worlds": ["default", "box.yaml"], "seeds": "1-2",
                       "axes": {"protocol.odometry": {"ideal": {"kind": "none"},
                                                      "noisy": {"kind": "gaussian"}}}},
                      "spec", tmp_path)  # fmt: skip
    rows = []
    for k, p in enumerate(spec.points()):
        rows.append({"point": p.name, "status": "failed" if k == 0 else "done",
                     "world": p.world, **dict(p.axes), "map_precision": 0.1 * k,
                     "map_recall": 0.05 * k, "stages.blind.vision": False,
                     "stages.explore.vision": True, "collisions.blind": k,
                     "collisions.explore": 100})  # fmt: skip
    paths = summary_plots(spec, rows, tmp_path)
    assert [p.name for p in paths] == ["by_world.png", "by_odometry.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    # the figure itself: one panel per metric, the axis labels as ticks, NaN left out
    y = np.array([np.nan, 0.2, 0.4, 0.6])
    fig = metrics_by_value(["ideal", "noisy"], np.array([0, 0, 1, 1]),
                           np.array(["default", "box", "default", "box"]),
                           {"map precision": y, "contacts": y * 10}, xlabel="odometry")  # fmt: skip
    axes = fig.get_axes()
    assert [a.get_title() for a in axes] == ["map precision", "contacts"]
    assert [t.get_text() for t in axes[0].get_xticklabels()] == ["ideal", "noisy"]
    dots = [ln for ln in axes[0].get_lines() if ln.get_marker() == "o"]
    assert sorted(len(ln.get_xdata()) for ln in dots) == [1, 2]  # 3 finite runs in 2 worlds


def test_summary_plots_start_at_0_with_fractions_to_1_and_whole_contacts(tmp_path):
    """Precision and recall span 0 to 1 and the blind contact onsets (0 or 1 per run here,
    a range where matplotlib's own ticks would be 0.2 apart) get integer ticks."""
    from gridbot.experiment.sweeps.spec import parse_spec
    from gridbot.experiment.sweeps.table import PLOTTED, summary_figures
    from gridbot.plots.sweep import metrics_by_value

    _rooms(tmp_path)
    spec = parse_spec({"worlds": ["default", "box.yaml"], "seeds": "1-2"}, "spec", tmp_path)
    rows = [{"point": p.name, "status": "done", "world": p.world, "map_precision": 0.3 + 0.1 * k,
             "map_recall": 0.2 + 0.05 * k, "stages.blind.vision": False,
             "collisions.blind": k % 2} for k, p in enumerate(spec.points())]  # fmt: skip
    figures = summary_figures(spec, rows)
    assert list(figures) == ["by_world.png"]
    axes = figures["by_world.png"].get_axes()
    assert [a.get_title() for a in axes] == [title for _, title, _ in PLOTTED]
    for ax, (_, title, kind) in zip(axes, PLOTTED, strict=True):
        bottom, top = ax.get_ylim()
        assert bottom == 0, title
        ticks = ax.get_yticks()
        if kind == "fraction":
            assert top >= 1, title
        else:
            assert np.array_equal(ticks, np.round(ticks)) and top >= 1, (title, ticks)
    # the same data without counts= would have fractional ticks: the test can fail
    plain = metrics_by_value(["a"], np.zeros(4, int), np.array(["w"] * 4),
                             {"contacts": np.array([0, 1, 0, 1.0])}, xlabel="x")  # fmt: skip
    assert not np.array_equal(plain.get_axes()[0].get_yticks(),
                              np.round(plain.get_axes()[0].get_yticks()))  # fmt: skip
    with pytest.raises(ValidationError, match=r"\['contact'\], which are not metrics"):
        metrics_by_value(["a"], np.zeros(1, int), np.array(["w"]), {"contacts": np.ones(1)},
                         xlabel="x", counts=["contact"])  # fmt: skip


# ---- sweeps on Dask -----------------------------------------------------------------------------
def _checksum(folder) -> str:
    """SHA-256 over every file's relative path, bytes and mtime."""
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(path.relative_to(folder)).encode())
        h.update(path.read_bytes())
        h.update(str(path.stat().st_mtime_ns).encode())
    return h.hexdigest()


def _rows(out) -> dict[str, dict]:
    parquet = pq.read_table(out / "table.parquet").to_pylist()
    import csv

    with open(out / "table.csv", newline="") as fh:
        assert [r["point"] for r in csv.DictReader(fh)] == [r["point"] for r in parquet]
    return {r["point"]: r for r in parquet}


def test_sweep_runs_reports_failures_and_resumes(tmp_path, capsys):
    """Three points, as an interrupted earlier call of the sweep left them: p1 not started,
    p2 stopped after its first checkpoint, p3 with a checkpoint no resume can read."""
    from distributed import LocalCluster

    from gridbot.experiment.runfolder.rundata import RunData
    from gridbot.experiment.sweeps.spec import load_spec
    from gridbot.experiment.sweeps.sweep import claim
    from gridbot.world import Maze

    _rooms(tmp_path)
    spec_file = _write_spec(tmp_path, {"protocol": TINY, "seeds": "2",
                                       "worlds": ["default", "box.yaml", "hall.yaml"],
                                       "axes": {AVOID: [60]}})  # fmt: skip
    out = tmp_path / "sweep"
    spec = load_spec(spec_file)
    claim(spec, out)
    p1, p2, p3 = (pt.name for pt in spec.points())
    assert (p1, p3) == ("world=default,avoid_deg=60,seed=2", "world=hall,avoid_deg=60,seed=2")
    # p2 stopped in a process of its own, gone since (as a killed sweep leaves a run)
    code = (
        "import json, sys; from gridbot.experiment.loop.run import Run;"
        "from gridbot.world import Maze;"
        "from gridbot.experiment.protocol import Protocol; a = json.loads(sys.argv[1]);"
        "r = Run(a['out'], Maze.from_yaml(a['world']), Protocol.from_dict(a['protocol']), 2,"
        " progress=False, stop_after_ticks=450).execute(); assert r['status'] == 'interrupted'"
    )
    pt2 = spec.points()[1]
    arg = {"out": str(out / p2), "world": pt2.world_file, "protocol": pt2.protocol}
    subprocess.run([sys.executable, "-c", code, json.dumps(arg)], check=True, timeout=120)
    p2_config = (out / p2 / "config.yaml").stat().st_mtime_ns
    (out / p3).mkdir()  # a checkpoint an older Gridbot wrote (a pickle: never loaded)
    (out / p3 / "checkpoint.pkl").write_bytes(pickle.dumps({"version": 1, "tick": 300}))

    # first call, no retries: p1 runs, p2 resumes, p3 fails and is reported, exit code 1
    argv = ["sweep", spec_file, "--out", str(out), "--workers", "2"]
    assert main([*argv, "--retries", "0"]) == 1
    printed = capsys.readouterr()
    assert "0 finished earlier (skipped), 2 to resume, 1 to run" in printed.out
    assert f"done    {p1}" in printed.out and f"done    {p2}" in printed.out
    assert f"{p3} failed after 1 attempts: ValidationError" in printed.err
    assert "its checkpoint is a pickle" in printed.err
    rows = _rows(out)
    assert list(rows) == [p1, p2, p3]
    for name, world in ((p1, "default"), (p2, "box")):
        r = rows[name]
        assert (r["status"], r["attempts"], r["error"]) == ("done", 1, "")
        assert (r["world"], r["seed"], r[AVOID]) == (world, 2, 60)
        assert r["robot_seconds"] == 10.0 and r["stages.blind.vision"] is False
        for key in ("map_precision", "map_recall", "coverage", "position_error_m.final",
                    "elapsed_s", "collisions.blind"):  # fmt: skip
            assert math.isfinite(r[key]), (name, key)
        # a share with an empty denominator is null (report version 2), never a fake 1.0
        bp = r["blind_path_map.recall"]
        assert (bp is None or (isinstance(bp, float) and math.isnan(bp))) or 0 <= bp <= 1
        assert r["pc0"] + r["pc1"] + r["pc_unused"] == 500
        assert RunData(out / name).report["map_recall"] == r["map_recall"]
        used = yaml.safe_load((out / name / "config.yaml").read_text())["protocol"]
        assert used["stages"][2]["params"] == {"avoid_deg": 60}
    assert (out / p2 / "config.yaml").stat().st_mtime_ns == p2_config  # resumed, not rerun
    assert RunData(out / p2).n_ticks == 1000
    r = rows[p3]
    assert (r["status"], r["attempts"], r["world"], r["seed"]) == ("failed", 1, "hall", 2)
    assert "is a pickle" in r["error"] and r["map_precision"] is None
    assert "Traceback" in (out / "errors" / f"{p3}.attempt1.txt").read_text()
    assert (out / "by_avoid_deg.png").stat().st_size > 10_000
    assert (out / "by_world.png").stat().st_size > 10_000

    # second call, on a running cluster: p1 and p2 untouched, p3 tried twice, then afresh
    before = {name: _checksum(out / name) for name in (p1, p2)}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:  # fmt: skip
        argv = ["sweep", spec_file, "--out", str(out), "--scheduler", cluster.scheduler_address]
        assert main(argv) == 0
    printed = capsys.readouterr()
    assert "2 finished earlier (skipped), 1 to resume, 0 to run" in printed.out
    assert f"failed  {p3} (attempt 2)" in printed.err and "trying again afresh" in printed.err
    assert f"done    {p3}" in printed.out and "3 done" in printed.out
    assert {name: _checksum(out / name) for name in (p1, p2)} == before
    rows = _rows(out)
    assert [(r["status"], r["attempts"]) for r in rows.values()] == [("done", 1), ("done", 1),
                                                                     ("done", 3)]  # fmt: skip
    assert rows[p3][AVOID] == 60 and math.isfinite(rows[p3]["map_recall"])
    assert "is a pickle" in rows[p3]["error"]  # why it took more than one attempt
    assert json.loads((out / p3 / "report.json").read_text())["robot_seconds"] == 10.0
    hall = Maze.from_yaml(tmp_path / "hall.yaml").to_yaml()
    assert RunData(out / p3).maze.to_yaml() == hall  # the retry ran in p3's own world
