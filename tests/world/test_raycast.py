"""The grid ray caster (world/raycast.py) is MuJoCo's mj_multiRay on the same boxes:
distances to ~1e-12 m, the same inf / NaN readings and goal colours, for the shipped
maze and for a world of many small, diagonal boxes (a SLAM map's pillars)."""

import math

import numpy as np
import pytest

from gridbot.world import Maze, MazeWorld
from gridbot.world.geometry import sample_free_poses
from gridbot.world.model import Pose, Wall


def _pillar_world() -> Maze:
    """A 5 m square room with 60 small pillars, some of them rotated."""
    rng = np.random.default_rng(3)
    walls = [Wall((0, 0), (5, 0)), Wall((5, 0), (5, 5)), Wall((5, 5), (0, 5)), Wall((0, 5), (0, 0))]
    for k in range(60):
        x, y = rng.uniform(0.6, 4.4, 2)
        a = rng.uniform(0, math.pi) if k % 2 else 0.0
        d = 0.08 * np.array([math.cos(a), math.sin(a)])
        walls.append(Wall(tuple(np.array([x, y]) - d), tuple(np.array([x, y]) + d), 0.06))
    return Maze(walls=tuple(walls), start=Pose(0.3, 0.3), name="pillars")


@pytest.mark.parametrize("maze", [Maze.default(), _pillar_world()], ids=["default", "pillars"])
def test_grid_caster_equals_mj_multiray(maze):
    world = MazeWorld(maze, seed=0)
    poses = sample_free_poses(maze, np.random.default_rng(1), 300, 0.11)
    hits = 0
    for p in poses:
        world.place(tuple(p))
        a, ca = world._scan()
        b, cb = world.scan_mujoco()
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        np.testing.assert_array_equal(np.isinf(a), np.isinf(b))
        fin = np.isfinite(a)
        np.testing.assert_allclose(a[fin], b[fin], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(ca, cb)
        hits += fin.sum()
    assert hits > 0.5 * len(poses) * len(world.ray_angles)  # the rays did hit walls
    world.close()
