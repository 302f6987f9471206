"""``gridbot map BAG --scan-topic /scan --odom-topic /odom [--out DIR]``: the connectome
open loop on a ROS bag (docs/formats.md, "gridbot map").

The bag's LaserScan and Odometry are put on the 10 ms tick
(:func:`gridbot.experiment.loop.replay.resample`) and drive the network
(:func:`gridbot.experiment.loop.replay.run_open_loop`); the connectome's field of view is the
scan's (up to a 360° lidar) unless ``--config`` sets one. With an OccupancyGrid on
``--map-topic`` the learned map is scored against it. The result is a run folder read by
``RunData`` (``gridbot.load(DIR)``), which ``gridbot export`` takes like any other.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from gridbot.errors import ValidationError

#: an odometry whose twists are all below this (m/s, rad/s) while its pose moves has no
#: twist filled in (some drivers publish only the pose)
TWIST_EPS = 1e-9
#: the box world of a bag without a map: this far (m) around the visited path
BOX_MARGIN_M = 0.5


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", metavar="BAG", help="a rosbag2 folder or an .mcap/.db3/.bag file")
    parser.add_argument(
        "--scan-topic",
        metavar="TOPIC",
        default="/scan",
        help="the sensor_msgs/LaserScan topic (default: %(default)s)",
    )
    parser.add_argument(
        "--odom-topic",
        metavar="TOPIC",
        default="/odom",
        help="the nav_msgs/Odometry topic (default: %(default)s)",
    )
    parser.add_argument(
        "--map-topic",
        metavar="TOPIC",
        default="/map",
        help="the nav_msgs/OccupancyGrid to score against, if the bag has it (default: "
        "%(default)s; an empty string: score against no map)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        help="the run folder, new or empty (default: a new folder under runs/, linked as "
        "runs/latest)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="with --out: replace the run in DIR (only a run's own files; a folder that "
        "holds anything else is refused)",
    )
    parser.add_argument(
        "--config",
        metavar="FILE",
        help="YAML with a connectome: section (its fov_deg replaces the scan's)",
    )
    parser.add_argument("--seed", type=int, default=1, help="the run seed (default: %(default)s)")
    parser.add_argument(
        "--max-gap",
        type=float,
        default=0.5,
        metavar="S",
        help="a gap between messages longer than S seconds is bridged (default: %(default)s)",
    )
    parser.add_argument(
        "--on-gap",
        choices=("bridge", "refuse"),
        default="bridge",
        help="bridge a gap (scan invalid, velocity zero; default) or refuse",
    )
    parser.add_argument(
        "--crop-scan",
        action="store_true",
        help="with a --config field of view narrower than the scan, use the "
        "rays inside it (default: refuse)",
    )
    parser.add_argument(
        "--colour-intensities",
        action="store_true",
        help="read the scan's intensities as goal colour ids (as gridbot "
        "export --mcap writes them)",
    )
    parser.add_argument("--no-figures", action="store_true", help="leave out figures/")


def scan_fov_deg(angles_deg: np.ndarray) -> float:
    """The field of view the connectome needs for rays at ``angles_deg``: 360 for a scan
    that goes all the way round, else twice the widest ray angle (wrapped to [-180, 180))
    in whole degrees, the SBC offsets being whole degrees (rays at +-29° -> 58°, the
    default camera's)."""
    a = np.asarray(angles_deg, float)
    inc = abs(float(np.diff(a).mean())) if a.size > 1 else 0.0
    if float(np.ptp(a)) + inc >= 360.0 - 1e-6:
        return 360.0
    w = np.rint((a + 180.0) % 360.0 - 180.0)
    return float(min(360.0, max(2.0, 2 * float(np.abs(w).max()))))


def _user_connectome(path: str | None):
    if not path:
        return None
    from gridbot.connectome.config import read_connectome_section

    return read_connectome_section(path)


def connectome_for(angles_deg: np.ndarray, user=None, crop: bool = False):
    """``(config, fov_from)``: the connectome for a scan of rays at ``angles_deg``: the
    user's (``(config, its dict)`` from ``--config``) when it sets ``sensory.fov_deg``,
    else the default with the scan's field of view. A user view narrower than the scan
    is refused unless ``crop``."""
    import dataclasses

    from gridbot.connectome.config import ConnectomeConfig

    need = scan_fov_deg(angles_deg)
    if user is not None and "fov_deg" in (user[1].get("sensory") or {}):
        cfg = user[0]
        have = cfg.sensory.fov_deg
        if have < need and not crop:
            raise ValidationError(
                f"--config: connectome.sensory.fov_deg = {have:g} is narrower than the bag's "
                f"scan ({need:g}°): the rays outside it would be dropped; give fov_deg >= "
                f"{need:g}, leave it out to take the scan's, or pass --crop-scan"
            )
        return cfg, "config"
    base = user[0] if user is not None else ConnectomeConfig()
    return dataclasses.replace(
        base, sensory=dataclasses.replace(base.sensory, fov_deg=need)
    ), "scan"


def _start_transform(bag) -> tuple[np.ndarray, str]:
    """The start pose in the map frame and where it came from."""
    from gridbot.export.frames import compose

    first = bag.odometry.pose[0]
    if bag.map_truth is not None:
        return bag.map_truth, "tf map->base_link_truth (ground truth)"
    if bag.map_odom is not None:
        return compose(bag.map_odom, first), "tf map->odom * the first odometry pose"
    return first, "the first odometry pose (no map->odom: map = odom)"


def _rate_hz(stamps: np.ndarray) -> float:
    """Messages per second (from the median interval; 100 for a single message)."""
    d = np.diff(np.asarray(stamps, np.int64))
    d = d[d > 0]
    return 100.0 if d.size == 0 else float(min(100.0, 1e9 / float(np.median(d))))


def _box_world(path_xy: np.ndarray, start):
    from gridbot.world import Maze, Pose, Wall

    lo = path_xy.min(axis=0) - BOX_MARGIN_M
    hi = path_xy.max(axis=0) + BOX_MARGIN_M
    (x0, y0), (x1, y1) = lo, hi
    t = 0.05
    walls = (
        Wall((x0, y0 - t / 2), (x1, y0 - t / 2), t, name="south"),
        Wall((x1 + t / 2, y0 - t), (x1 + t / 2, y1 + t), t, name="east"),
        Wall((x1, y1 + t / 2), (x0, y1 + t / 2), t, name="north"),
        Wall((x0 - t / 2, y1 + t), (x0 - t / 2, y0 - t), t, name="west"),
    )
    name = "box around the bag's path (no map: not ground truth)"
    return Maze(walls, Pose(float(start[0]), float(start[1]), float(start[2])), name=name)


def map_bag(
    bag_path: str | Path, out: str | Path, *, figures: bool = True, seed: int = 1, **kw
) -> dict:
    """Run the open loop on a bag into the (claimed) folder ``out``; returns the report
    (``kw``: those of :func:`prepare`)."""
    from gridbot.experiment.loop.replay import run_open_loop

    return run_open_loop(out=out, seed=seed, figures=figures, **prepare(bag_path, **kw))


def prepare(
    bag_path: str | Path,
    *,
    scan_topic: str = "/scan",
    odom_topic: str = "/odom",
    map_topic: str | None = "/map",
    config: Any = None,
    max_gap_s: float = 0.5,
    on_gap: str = "bridge",
    crop_scan: bool = False,
    colour_intensities: bool = False,
) -> dict:
    """Read and check a bag and put it on the tick: the arguments of
    :func:`~gridbot.experiment.loop.replay.run_open_loop` but ``out``. ``config``:
    ``(ConnectomeConfig, its dict)`` from ``--config``, or None."""
    from gridbot.experiment.loop.replay import resample
    from gridbot.experiment.protocol import anchoring_for
    from gridbot.experiment.sizing import place_cells_for
    from gridbot.export.bag import read_bag
    from gridbot.export.frames import compose, inverse
    from gridbot.world import Maze, Pose

    if not max_gap_s > 0:
        raise ValidationError(f"--max-gap {max_gap_s}: must be > 0 seconds")
    bag = read_bag(bag_path, scan_topic, odom_topic, map_topic)
    sc, od = bag.scans, bag.odometry
    cfg, fov_from = connectome_for(sc.angles_deg, config, crop_scan)
    cfg = anchoring_for(cfg, None, real=True)  # auto: a recorded bag is a real robot's
    angles = (sc.angles_deg + 180.0) % 360.0 - 180.0 if cfg.sensory.full_circle else sc.angles_deg
    moving = float(np.abs(np.diff(od.pose[:, :2], axis=0)).max()) > 1e-3
    use_twist = not (np.abs(od.twist).max() < TWIST_EPS and moving)
    colours = np.full(sc.ranges.shape, -1, np.int8)
    if colour_intensities:
        ok = np.isfinite(sc.intensities) & (sc.intensities >= 0) & (sc.intensities < 127)
        colours[ok] = np.rint(sc.intensities[ok]).astype(np.int8)
    streams = resample(
        sc.stamps,
        sc.ranges,
        colours,
        od.stamps,
        od.twist,
        od.pose,
        use_twist=use_twist,
        max_gap_s=max_gap_s,
        on_gap=on_gap,
    )
    start, start_from = _start_transform(bag)
    map_from_odom = compose(start, inverse(od.pose[0]))
    streams.reference = compose(map_from_odom, streams.reference)
    p0 = streams.reference[0]
    start_pose = (float(start[0]), float(start[1]), float(start[2]))
    if bag.grid is not None:
        g = bag.grid
        maze = Maze.from_grid(
            g.occupied,
            g.resolution,
            g.origin,
            free=g.free,
            name=f"{map_topic}",
            start=Pose(*start_pose),
            source=f"{bag.path}: {map_topic}",
        )
        pool_from = "--config" if cfg.place.n_cells != "auto" else "the bag's map"
        cfg = place_cells_for(cfg, maze)  # place.n_cells: auto, from the bag's map
    else:
        maze = _box_world(streams.reference[:, :2], start_pose)
        pool_from = (f"assumed (no map in the bag): the paper's {cfg.place.pool}"
                     if cfg.place.n_cells == "auto" else "--config")  # fmt: skip
    off = cfg.sensory.wrap_offsets(np.rint(angles))  # as the encoder bins them
    in_fov = (off >= cfg.sensory.offset_min) & (off <= cfg.sensory.offset_max)
    source = {
        "bag": str(bag.path),
        "scan_topic": scan_topic,
        "odom_topic": odom_topic,
        "map_topic": map_topic if bag.grid is not None else None,
        "n_scans": int(sc.stamps.size),
        "n_odometry": int(od.stamps.size),
        "n_rays": int(sc.angles_deg.size),
        "angle_min_deg": float(sc.angles_deg[0]),
        "angle_max_deg": float(sc.angles_deg[-1]),
        "fov_deg": float(cfg.sensory.fov_deg),
        "fov_from": fov_from,
        "rays_outside_fov": int((~in_fov).sum()),
        "range_min": sc.range_min,
        "range_max": sc.range_max,
        "odometry_from": "twist" if use_twist else "pose (differentiated: the twist is zero)",
        "start_from": start_from,
        "start": list(start_pose),
        "first_reference_pose": [float(v) for v in p0],
        "t0_ns": int(streams.t0_ns),
        "colours": "intensities" if colour_intensities else "none",
        "world": maze.name,
        "place_cells": cfg.place.pool,
        "place_cells_from": pool_from,
    }
    return {
        "streams": streams,
        "maze": maze,
        "connectome_config": cfg,
        "ray_angles_deg": angles,
        "scan_range": (sc.range_min, sc.range_max),
        "start": start_pose,
        "scored": bag.grid is not None,
        "scan_hz": _rate_hz(sc.stamps),
        "source": source,
    }


def main(args: argparse.Namespace) -> int:
    from gridbot.experiment.api import check_seed
    from gridbot.experiment.loop.replay import run_open_loop
    from gridbot.experiment.runfolder import folders

    check_seed(args.seed, "--seed")
    if args.force and not args.out:
        raise ValidationError("--force replaces the run in --out DIR; give --out DIR with it")
    inputs = {"BAG": args.bag, "--config": args.config}
    if args.out:  # checked before the bag is read; nothing is made until it is
        folders.check_claim(args.out, force=args.force, inputs=inputs)
    plan = prepare(
        args.bag,
        scan_topic=args.scan_topic,
        odom_topic=args.odom_topic,
        map_topic=args.map_topic or None,
        config=_user_connectome(args.config),
        max_gap_s=args.max_gap,
        on_gap=args.on_gap,
        crop_scan=args.crop_scan,
        colour_intensities=args.colour_intensities,
    )
    if args.out:
        out = folders.claim(args.out, force=args.force, inputs=inputs)
    else:
        out = folders.new_run_folder(args.seed, prefix="bag-seed")
        folders.point_latest(out)
    if plan["source"]["place_cells_from"].startswith("assumed"):
        print(
            f"gridbot map: place.n_cells: auto: {plan['source']['place_cells_from']} place "
            f"cells; give connectome.place.n_cells in --config for a larger world"
        )
    rep = run_open_loop(out=out, seed=args.seed, figures=not args.no_figures, **plan)
    line = f"done: {rep['pc0']} PC0 + {rep['pc1']} PC1, path coverage {rep['path_coverage']:.2f}"
    if rep["scored_against_map"]:
        line += f", map P/R {rep['map_precision']:.2f}/{rep['map_recall']:.2f}"
    b = rep["bridged"]
    print(f"{line}, bridged {b['odometry_ticks']} + {b['scan_ticks']} ticks; see {out}/report.md")
    return 0
