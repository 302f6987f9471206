"""The compiled world step (MuJoCo's C functions called from numba) is MazeWorld.step:
the same pose, scan, colours, odometry, drive load and contact onsets, tick by tick."""

import numpy as np
import pytest

from gridbot.world import Gaussian, Maze, MazeWorld, ScanConfig
from gridbot.world.compiled import CompiledWorld, functions, world_step
from gridbot.world.depth_noise import DepthNoise


@pytest.mark.parametrize("rate_hz, noise, camera", [
    (100.0, None, None),
    (30.0, Gaussian(0.02, 0.05), None),
    (100.0, Gaussian(0.02, 0.05), DepthNoise(dropout=0.05)),
])  # fmt: skip
def test_compiled_step_equals_python_step(rate_hz, noise, camera):
    maze = Maze.default()
    scan = ScanConfig(rate_hz=rate_hz)
    py = MazeWorld(maze, seed=4, scan=scan, odometry=noise, depth_noise=camera)
    co = MazeWorld(maze, seed=4, scan=scan, odometry=noise, depth_noise=camera)
    cw = CompiledWorld(co)
    fns = functions()[:3]  # mj_step1, mj_step2, memcpy
    n = len(co.ray_angles)
    out_scan, out_colour, odo = np.zeros(n), np.zeros(n, np.int64), np.zeros(3)
    rng = np.random.default_rng(0)
    onsets = frames = loaded = 0
    last = None
    for t in range(4000):
        if t % 150 == 0:  # long straight pushes reach the walls
            v, w = rng.uniform(0.1, 0.35), rng.uniform(-1.6, 1.6) * (rng.random() < 0.4)
        obs = py.step(v, w)
        flags = world_step(*fns, *cw.args()[:10], v, w, cw.scan, cw.colour, odo, *cw.camera())
        out_scan[:], out_colour[:] = cw.scan, cw.colour
        np.testing.assert_array_equal(out_scan, obs.scan, err_msg=str(t))
        np.testing.assert_array_equal(out_colour, obs.colour, err_msg=str(t))
        np.testing.assert_array_equal(odo[:2], obs.odometry, err_msg=str(t))
        assert odo[2] == obs.load, t
        loaded += obs.load >= 5.0
        assert flags & 1 == obs.new_collisions, t
        assert bool(flags & 2) == obs.clipped, t
        np.testing.assert_array_equal(co.data.qpos, py.data.qpos)
        onsets += obs.new_collisions
        frames += last is None or not np.array_equal(obs.scan, last, equal_nan=True)
        last = obs.scan
    assert onsets >= 3 and loaded > 0  # contacts and pushes were exercised
    assert cw.wi[10] == py.tick and cw.wi[12] == py.clip_count  # tick, clip count
    cw.push(np.zeros(0, np.int64))
    assert co.max_penetration == py.max_penetration > 0
    expected = 4000 * rate_hz / 100
    assert 0.8 * expected <= frames <= expected + 1  # a new scan only when a frame is due
