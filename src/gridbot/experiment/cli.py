"""``gridbot run``: the paper's experiment end to end (paper §6, DESIGN.md §5 and §7)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--world", help="world file (YAML or ROS map YAML); default: double T-maze")
    parser.add_argument("--config", help="YAML with 'protocol:' and/or 'connectome:' sections")
    parser.add_argument("--seed", type=int, default=1, help="run seed (default: %(default)s)")
    parser.add_argument("--out", default="runs/latest", help="run folder (default: %(default)s)")
    parser.add_argument("--quick", action="store_true", help="~10 robot-minutes preset for demos")
    parser.add_argument("--resume", metavar="DIR", help="continue the stopped run in DIR")
    parser.add_argument(
        "--odometry-noise",
        type=float,
        default=None,
        metavar="SIGMA",
        help="Gaussian odometry noise: sigma_v = SIGMA m/s, sigma_omega = SIGMA rad/s",
    )
    parser.add_argument(
        "--dead-fov",
        action="store_true",
        help="half of the field of view dead during stages with vision",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress lines")


def main(args: argparse.Namespace) -> int:
    from dataclasses import replace

    import yaml

    from gridbot.errors import ValidationError, check_keys
    from gridbot.experiment.protocol import OdometryNoise, Protocol
    from gridbot.experiment.run import Run
    from gridbot.world import Maze

    if args.resume:
        run = Run.resume(args.resume, progress=not args.no_progress)
        rep = run.execute()
        return 0 if rep.get("status") == "complete" else 130
    protocol = Protocol.quick() if args.quick else Protocol()
    connectome_config = None
    if args.config:
        path = Path(args.config)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ValidationError(f"--config {path}: cannot read ({exc})") from None
        check_keys(str(path), data, ["protocol", "connectome"])
        if "protocol" in data:
            protocol = Protocol.from_dict(data["protocol"], where=f"{path}: protocol")
        if "connectome" in data:
            from gridbot.connectome.config import ConnectomeConfig

            connectome_config = ConnectomeConfig.from_dict(data["connectome"])
    if args.odometry_noise is not None:
        s = float(args.odometry_noise)
        protocol = replace(protocol, odometry=OdometryNoise("gaussian", s, s))
    if args.dead_fov:  # the left half of the view (0 to 29 degrees) in stages with vision
        protocol = replace(
            protocol,
            stages=tuple(
                replace(st, dead_sectors=((0.0, 29.0),)) if st.vision else st
                for st in protocol.stages
            ),
        )
    maze = Maze.from_yaml(args.world) if args.world else Maze.default()
    run = Run(args.out, maze, protocol, args.seed, connectome_config, progress=not args.no_progress)
    print(
        f"gridbot run: {protocol.total_seconds / 60:.0f} robot-minutes, seed {args.seed}, "
        f"writing to {args.out}"
    )
    rep = run.execute()
    if rep.get("status") != "complete":
        return 130
    print(
        f"done: {rep['pc0']} PC0 + {rep['pc1']} PC1, collisions {rep['collisions']}, "
        f"coverage {rep['coverage']:.2f}, map P/R {rep['map_precision']:.2f}/"
        f"{rep['map_recall']:.2f}, {rep['real_time_factor']:.0f}x real time; "
        f"see {Path(args.out) / 'report.md'}"
    )
    return 0
