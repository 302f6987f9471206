"""The wall compass in the closed loop: the compiled loop equals the Python one, and it
holds a drifting gyro's heading where the paper's network drifts with it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gridbot.connectome import ConnectomeConfig

ON = {"anchoring": {"enabled": True}}


def _run(tmp_path, name, protocol, connectome, seed=4):
    from gridbot.experiment.loop.run import Run
    from gridbot.world import Maze

    cfg = ConnectomeConfig.from_dict(connectome)
    return Run(tmp_path / name, Maze.default(), protocol, seed, connectome_config=cfg,
               progress=False).execute()  # fmt: skip


def test_compiled_loop_equals_the_python_loop_with_the_compass(tmp_path, read_datasets):
    import dataclasses

    from gridbot.experiment.protocol import OdometryNoise, Protocol, Stage

    p = Protocol(
        stages=(
            Stage("wall_follow", 6.0, "wall_follow"),
            Stage("blind", 2.0, "blind", vision=False),
        ),
        odometry=OdometryNoise("wheel"),
        depth_noise="d435",
        checkpoint_every_s=4.0,
    )
    reps = {}
    for loop in ("python", "compiled"):
        reps[loop] = _run(tmp_path, loop, dataclasses.replace(p, loop=loop), ON)
        for k in ("wall_seconds", "real_time_factor"):
            reps[loop].pop(k)
    assert reps["compiled"] == reps["python"]
    a = read_datasets(tmp_path / "python" / "recording.h5")
    b = read_datasets(tmp_path / "compiled" / "recording.h5")
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


@pytest.fixture(scope="module")
def drifting(tmp_path_factory):
    """90 s of wall-follow with a gyro biased 0.1 deg/s, with and without the compass."""
    from gridbot.experiment.protocol import OdometryNoise, Protocol, Stage

    p = Protocol(
        stages=(Stage("wall_follow", 90.0, "wall_follow"),),
        odometry=OdometryNoise("systematic", bias_omega=math.radians(0.1)),
        checkpoint_every_s=45.0,
    )
    out = tmp_path_factory.mktemp("drift")
    return {k: (_run(out, k, p, c), out / k) for k, c in (("off", {}), ("on", ON))}


def test_the_compass_holds_a_drifting_heading(drifting):
    from gridbot.experiment.runfolder.rundata import RunData

    err = {}
    for k, (_rep, d) in drifting.items():
        _t, herr, _p = RunData(d).pose_errors()
        err[k] = herr
    assert err["off"].max() >= 8.0  # 0.1 deg/s for 90 s, as the ring integrates it
    assert err["on"].max() <= 0.3 * err["off"].max()
    assert err["on"][-500:].max() <= 2.0  # held, not merely slowed
    data = RunData(drifting["on"][1])
    a = ConnectomeConfig().anchoring
    ticks, cells = data.spikes("hd_cmp")
    # the net correction (CW spikes - CCW spikes) x 0.01 deg, and the slow term's, which
    # learned part of the drift: together most of the 9 deg the bias turned the ring CCW
    net = ((cells == 0).sum() - (cells == 1).sum()) * a.correction_deg
    _t, out = data.spikes("hdd_out")
    learned = ((out == 0).sum() - (out == 1).sum()) * a.drift_correction_deg
    assert learned >= 1.0
    assert 0.6 * 9.0 <= net + learned <= 1.1 * 9.0
    (wf,) = drifting["on"][0]["stages"]  # the report counts the same spikes
    hc = wf["heading_corrections"]
    assert hc["cw"] - hc["ccw"] == round(net / a.correction_deg)
    assert hc["drift_cw"] - hc["drift_ccw"] == round(learned / a.drift_correction_deg)
    assert (drifting["on"][1] / "figures" / "errors.png").stat().st_size > 10_000
    _t, wom = data.spikes("wom", start=data.n_ticks - 1)
    # what it remembers: the maze's four wall normals (0, 90, 180, 270 degrees), a few
    # degrees wide each
    d = np.abs((wom[:, None] - np.array([0, 90, 180, 270])[None, :] + 180) % 360 - 180)
    assert (d.min(axis=1) <= 3).all() and (d.min(axis=0) <= 3).all()


@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    """Four minutes of wall-follow with ideal odometry, the anchoring on (a map whose
    place cells hold the walls' phases) and off."""
    from gridbot.experiment.protocol import Protocol, Stage

    p = Protocol(stages=(Stage("wall_follow", 240.0, "wall_follow"),), checkpoint_every_s=120.0)
    out = tmp_path_factory.mktemp("learned")
    for name, c in (("on", ON), ("off", {})):
        _run(out, name, p, c)
    return out


def test_the_report_counts_the_wall_memorys_corrections(learned):
    """report v9: per stage, the wall memory's comparator spikes and their net charge
    (with ideal odometry they fire too: the place fields' walls are learned with the
    0.25 m module's rounding, docs/results.md); none without the anchoring."""
    import json

    from gridbot.experiment.runfolder.rundata import RunData

    data = RunData(learned / "on")
    m = data.connectome_config.anchoring.correction_m
    (st,) = json.loads((learned / "on" / "report.json").read_text())["stages"]
    pc = st["position_corrections"]
    fired = 0
    for axis in "xy":
        _t, cells = data.spikes(f"perr_{axis}")
        minus, plus = int((cells == 0).sum()), int((cells == 1).sum())
        fired += minus + plus
        assert (pc[f"{axis}_minus"], pc[f"{axis}_plus"]) == (minus, plus)
        assert pc[f"net_{axis}_m"] == pytest.approx((plus - minus) * m)
    assert fired > 0
    (off,) = json.loads((learned / "off" / "report.json").read_text())["stages"]
    assert off["position_corrections"] is None and off["heading_corrections"] is None


def _kidnapped(learned, tmp_path, name, dx, kidnap=True):
    """The learned map's run continued for a minute with the robot carried ``dx`` metres
    along its heading (the brain not told); the position error over that minute."""
    from gridbot.experiment.api import from_map
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.runfolder.rundata import RunData

    x, y, h = RunData(learned).table[-1, :3]
    start = (x + dx * math.cos(math.radians(h)), y + dx * math.sin(math.radians(h)), h)
    m = from_map(learned, stages=["wall_follow"], start=",".join(f"{v:.4f}" for v in start),
                 kidnap=kidnap)  # fmt: skip
    proto = dataclasses.replace(
        m["protocol"],
        stages=(dataclasses.replace(m["protocol"].stages[0], seconds=60.0),),
        checkpoint_every_s=30.0,
    )
    run = Run(tmp_path / name, m["maze"], proto, m["seed"], m["connectome_config"],
              progress=False)  # fmt: skip
    run.start_from = m["start_from"]
    run.execute()
    return RunData(tmp_path / name).pose_errors()[2]


def test_a_small_error_is_corrected_and_a_kidnap_is_not_snapped_onto(learned, tmp_path):
    """Carried 4 cm, the network pulls its estimate back onto the walls it remembers
    (without anchoring the error stays); carried 1 m, nothing pulls it anywhere near."""
    small = _kidnapped(learned / "on", tmp_path, "small", 0.04)
    kept = _kidnapped(learned / "off", tmp_path, "kept", 0.04)
    print(small[0], small[-100:].mean(), kept[-100:].mean())
    assert small[0] >= 0.035 and kept[-100:].mean() >= 0.03
    assert small[-100:].mean() <= 0.65 * kept[-100:].mean()  # within the 2.5 cm cells
    far = _kidnapped(learned / "on", tmp_path, "far", 1.0)
    print(far[0], far.min(), far.max())
    assert far[0] >= 0.95 and far.min() >= 0.8
