"""The MuJoCo world: a planar robot in a maze, sensing a depth scan, goal colours and
odometry, one 10 ms tick per :meth:`MazeWorld.step`.

    world = MazeWorld(Maze.default(), seed=0)
    obs = world.reset()
    obs = world.step(0.2, 0.1)     # forward speed (m/s), yaw rate (rad/s), robot frame

The observation never contains the true pose; :meth:`MazeWorld.true_pose` is for metrics.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from typing import Any

import mujoco
import numpy as np

from gridbot.constants import TICK_S
from gridbot.errors import SimulationError, WorldError
from gridbot.seeding import derive
from gridbot.world import depth_noise, raycast
from gridbot.world.depth_noise import DepthNoise
from gridbot.world.mjcf import GOAL_GROUP, WALL_GROUP, PhysicsOptions, build_mjcf
from gridbot.world.model import Maze, Pose
from gridbot.world.observation import Observation, ScanConfig, frame_due
from gridbot.world.odometry import NoNoise, OdometryNoise
from gridbot.world.raycast import RayGrid
from gridbot.world.wheels import WheelOdometry, measure


class MazeWorld:
    """A :class:`Maze` simulated in MuJoCo (see the module docstring)."""

    def __init__(
        self,
        maze: Maze,
        seed: int = 0,
        *,
        scan: ScanConfig | None = None,
        odometry: OdometryNoise | None = None,
        physics: PhysicsOptions | None = None,
        depth_noise: DepthNoise | None = None,
    ) -> None:
        self.maze = maze
        self.scan_config = scan or ScanConfig()
        #: the camera's range noise and dropouts (None: the exact scan)
        self.depth_noise = depth_noise
        self._depth_params = depth_noise.params() if depth_noise is not None else np.zeros(0)
        self.odometry_noise = odometry or NoNoise()
        self.physics = physics or PhysicsOptions()
        self.seed = seed
        wheel = isinstance(self.odometry_noise, WheelOdometry)
        #: the wheel model's parameters (empty for the other noise models)
        self._wheel_params = self.odometry_noise.params() if wheel else np.zeros(0)
        self.xml = build_mjcf(maze, self.physics)
        noise = self.odometry_noise
        noise_id = repr(noise) if dataclasses.is_dataclass(noise) else type(noise).__qualname__
        camera_id = "" if depth_noise is None else repr(depth_noise)  # old runs: unchanged
        self.fingerprint = hashlib.sha256(
            (self.xml + repr(self.scan_config) + noise_id + camera_id).encode()
        ).hexdigest()[:16]
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        m.vis.map.znear = 0.01 / m.stat.extent  # 1 cm, absolute (MuJoCo scales by extent)
        m.vis.map.zfar = 50.0 / m.stat.extent
        self._robot_body = m.body("robot").id
        self._robot_geom = m.geom("robot").id
        # geom id -> goal colour id; index -1 (no hit) maps to the appended -1
        lut = np.full(m.ngeom + 1, -1, dtype=np.int64)
        for k, goal in enumerate(maze.goals):
            lut[m.geom(f"goal{k}").id] = goal.colour_id
        self._colour_lut = lut
        self._groups = np.zeros(6, dtype=np.uint8)
        self._groups[[WALL_GROUP, GOAL_GROUP]] = 1
        self._angles = self.scan_config.angles()
        self._angles.setflags(write=False)
        self._local = np.stack([np.cos(self._angles), np.sin(self._angles)], axis=1)
        n = len(self._angles)
        self._vec = np.zeros((n, 3))
        self._pnt = np.zeros(3)
        self._dist = np.zeros(n)
        self._geomid = np.zeros(n, dtype=np.int32)
        self._state_sig = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._renderers: dict[tuple[int, int], Any] = {}
        mujoco.mj_forward(m, self.data)  # the static geoms' poses, for the ray grid
        self._raygrid = RayGrid(m, self.data, self._groups, lut)
        self._ray_id = 0  # rays cast so far (each ray marks the boxes it tested)
        self.reset()

    # -- running --------------------------------------------------------------------
    def reset(self, seed: int | None = None, pose: Pose | None = None) -> Observation:
        """Back to tick 0 at the start pose (or ``pose``). The odometry stream restarts
        from ``seed`` (default: the world's seed), so every reset is reproducible."""
        if seed is not None:
            self.seed = seed
        self.rng = derive(self.seed, "world", "odometry")
        self.camera_rng = derive(self.seed, "world", "camera")
        #: the wheel odometry's state (scale errors, gyro bias, wheel angles, counts)
        self.odometry_state = np.zeros(0)
        if self._wheel_params.size:
            self.odometry_state = self.odometry_noise.initial_state(self.rng)
        self.tick = 0
        self._collisions: list[int] = []
        self.max_penetration = 0.0
        self.clip_count = 0
        self._in_contact = False
        self.place(pose or self.maze.start)
        self._in_contact = self._contact()
        scan, colour = self._frame = self._scan()
        #: the observation of the last reset or step, before any fault wrapper
        self.last_observation = obs = Observation(scan, colour, np.zeros(2), 0)
        return obs

    def place(self, pose: Pose | tuple[float, float, float]) -> None:
        """Put the robot at rest at ``pose`` (for resets, tests and tools; not a sensor)."""
        x, y, heading = pose.as_array() if isinstance(pose, Pose) else pose
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = (x, y, heading)
        mujoco.mj_forward(self.model, self.data)

    def step(self, v: float, omega: float) -> Observation:
        """Advance one tick with command ``(v, omega)`` (robot frame), clipped to limits."""
        v, omega = float(v), float(omega)
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise WorldError(f"MazeWorld.step: command must be finite (got v={v}, omega={omega})")
        r = self.maze.robot
        vc = min(max(v, -r.max_v), r.max_v)
        wc = min(max(omega, -r.max_omega), r.max_omega)
        clipped = vc != v or wc != omega
        if clipped:
            self.clip_count += 1
        m, d = self.model, self.data
        ctrl = d.ctrl
        ctrl[0] = vc  # forward speed (body frame)
        ctrl[1] = 0.0  # no sideways motion
        ctrl[2] = wc
        for _ in range(self.physics.substeps):
            mujoco.mj_step2(m, d)  # actuation, constraints, integration
            mujoco.mj_step1(m, d)  # kinematics and contacts of the new pose
        self.tick += 1
        new = 0
        contact = self._contact()
        if contact and not self._in_contact:
            self._collisions.append(self.tick)
            new = 1
        self._in_contact = contact
        fresh = frame_due(self.tick, self.scan_config.rate_hz)
        if fresh:
            self._frame = self._scan()
        scan, colour = self._frame  # between frames the camera's last frame is held
        heading = d.qpos[2]
        qvel = d.qvel
        v_meas = qvel[0] * math.cos(heading) + qvel[1] * math.sin(heading)
        if self._wheel_params.size:
            odo = measure(self._wheel_params, self.odometry_state, float(v_meas),
                          float(qvel[2]), vc, wc, contact, self.rng)  # fmt: skip
        else:
            odo = self.odometry_noise(float(v_meas), float(qvel[2]), self.rng)
        load = float(d.actuator_force[0])  # the forward drive's force (docs/world.md)
        self.last_observation = obs = Observation(
            scan, colour, np.array(odo), self.tick, new, clipped, new_frame=fresh, load=load
        )
        return obs

    def _contact(self) -> bool:
        """Robot touching a wall now (all contacts involve the robot); tracks penetration."""
        n = self.data.ncon
        if not n:
            return False
        depth = -float(self.data.contact.dist[:n].min())
        if depth > self.max_penetration:
            self.max_penetration = depth
        return True

    def _scan(self) -> tuple[np.ndarray, np.ndarray]:
        q, cfg, n = self.data.qpos, self.scan_config, len(self._local)
        out, colour = np.empty(n), np.empty(n, np.int64)
        raycast.scan(q[0], q[1], q[2], self._local, cfg.range_min, cfg.range_max,
                     self._ray_id, *self._raygrid.args(), out, colour)  # fmt: skip
        self._ray_id += n
        if self._depth_params.size:
            depth_noise.apply(out, colour, self._depth_params, self.camera_rng, cfg.range_min,
                              cfg.range_max)  # fmt: skip
        return out, colour

    def scan_mujoco(self, angles: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The scan by MuJoCo's own ``mj_multiRay`` (the reference the grid caster is
        tested against), along ``angles`` (default: the scan's rays)."""
        a = self._angles if angles is None else np.asarray(angles, dtype=float).reshape(-1)
        a = a + self.data.qpos[2]
        vec = np.zeros((len(a), 3))
        vec[:, 0], vec[:, 1] = np.cos(a), np.sin(a)
        return self._cast(self.data.qpos[0], self.data.qpos[1], vec)

    def _cast(self, x: float, y: float, vec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.scan_config
        pnt = self._pnt
        pnt[0], pnt[1], pnt[2] = x, y, self.physics.scan_height
        n = len(vec)
        dist = self._dist if n == len(self._dist) else np.zeros(n)
        geomid = self._geomid if n == len(self._geomid) else np.zeros(n, dtype=np.int32)
        mujoco.mj_multiRay(
            self.model, self.data, pnt, vec.reshape(-1), self._groups, 1,
            self._robot_body, geomid, dist, None, n, cfg.range_max,
        )  # fmt: skip
        # mj_multiRay's cutoff only prunes geoms by their bounding volume: cap here
        far = (geomid < 0) | (dist > cfg.range_max)
        near = dist < cfg.range_min  # includes -1 (no hit), overridden by far
        scan = np.where(far, np.inf, np.where(near, np.nan, dist))
        colour = self._colour_lut[geomid]
        colour[near | far] = -1
        return scan, colour

    def scan_at(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scan and colour along arbitrary ``angles`` (rad, relative to the heading) from
        the current pose, with the same semantics as :attr:`Observation.scan`."""
        a = np.asarray(angles, dtype=float).reshape(-1) + self.data.qpos[2]
        dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
        cfg = self.scan_config
        out, colour = np.empty(len(a)), np.empty(len(a), np.int64)
        x, y = self.data.qpos[0], self.data.qpos[1]
        grid = self._raygrid.args()
        raycast.cast_dirs(x, y, dirs, cfg.range_min, cfg.range_max, self._ray_id, *grid, out,
                          colour)  # fmt: skip
        self._ray_id += len(a)
        return out, colour

    # -- ground truth and bookkeeping --------------------------------------------------
    def true_pose(self) -> np.ndarray:
        """``(x, y, heading)`` with heading wrapped to [-pi, pi). Metrics only."""
        x, y, h = self.data.qpos
        return np.array([x, y, (h + math.pi) % (2 * math.pi) - math.pi])

    @property
    def ray_angles(self) -> np.ndarray:
        """Ray angles (rad), ascending from -fov/2 to +fov/2, CCW positive (read-only)."""
        return self._angles

    @property
    def in_contact(self) -> bool:
        """The robot touches a wall now (after the last step)."""
        return self._in_contact

    @property
    def collisions(self) -> list[int]:
        """Ticks at which a robot-wall contact began."""
        return list(self._collisions)

    @property
    def unwrapped(self) -> MazeWorld:
        return self

    @property
    def time(self) -> float:
        return self.tick * TICK_S

    # -- checkpoints ----------------------------------------------------------------
    def get_state(self) -> dict:
        """Everything needed to resume bit-identically (plain numbers and arrays)."""
        buf = np.empty(mujoco.mj_stateSize(self.model, self._state_sig))
        mujoco.mj_getState(self.model, self.data, buf, self._state_sig)
        return {
            "world": self.fingerprint,
            "mujoco": buf,
            "tick": self.tick,
            "seed": self.seed,
            "rng": self.rng.bit_generator.state,
            "camera_rng": self.camera_rng.bit_generator.state,
            "collisions": list(self._collisions),
            "in_contact": self._in_contact,
            "max_penetration": self.max_penetration,
            "clip_count": self.clip_count,
            "frame": (self._frame[0].copy(), self._frame[1].copy()),
            "odometry_state": self.odometry_state.copy(),
        }

    def set_state(self, state: dict) -> None:
        """Restore a :meth:`get_state` of a world with the same maze, sensors and noise."""
        if state.get("world") != self.fingerprint:
            raise SimulationError(
                "MazeWorld.set_state: the state comes from a different world (maze, physics, "
                f"scan or odometry model differ: {state.get('world')} != {self.fingerprint})"
            )
        buf = np.asarray(state["mujoco"], dtype=float)
        if buf.shape != (mujoco.mj_stateSize(self.model, self._state_sig),):
            raise SimulationError(
                f"MazeWorld.set_state: state of size {buf.shape} does not fit this world"
            )
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, buf, self._state_sig)
        mujoco.mj_step1(self.model, self.data)
        self.tick = int(state["tick"])
        self.seed = state["seed"]
        self.rng = derive(self.seed, "world", "odometry")
        self.rng.bit_generator.state = state["rng"]
        self.camera_rng = derive(self.seed, "world", "camera")
        if "camera_rng" in state:  # (a state written before the camera noise has none)
            self.camera_rng.bit_generator.state = state["camera_rng"]
        self._collisions = list(state["collisions"])
        self._in_contact = bool(state["in_contact"])
        self.max_penetration = float(state["max_penetration"])
        self.clip_count = int(state["clip_count"])
        scan, colour = state["frame"]
        self._frame = (np.array(scan, dtype=float), np.array(colour, dtype=np.int64))
        odo = np.array(state.get("odometry_state", np.zeros(0)), dtype=float)
        if odo.shape != self.odometry_state.shape:
            raise SimulationError(
                f"MazeWorld.set_state: odometry_state of shape {odo.shape} does not fit this "
                f"world's odometry model (shape {self.odometry_state.shape})"
            )
        self.odometry_state = odo

    # -- pictures ---------------------------------------------------------------------
    def render_rgbd(self, width: int = 320, height: int = 240) -> tuple[np.ndarray, np.ndarray]:
        """RGB ``(h, w, 3)`` uint8 and depth ``(h, w)`` float32 (m along the optical axis)
        from the robot's camera; see :mod:`gridbot.world.render`."""
        from gridbot.world.render import render_rgbd

        return render_rgbd(self, width, height)

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()
