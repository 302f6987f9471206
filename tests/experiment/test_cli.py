"""`gridbot run` end to end on a tiny protocol: every file of a run folder is written, and
no run folder is ever overwritten without --force."""

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from gridbot.cli import main
from gridbot.experiment.report.figures import FIGURES

TINY = {
    "protocol": {
        "stages": [
            {"name": "wall_follow", "seconds": 6, "strategy": "wall_follow"},
            {"name": "explore", "seconds": 4, "strategy": "explore"},
            {"name": "blind", "seconds": 4, "strategy": "blind", "vision": False},
        ],
        "checkpoint_every_s": 5,
        "weight_snapshot_every_s": 5,
        "progress_every_s": 5,
    }
}


def test_run_leaves_config_recording_report_and_figures(tmp_path, capsys):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(yaml.safe_dump(TINY))
    out = tmp_path / "run"
    assert main(["run", "--config", str(cfg), "--out", str(out), "--seed", "2"]) == 0
    printed = capsys.readouterr()
    assert "[wall_follow]" in printed.err and "RTF" in printed.err  # the progress bar
    assert printed.out.splitlines()[-1].startswith("done: ")
    for name in ("config.yaml", "world.yaml", "recording.h5", "checkpoint.npz", "report.md"):
        assert (out / name).stat().st_size > 0, name
    rep = json.loads((out / "report.json").read_text())
    for key in (
        "seed",
        "stages",
        "pc0",
        "pc1",
        "pc_unused",
        "collisions",
        "coverage",
        "map_precision",
        "map_recall",
        "blind_bc_agreement",
        "blind_path_map",
        "goal_recall",
        "goal_precision",
        "contacts",
        "map_near_recall",
        "map_precision_tol",
        "coverage_pc0",
        "heading_error_deg",
        "position_error_m",
        "real_time_factor",
        "wall_seconds",
    ):
        assert key in rep, key
    assert rep["seed"] == 2
    assert [s["seconds"] for s in rep["stages"]] == [6, 4, 4]
    assert all(s["distance_m"] >= 0 for s in rep["stages"])
    assert all(0.0 <= s["reach"] <= 1.0 for s in rep["stages"])
    assert rep["stages"][0]["reach"] > 0.0
    assert rep["stages"][0]["distance_m"] > 0.1  # the robot drives in the first stage
    assert rep["pc0"] + rep["pc1"] + rep["pc_unused"] == 500
    blind = rep["stages"][2]["distance_m"]  # one sample per 0.1 m of the blind true path
    assert rep["blind_path_map"]["n"] == pytest.approx(blind / 0.1, abs=1)
    for fig in FIGURES:
        assert (out / "figures" / fig).stat().st_size > 10_000, fig
    # the run folder's own config.yaml runs the run again, its seed the default
    again = tmp_path / "again"
    assert main(["run", "--config", str(out / "config.yaml"), "--out", str(again),
                 "--no-progress"]) == 0  # fmt: skip
    rep2 = json.loads((again / "report.json").read_text())
    assert rep2["seed"] == 2 and rep2["stages"] == rep["stages"]
    assert rep2["map_precision"] == rep["map_precision"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("protocl: {}\n", ": unknown key 'protocl' (did you mean 'protocol'"),
        (
            "protocol: {stages: [{name: a, seconds: 1, strategy: fly}]}\n",
            ": protocol.stages[0]: Stage 'a': strategy must be one",
        ),
        ("protocol: {stages: [{name: a, seconds: 1}]}\n", "missing required key 'strategy'"),
        ("protocol: {checkpoint_every_s: -1}\n", ": protocol: Protocol.checkpoint_every_s"),
        ("connectome: {place: {n_cels: 3}}\n", ": connectome: ConnectomeConfig.place: unknown"),
        ("connectome: {place: {n_cells: 0}}\n", ": connectome: PlaceConfig.n_cells: must be"),
        (
            "protocol:\n  stages: [{name: a, seconds: 1}\nconnectome: {}\n",
            ": not valid YAML: line 3, column 1: expected ',' or ']', but got '<scalar>'",
        ),
        ("- a list\n", ": must be a mapping with protocol: and/or connectome: sections"),
        ("seed: -3\n", ": seed -3: must be a whole number from 0 to 2^64 - 1"),
    ],
)
def test_bad_config_is_a_clear_error_naming_the_file(tmp_path, capsys, text, message):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert f"gridbot: error: --config {cfg}" in err and message in err
    assert "Traceback" not in err and not (tmp_path / "x").exists()


def test_protocol_and_connectome_files_name_themselves(tmp_path):
    from gridbot.connectome import ConnectomeConfig
    from gridbot.errors import ValidationError
    from gridbot.experiment.protocol import Protocol

    path = tmp_path / "p.yaml"
    path.write_text("stages:\n  - {name: a, seconds: 1, strategy: fly}\n")
    with pytest.raises(ValidationError, match=f"^{path}: protocol.stages\\[0\\]: Stage 'a'"):
        Protocol.from_yaml(path)
    path.write_text("stages: [\n")
    with pytest.raises(ValidationError, match=f"^{path}: not valid YAML: line 2, column 1"):
        Protocol.from_yaml(path)
    path.write_text("place:\n  n_cells: 0\n")
    with pytest.raises(ValidationError, match=f"^{path}: PlaceConfig.n_cells"):
        ConnectomeConfig.from_yaml(path)
    path.write_text("place:\n  n_cells: 3\n   threshold: 1\n")
    with pytest.raises(ValidationError, match=f"^{path}: not valid YAML: line 3, column 13"):
        ConnectomeConfig.from_yaml(path)


def test_resume_of_a_folder_without_checkpoint(tmp_path, capsys):
    assert main(["run", "--resume", str(tmp_path)]) == 2
    assert "no checkpoint.npz" in capsys.readouterr().err


def test_fault_and_noise_flags_reach_the_protocol(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    tiny = {"protocol": {**TINY["protocol"], "stages": TINY["protocol"]["stages"][:1]}}
    tiny["protocol"]["stages"][0] = {**tiny["protocol"]["stages"][0], "seconds": 2}
    cfg.write_text(yaml.safe_dump(tiny))
    out = tmp_path / "run"
    argv = ["run", "--config", str(cfg), "--out", str(out), "--no-progress",
            "--dead-fov", "--odometry", "wheel-poor"]  # fmt: skip
    assert main(argv) == 0
    used = yaml.safe_load((out / "config.yaml").read_text())["protocol"]
    assert used["stages"][0]["dead_sectors"] == [[0.0, 29.0]]
    assert used["odometry"]["kind"] == "wheel-poor"
    assert json.loads((out / "report.json").read_text())["odometry"] == "wheel-poor"


def _tiny(tmp_path, seconds=(3, 2, 2)):
    cfg = tmp_path / "tiny.yaml"
    tiny = json.loads(json.dumps(TINY))
    for st, sec in zip(tiny["protocol"]["stages"], seconds, strict=True):
        st["seconds"] = sec
    cfg.write_text(yaml.safe_dump(tiny))
    return cfg


def _checksum(folder):
    """SHA-256 over every file's relative path, bytes and mtime (nothing may change)."""
    h = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        h.update(str(path.relative_to(folder)).encode())
        h.update(path.read_bytes())
        h.update(str(path.stat().st_mtime_ns).encode())
    return h.hexdigest()


def test_out_refuses_a_folder_that_holds_a_run_and_force_replaces_it(tmp_path, capsys):
    cfg, out = _tiny(tmp_path), tmp_path / "run"
    argv = ["run", "--config", str(cfg), "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    before = _checksum(out)
    capsys.readouterr()
    assert main([*argv, "--seed", "5"]) == 2
    err = capsys.readouterr().err
    assert "holds a finished run" in err and "--force" in err
    assert "--resume" not in err  # a finished run has nothing to continue
    assert _checksum(out) == before  # byte for byte as it was
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("my notes")
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "notes")]) == 2
    assert "1 file no run wrote (mine.txt)" in capsys.readouterr().err
    assert (tmp_path / "notes" / "mine.txt").read_text() == "my notes"
    assert main([*argv, "--seed", "5", "--force"]) == 0
    assert yaml.safe_load((out / "config.yaml").read_text())["seed"] == 5


def test_without_out_every_run_gets_a_new_folder_and_latest_follows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = _tiny(tmp_path, (1, 1, 1))
    for seed in ("1", "2"):
        assert main(["run", "--config", str(cfg), "--seed", seed, "--no-progress"]) == 0
    runs = sorted(p for p in (tmp_path / "runs").iterdir() if not p.is_symlink())
    assert [yaml.safe_load((r / "config.yaml").read_text())["seed"] for r in runs] == [1, 2]
    assert all((r / "report.json").exists() for r in runs)
    latest = tmp_path / "runs" / "latest"
    assert latest.is_symlink() and latest.resolve() == runs[1].resolve()
    assert not os.path.isabs(os.readlink(latest))  # relative: the runs folder can move


def test_latest_that_is_a_folder_is_left_alone(tmp_path, monkeypatch):
    """An earlier version wrote runs/latest as a folder: it is never replaced."""
    monkeypatch.chdir(tmp_path)
    old = tmp_path / "runs" / "latest"
    old.mkdir(parents=True)
    (old / "report.json").write_text("{}")
    assert main(["run", "--config", str(_tiny(tmp_path, (1, 1, 1))), "--no-progress"]) == 0
    assert not old.is_symlink() and (old / "report.json").read_text() == "{}"


def test_resume_prints_the_done_line(tmp_path, capsys):
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol
    from gridbot.world import Maze

    protocol = Protocol.from_dict(yaml.safe_load(_tiny(tmp_path).read_text())["protocol"])
    out = tmp_path / "run"
    stopped = Run(out, Maze.default(), protocol, seed=2, progress=False, stop_after_ticks=520)
    assert stopped.execute()["status"] == "interrupted"
    assert main(["run", "--resume", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[-1].startswith("done: ") and str(out / "report.md") in printed[-1]


def test_a_world_larger_than_the_grid_code_is_refused_before_anything_is_made(tmp_path, capsys):
    """A 36 m corridor is beyond the default place code's 35 m (the gate module): refused,
    with the settings that give the range; nothing written. The office of worlds/ (8.4 m)
    is within it, but not within the 7 m of the four modules without the gate: refused
    there, and the refusal names them. A coarser module of weight 0 without the gate makes
    the decoder's range 35 m but not the place fields'."""
    from PIL import Image

    from gridbot.connectome import Connectome, ConnectomeConfig

    img = np.full((24, 364), 0, np.uint8)  # 0.1 m cells: a 36 m x 2 m corridor, walls round
    img[2:-2, 2:-2] = 254
    Image.fromarray(img).save(tmp_path / "long.pgm")
    (tmp_path / "long.yaml").write_text(
        "image: long.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    out = tmp_path / "run"
    assert main(["run", "--world", str(tmp_path / "long.yaml"), "--out", str(out),
                 "--no-progress"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "larger than max_extent = 35.0 m" in err and "place fields repeat every 35 m" in err
    assert "connectome.grid.spacings [0.25, 0.7, 1.0, 7.0, 35.0]" in err
    assert "place.gate_layer 4, its gate module, layer 4" in err  # the 35 m of the range
    assert not out.exists()
    office = Path(__file__).resolve().parents[2] / "worlds" / "office.yaml"
    four = tmp_path / "four.yaml"
    four.write_text("connectome:\n  grid: {spacings: [0.25, 0.7, 1.0, 7.0]}\n")
    assert main(["run", "--world", str(office), "--config", str(four), "--out", str(out),
                 "--no-progress"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "the world is 8.40 m x 6.40 m, larger than max_extent = 7.0 m" in err
    assert "connectome.grid.spacings [0.25, 0.7, 1.0, 7.0]" in err and "35" not in err
    assert "place fields repeat every 7 m" in err and "place.layer_weights" in err
    assert "place.gate_layer None, no gate module" in err
    assert not out.exists()
    # (the default five spacings written out keep the gate: turned off here by name)
    five = {"grid": {"spacings": [0.25, 0.7, 1.0, 7.0, 35.0], "n_side": 10},
            "place": {"layer_weights": [0, 0.2, 0.2, 0.6, 0], "gate_layer": None}}  # fmt: skip
    cfg = ConnectomeConfig.from_dict(five)
    assert Connectome(cfg).unique_range() == 35.0 and Connectome(cfg).place_range() == 7.0
