"""The demo: the HD bump follows the rotation-cell count, and ``gridbot demo`` writes
raster.png (the command lives in ``gridbot.plots.demo``: the engine draws nothing)."""

from __future__ import annotations

import argparse

import numpy as np

from gridbot.engine import demo


def test_bump_tracks_rotation_spikes():
    sim = demo.run_demo(seconds=3.0)
    rot = sim.data["rot.spikes"]
    ccw_minus_cw = int(np.sum(rot.indices == 1)) - int(np.sum(rot.indices == 0))
    bump = np.flatnonzero(sim.spikes("hdc"))
    assert bump.size == 3  # one bump of the calibration width
    expected = {(c + ccw_minus_cw) % demo.N_HD for c in (35, 0, 1)}
    assert set(bump.tolist()) == expected


def test_demo_writes_raster(tmp_path, capsys):
    out = tmp_path / "demo"
    from gridbot.plots import demo as demo_command

    assert demo_command.main(argparse.Namespace(out=str(out), seed=3, seconds=1.0)) == 0
    png = out / "raster.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert str(png) in capsys.readouterr().out


def test_raster_helper_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gridbot.plots import raster

    sim = demo.run_demo(seconds=0.5)
    before = dict(matplotlib.rcParams)
    fig, ax = plt.subplots()
    assert raster({"hdc": sim.data["hdc.spikes"]}, ax) is ax
    assert raster(sim.data["rot.spikes"]) is not None
    assert dict(matplotlib.rcParams) == before
    plt.close("all")
