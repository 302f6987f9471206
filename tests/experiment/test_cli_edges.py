"""``gridbot run`` at its edges (issue 19): ``--force`` replaces only a run's own files and
never an input, ``--resume`` of a finished run changes nothing, every bad argument is
refused before a folder is made, ``--start`` takes negative numbers and names a bad
start, ``--quick`` and a config's ``protocol:`` do not mix, and Ctrl-C says how to go on
with or without the progress bar."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from gridbot.cli import attach_number_lists, main
from gridbot.experiment.runfolder import folders

#: about 3 robot-seconds over the paper's three stages, a checkpoint every second
TINY = {
    "protocol": {
        "stages": [
            {"name": "wall_follow", "seconds": 1, "strategy": "wall_follow"},
            {"name": "explore", "seconds": 1, "strategy": "explore"},
            {"name": "blind", "seconds": 1, "strategy": "blind", "vision": False},
        ],
        "checkpoint_every_s": 1,
        "weight_snapshot_every_s": 1,
        "progress_every_s": 1,
    }
}


def sha256_tree(folder: Path) -> dict[str, str]:
    """SHA-256 of every file's bytes under ``folder``, by relative path."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def tiny(tmp_path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    return path


@pytest.fixture
def finished(tmp_path, tiny) -> Path:
    """A finished tiny run of seed 1 (made through the command line)."""
    out = tmp_path / "run"
    assert main(["run", "--config", str(tiny), "--out", str(out), "--no-progress"]) == 0
    return out


def test_force_refuses_a_folder_that_holds_files_no_run_wrote(finished, tiny, capsys):
    (finished / "notes.txt").write_text("my notes")
    (finished / "figures" / "mine.png").write_bytes(b"my own figure")
    before = sha256_tree(finished)
    capsys.readouterr()
    argv = ["run", "--config", str(tiny), "--out", str(finished), "--force", "--seed", "2"]
    assert main([*argv, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "a finished run and 2 files no run wrote (figures/mine.png, notes.txt)" in err
    assert "--force replaces only the files a run writes" in err
    assert sha256_tree(finished) == before  # byte for byte as it was
    (finished / "notes.txt").unlink()
    (finished / "figures" / "mine.png").unlink()
    assert main([*argv, "--no-progress"]) == 0  # only the run's files: replaced
    assert yaml.safe_load((finished / "config.yaml").read_text())["seed"] == 2
    assert set(sha256_tree(finished)) == set(before) - {"notes.txt", "figures/mine.png"}


def test_the_config_passed_is_never_overwritten(finished, tiny, tmp_path, capsys):
    # a user's config named config.yaml is not a run's (no seed): the folder is theirs
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "config.yaml").write_bytes(tiny.read_bytes())
    for force in ([], ["--force"]):
        argv = ["run", "--config", str(mine / "config.yaml"), "--out", str(mine), *force]
        assert main([*argv, "--no-progress"]) == 2
        assert "config.yaml" in capsys.readouterr().err
        assert (mine / "config.yaml").read_bytes() == tiny.read_bytes()
        assert sorted(p.name for p in mine.iterdir()) == ["config.yaml"]
    # a config inside a run folder that --force would empty
    inside = finished / "my-run.yaml"
    inside.write_bytes(tiny.read_bytes())
    before = sha256_tree(finished)
    argv = ["run", "--config", str(inside), "--out", str(finished), "--force", "--no-progress"]
    assert main(argv) == 2
    assert f"--config {inside} lies in that folder" in capsys.readouterr().err
    assert sha256_tree(finished) == before


def test_resume_of_a_finished_run_says_so_and_changes_nothing(finished, capsys):
    before = sha256_tree(finished)
    mtimes = {p: p.stat().st_mtime_ns for p in finished.rglob("*")}
    capsys.readouterr()
    assert main(["run", "--resume", str(finished), "--no-progress"]) == 2
    assert "the run is complete" in capsys.readouterr().err
    assert sha256_tree(finished) == before
    assert {p: p.stat().st_mtime_ns for p in finished.rglob("*")} == mtimes


def test_force_on_a_batch_folder_and_a_sweeps_mark(tmp_path, tiny, capsys):
    out = tmp_path / "batch"
    argv = ["run", "--config", str(tiny), "--out", str(out), "--no-progress"]
    assert main([*argv, "--seeds", "1-2"]) == 0
    (out / "seed-2" / "notes.txt").write_text("mine")
    assert main([*argv, "--seeds", "3", "--force"]) == 2
    assert "seed-2/notes.txt" in capsys.readouterr().err
    (out / "seed-2" / "notes.txt").unlink()
    assert main([*argv, "--seeds", "3", "--force"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["seed-3"]  # the emptied seed-N go
    # a sweep marks a point's folder before it runs into it with force: the mark stays
    point = tmp_path / "point"
    point.mkdir()
    (point / folders.MARKS[0]).write_text("attempt-1")
    folders.claim(point, force=True)
    assert (point / folders.MARKS[0]).read_text() == "attempt-1"


def test_the_run_folder_rules_know_the_names_others_write():
    from gridbot.experiment.report.figures import FIGURES
    from gridbot.experiment.sweeps.points import ATTEMPT_MARK

    assert tuple(FIGURES) == folders.FIGURE_FILES
    assert ATTEMPT_MARK in folders.MARKS


BAD = [
    (["--seed", str(2**64)], "--seed 18446744073709551616: must be a whole number from 0"),
    (["--seed", "-1"], "--seed -1: must be a whole number from 0 to 2^64 - 1"),
    (["--seeds", "5-1"], "--seeds: '5-1' must be N or LO-HI"),
    (["--seeds", f"1,{2**64}"], "<= 2^64 - 1"),
    (["--seeds", "1-2", "--seed", "3"], "--seed 3 and --seeds 1-2: give one"),
    (["--quick", "--config", "{tiny}"], "--quick and --config"),
    (["--protocol", "sized", "--config", "{tiny}"], "--protocol sized and --config"),
    (["--protocol", "sized", "--quick"], "--quick and --protocol sized: both name"),
    (["--stages", "blind"], "go with --load-map"),
    (["--start", "-1,1,90"], "go with --load-map"),
    (["--force"], "give --out DIR with it"),
]


@pytest.mark.parametrize("argv, message", BAD)
def test_a_bad_argument_is_refused_before_a_folder_is_made(tmp_path, tiny, capsys, argv, message):
    argv = [a.format(tiny=tiny) for a in argv]
    out = tmp_path / "x"
    with_out = [] if argv == ["--force"] else ["--out", str(out)]
    assert main(["run", *argv, *with_out, "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
    assert not (tmp_path / "runs").exists()


LOAD_MAP_BAD = [
    (["--start", "1,2"], "--start 1,2: must be three finite numbers X,Y,HEADING_DEG"),
    (["--start", "1,2,nan"], "must be three finite numbers"),
    (["--start", "-1,1,90"], "--start -1,1,90: a bad start: (-1, 1) is not in the free space"),
    (["--start=0,0.02,0"], "a bad start: the robot (radius 0.1 m) at (0, 0.02) would touch"),
    (["--odometry", "wheel"], "leave out --odometry"),
    (["--dead-fov", "--record-scan"], "leave out --dead-fov, --record-scan"),
]


@pytest.mark.parametrize("argv, message", LOAD_MAP_BAD)
def test_a_bad_load_map_argument_is_refused_before_a_folder_is_made(
    finished_run, tmp_path, capsys, argv, message
):
    out = tmp_path / "x"
    argv = ["run", "--load-map", str(finished_run), *argv, "--out", str(out), "--no-progress"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "goals[" not in err  # a bad start, not a goal error
    assert not out.exists()


def test_resume_takes_no_other_option(finished_run, tmp_path, capsys):
    before = sha256_tree(finished_run)
    argv = ["run", "--resume", str(finished_run), "--seed", "4", "--quick"]
    assert main(argv) == 2
    assert "leave out --seed, --quick" in capsys.readouterr().err
    assert sha256_tree(finished_run) == before


def test_negative_numbers_reach_start_and_pose(finished_run, tmp_path):
    assert attach_number_lists(["run", "--start", "-1,1,90", "--out", "x"]) == [
        "run", "--start=-1,1,90", "--out", "x"
    ]  # fmt: skip
    assert attach_number_lists(["--start", "--out"]) == ["--start", "--out"]
    out = tmp_path / "moved"
    argv = ["run", "--load-map", f"{finished_run}:explore", "--stages", "blind",
            "--start", "-2.4,3.6,90", "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    start = yaml.safe_load((out / "world.yaml").read_text())["start"]
    assert (start["x"], start["y"]) == (-2.4, 3.6)
    assert json.loads((out / "report.json").read_text())["status"] == "complete"


def test_interrupt_without_progress_bar_names_the_resume(tmp_path, capsys, tiny_protocol):
    from gridbot.experiment.loop.run import Run
    from gridbot.world import Maze

    out = tmp_path / "stopped"
    run = Run(out, Maze.default(), tiny_protocol, seed=2, progress=False, stop_after_ticks=900)
    assert run.execute()["status"] == "interrupted"
    err = capsys.readouterr().err
    assert "(tick 900); everything so far is flushed" in err
    assert f"continue with: gridbot run --resume {out} (from the last checkpoint" in err
    early = Run(tmp_path / "early", Maze.default(), tiny_protocol, seed=2, progress=False,
                stop_after_ticks=100)  # fmt: skip
    assert early.execute()["status"] == "interrupted"
    err = capsys.readouterr().err
    assert "before the run's first checkpoint" in err and "--resume" not in err


def test_ctrl_c_of_the_command_prints_the_resume_hint(tmp_path):
    """A real SIGINT to ``gridbot run --no-progress``: the hint, exit 130, no traceback."""
    cfg = tmp_path / "long.yaml"
    cfg.write_text(yaml.safe_dump({"protocol": {
        "stages": [{"name": "wall_follow", "seconds": 3600, "strategy": "wall_follow"}],
        "checkpoint_every_s": 30}}))  # fmt: skip
    out = tmp_path / "run"
    code = "import sys; from gridbot.cli import main; sys.exit(main())"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "run", "--config", str(cfg), "--out", str(out),
         "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")},
    )  # fmt: skip
    assert "writing to" in proc.stdout.readline()
    for _ in range(6000):  # until the first checkpoint is on disk (the loop is running)
        if (out / "checkpoint.npz").exists() or proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert f"continue with: gridbot run --resume {out}" in err
