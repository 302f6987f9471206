"""What the robot senses each tick, and the depth-scan geometry.

Scan semantics follow ROS ``sensor_msgs/LaserScan``: ``scan[i]`` is the distance (m) from
the scan origin (robot centre, ``scan_height`` above the floor) to the first wall or goal
patch along ray ``i``; ``+inf`` when nothing is hit within ``range_max``; ``NaN`` when the
reading is invalid (closer than ``range_min``, vision off, a dropped ray or frame).
``colour[i]`` is the goal colour id hit by ray ``i`` (0 red, 1 green, 2 blue, 3 yellow,
see :data:`~gridbot.world.model.GOAL_COLOURS`), ``-1`` for a plain wall, no return or an
invalid reading.

Ray angles (rad) ascend from ``-fov/2`` to ``+fov/2`` relative to the heading,
counter-clockwise positive: ray 0 looks furthest to the robot's right, the last ray
furthest to its left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gridbot.constants import MAX_FOV_DEG, TICK_S
from gridbot.errors import ValidationError


@dataclass(frozen=True)
class ScanConfig:
    """The depth scan cut from the RGB-D camera's field of view."""

    fov_deg: float = 58.0
    n_rays: int = 64
    range_min: float = 0.1
    range_max: float = 4.0
    #: frames per second: a new scan when a frame is due, the last one held in between
    #: (100: every 10 ms tick; the paper's RGB-D camera delivers 30)
    rate_hz: float = 100.0

    def __post_init__(self) -> None:
        if not (isinstance(self.n_rays, int) and self.n_rays >= 1):
            raise ValidationError(
                f"ScanConfig.n_rays: must be an integer >= 1 (got {self.n_rays!r})"
            )
        if not 0 < self.fov_deg < MAX_FOV_DEG:
            raise ValidationError(
                f"ScanConfig.fov_deg: must be in (0, {MAX_FOV_DEG:g}) degrees "
                f"(got {self.fov_deg!r})"
            )
        if not (isinstance(self.rate_hz, int | float) and 0 < self.rate_hz <= 1 / TICK_S):
            raise ValidationError(
                f"ScanConfig.rate_hz: must be in (0, {1 / TICK_S:g}] frames per second, at "
                f"most one per tick (got {self.rate_hz!r})"
            )
        if not 0 <= self.range_min < self.range_max < math.inf:
            raise ValidationError(
                "ScanConfig: need 0 <= range_min < range_max < inf "
                f"(got {self.range_min!r}, {self.range_max!r})"
            )

    @property
    def fov(self) -> float:
        return math.radians(self.fov_deg)

    def angles(self) -> np.ndarray:
        """Ray angles (rad), ascending, counter-clockwise positive, relative to heading."""
        if self.n_rays == 1:
            return np.zeros(1)
        return np.linspace(-self.fov / 2, self.fov / 2, self.n_rays)


@dataclass(frozen=True, slots=True)
class Observation:
    """One tick's sensing. The true pose is never part of it (see ``true_pose()``)."""

    scan: np.ndarray  # float64 (n_rays,), LaserScan semantics
    colour: np.ndarray  # int64 (n_rays,), goal colour id or -1
    odometry: np.ndarray  # float64 (2,): measured (v m/s, omega rad/s), noise applied
    tick: int  # ticks since reset (10 ms each)
    new_collisions: int = 0  # contact onsets robot-wall in this tick (0 or 1)
    clipped: bool = False  # the command was clipped to the robot's limits
    vision: bool = True  # False when a wrapper switched vision off
    frame_dropped: bool = False  # True when a wrapper dropped this frame
    new_frame: bool = True  # the camera delivered a new frame this tick (else the last is held)
    #: N, the force the forward drive applies (its servo's effort; a velocity-servoed
    #: motor reports it as its load or current): about 0 at a steady speed, up to the
    #: drive's limit while it pushes against a wall (docs/world.md, *Drive load*)
    load: float = 0.0


def frame_due(tick: int, rate_hz: float) -> bool:
    """Whether tick ``tick`` (>= 1) starts a new camera frame at ``rate_hz``: frame
    ``floor(t * rate * dt)`` changes (every tick at 100 Hz; ticks 4, 7, 10, 14, ... at 30)."""
    f = rate_hz * TICK_S
    return math.floor(tick * f + 1e-9) != math.floor((tick - 1) * f + 1e-9)
