"""`gridbot map BAG`: the connectome open loop on a bag written from a simulated run learns
the closed loop's map; a 360° lidar at 10 Hz; the twist or the pose; gaps; bad bags."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from gridbot.cli import main
from gridbot.experiment.runfolder.rundata import RunData
from gridbot.export import ros


def derive_bag(src, dst, *, topics=None, stop_s=None, hole_s=None, zero_twist=False, extra=()):
    """A rosbag2 (sqlite3) made of ``src``'s messages: only ``topics``, up to ``stop_s``,
    without the messages in ``hole_s`` (a, b), twists zeroed; plus ``extra`` messages
    ``(topic, msgtype, stamp ns, message)``."""
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Writer

    ts = ros.typestore()
    with AnyReader([src], default_typestore=ts) as r, Writer(dst, version=9) as w:
        conns = {}
        for c in r.connections:
            if topics is None or c.topic in topics:
                conns[c.id] = w.add_connection(c.topic, c.msgtype, typestore=ts)
        for topic, msgtype, _, _ in extra:
            if topic not in {c.topic for c in conns.values()}:
                conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
        for c, stamp, raw in r.messages():
            if c.id not in conns or (stop_s is not None and stamp > stop_s * 1e9):
                continue
            if hole_s is not None and hole_s[0] * 1e9 < stamp < hole_s[1] * 1e9:
                continue
            if zero_twist and c.msgtype == "nav_msgs/msg/Odometry":
                m = ts.deserialize_cdr(raw, c.msgtype)
                z = m.twist.twist
                z = dataclasses.replace(
                    z,
                    linear=dataclasses.replace(z.linear, x=0.0),
                    angular=dataclasses.replace(z.angular, z=0.0),
                )
                m = dataclasses.replace(m, twist=dataclasses.replace(m.twist, twist=z))
                raw = ts.serialize_cdr(m, c.msgtype)
            w.write(conns[c.id], stamp, raw)
        for topic, msgtype, stamp, msg in extra:
            w.write(conns[topic], stamp, ts.serialize_cdr(msg, msgtype))
    return dst


def test_the_bag_replay_learns_the_closed_loop_map(scan_run, scan_mcap, tmp_path, capsys):
    mcap, _ = scan_mcap
    out = tmp_path / "mapped"
    assert (
        main(
            ["map", str(mcap), "--scan-topic", "/scan", "--odom-topic", "/odom", "--out", str(out)]
        )
        == 0
    )
    assert "map P/R" in capsys.readouterr().out
    closed, bag = RunData(scan_run), RunData(out)
    a, b = closed.report, bag.report
    assert b["scored_against_map"] and b["source"]["fov_deg"] == 58.0
    assert b["source"]["odometry_from"] == "twist" and b["bridged"]["n_gaps"] == 0
    # place.n_cells: auto, from the bag's map (its free space, walls drawn one cell thin:
    # 23.9 m2 and a 43.7 m outline, against the maze's 16.9 m2 and 32.5 m)
    assert b["source"]["place_cells"] == 700
    assert b["source"]["place_cells_from"] == "the bag's map"
    assert a["map_recall"] > 0.02 and a["pc0"] > 0  # a map with learned borders
    assert abs(b["map_precision"] - a["map_precision"]) <= 0.05
    assert abs(b["map_recall"] - a["map_recall"]) <= 0.05
    assert abs(b["coverage"] - a["coverage"]) <= 0.05
    assert abs(b["pc0"] - a["pc0"]) <= 2 and abs(b["pc1"] - a["pc1"]) <= 2
    # the same kind of run folder, read back through RunData
    assert bag.n_ticks == closed.n_ticks and [s.name for s in bag.stages] == ["bag"]
    t, r, _ = bag.scans()
    assert np.array_equal(r, closed.scans()[1], equal_nan=True)
    assert np.array_equal(bag.column("odo_v"), closed.column("odo_v"))
    assert np.abs(bag.trajectory()[:, :2] - closed.trajectory()[:, :2]).max() < 0.01
    assert len(bag.place_fields().cells) == b["pc0"] + b["pc1"]
    assert all((out / "figures" / n).exists() for n in ("place_fields.png", "border_maps.png"))
    assert bag.scan_range == (np.float32(0.1), 4.0)


def lidar_bag(data: RunData, mcap, dst, *, n_rays=360, hz=10, seconds=20.0):
    """A 360° lidar at ``hz`` cast along the run's true path, with the run's /odom, /tf and
    /map: a scan rate, a ray count and a field of view the camera cannot give."""
    from gridbot.experiment.scoring.groundtruth import ray_distances

    b = ros._Builder(data.dt)
    every = int(round(1 / (hz * data.dt)))
    ticks = np.arange(0, int(seconds / data.dt), every)
    pose = data.trajectory()[ticks]
    angles = -math.pi + np.arange(n_rays) * 2 * math.pi / n_rays
    world = np.radians(pose[:, 2])[:, None] + angles[None, :]
    ranges = ray_distances(data.maze, pose[:, :2], world, max_range=8.0).astype(np.float32)
    LS = b.T["sensor_msgs/msg/LaserScan"]
    extra = [
        (
            "/lidar",
            "sensor_msgs/msg/LaserScan",
            int(t) * b.ns,
            LS(
                header=b.header(int(t), "base_link"),
                angle_min=float(angles[0]),
                angle_max=float(angles[-1]),
                angle_increment=2 * math.pi / n_rays,
                time_increment=0.0,
                scan_time=1.0 / hz,
                range_min=0.05,
                range_max=8.0,
                ranges=r,
                intensities=np.zeros(0, np.float32),
            ),
        )
        for t, r in zip(ticks, ranges, strict=True)
    ]
    return derive_bag(mcap, dst, topics={"/odom", "/tf", "/map"}, stop_s=seconds, extra=extra)


def test_a_360_degree_lidar_at_10_hz(scan_run, scan_mcap, tmp_path):
    data = RunData(scan_run)
    bag = lidar_bag(data, scan_mcap[0], tmp_path / "lidar")
    out = tmp_path / "mapped"
    assert main(["map", str(bag), "--scan-topic", "/lidar", "--out", str(out), "--no-figures"]) == 0
    run = RunData(out)
    rep = run.report
    assert rep["source"]["fov_deg"] == 360.0 and rep["source"]["rays_outside_fov"] == 0
    assert run.connectome_config.sensory.n_offsets == 360
    assert run.ray_angles_deg.size == 360 and run.scan_range == (np.float32(0.05), 8.0)
    # odometry at 100 Hz to 20.00 s: 2001 ticks, each with a scan (held between frames)
    assert rep["ticks"] == 2001 and rep["vision_ticks"] == 2001
    assert run.protocol.camera_hz == 10.0
    t, _, _ = run.scans()
    assert np.array_equal(t, np.arange(0, 2000, 10))  # one new frame every 10 ticks
    assert rep["pc0"] + rep["pc1"] > 0 and rep["scored_against_map"]
    assert 0 < rep["map_precision"] <= 1 and rep["map_recall"] > 0


def test_zero_twist_uses_the_pose_and_no_map_scores_nothing(scan_mcap, tmp_path, capsys):
    bag = derive_bag(
        scan_mcap[0], tmp_path / "bag", topics={"/scan", "/odom"}, stop_s=15.0, zero_twist=True
    )
    out = tmp_path / "mapped"
    assert main(["map", str(bag), "--out", str(out), "--no-figures"]) == 0
    rep = json.loads((out / "report.json").read_text())
    assert rep["source"]["odometry_from"].startswith("pose")
    assert not rep["scored_against_map"] and "map_precision" not in rep
    assert rep["source"]["start_from"].startswith("the first odometry pose")
    assert rep["source"]["place_cells_from"].startswith("assumed (no map in the bag)")
    assert "place.n_cells: auto: assumed" in capsys.readouterr().out
    assert rep["odometry_integration_error"]["position_m_max"] < 0.02
    assert 0 <= rep["path_coverage"] <= 1 and rep["pc0"] + rep["pc1"] > 0
    assert "not ground truth" in RunData(out).maze.name
    assert main(["run", "--resume", str(out)]) == 2  # no closed loop to continue
    assert "open-loop run of a bag" in capsys.readouterr().err


def test_gaps_are_bridged_or_refused(scan_mcap, tmp_path, capsys):
    bag = derive_bag(
        scan_mcap[0], tmp_path / "bag", topics={"/scan", "/odom"}, stop_s=12.0, hole_s=(5.0, 6.2)
    )
    out = tmp_path / "mapped"
    assert main(["map", str(bag), "--out", str(out), "--no-figures"]) == 0
    b = json.loads((out / "report.json").read_text())["bridged"]
    assert b["n_gaps"] == 2 and {g["topic"] for g in b["gaps"]} == {"scan", "odometry"}
    # odometry messages at 5.00 and 6.20 s: the 119 ticks between have zero velocity; the
    # scan of 5.00 s is held 0.5 s, then 69 ticks have none
    assert b["odometry_ticks"] == 119 and b["scan_ticks"] == 69
    assert main(["map", str(bag), "--out", str(tmp_path / "no"), "--on-gap", "refuse"]) == 2
    err = capsys.readouterr().err
    assert "gap from 5.000 s to 6.200 s" in err and "--max-gap 0.5" in err
    assert not (tmp_path / "no").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--scan-topic", "/nope"], r"--scan-topic /nope: no such topic in the bag"),
        (["--odom-topic", "/cmd_vel"], r"--odom-topic /cmd_vel holds geometry_msgs/msg/Twist"),
        (["--scan-topic", "/odom"], r"holds nav_msgs/msg/Odometry messages, not sensor_msgs"),
    ],
)
def test_bad_topics_are_named(scan_mcap, tmp_path, capsys, args, message):
    import re

    out = tmp_path / "mapped"
    assert main(["map", str(scan_mcap[0]), *args, "--out", str(out)]) == 2
    assert re.search(message, capsys.readouterr().err) and not out.exists()


def test_a_narrower_configured_view_is_refused_or_cropped(scan_mcap, tmp_path, capsys):
    bag = derive_bag(scan_mcap[0], tmp_path / "bag", topics={"/scan", "/odom"}, stop_s=5.0)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("connectome: {sensory: {fov_deg: 30}}\n")
    out = tmp_path / "mapped"
    assert main(["map", str(bag), "--config", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "fov_deg = 30 is narrower than the bag's scan (58°)" in err and "--crop-scan" in err
    assert (
        main(
            [
                "map",
                str(bag),
                "--config",
                str(cfg),
                "--out",
                str(out),
                "--crop-scan",
                "--no-figures",
            ]
        )
        == 0
    )
    src = json.loads((out / "report.json").read_text())["source"]
    assert src["fov_deg"] == 30 and src["fov_from"] == "config" and src["rays_outside_fov"] > 0
    assert main(["map", str(bag), "--out", str(out)]) == 2  # a run is there: not replaced
    assert "holds a finished run" in capsys.readouterr().err


def test_not_a_bag(tmp_path, capsys):
    junk = tmp_path / "x.mcap"
    junk.write_bytes(b"not a bag")
    assert main(["map", str(junk), "--out", str(tmp_path / "o")]) == 2
    assert "is not a readable ROS bag" in capsys.readouterr().err
    assert main(["map", str(tmp_path / "none"), "--out", str(tmp_path / "o")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_a_drifting_bag_comes_out_corrected_with_the_anchoring(tmp_path, capsys):
    """A run whose gyro reads 0.1 deg/s off, exported with its scans: replayed, the
    paper's network (``anchoring: {enabled: false}``) drifts as the bag's odometry does;
    with the anchoring, which ``gridbot map`` has by default (``auto``: a bag is a real
    robot's), its decoded heading and position stay on the run's true path."""
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol
    from gridbot.export import export
    from gridbot.world import Maze

    protocol = Protocol.from_dict({
        "stages": [{"name": "wall_follow", "seconds": 90.0, "strategy": "wall_follow"}],
        "odometry": {"kind": "systematic", "bias_omega": float(np.radians(0.1))},
        "checkpoint_every_s": 45.0, "record_scan": True})  # fmt: skip
    run = tmp_path / "run"
    Run(run, Maze.default(), protocol, seed=3, progress=False).execute()
    mcap = tmp_path / "run.mcap"
    export(run, {"mcap": mcap})
    cfg = tmp_path / "paper.yaml"
    cfg.write_text("connectome:\n  anchoring: {enabled: false}\n")
    true = RunData(run).table
    err = {}
    for name, extra in (("off", ["--config", str(cfg)]), ("on", [])):
        out = tmp_path / name
        assert main(["map", str(mcap), "--out", str(out), "--no-figures", *extra]) == 0
        ticks, dec = RunData(out).decoded()
        err[name] = np.abs((dec[:, 2] - true[ticks, 2] + 180) % 360 - 180)
    capsys.readouterr()
    assert err["off"].max() >= 8.0  # the bag's gyro, integrated
    assert err["on"].max() <= 0.3 * err["off"].max() and err["on"][-100:].max() <= 2.0
