"""Saved maps: every stage leaves maps/<stage>.npz; a new run started from the map at the
end of the last stage with vision walks the blind stage exactly as the original did."""

import json

import numpy as np
import pytest

import gridbot
from gridbot.cli import main
from gridbot.errors import ValidationError

SAME = ("reach", "seconds", "strategy", "vision")


def test_blind_from_the_saved_map_repeats_the_original_blind_stage(finished_run, tmp_path):
    assert sorted(p.name for p in (finished_run / "maps").iterdir()) == [
        "blind.npz", "explore.npz", "wall_follow.npz"]  # fmt: skip
    original = gridbot.load(finished_run).report
    assert main(["run", "--load-map", str(finished_run), "--out", str(tmp_path / "b"),
                 "--no-progress"]) == 0  # fmt: skip
    again = gridbot.load(tmp_path / "b")
    rep = again.report
    assert [s["name"] for s in rep["stages"]] == ["blind"] and rep["seed"] == 3
    blind = original["stages"][-1]
    assert {k: rep["stages"][0][k] for k in SAME} == {k: blind[k] for k in SAME}
    assert rep["stages"][0]["distance_m"] > 0.05  # it walked
    # the original's blind path also counts the step from the last explore tick (<= 3 mm)
    assert 0 <= blind["distance_m"] - rep["stages"][0]["distance_m"] <= 0.003
    for key in ("pc0", "pc1", "coverage", "map_precision", "map_recall", "blind_bc_agreement",
                "blind_path_map", "goal_recall"):  # fmt: skip
        assert rep[key] == original[key], key
    assert rep["collisions"]["blind"] == original["collisions"]["blind"]
    assert rep["position_error_m"]["final"] == original["position_error_m"]["final"]
    src = gridbot.load(finished_run)
    np.testing.assert_array_equal(again.trajectory("blind"), src.trajectory("blind"))
    assert again.config["load_map"] == {"source": str(finished_run), "stage": "explore",
                                        "exact": True}  # fmt: skip


def test_a_map_used_elsewhere_keeps_what_it_learned(finished_run, tmp_path):
    r = gridbot.run(load_map=f"{finished_run}:explore", stages="blind", start=(0.0, 2.0, 0.0),
                    out=tmp_path / "moved")  # fmt: skip
    src = json.loads((finished_run / "report.json").read_text())
    assert (r.report["pc0"], r.report["pc1"]) == (src["pc0"], src["pc1"])
    assert r.report["map_precision"] == src["map_precision"]  # the same learned weights
    ticks, pose = r.decoded()
    assert np.hypot(*(pose[0, :2] - [0.0, 2.0])) < 0.02 and abs(pose[0, 2]) < 1.0  # re-anchored


@pytest.mark.parametrize("argv, message", [
    (["--load-map", "{run}:nope"], "no stage 'nope'"),
    (["--load-map", "{run}", "--stages", "blnd"], "did you mean 'blind'"),
    (["--load-map", "{run}", "--quick"], "leave out --quick"),
    (["--stages", "blind"], "go with --load-map"),
])  # fmt: skip
def test_bad_load_map_arguments_are_named(finished_run, tmp_path, capsys, argv, message):
    argv = [a.format(run=finished_run) for a in argv]
    assert main(["run", *argv, "--out", str(tmp_path / "x")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    with pytest.raises(ValidationError, match="no saved map"):
        (tmp_path / "empty").mkdir()
        (tmp_path / "empty" / "config.yaml").write_text((finished_run / "config.yaml").read_text())
        gridbot.run(load_map=tmp_path / "empty", out=tmp_path / "y")
