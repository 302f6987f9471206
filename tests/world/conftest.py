"""Fixtures for the world tests. MuJoCo renders offscreen (EGL) in tests."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from gridbot.world import Maze  # noqa: E402


@pytest.fixture(scope="session")
def maze() -> Maze:
    return Maze.default()


@pytest.fixture
def world(maze):
    from gridbot.world.mujoco_world import MazeWorld

    w = MazeWorld(maze, seed=0)
    yield w
    w.close()
