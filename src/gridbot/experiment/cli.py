"""``gridbot run``: the paper's experiment end to end (paper §6; docs/experiment.md).

Every run gets a folder that is never overwritten: without ``--out`` a new one under
``runs/`` (``runs/latest`` links to the newest); ``--out DIR`` must be empty or new, and
a DIR that holds anything is refused unless ``--force`` (see
:mod:`gridbot.experiment.folders`).
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--world", help="world file (YAML or ROS map YAML); default: double T-maze")
    parser.add_argument("--config", help="YAML with 'protocol:' and/or 'connectome:' sections")
    parser.add_argument("--seed", type=int, default=1, help="run seed (default: %(default)s)")
    parser.add_argument(
        "--out",
        help="run folder, new or empty (default: a new folder under runs/, linked as runs/latest)",
    )
    parser.add_argument(
        "--force", action="store_true", help="with --out: replace the run already in that folder"
    )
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
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def protocol_and_config(args: argparse.Namespace):
    """The protocol and connectome config that ``args`` ask for (``--quick``,
    ``--config``, ``--odometry-noise``, ``--dead-fov``)."""
    from dataclasses import replace

    import yaml

    from gridbot.errors import ValidationError, check_keys
    from gridbot.experiment.protocol import OdometryNoise, Protocol

    protocol = Protocol.quick() if args.quick else Protocol.paper()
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
    return protocol, connectome_config


def main(args: argparse.Namespace) -> int:
    from gridbot.errors import ValidationError
    from gridbot.experiment import folders
    from gridbot.experiment.report import done_line
    from gridbot.experiment.run import Run
    from gridbot.world import Maze

    if args.resume:
        if args.out or args.force:
            raise ValidationError(
                "--resume DIR continues the run in DIR; leave out --out and --force"
            )
        run = Run.resume(args.resume, progress=not args.no_progress)
        print(f"gridbot run: resuming {args.resume} at robot minute {run.tick * run.dt / 60:.1f}")
        rep = run.execute()
        if rep.get("status") != "complete":
            return 130
        print(done_line(rep, run.out))
        return 0
    if args.force and not args.out:
        raise ValidationError("--force replaces the run in --out DIR; give --out DIR with it")
    protocol, connectome_config = protocol_and_config(args)
    maze = Maze.from_yaml(args.world) if args.world else Maze.default()
    if args.out:  # checked before anything is built or written
        folders.claim(args.out, force=args.force)
    run = Run(args.out or folders.DEFAULT_ROOT, maze, protocol, args.seed, connectome_config,
              progress=not args.no_progress)  # fmt: skip
    if not args.out:  # made only now: a run that cannot be built leaves no empty folder
        run.out = folders.new_run_folder(args.seed)
    out = run.out
    latest = folders.point_latest(out) if not args.out else None
    where = f"{out}" + (f" ({latest} links to it)" if latest else "")
    print(
        f"gridbot run: {protocol.total_seconds / 60:.1f} robot-minutes, seed {args.seed}, "
        f"writing to {where}"
    )
    rep = run.execute()
    if rep.get("status") != "complete":
        return 130
    print(done_line(rep, out))
    return 0
