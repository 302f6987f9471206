"""GridbotMaze-v0: Gymnasium's env checker and same-seed rollouts tick by tick."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from gridbot.errors import ValidationError
from gridbot.world import Gaussian
from gridbot.world.faults import VisionOff
from gridbot.world.gym_env import ENV_ID, GridbotMazeEnv, register_envs


@pytest.fixture(scope="module", autouse=True)
def registered():
    register_envs()
    register_envs()  # idempotent


def test_check_env():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    with pytest.warns(UserWarning):  # Gymnasium advises normalised / finite Boxes
        check_env(env.unwrapped)
    frame = env.unwrapped.render()
    assert frame.shape == (240, 320, 3)
    env.close()


def _rollout(seed, n=300, **kwargs):
    env = gym.make(ENV_ID, odometry=Gaussian(0.01, 0.02), **kwargs)
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed, options={"random_start": True})
    out = [(obs, 0.0, info)]
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated and not truncated
        out.append((obs, reward, info))
    pose = env.unwrapped.world.true_pose()
    env.close()
    return out, pose


def test_same_seed_rollouts_are_identical():
    a, pose_a = _rollout(11)
    b, pose_b = _rollout(11)
    for (oa, ra, ia), (ob, rb, ib) in zip(a, b, strict=True):
        for key in ("scan", "colour", "odometry"):
            assert np.array_equal(oa[key], ob[key])
        assert ra == rb and ia == ib
    assert np.array_equal(pose_a, pose_b)
    c, pose_c = _rollout(12)
    assert not np.array_equal(pose_a, pose_c)


def test_observations_are_in_their_spaces():
    env = gym.make(ENV_ID, make_world=lambda w: VisionOff(w))
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert (obs["scan"] == 0.0).all() and (obs["colour"] == -1).all()  # NaN -> 0.0
    assert info["vision"] is False and info["load"] == 0.0  # standing: the drive is idle
    with pytest.raises(ValidationError, match="unknown key 'random_strat'"):
        env.reset(options={"random_strat": True})
    env.close()


def test_reset_pose_option_and_render_mode_check():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=1, options={"pose": (-2.4, 3.8, np.pi / 2)})
    assert info["tick"] == 0
    assert env.unwrapped.world.true_pose() == pytest.approx([-2.4, 3.8, np.pi / 2])
    assert (obs["colour"][28:36] == 0).all()  # facing the red goal
    env.close()
    with pytest.raises(ValidationError, match="render_mode: must be None or 'rgb_array'"):
        GridbotMazeEnv(render_mode="human")  # (gym.make would wrap it in HumanRendering)
