"""`gridbot export`: registered, refuses to overwrite without --force, refuses an unfinished
run, and writes nothing when it refuses."""

from __future__ import annotations

import shutil

import nir

from gridbot.cli import build_parser, main


def test_export_is_a_command_with_one_flag_per_format():
    from gridbot.export import FORMATS

    args = build_parser().parse_args(["export", "RUN", "--nwb", "a.nwb", "--nir", "b.nir"])
    assert args._module == "gridbot.export.cli" and (args.nwb, args.nir) == ("a.nwb", "b.nir")
    assert set(FORMATS) == {"nwb", "nir", "mcap", "rosbag2"}


def test_an_existing_file_is_refused_and_nothing_is_written(finished_run, tmp_path, capsys):
    mine = tmp_path / "mine.nir"
    mine.write_bytes(b"a file the user made")
    new = tmp_path / "new.nwb"
    assert main(["export", str(finished_run), "--nwb", str(new), "--nir", str(mine)]) == 2
    err = capsys.readouterr().err
    assert str(mine) in err and "--force" in err
    assert mine.read_bytes() == b"a file the user made"
    assert not new.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["mine.nir"]


def test_force_replaces_the_file(finished_run, tmp_path, capsys):
    mine = tmp_path / "mine.nir"
    mine.write_bytes(b"old")
    assert main(["export", str(finished_run), "--nir", str(mine), "--force"]) == 0
    assert "nir: " in capsys.readouterr().out
    assert len(nir.read(mine).nodes) > 100
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.nir"]  # no temporary left


def test_a_folder_that_is_not_a_finished_run_is_an_error(finished_run, tmp_path, capsys):
    stopped = tmp_path / "stopped"
    stopped.mkdir()
    for name in ("config.yaml", "world.yaml", "recording.h5"):
        shutil.copy(finished_run / name, stopped / name)
    out = tmp_path / "x.nir"
    assert main(["export", str(stopped), "--nir", str(out)]) == 2
    assert "not a finished run" in capsys.readouterr().err and not out.exists()
    assert main(["export", str(tmp_path / "nothing"), "--nir", str(out)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert main(["export", str(finished_run)]) == 2
    assert "--nwb FILE" in capsys.readouterr().err
