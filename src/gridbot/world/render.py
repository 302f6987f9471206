"""Offscreen RGB-D frames from the robot's camera (pictures and videos, not the loop).

The camera sits at the scan origin and looks along the heading. Its horizontal field of
view is the scan's (``ScanConfig.fov_deg``, 58 deg by default); the vertical one follows
from the image's aspect ratio. Column ``j`` looks at angle
``atan((1 - 2 (j + 0.5) / width) * tan(fov / 2))`` from the heading (counter-clockwise
positive, so column 0 is the robot's left). Depth is MuJoCo's linearised depth buffer:
metres along the optical axis; ``depth / cos(angle)`` is the distance along the ray.

Shadows are off; the robot's own geoms (group 2) are hidden from the camera.
"""

from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from gridbot.errors import ValidationError  # noqa: E402
from gridbot.world.mjcf import FLOOR_GROUP, ROBOT_GROUP  # noqa: E402


def column_angles(width: int, fov: float) -> np.ndarray:
    """Angle (rad, CCW from the heading) of each pixel column's centre."""
    x = 1.0 - 2.0 * (np.arange(width) + 0.5) / width
    return np.arctan(x * math.tan(fov / 2))


def vertical_fov_deg(width: int, height: int, fov: float) -> float:
    return math.degrees(2 * math.atan(math.tan(fov / 2) * height / width))


def _renderer(world, width: int, height: int):
    key = (width, height)
    if key not in world._renderers:
        offw, offh = world.model.vis.global_.offwidth, world.model.vis.global_.offheight
        if width > offw or height > offh or width < 1 or height < 1:
            raise ValidationError(
                f"render_rgbd: image size must be within 1..{offw} x 1..{offh} "
                f"(got {width} x {height})"
            )
        r = mujoco.Renderer(world.model, height=height, width=width)
        world._renderers[key] = r
    return world._renderers[key]


def render_rgbd(world, width: int = 320, height: int = 240) -> tuple[np.ndarray, np.ndarray]:
    """RGB ``(height, width, 3)`` uint8 and depth ``(height, width)`` float32 (m)."""
    r = _renderer(world, width, height)
    m = world.model
    cam = m.camera("rgbd").id
    m.cam_fovy[cam] = vertical_fov_deg(width, height, world.scan_config.fov)
    opt = mujoco.MjvOption()
    opt.geomgroup[ROBOT_GROUP] = 0
    opt.geomgroup[FLOOR_GROUP] = 1
    r.update_scene(world.data, camera=cam, scene_option=opt)
    r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
    r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
    rgb = r.render().copy()
    r.enable_depth_rendering()
    r.update_scene(world.data, camera=cam, scene_option=opt)
    depth = r.render().astype(np.float32)
    r.disable_depth_rendering()
    return rgb, depth


def depth_to_ranges(depth_row: np.ndarray, fov: float) -> np.ndarray:
    """Distances along each column's ray from one depth-image row (optical-axis metres)."""
    return depth_row / np.cos(column_angles(len(depth_row), fov))


def record(world, driver, n_ticks: int, path, *, every: int = 10, width: int = 160,
           height: int = 120, fps: int = 10) -> int:  # fmt: skip
    """Drive ``n_ticks`` ticks with ``driver(obs) -> (v, omega)`` and save every
    ``every``-th camera frame as an animated GIF (RGB left, depth right). Returns the
    number of frames. The world is stepped from its current state, not reset."""
    from PIL import Image

    if every < 1 or n_ticks < 1:
        raise ValidationError(f"record: need n_ticks >= 1 and every >= 1 (got {n_ticks}, {every})")
    range_max = world.unwrapped.scan_config.range_max
    frames = []
    obs = None
    for k in range(n_ticks):
        obs = world.step(*driver(obs)) if obs is not None else world.step(0.0, 0.0)
        if k % every == 0:
            rgb, depth = render_rgbd(world.unwrapped, width, height)
            grey = (255 * (1 - np.clip(depth, 0, range_max) / range_max)).astype(np.uint8)
            frames.append(Image.fromarray(np.hstack([rgb, np.repeat(grey[..., None], 3, 2)])))
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=1000 // fps, loop=0)
    return len(frames)
