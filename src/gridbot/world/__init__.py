"""The world: maze description, MuJoCo backend, sensor faults, Gymnasium environment.

    from gridbot.world import Maze, MazeWorld
    world = MazeWorld(Maze.default(), seed=0)
    obs = world.reset()
    obs = world.step(0.2, 0.0)

``MazeWorld`` and the fault wrappers import MuJoCo, so they load on first use.
"""

from __future__ import annotations

import os

# MuJoCo picks its OpenGL backend at import: render offscreen (headless) unless told not to.
os.environ.setdefault("MUJOCO_GL", "egl")

from gridbot.world.model import GOAL_COLOURS, GOAL_RGBA, Goal, Maze, Pose, Robot, Wall  # noqa: E402
from gridbot.world.observation import Observation, ScanConfig  # noqa: E402
from gridbot.world.odometry import Chain, Gaussian, NoNoise, OdometryNoise, Systematic  # noqa: E402

_LAZY = {
    "MazeWorld": "gridbot.world.mujoco_world",
    "PhysicsOptions": "gridbot.world.mjcf",
    "VisionOff": "gridbot.world.faults",
    "SectorLoss": "gridbot.world.faults",
    "RayDropout": "gridbot.world.faults",
    "FrameDrop": "gridbot.world.faults",
    "ScanNoise": "gridbot.world.faults",
    "WorldWrapper": "gridbot.world.faults",
    "GridbotMazeEnv": "gridbot.world.gym_env",
}

__all__ = [
    "GOAL_COLOURS",
    "GOAL_RGBA",
    "Chain",
    "Gaussian",
    "Goal",
    "Maze",
    "NoNoise",
    "Observation",
    "OdometryNoise",
    "Pose",
    "Robot",
    "ScanConfig",
    "Systematic",
    "Wall",
    *_LAZY,
]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'gridbot.world' has no attribute {name!r}")
