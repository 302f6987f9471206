"""``gridbot world show [FILE] --out PNG [--camera]``: draw a world from above.

Without FILE the default double T-maze is drawn. ``--camera`` also writes the RGB-D
snapshot from the start pose (RGB and depth side by side) to ``--camera-out``
(default: the ``--out`` name with ``_camera`` appended), with the scan drawn on the top view.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", nargs="?", help="world YAML or ROS map YAML (default: double T)")
    parser.add_argument("--out", default="world.png", help="PNG to write (default: %(default)s)")
    parser.add_argument("--camera", action="store_true", help="also an RGB-D snapshot")
    parser.add_argument("--camera-out", help="PNG for the snapshot (default: OUT_camera.png)")
    parser.add_argument("--size", default="480x360", help="camera image WxH (default: %(default)s)")
    parser.add_argument(
        "--pose",
        help="camera pose X,Y,HEADING_DEG instead of the start pose (e.g. -2.4,3.6,90)",
    )
    parser.add_argument(
        "--max-extent", type=float, default=11.0, help="largest world size in m (default: 11)"
    )


def main(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from gridbot.errors import ValidationError
    from gridbot.world.model import Maze, Pose
    from gridbot.world.plot import plot_maze, plot_rgbd, plot_scan

    maze = Maze.from_yaml(args.file, max_extent=args.max_extent) if args.file else Maze.default()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    from gridbot.world.default import DIMENSIONS

    ax = plot_maze(maze, marks=() if args.file else DIMENSIONS)
    if args.camera:
        from gridbot.world.mujoco_world import MazeWorld

        try:
            width, height = (int(x) for x in args.size.lower().split("x"))
        except ValueError:
            raise ValidationError(f"--size: must be WIDTHxHEIGHT (got {args.size!r})") from None
        world = MazeWorld(maze, seed=0)
        pose = None
        if args.pose:
            try:
                x, y, deg = (float(v) for v in args.pose.split(","))
            except ValueError:
                problem = f"--pose: must be X,Y,HEADING_DEG (got {args.pose!r})"
                raise ValidationError(problem) from None
            pose = Pose(x, y, math.radians(deg))
        obs = world.reset(pose=pose)
        plot_scan(world.true_pose(), world.ray_angles, obs.scan, obs.colour, ax=ax)
        rgb, depth = world.render_rgbd(width, height)
        world.close()
        cam_out = Path(args.camera_out) if args.camera_out else out.with_name(
            out.stem + "_camera" + out.suffix
        )  # fmt: skip
        ax_rgb, _ = plot_rgbd(rgb, depth, range_max=world.scan_config.range_max)
        where = f"pose {args.pose}" if args.pose else "the start pose"
        fov = world.scan_config.fov_deg
        ax_rgb.figure.suptitle(f"{maze.name}: camera at {where} ({fov:g} deg FOV)")
        ax_rgb.figure.savefig(cam_out, dpi=120)
        print(f"wrote {cam_out}")
    ax.figure.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # python -m gridbot.world.<module>, independent of gridbot.cli
    import sys

    _parser = argparse.ArgumentParser(prog=f"python -m {__spec__.name}")
    add_arguments(_parser)
    sys.exit(main(_parser.parse_args()))
