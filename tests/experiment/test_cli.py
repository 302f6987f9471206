"""`gridbot run` end to end on a tiny protocol: every file of a run folder is written."""

import json

import pytest
import yaml

from gridbot.cli import main
from gridbot.experiment.report import FIGURES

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
    printed = capsys.readouterr().out
    assert "[wall_follow]" in printed and "RTF" in printed  # progress lines per stage
    for name in ("config.yaml", "world.yaml", "recording.h5", "checkpoint.pkl", "report.md"):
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
    assert rep["blind_path_map"]["n"] == 4 * 100 // 50  # one sample per 0.5 s blind
    for fig in FIGURES:
        assert (out / "figures" / fig).stat().st_size > 10_000, fig


@pytest.mark.parametrize(
    "text, message",
    [
        ("protocl: {}\n", "did you mean 'protocol'"),
        ("protocol: {stages: [{name: a, seconds: 1, strategy: fly}]}\n", "strategy must be one"),
        ("connectome: {place: {n_cels: 3}}\n", "did you mean 'n_cells'"),
    ],
)
def test_bad_config_is_a_clear_error(tmp_path, capsys, text, message):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    assert main(["run", "--config", str(cfg), "--out", str(tmp_path / "x")]) == 2
    assert message in capsys.readouterr().err


def test_resume_of_a_folder_without_checkpoint(tmp_path, capsys):
    assert main(["run", "--resume", str(tmp_path)]) == 2
    assert "no checkpoint.pkl" in capsys.readouterr().err


def test_fault_and_noise_flags_reach_the_protocol(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    tiny = {"protocol": {**TINY["protocol"], "stages": TINY["protocol"]["stages"][:1]}}
    tiny["protocol"]["stages"][0] = {**tiny["protocol"]["stages"][0], "seconds": 2}
    cfg.write_text(yaml.safe_dump(tiny))
    out = tmp_path / "run"
    argv = ["run", "--config", str(cfg), "--out", str(out), "--no-progress",
            "--dead-fov", "--odometry-noise", "0.02"]  # fmt: skip
    assert main(argv) == 0
    used = yaml.safe_load((out / "config.yaml").read_text())["protocol"]
    assert used["stages"][0]["dead_sectors"] == [[0.0, 29.0]]
    assert used["odometry"]["kind"] == "gaussian"
    assert used["odometry"]["sigma_v"] == used["odometry"]["sigma_omega"] == 0.02
