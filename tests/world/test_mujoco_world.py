"""The MuJoCo backend: scan semantics, servo, clipping, collisions, odometry, checkpoints."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gridbot.errors import WorldError
from gridbot.world import Gaussian, NoNoise, Observation, Pose, ScanConfig, Systematic
from gridbot.world.drive import RandomWalk
from gridbot.world.mujoco_world import MazeWorld


def test_observation_shapes_and_no_ground_truth(world):
    obs = world.reset()
    assert obs.scan.shape == (64,) and obs.scan.dtype == np.float64
    assert obs.colour.shape == (64,) and np.issubdtype(obs.colour.dtype, np.integer)
    assert obs.odometry.shape == (2,)
    assert obs.tick == 0
    names = {f.name for f in dataclasses.fields(Observation)}
    assert not names & {"pose", "x", "y", "heading", "true_pose", "position"}
    assert world.step(0.0, 0.0).tick == 1


def test_ray_angles_ascend_over_the_fov(world):
    a = world.ray_angles
    assert a.shape == (64,)
    assert a[0] == pytest.approx(-np.radians(29)) and a[-1] == pytest.approx(np.radians(29))
    assert (np.diff(a) > 0).all()
    with pytest.raises(ValueError):
        a[0] = 1.0  # read-only


def test_scan_geometry_at_start(world):
    world.reset()
    # straight up the stem and across the cross bar to its top wall at y = 3.0
    (ahead,), _ = world.scan_at([0.0])
    assert ahead == pytest.approx(3.0 - 0.35, abs=1e-6)
    # the rightmost ray (-29 deg) hits the stem's right wall face x = 0.55
    assert world.reset().scan[0] == pytest.approx(0.55 / np.sin(np.radians(29)), abs=1e-6)
    # ray 0 is on the right: turning left by 90 deg makes it look up the stem
    world.place((0.0, 0.35, np.pi / 2 + np.radians(29)))
    (r0,), _ = world.scan_at([-np.radians(29)])
    assert r0 == pytest.approx(2.65, abs=1e-6)


def test_goal_colours_and_laserscan_semantics(maze):
    world = MazeWorld(maze, scan=ScanConfig(range_min=0.2, range_max=1.5))
    a = np.abs(world.ray_angles)
    # facing the red end wall 1.098 m ahead: rays within atan(0.55 / 1.098) = 26.6 deg hit
    # the patch, the outer ones the side walls
    obs = world.reset(pose=Pose(-2.4, 3.8, np.pi / 2))
    assert (obs.colour[a < np.radians(26.4)] == 0).all()
    assert (obs.colour[a > np.radians(26.8)] == -1).all()
    assert obs.scan[32] == pytest.approx(4.9 - 0.002 - 3.8, abs=1e-3)
    obs = world.reset(pose=Pose(2.4, 1.0, -np.pi / 2))  # facing the yellow end wall
    assert (obs.colour[a < np.radians(26.4)] == 3).all()
    obs = world.reset(pose=Pose(0.0, 0.35, np.pi / 2))  # up the stem: nothing within 1.5 m
    mid = obs.scan[20:44]
    assert np.isposinf(mid).all() and (obs.colour[20:44] == -1).all()
    obs = world.reset(pose=Pose(-0.4, 1.0, np.pi))  # 0.15 m from the left wall face
    assert np.isnan(obs.scan[32]) and obs.colour[32] == -1  # closer than range_min
    world.close()


def test_servo_reaches_commanded_speed(world):
    world.reset(pose=Pose(0.0, 0.35, np.pi / 2))
    for _ in range(100):
        obs = world.step(0.2, 0.0)
    x, y, h = world.true_pose()
    assert obs.odometry[0] == pytest.approx(0.2, abs=1e-3)
    assert x == pytest.approx(0.0, abs=1e-6) and h == pytest.approx(np.pi / 2, abs=1e-6)
    # 1 s at 0.2 m/s minus the servo lag (time constant 0.03 s)
    assert y - 0.35 == pytest.approx(0.2 * (1.0 - 0.03), abs=0.01)
    for _ in range(100):
        obs = world.step(0.0, 1.0)
    assert obs.odometry[1] == pytest.approx(1.0, abs=1e-3)
    turned = (world.true_pose()[2] - h + np.pi) % (2 * np.pi) - np.pi
    assert turned == pytest.approx(1.0 * (1.0 - 0.03), abs=0.02)


def test_robot_does_not_slip_sideways_in_arcs(world):
    """Non-holonomic like a wheeled robot: integrating its own odometry (forward speed and
    turn rate only) along an S-curve ends where the robot is, to within a millimetre."""
    world.reset(pose=Pose(0.0, 0.35, np.pi / 2))
    x, y, h = world.true_pose()
    lateral = 0.0
    for k in range(400):  # 0.8 m of S-curve, |omega| up to 1 rad/s
        obs = world.step(0.2, np.sin(k / 40))
        v, w = obs.odometry[:2]
        x, y, h = x + v * np.cos(h) * 0.01, y + v * np.sin(h) * 0.01, h + w * 0.01
        vel = world.data.qvel[:2]
        hh = world.true_pose()[2]
        lateral = max(lateral, abs(-vel[0] * np.sin(hh) + vel[1] * np.cos(hh)))
    tx, ty, _ = world.true_pose()
    assert np.hypot(tx - x, ty - y) < 1e-3
    assert lateral < 4e-3  # m/s sideways at most (world-frame servos: ~6e-3)


def test_commands_are_clipped_and_reported(world, maze):
    world.reset()
    obs = world.step(5.0, -9.0)
    assert obs.clipped and world.clip_count == 1
    assert not world.step(0.1, 0.1).clipped
    for _ in range(60):
        obs = world.step(5.0, 0.0)
    assert obs.odometry[0] == pytest.approx(maze.robot.max_v, abs=1e-3)
    with pytest.raises(WorldError, match="command must be finite"):
        world.step(float("nan"), 0.0)


def test_collision_onsets_and_penetration(world):
    world.reset(pose=Pose(0.0, 1.0, 0.0))  # facing the stem's right wall, 0.45 m of travel
    ticks = []
    for _ in range(400):
        ticks.append(world.step(0.3, 0.0).new_collisions)
    assert sum(ticks) == 1  # one onset for one sustained push
    onset = world.collisions[0]
    assert ticks[onset - 1] == 1
    # contact when the rim reaches x = 0.55: 0.45 m at 0.3 m/s (+ servo lag), i.e. ~1.5 s
    assert 145 <= onset <= 160
    x = world.true_pose()[0]
    assert 0.45 - 0.01 <= x <= 0.45 + 1e-3
    assert 0 < world.max_penetration <= 0.01
    for _ in range(100):  # back off and hit again: a second onset
        world.step(-0.3, 0.0)
    for _ in range(200):
        world.step(0.3, 0.0)
    assert len(world.collisions) == 2


def test_odometry_noise_models(maze):
    def run(noise, seed=0, n=2000):
        w = MazeWorld(maze, seed=seed, odometry=noise)
        w.reset(pose=Pose(0.0, 0.35, np.pi / 2))
        odo = np.array([w.step(0.05, 0.0).odometry for _ in range(n)])  # 1 m up the stem
        w.close()
        return odo[200:]  # after the servo settled

    clean = run(NoNoise())
    assert clean.std(axis=0) == pytest.approx([0, 0], abs=1e-9)
    noisy = run(Gaussian(0.01, 0.02))
    assert noisy.std(axis=0) == pytest.approx([0.01, 0.02], rel=0.1)
    assert noisy.mean(axis=0) == pytest.approx(clean.mean(axis=0), abs=0.003)
    assert np.array_equal(run(Gaussian(0.01, 0.02)), noisy)  # same seed, same noise
    assert not np.array_equal(run(Gaussian(0.01, 0.02), seed=1), noisy)
    biased = run(Systematic(scale_v=1.1, bias_omega=0.05))
    assert biased == pytest.approx(clean * [1.1, 1.0] + [0, 0.05])
    both = run(Systematic(scale_v=1.1) + Gaussian(0.01, 0.0))
    assert both[:, 0].mean() == pytest.approx(0.055, abs=0.002)


def test_checkpoint_resumes_bit_identically(maze):
    world = MazeWorld(maze, seed=3, odometry=Gaussian(0.01, 0.01))
    driver = RandomWalk(0.3, 1.5, seed=4)
    obs = world.reset()
    for _ in range(700):
        obs = world.step(*driver(obs))
    state = world.get_state()
    rng = np.random.default_rng(0)  # piecewise-constant random commands, some clipped
    cmds = np.repeat(rng.uniform([0.1, -0.6], [0.4, 0.6], size=(30, 2)), 50, axis=0)
    first = [world.step(v, w) for v, w in cmds]
    pose1, coll1, pen1 = world.true_pose(), world.collisions, world.max_penetration

    # a different world object (same noise model), restored from the state
    other = MazeWorld(maze, seed=99, odometry=Gaussian(0.01, 0.01))
    other.set_state(state)
    second = [other.step(v, w) for v, w in cmds]
    for a, b in zip(first, second, strict=True):
        assert np.array_equal(a.scan, b.scan, equal_nan=True)
        assert np.array_equal(a.colour, b.colour)
        assert np.array_equal(a.odometry, b.odometry)
        assert (a.tick, a.new_collisions, a.clipped) == (b.tick, b.new_collisions, b.clipped)
    assert np.array_equal(other.true_pose(), pose1)
    assert other.collisions == coll1 and other.max_penetration == pen1
    assert len(coll1) >= 1  # the random commands did hit something
    world.close()
    other.close()


def test_short_soak_is_clean(maze):
    world = MazeWorld(maze, seed=5)
    driver = RandomWalk(maze.robot.max_v, maze.robot.max_omega, seed=5)
    obs = world.reset()
    poses = np.empty((5000, 3))
    for k in range(5000):
        obs = world.step(*driver(obs))
        poses[k] = world.true_pose()
        assert np.isfinite(obs.odometry).all()
    assert np.isfinite(poses).all()
    assert world.max_penetration <= 0.01
    assert maze.is_free(poses[:, :2], clearance=maze.robot.radius - 0.01).all()
    assert np.ptp(poses[:, 1]) > 1.0  # it went somewhere
    world.close()


def test_state_from_another_world_is_refused(maze):
    from gridbot.errors import SimulationError

    a = MazeWorld(maze)
    b = MazeWorld(maze, odometry=Gaussian(0.01, 0.0))
    with pytest.raises(SimulationError, match="state comes from a different world"):
        b.set_state(a.get_state())
    a.close()
    b.close()
