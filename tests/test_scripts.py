"""Smoke tests of the research tools in scripts/ (not part of the command line)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _script(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_map_ceiling_scores_a_run_and_a_lattice(finished_run, capsys):
    mc = _script("map_ceiling")
    rows = mc.ceiling(str(finished_run))
    learned = rows[0]
    assert learned[0] == "learned, all PCs"
    assert all(v is None or 0.0 <= v <= 1.0 for v in learned[1:])  # None: nothing to count
    from gridbot.experiment.rundata import RunData

    rep = RunData(finished_run).report
    assert learned[1:3] == (rep["map_precision"], rep["map_recall"])  # the reported map
    ((s, p, r, q, n, nb),) = mc.lattice(RunData(finished_run).maze, sizes=(0.5,), resolution=0.1)
    assert s == 0.5 and 0 < p <= 1 and 0 < r <= 1 and nb <= n
    mc.main([str(finished_run)])
    assert "| learned, all PCs |" in capsys.readouterr().out


def test_paper_runs_tabulates_existing_runs(finished_run, tmp_path, capsys):
    pr = _script("paper_runs")
    (tmp_path / "seed1").symlink_to(finished_run, target_is_directory=True)
    assert pr.main(["--out", str(tmp_path), "--table-only"]) == 0
    table = (tmp_path / "summary.md").read_text().splitlines()
    assert len(table) == 3 and table[2].startswith("| seed1 | ")


def test_field_analysis_runs(capsys):
    fa = _script("field_analysis")
    fa.main(["--learn", "3", "--resolution", "0.1"])
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("m2)") and len(out) == 3 + len(fa.CANDIDATES)


def test_worlds_are_reproducible_and_load(tmp_path):
    """worlds/make_worlds.py writes the shipped maps byte for byte; each loads or is
    refused in the world's terms."""
    import pytest

    from gridbot.errors import WorldError
    from gridbot.world import Maze

    spec = importlib.util.spec_from_file_location("mw", SCRIPTS.parent / "worlds/make_worlds.py")
    mw = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mw)
    for path in mw.main(tmp_path):
        for suffix in (".yaml", ".pgm"):
            shipped = SCRIPTS.parent / "worlds" / (path.stem + suffix)
            assert shipped.read_bytes() == path.with_suffix(suffix).read_bytes(), shipped
    arena = Maze.from_yaml(tmp_path / "slam_arena.yaml")
    assert len(arena.walls) > 200  # ragged walls, pillar rings, unknown space: many boxes
    assert len(Maze.from_yaml(tmp_path / "plus.yaml").walls) >= 4
    with pytest.raises(WorldError, match="office.yaml: walls: the world is 8.40 m x 6.40 m"):
        Maze.from_yaml(tmp_path / "office.yaml")
