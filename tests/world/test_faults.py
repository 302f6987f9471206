"""Sensor-fault wrappers: semantics, seeds, run-time switching, composition, state."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.errors import ValidationError
from gridbot.world import Pose
from gridbot.world.faults import (
    FrameDrop,
    RayDropout,
    ScanNoise,
    SectorLoss,
    VisionOff,
    find,
)
from gridbot.world.mujoco_world import MazeWorld

FACING_RED = Pose(-2.4, 3.8, np.pi / 2)


def _drive(w, n=50):
    return [w.step(0.1, 0.3 * np.sin(k / 10)) for k in range(n)]


def test_vision_off_switches_at_run_time(world):
    blind = VisionOff(world, enabled=False)
    obs = blind.reset(pose=FACING_RED)
    assert np.isfinite(obs.scan).all() and obs.vision
    blind.enabled = True
    obs = blind.step(0.0, 0.0)
    assert np.isnan(obs.scan).all() and (obs.colour == -1).all() and not obs.vision
    assert np.isfinite(obs.odometry).all()  # odometry is not vision
    assert blind.true_pose() == pytest.approx(world.true_pose())  # passes through
    assert blind.ray_angles is world.ray_angles


def test_sector_loss(world):
    lossy = SectorLoss(world, sectors=[(-0.1, 0.1), (0.4, 1.0)])
    obs = lossy.reset(pose=FACING_RED)
    a = world.ray_angles
    dead = ((a >= -0.1) & (a <= 0.1)) | (a >= 0.4)
    assert np.isnan(obs.scan[dead]).all() and (obs.colour[dead] == -1).all()
    assert np.isfinite(obs.scan[~dead]).all()
    with pytest.raises(ValidationError, match=r"sectors\[0\]: need finite a0 <= a1"):
        SectorLoss(world, sectors=[(0.5, 0.1)])


def test_ray_dropout_rate_and_seed(maze):
    def run(seed):
        w = RayDropout(MazeWorld(maze), p=0.2, seed=seed)
        w.reset(pose=FACING_RED)
        return np.array([np.isnan(o.scan) for o in _drive(w, 200)])

    lost = run(7)
    assert lost.mean() == pytest.approx(0.2, abs=0.02)
    assert np.array_equal(run(7), lost)
    assert not np.array_equal(run(8), lost)
    with pytest.raises(ValidationError, match=r"RayDropout\.p: must be a probability"):
        RayDropout(MazeWorld(maze), p=1.5)


@pytest.mark.parametrize("mode", ["repeat", "none"])
def test_frame_drop(world, mode):
    w = FrameDrop(world, p=0.3, seed=1, mode=mode)
    w.reset(pose=Pose(0.0, 0.35, np.pi / 2))
    obs = _drive(w, 300)
    dropped = np.array([o.frame_dropped for o in obs])
    assert dropped.mean() == pytest.approx(0.3, abs=0.08)
    for prev, o in zip(obs, obs[1:], strict=False):
        if not o.frame_dropped:
            continue
        if mode == "none":
            assert np.isnan(o.scan).all()
        else:
            last = prev  # the last delivered frame is repeated
            assert np.array_equal(o.scan, last.scan, equal_nan=True)
    assert np.isfinite(np.array([o.odometry for o in obs])).all()


def test_scan_noise(world):
    clean = world.reset(pose=FACING_RED).scan
    noisy_world = ScanNoise(world, sigma=0.01, seed=3)
    noisy = np.array([noisy_world.reset(pose=FACING_RED, seed=s).scan for s in range(200)])
    err = noisy - clean
    assert err.std() == pytest.approx(0.01, rel=0.1)
    assert abs(err.mean()) < 0.001


def test_wrappers_compose_and_checkpoint(maze):
    base = MazeWorld(maze, seed=2)
    w = ScanNoise(FrameDrop(RayDropout(VisionOff(base, enabled=False), 0.1, 4), 0.2, 5), 0.01, 6)
    assert find(w, VisionOff).world is base and w.unwrapped is base
    w.reset()
    _drive(w, 100)
    state = w.get_state()
    a = _drive(w, 100)
    w.set_state(state)
    b = _drive(w, 100)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.scan, y.scan, equal_nan=True)
        assert np.array_equal(x.colour, y.colour) and x.frame_dropped == y.frame_dropped
    find(w, VisionOff).enabled = True
    assert np.isnan(w.step(0.0, 0.0).scan).all()
    with pytest.raises(ValidationError, match="no SectorLoss in this world stack"):
        find(w, SectorLoss)
