"""The MuJoCo ray scan against an independent numpy ray caster (tests/world/oracle.py)."""

from __future__ import annotations

import numpy as np

from gridbot.world import Pose
from gridbot.world.geometry import sample_free_poses

from .oracle import cast


def test_scan_matches_oracle_within_1mm(maze, world):
    rng = np.random.default_rng(2024)
    poses = sample_free_poses(maze, rng, 40, clearance=maze.robot.radius + 0.01)
    cfg = world.scan_config
    mj, mj_colour, ref, ref_colour = [], [], [], []
    for x, y, h in poses:
        obs = world.reset(pose=Pose(x, y, h))
        a = h + world.ray_angles
        origins = np.tile([x, y], (len(a), 1))
        d, c = cast(maze, origins, np.stack([np.cos(a), np.sin(a)], axis=1))
        mj.append(obs.scan)
        mj_colour.append(obs.colour)
        ref.append(d)
        ref_colour.append(c)
    mj, ref = np.concatenate(mj), np.concatenate(ref)
    mj_colour, ref_colour = np.concatenate(mj_colour), np.concatenate(ref_colour)
    assert len(mj) >= 1000
    # the same LaserScan semantics applied to the oracle's raw distances
    expected = np.where(ref > cfg.range_max, np.inf, np.where(ref < cfg.range_min, np.nan, ref))
    edge = np.abs(ref - cfg.range_max) < 1e-3  # either side of range_max is fine
    finite = np.isfinite(expected) & ~edge
    assert finite.sum() > 800
    assert np.max(np.abs(mj[finite] - expected[finite])) < 1e-3
    assert np.array_equal(np.isposinf(mj[~edge]), np.isposinf(expected[~edge]))
    assert np.array_equal(np.isnan(mj), np.isnan(expected))
    assert np.array_equal(mj_colour[finite], ref_colour[finite])
    assert (ref_colour[finite] >= 0).sum() > 20  # some rays did see goal patches
