"""``GridbotMaze-v0``: the MuJoCo maze world as a Gymnasium environment.

Observation (``Dict``):

* ``scan``: ``Box(0, inf, (n_rays,), float64)``: the ray scan with LaserScan semantics,
  except that invalid readings (NaN in :class:`~gridbot.world.observation.Observation`:
  too close, vision off, dropped) are reported as ``0.0`` (Gymnasium spaces cannot hold
  NaN); ``+inf`` is still "no return within range_max";
* ``colour``: ``Box(-1, 3, (n_rays,), int64)``: goal colour id per ray, -1 for none;
* ``odometry``: ``Box(-inf, inf, (2,), float64)``: measured (v, omega) with noise.

Action: ``Box([-max_v, -max_omega], [max_v, max_omega], float64)`` (robot frame).
Reward is 0 (the task is mapping, not reward). Never terminates; wrap it in a
``TimeLimit`` if you need episodes. All randomness comes from ``self.np_random``: the
world's odometry seed is drawn from it at each reset, and ``options={"random_start":
True}`` samples a free start pose with it. ``options={"pose": (x, y, heading)}`` starts
there. ``info`` holds ``tick``, ``new_collisions``, ``clipped``, ``vision`` (no ground
truth; use ``env.unwrapped.world.true_pose()`` for metrics).

``make_world`` (optional) wraps the bare world, e.g. ``lambda w: VisionOff(w)``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from gridbot.errors import check_keys
from gridbot.world.model import GOAL_COLOURS, Maze

ENV_ID = "GridbotMaze-v0"


class GridbotMazeEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        maze: Maze | str | Path | None = None,
        render_mode: str | None = None,
        *,
        scan: Any = None,
        odometry: Any = None,
        make_world: Callable[[Any], Any] | None = None,
        render_size: tuple[int, int] = (320, 240),
    ) -> None:
        from gridbot.world.mujoco_world import MazeWorld

        if maze is None:
            maze = Maze.default()
        elif not isinstance(maze, Maze):
            maze = Maze.from_yaml(maze)
        if render_mode not in (None, *self.metadata["render_modes"]):
            from gridbot.errors import ValidationError

            raise ValidationError(
                f"GridbotMazeEnv.render_mode: must be None or 'rgb_array' (got {render_mode!r})"
            )
        self.render_mode = render_mode
        self.render_size = render_size
        self.maze = maze
        base = MazeWorld(maze, seed=0, scan=scan, odometry=odometry)
        self.world = make_world(base) if make_world else base
        n = len(base.ray_angles)
        self.observation_space = spaces.Dict(
            {
                "scan": spaces.Box(0.0, np.inf, (n,), np.float64),
                "colour": spaces.Box(-1, len(GOAL_COLOURS) - 1, (n,), np.int64),
                "odometry": spaces.Box(-np.inf, np.inf, (2,), np.float64),
            }
        )
        r = maze.robot
        self.action_space = spaces.Box(
            np.array([-r.max_v, -r.max_omega]), np.array([r.max_v, r.max_omega]), dtype=np.float64
        )

    def _convert(self, obs) -> tuple[dict, dict]:
        scan = np.where(np.isnan(obs.scan), 0.0, obs.scan)
        o = {"scan": scan, "colour": obs.colour.astype(np.int64), "odometry": obs.odometry}
        info = {
            "tick": obs.tick,
            "new_collisions": obs.new_collisions,
            "clipped": obs.clipped,
            "vision": obs.vision,
            "load": obs.load,  # N, the forward drive's force (docs/world.md, Drive load)
        }
        return o, info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        check_keys("GridbotMazeEnv.reset options", options, ("pose", "random_start"))
        world_seed = int(self.np_random.integers(2**31 - 1))
        pose = options.get("pose")
        if options.get("random_start"):
            from gridbot.world.geometry import sample_free_poses

            clearance = self.maze.robot.radius + 0.05
            pose = tuple(sample_free_poses(self.maze, self.np_random, 1, clearance)[0])
        return self._convert(self.world.reset(world_seed, pose))

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(2)
        obs, info = self._convert(self.world.step(a[0], a[1]))
        return obs, 0.0, False, False, info

    def render(self):
        if self.render_mode == "rgb_array":
            return self.world.render_rgbd(*self.render_size)[0]
        return None

    def close(self) -> None:
        self.world.close()


def register_envs() -> None:
    """Register ``GridbotMaze-v0`` (idempotent; Gymnasium's plugin entry point)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="gridbot.world.gym_env:GridbotMazeEnv")


register_envs()
