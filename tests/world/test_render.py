"""Offscreen RGB-D frames agree with the ray scan and show the goal colours."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.world import Pose
from gridbot.world.render import column_angles, depth_to_ranges


@pytest.mark.parametrize(
    "pose",
    [Pose(0.0, 0.35, np.pi / 2), Pose(-2.4, 3.6, np.pi / 2), Pose(0.3, 2.4, 2.5)],
)
def test_depth_centre_row_matches_ray_scan(world, pose):
    world.reset(pose=pose)
    width, height = 160, 121  # odd height: row 60 is exactly the optical axis
    rgb, depth = world.render_rgbd(width, height)
    assert rgb.shape == (height, width, 3) and rgb.dtype == np.uint8
    assert depth.shape == (height, width)
    ranges = depth_to_ranges(depth[height // 2], world.scan_config.fov)
    scan, _ = world.scan_at(column_angles(width, world.scan_config.fov))
    ok = np.isfinite(scan)
    assert ok.sum() > width // 2
    # tolerance 1 mm: float32 depth buffer with znear 1 cm resolves ~1e-6 m at 4 m
    assert np.max(np.abs(ranges[ok] - scan[ok])) < 1e-3


def test_camera_sees_goal_colours(world, maze):
    for goal, pose in zip(
        maze.goals,
        [Pose(-2.4, 3.6, np.pi / 2), Pose(2.4, 3.6, np.pi / 2), Pose(-2.4, 1.3, -np.pi / 2)],
        strict=False,
    ):
        world.reset(pose=pose)
        rgb, _ = world.render_rgbd(64, 48)
        centre = rgb[24, 32].astype(float) / 255
        target = np.array(goal.rgba[:3])
        # lit, not black; hue of the patch: the dominant channel(s) match
        assert centre.max() > 0.3
        assert np.argmax(centre) == np.argmax(target)
        assert np.linalg.norm(centre / centre.max() - target / target.max()) < 0.35


def test_render_size_is_checked(world):
    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match="image size must be within"):
        world.render_rgbd(5000, 10)


def test_record_gif(world, tmp_path):
    from PIL import Image

    from gridbot.world.drive import RandomWalk
    from gridbot.world.render import record

    world.reset()
    n = record(world, RandomWalk(0.3, 1.5, seed=0), 100, tmp_path / "v.gif", every=20)
    assert n == 5
    with Image.open(tmp_path / "v.gif") as im:
        assert im.n_frames == 5 and im.size == (320, 120)
    assert world.tick == 100
