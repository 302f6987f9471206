"""The worlds suite (``worlds/``) and its generator, ``worlds/make_worlds.py``: a
maintainer's script, not a command (it writes the files the repository ships)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def test_worlds_are_reproducible_and_load(tmp_path):
    """worlds/make_worlds.py writes the shipped maps byte for byte; each loads or is
    refused in the world's terms."""
    import pytest

    from gridbot.errors import WorldError
    from gridbot.world import Maze

    spec = importlib.util.spec_from_file_location("mw", ROOT / "worlds/make_worlds.py")
    mw = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mw)
    for path in mw.main(tmp_path):
        for suffix in (".yaml", ".pgm"):
            shipped = ROOT / "worlds" / (path.stem + suffix)
            assert shipped.read_bytes() == path.with_suffix(suffix).read_bytes(), shipped
    arena = Maze.from_yaml(tmp_path / "slam_arena.yaml")
    assert len(arena.walls) > 200  # ragged walls, pillar rings, unknown space: many boxes
    assert len(Maze.from_yaml(tmp_path / "plus.yaml").walls) >= 4
    with pytest.raises(WorldError, match="office.yaml: walls: the world is 8.40 m x 6.40 m"):
        Maze.from_yaml(tmp_path / "office.yaml")
    # the worlds past 7 m (issue: worlds to 30 m): refused today, in the world's terms,
    # and whole with a larger max_extent (their reachable space is one component)
    for name, (w, h) in (("shop_floor", (14.6, 9.2)), ("warehouse", (29.6, 22.5))):
        with pytest.raises(WorldError, match=f"{name}.yaml: .*larger than max_extent"):
            Maze.from_yaml(tmp_path / f"{name}.yaml")
        big = Maze.from_yaml(tmp_path / f"{name}.yaml", max_extent=35.0)
        xmin, ymin, xmax, ymax = big.bounds()
        assert abs((xmax - xmin) - w) < 0.5 and abs((ymax - ymin) - h) < 0.5, name
        assert big.is_free(np.array([[big.start.x, big.start.y]]))[0]


def test_the_suite_spec_names_every_world_that_fits():
    """worlds/suite.yaml is a valid sweep spec over every shipped world up to 7 m (each
    loads), seeds 1-3, ideal and wheel odometry: a world added to worlds/ that fits but is
    left out of the suite fails here."""
    from gridbot.errors import WorldError
    from gridbot.experiment.sweeps.spec import load_spec
    from gridbot.world import Maze

    spec = load_spec(ROOT / "worlds/suite.yaml")
    files = {Path(f).name for _, f in spec.worlds if f is not None}
    fits, large = set(), set()
    for path in sorted((ROOT / "worlds").glob("*.yaml")):
        if path.name.startswith("suite"):
            continue
        try:
            Maze.from_yaml(path)
        except WorldError:
            large.add(path.name)
            continue
        fits.add(path.name)
    assert files == fits
    assert dict(spec.worlds)["default"] is None  # the built-in double T-maze
    assert spec.seeds == (1, 2, 3)
    assert [a.labels for a in spec.axes] == [("ideal", "wheel")]
    assert len(spec.points()) == (len(fits) + 1) * 3 * 2
    # the same worlds with the sized protocol, and every world past 7 m in suite_large
    sized = load_spec(ROOT / "worlds/suite_sized.yaml")
    assert sized.worlds == spec.worlds and sized.protocol == "sized"
    big = load_spec(ROOT / "worlds/suite_large.yaml")
    assert (
        {Path(f).name for _, f in big.worlds}
        == large
        == {"office.yaml", "shop_floor.yaml", "warehouse.yaml"}
    )
    assert big.protocol == "sized" and big.seeds == (1, 2, 3)
