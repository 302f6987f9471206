"""Wheel odometry (world/wheels.py): encoders with scale errors and slip, a gyro with
noise and bias; the same in the compiled world step; checkpointed."""

import math

import numpy as np
import pytest

from gridbot.errors import ValidationError
from gridbot.world import Maze, MazeWorld
from gridbot.world.compiled import CompiledWorld, functions, world_step
from gridbot.world.model import Pose
from gridbot.world.wheels import S_BIAS, S_SCALE_L, S_SCALE_R, S_TRACK, WheelOdometry


def _drive(world, cmds):
    return np.array([world.step(v, w).odometry for v, w in cmds])


def test_encoders_integrate_the_distance_with_the_run_scale_errors(maze):
    w = MazeWorld(maze, seed=5, odometry=WheelOdometry(gyro=False))
    w.reset(pose=Pose(0.0, 0.35, math.pi / 2))
    s = w.odometry_state.copy()
    odo = _drive(w, [(0.1, 0.0)] * 800)  # 0.8 m up the stem, no wall
    true = w.true_pose()
    travelled = math.hypot(true[0] - 0.0, true[1] - 0.35)
    measured = odo[:, 0].sum() * 0.01
    # the encoders read the distance over the nominal radius: true / mean scale, to a count
    expected = travelled / ((s[S_SCALE_L] + s[S_SCALE_R]) / 2)
    assert measured == pytest.approx(expected, abs=3 * 2 * math.pi * 0.033 / 4096)
    assert abs(measured - travelled) > 1e-5  # the scale errors are there
    assert odo[:, 0].std() > 0  # counts quantise each tick's speed
    assert s[S_SCALE_L] != s[S_SCALE_R] and s[S_TRACK] != 1.0


def test_against_a_wall_the_wheels_slip_and_keep_counting(maze):
    w = MazeWorld(maze, seed=1, odometry=WheelOdometry())
    w.reset(pose=Pose(0.0, 0.35, math.pi))  # facing the stem's wall at x = -0.6 (0.5 m)
    odo = _drive(w, [(0.2, 0.0)] * 600)
    assert w.in_contact
    stuck = odo[-200:, 0]  # pushing against the wall: the body does not move
    assert np.abs(w.data.qvel[:2]).max() < 0.01
    assert stuck.mean() == pytest.approx(0.2, rel=0.02)  # the encoders count the command


def test_the_drive_load_tells_a_wall_the_slipping_wheels_do_not(maze):
    """Against a wall the forward drive pushes with its servo's gain times the commanded
    speed (2 kg / 0.03 s x 0.2 m/s = 13.3 N), above the load cell's 5 N; cruising at the
    same speed it pushes with about nothing, and accelerating briefly with less than
    that."""
    w = MazeWorld(maze, seed=1, odometry=WheelOdometry())
    w.reset(pose=Pose(0.0, 0.35, math.pi))  # facing the stem's wall at x = -0.6 (0.5 m)
    loads, touching = [], []
    for k in range(600):
        obs = w.step(min(0.2, 0.01 * k), 0.0)  # a ramp, as the motor trace gives
        loads.append(obs.load)
        touching.append(w.in_contact)
    loads, touching = np.array(loads), np.array(touching)
    assert touching[-200:].all() and not touching[:100].any()
    assert loads[-200:] == pytest.approx(2.0 / 0.03 * 0.2, rel=0.02)
    assert np.abs(loads[:100]).max() < 5.0 <= loads[-200:].min()
    cruise = loads[40:100]
    assert np.abs(cruise).max() < 0.1


def test_gyro_noise_and_bias(maze):
    model = WheelOdometry()
    w = MazeWorld(maze, seed=2, odometry=model)
    w.reset(pose=Pose(0.0, 1.0, 0.0))
    bias0 = w.odometry_state[S_BIAS]
    odo = _drive(w, [(0.0, 0.0)] * 3000)  # standing still: the gyro reads bias + noise
    # one model: the density is the angle random walk N (deg/sqrt(s)); a reading every
    # dt = 10 ms has the rms N / sqrt(dt), and the heading wanders N sqrt(t)
    arw = model.gyro_noise_density_dps * math.pi / 180
    sigma = arw / math.sqrt(0.01)
    assert odo[:, 1].std() == pytest.approx(sigma, rel=0.1)
    turn = (odo[:, 1] - odo[:, 1].mean()).reshape(30, 100).sum(axis=1) * 0.01  # per 1 s
    assert turn.std() == pytest.approx(arw * math.sqrt(1.0), rel=0.35)
    assert odo[:, 1].mean() == pytest.approx(bias0, abs=4 * sigma / math.sqrt(3000) + 1e-5)
    assert bias0 != 0.0
    assert np.abs(odo[:, 0]).max() <= 2 * 2 * math.pi * 0.033 / 4096 / 0.01  # a count's jitter


def test_wheel_poor_heading_comes_from_the_wheels(maze):
    w = MazeWorld(maze, seed=3, odometry=WheelOdometry(gyro=False))
    w.reset(pose=Pose(0.0, 1.5, 0.0))
    s = w.odometry_state.copy()
    odo = _drive(w, [(0.0, 1.0)] * 300)  # turning on the spot
    turned = odo[50:, 1].sum() * 0.01
    true = 250 * 0.01 * 1.0
    # track error and unequal radii scale the turn measured from the wheels
    ratio = s[S_TRACK] * 2 / (s[S_SCALE_L] + s[S_SCALE_R])
    assert turned == pytest.approx(true * ratio, rel=0.01)


def test_bad_parameters_name_the_field():
    with pytest.raises(ValidationError, match="WheelOdometry.track: must be a number > 0"):
        WheelOdometry(track=0.0)
    with pytest.raises(ValidationError, match="WheelOdometry.scale_sigma"):
        WheelOdometry(scale_sigma=float("nan"))


@pytest.mark.parametrize("gyro", [True, False])
def test_compiled_step_and_checkpoint_equal_python(gyro):
    maze = Maze.default()
    model = WheelOdometry(gyro=gyro)
    py, co = MazeWorld(maze, seed=4, odometry=model), MazeWorld(maze, seed=4, odometry=model)
    cw = CompiledWorld(co)
    fns = functions()[:3]
    odo = np.zeros(3)
    rng = np.random.default_rng(0)
    state = None
    for t in range(3000):
        if t % 150 == 0:
            v, om = rng.uniform(0.1, 0.35), rng.uniform(-1.6, 1.6) * (rng.random() < 0.4)
        if t == 1500:
            state = py.get_state()
        obs = py.step(v, om)
        world_step(*fns, *cw.args()[:10], v, om, cw.scan, cw.colour, odo, *cw.camera())
        np.testing.assert_array_equal(odo[:2], obs.odometry, err_msg=str(t))
        assert odo[2] == obs.load, t
    np.testing.assert_array_equal(co.odometry_state, py.odometry_state)
    assert len(py.collisions) >= 2  # slip was exercised
    again = MazeWorld(maze, seed=99, odometry=model)
    again.set_state(state)
    rng = np.random.default_rng(0)
    for t in range(3000):
        if t % 150 == 0:
            v, om = rng.uniform(0.1, 0.35), rng.uniform(-1.6, 1.6) * (rng.random() < 0.4)
        if t >= 1500:
            again.step(v, om)
    np.testing.assert_array_equal(again.odometry_state, py.odometry_state)
    np.testing.assert_array_equal(again.true_pose(), py.true_pose())
