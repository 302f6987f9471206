"""Reading a ROS bag for ``gridbot map``: LaserScan, Odometry, an optional OccupancyGrid
and the first transforms, into arrays (``rosbags``' AnyReader: a rosbag2 folder, sqlite3
or MCAP storage, a bare ``.mcap`` or ``.db3`` file, or a ROS 1 ``.bag``).

Stamps are the messages' ``header.stamp`` (the time of the measurement), sorted.
Every problem is a :class:`~gridbot.errors.ValidationError` naming the bag, the topic and
what to do (``docs/formats.md``, "gridbot map").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gridbot.errors import ValidationError

SCAN_TYPE = "sensor_msgs/msg/LaserScan"
ODOM_TYPE = "nav_msgs/msg/Odometry"
MAP_TYPE = "nav_msgs/msg/OccupancyGrid"
TF_TYPE = "tf2_msgs/msg/TFMessage"
#: how long after the first odometry message the start transforms are looked for (s)
START_WINDOW_S = 1.0


@dataclass
class Scans:
    stamps: np.ndarray  # (f,) int64 ns
    ranges: np.ndarray  # (f, n) float32
    intensities: np.ndarray  # (f, n) float32 (zeros when the messages carry none)
    angles_deg: np.ndarray  # (n,) ray angles, CCW from the sensor's x axis
    range_min: float
    range_max: float


@dataclass
class Odometry:
    stamps: np.ndarray  # (k,) int64 ns
    pose: np.ndarray  # (k, 3) x, y, yaw (rad) in the odometry frame
    twist: np.ndarray  # (k, 2) forward speed (m/s), yaw rate (rad/s), in the body frame
    frame: str


@dataclass
class Grid:
    occupied: np.ndarray  # (rows, cols) bool, row 0 at the lowest y
    free: np.ndarray
    resolution: float
    origin: tuple[float, float]


@dataclass
class Bag:
    path: Path
    scans: Scans
    odometry: Odometry
    grid: Grid | None
    #: the first ``map -> odom`` and ``map -> base_link_truth`` (x, y, yaw) in the bag's
    #: first second of odometry, when it has them
    map_odom: np.ndarray | None = None
    map_truth: np.ndarray | None = None
    topics: dict[str, str] = field(default_factory=dict)


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _connection(reader, bag: Path, topic: str, msgtype: str, flag: str, required: bool = True):
    conns = [c for c in reader.connections if c.topic == topic]
    if not conns:
        if not required:
            return None
        have = ", ".join(f"{c.topic} ({c.msgtype})" for c in reader.connections) or "none"
        raise ValidationError(
            f"gridbot map {bag}: {flag} {topic}: no such topic in the bag (its topics: "
            f"{have}); give the topic with {flag}"
        )
    bad = [c.msgtype for c in conns if c.msgtype != msgtype]
    if bad:
        raise ValidationError(
            f"gridbot map {bag}: {flag} {topic} holds {bad[0]} messages, not {msgtype}; "
            f"give a topic of {msgtype}"
        )
    return conns


def read_bag(
    path: str | Path,
    scan_topic: str = "/scan",
    odom_topic: str = "/odom",
    map_topic: str | None = "/map",
    tf_topic: str = "/tf",
) -> Bag:
    """The streams of a bag, checked (see the module docstring)."""
    from rosbags.highlevel import AnyReader, AnyReaderError

    from gridbot.export.ros import typestore

    bag = Path(path)
    if not bag.exists():
        raise ValidationError(
            f"gridbot map: BAG {bag} does not exist; give a rosbag2 folder "
            f"or an .mcap / .db3 / .bag file"
        )
    try:
        reader = AnyReader([bag], default_typestore=typestore())
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError) as exc:
        raise ValidationError(f"gridbot map: BAG {bag} is not a readable ROS bag ({exc})") from None
    try:
        scan_c = _connection(reader, bag, scan_topic, SCAN_TYPE, "--scan-topic")
        odom_c = _connection(reader, bag, odom_topic, ODOM_TYPE, "--odom-topic")
        map_c = (
            _connection(reader, bag, map_topic, MAP_TYPE, "--map-topic", required=False)
            if map_topic
            else None
        )
        tf_c = _connection(reader, bag, tf_topic, TF_TYPE, "--tf-topic", required=False)
        scans = _scans(reader, bag, scan_c, scan_topic)
        odom = _odometry(reader, bag, odom_c, odom_topic)
        grid = _grid(reader, map_c) if map_c else None
        map_odom = map_truth = None
        if tf_c:
            t0 = int(odom.stamps[0])
            map_odom, map_truth = _start_transforms(reader, tf_c, t0)
        topics = {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()
    return Bag(bag, scans, odom, grid, map_odom, map_truth, topics)


def _messages(reader, conns):
    for conn, _, raw in reader.messages(connections=conns):
        yield reader.deserialize(raw, conn.msgtype)


def _scans(reader, bag: Path, conns, topic: str) -> Scans:
    stamps, ranges, inten = [], [], []
    geometry = None
    for k, m in enumerate(_messages(reader, conns)):
        r = np.asarray(m.ranges, np.float32)
        g = (float(m.angle_min), float(m.angle_increment), r.size)
        if geometry is None:
            geometry, first = g, m
            if r.size == 0:
                raise ValidationError(f"gridbot map {bag}: {topic}: the scans hold no rays")
        elif g != geometry:
            raise ValidationError(
                f"gridbot map {bag}: {topic}: scan {k} (stamp {_ns(m.header.stamp) / 1e9:.3f} s)"
                f" has angle_min {g[0]:.6f}, angle_increment {g[1]:.6f}, {g[2]} rays where the "
                f"first has {geometry[0]:.6f}, {geometry[1]:.6f}, {geometry[2]}: the connectome "
                f"is built for one scan geometry; split the bag or give one sensor's topic"
            )
        i = np.asarray(m.intensities, np.float32)
        stamps.append(_ns(m.header.stamp))
        ranges.append(r)
        inten.append(i if i.size == r.size else np.zeros(r.size, np.float32))
    if not stamps:
        raise ValidationError(
            f"gridbot map {bag}: {topic} has no messages; give a topic with scans"
        )
    order = np.argsort(np.asarray(stamps, np.int64), kind="stable")
    amin, inc, n = geometry
    angles = np.degrees(amin + inc * np.arange(n))
    rmin, rmax = float(first.range_min), float(first.range_max)
    if not (math.isfinite(rmax) and 0 <= rmin < rmax):
        raise ValidationError(
            f"gridbot map {bag}: {topic}: range_min {rmin}, range_max {rmax} "
            f"are not a valid range (0 <= range_min < range_max < inf)"
        )
    return Scans(
        np.asarray(stamps, np.int64)[order],
        np.stack(ranges)[order],
        np.stack(inten)[order],
        angles,
        rmin,
        rmax,
    )


def _odometry(reader, bag: Path, conns, topic: str) -> Odometry:
    stamps, pose, twist = [], [], []
    frame = ""
    for m in _messages(reader, conns):
        p = m.pose.pose
        stamps.append(_ns(m.header.stamp))
        pose.append((p.position.x, p.position.y, _yaw(p.orientation)))
        twist.append((m.twist.twist.linear.x, m.twist.twist.angular.z))
        frame = m.header.frame_id
    if len(stamps) < 2:
        raise ValidationError(
            f"gridbot map {bag}: {topic} has {len(stamps)} message(s); the network needs an "
            f"odometry stream (at least two messages)"
        )
    order = np.argsort(np.asarray(stamps, np.int64), kind="stable")
    st = np.asarray(stamps, np.int64)[order]
    if np.any(np.diff(st) == 0):
        k = int(np.flatnonzero(np.diff(st) == 0)[0])
        raise ValidationError(
            f"gridbot map {bag}: {topic}: two messages share the stamp "
            f"{st[k] / 1e9:.9f} s; give one odometry source"
        )
    return Odometry(st, np.asarray(pose, float)[order], np.asarray(twist, float)[order], frame)


def _grid(reader, conns) -> Grid:
    for m in _messages(reader, conns):
        info = m.info
        cells = np.asarray(m.data, np.int16).reshape(int(info.height), int(info.width))
        q = info.origin.orientation
        if abs(_yaw(q)) > 1e-9:
            raise ValidationError(
                f"gridbot map: the map's origin is rotated (yaw "
                f"{_yaw(q):.4f} rad); rotated maps are not supported"
            )
        # a float32 resolution (0.025 -> 0.0250000004): its shortest decimal form
        res = float(str(np.float32(info.resolution)))
        origin = (float(info.origin.position.x), float(info.origin.position.y))
        # map_server's trinary thresholds: occupied > 65, free < 19.6 (of 100), else unknown
        return Grid(cells > 65, (cells >= 0) & (cells < 19.6), res, origin)
    return None


def _start_transforms(reader, conns, t0: int) -> tuple[Any, Any]:
    """The first ``map -> odom`` and ``map -> base_link_truth`` within START_WINDOW_S of
    ``t0`` (ns)."""
    found: dict[str, np.ndarray] = {}
    stop = t0 + int(START_WINDOW_S * 1e9)
    for conn, _, raw in reader.messages(connections=conns, stop=stop):
        for tf in reader.deserialize(raw, conn.msgtype).transforms:
            key = (tf.header.frame_id.lstrip("/"), tf.child_frame_id.lstrip("/"))
            name = {("map", "odom"): "odom", ("map", "base_link_truth"): "truth"}.get(key)
            if name and name not in found:
                tr = tf.transform
                found[name] = np.array([tr.translation.x, tr.translation.y, _yaw(tr.rotation)])
        if len(found) == 2:
            break
    return found.get("odom"), found.get("truth")
