"""The research tools of ``gridbot analyse`` (:mod:`gridbot.analysis`), on a finished run
of the shipped default configuration and through the command line."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.analysis import fields, map_ceiling
from gridbot.cli import main
from gridbot.errors import ValidationError
from gridbot.experiment.runfolder.rundata import RunData


def test_map_ceiling_scores_a_run_and_a_lattice(finished_run, capsys):
    rows = map_ceiling.ceiling(str(finished_run))
    learned = rows[0]
    assert learned[0] == "learned, all PCs"
    assert all(v is None or 0.0 <= v <= 1.0 for v in learned[1:])  # None: nothing to count
    rep = RunData(finished_run).report
    assert learned[1:3] == (rep["map_precision"], rep["map_recall"])  # the reported map
    ((s, p, r, q, n, nb),) = map_ceiling.lattice(RunData(finished_run).maze, sizes=(0.5,),
                                                  resolution=0.1)  # fmt: skip
    assert s == 0.5 and 0 < p <= 1 and 0 < r <= 1 and nb <= n
    assert main(["analyse", "map-ceiling", str(finished_run)]) == 0
    assert "| learned, all PCs |" in capsys.readouterr().out
    assert main(["analyse", "map-ceiling"]) == 2  # nothing to score: a named error
    assert "give RUN_DIR folders, --lattice, or both" in capsys.readouterr().err


def test_table_tabulates_finished_runs(finished_run, tmp_path, capsys):
    (tmp_path / "seed1").symlink_to(finished_run, target_is_directory=True)
    out = tmp_path / "summary.md"
    assert main(["analyse", "table", str(tmp_path / "seed1"), "--out", str(out)]) == 0
    table = out.read_text().splitlines()
    rep = RunData(finished_run).report
    assert len(table) == 3
    assert table[2].startswith(f"| seed1 | double-T maze | ideal | {rep['pc0']} / {rep['pc1']} |")
    c = rep["contacts"]["blind"]  # onsets, events and seconds side by side
    assert f"| {c['onsets']} / {c['events']} / {c['seconds']:.0f} |" in table[2]
    before = out.read_bytes()
    assert main(["analyse", "table", str(tmp_path / "seed1"), "--out", str(out)]) == 2
    assert out.read_bytes() == before  # an existing file is never overwritten
    (tmp_path / "unfinished").mkdir()
    (tmp_path / "unfinished" / "config.yaml").write_text("seed: 1\n")
    with pytest.raises(ValidationError, match="has no report.json"):
        from gridbot.analysis.table import table as tabulate

        tabulate([tmp_path / "unfinished"])


def test_field_analysis_runs(capsys):
    assert main(["analyse", "fields", "--learn", "3", "--resolution", "0.1"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("m2)") and len(out) == 3 + len(fields.CANDIDATES)


@pytest.fixture(scope="module")
def seeing_run(tmp_path_factory):
    """70 robot-seconds of wall-follow with the camera's frames recorded (default maze,
    shipped defaults, ideal odometry)."""
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol
    from gridbot.world import Maze

    protocol = Protocol.from_dict(
        {
            "stages": [{"name": "wall_follow", "seconds": 70.0, "strategy": "wall_follow"}],
            "checkpoint_every_s": 35.0,
            "weight_snapshot_every_s": 35.0,
            "record_scan": True,
        }
    )
    out = tmp_path_factory.mktemp("seeing") / "run"
    Run(out, Maze.default(), protocol, seed=4, progress=False).execute()
    return out


def test_the_offline_compass_holds_a_drifting_heading(seeing_run, finished_run, capsys):
    """A 0.1 deg/s gyro bias drifts dead reckoning 7 degrees in 70 s; the chord compass,
    correcting from the recorded scans, holds it to under half of that (its 95th
    percentile under 2 degrees); exact odometry stays within a degree under it."""
    from gridbot.analysis import compass

    out = compass.replay(seeing_run, bias_deg_s=0.1)
    (wf,) = out["stages"]
    assert wf["dead_reckoning_max_deg"] >= 6.5
    assert wf["compass_max_deg"] <= 0.5 * wf["dead_reckoning_max_deg"]
    assert wf["compass_p95_deg"] <= 2.0 and abs(wf["compass_final_deg"]) <= 1.0
    assert out["frames_read"] >= 0.9 and out["corrections"] > 0
    assert {0, 90, 180, 270} & set(out["learned_bins"])  # the maze's wall normals
    exact = compass.replay(seeing_run)["stages"][0]
    # at most one tick's turn (1 rad/s x 10 ms): the table's heading is the tick's end
    assert exact["dead_reckoning_max_deg"] <= 0.6 and exact["compass_max_deg"] <= 1.0
    noisy = compass.replay(seeing_run, bias_deg_s=0.1, depth_noise="d435", seed=1)
    assert noisy["stages"][0]["compass_max_deg"] < wf["dead_reckoning_max_deg"]
    lines = compass.replay(seeing_run, compass.CompassConfig(front="lines"), bias_deg_s=0.1)
    assert lines["stages"][0]["compass_max_deg"] < wf["dead_reckoning_max_deg"]
    assert main(["analyse", "compass", str(seeing_run), "--bias", "0.1"]) == 0
    assert "wall_follow: heading error max / p95" in capsys.readouterr().out
    with pytest.raises(ValidationError, match="recorded no scans"):
        compass.replay(finished_run)
    with pytest.raises(ValidationError, match="CompassConfig.front"):
        compass.CompassConfig(front="hough")


def test_the_range_check_finds_todays_aliases_and_a_gate_that_removes_them():
    """``gridbot analyse range``: in an open 15 m square every PC of today's code fires
    again 7 m away (its range is 7 m), a 35 m gate module on a 20 x 20 torus leaves none
    firing more than 2 m away and cuts no field; the disc overlaps are the network's."""
    from gridbot.analysis import place_range

    tab = place_range.overlap_table(20)
    assert tab[0, 0] == 5 and tab[1, 0] == tab[0, 19] == tab[1, 1] == 2 and tab[2, 0] == 1
    assert tab[3, 0] == 0 and tab[10, 10] == 0
    rows = place_range.evaluate(15.0, 12, seed=3, res=0.1)
    for kind in ("PC0", "PC1"):
        today, gated = (next(r for r in rows if r["type"] == kind and key in r["candidate"])
                        for key in ("no gate", "20 x 20"))  # fmt: skip
        assert today["aliased"] == 1.0 and 6.0 < today["farthest_m"] < 21.3
        assert gated["aliased"] == 0.0 and gated["field_cut"] == 0.0


def test_band_splits_what_the_report_misses(finished_run, tmp_path, capsys):
    from gridbot.analysis import band

    data = RunData(finished_run)
    b = band.band(data)
    rep = data.report
    assert b["coverage_near"] == pytest.approx(rep["coverage_near"])  # the reported band
    missed = b["missed_strip"] + b["missed_unvisited"] + b["missed_visited"]
    assert missed == pytest.approx(1.0 - b["coverage_near"])
    pts, cls = b["points"]
    assert len(pts) == b["band_points"] and set(np.unique(cls)) <= {0, 1, 2, 3}
    # a 10-second wall-follow sees a small part of the maze: most misses are unvisited
    assert b["missed_unvisited"] > b["missed_visited"]
    wall_follow = rep["stages"][0]["boundary_followed"]
    assert b["boundary_followed"] == wall_follow  # sampled as the report samples it
    assert b["boundary_followed_slack"] >= b["boundary_followed"]
    lo, mid, hi = b["standoff_m"]
    assert 0.0 < lo <= mid <= hi
    fig = tmp_path / "band.png"
    assert main(["analyse", "band", str(finished_run), "--figure", str(fig)]) == 0
    assert fig.stat().st_size > 10_000
    out = capsys.readouterr().out
    assert out.count("\n|---") == 1 and f"| {finished_run.name} |" in out
    assert main(["analyse", "band", str(finished_run), "--figure", str(fig)]) == 2
    assert "the file exists" in capsys.readouterr().err
