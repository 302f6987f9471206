"""The MuJoCo world stepped from compiled code: :func:`world_step` is
:meth:`MazeWorld.step <gridbot.world.mujoco_world.MazeWorld.step>` in numba.

MuJoCo's own C functions (``mj_step2``, ``mj_step1``) are called through ctypes
function pointers handed to the compiled function as arguments (so the compiled code
caches across processes), on the world's own ``mjModel`` / ``mjData``; the scan is the
world's grid ray caster (:mod:`gridbot.world.raycast`), compiled into the same call:
the same physics, scan and contacts as the Python path, bit for bit (tested). What numba
cannot read from Python objects it reads from the ``mjData`` struct by address:
``ncon`` and the contact array, at offsets derived from the MuJoCo header layout and
checked against the bindings when a :class:`CompiledWorld` is built.

A :class:`CompiledWorld` holds the arrays; :meth:`CompiledWorld.pull` copies the
Python-side bookkeeping (tick, contact flag, clip count, ...) in, :meth:`push` back out,
so ``MazeWorld.get_state`` stays the one checkpoint of the world.
"""

from __future__ import annotations

import ctypes
import functools
import math
import os

import mujoco
import numpy as np
from numba import njit

from gridbot.constants import TICK_S
from gridbot.errors import SimulationError
from gridbot.world import depth_noise, raycast
from gridbot.world.odometry import Chain, Gaussian, NoNoise, OdometryNoise, Systematic
from gridbot.world.wheels import WheelOdometry, measure

# int64 parameters and state of one world (``CompiledWorld.wi``)
WI_M, WI_D, WI_QPOS, WI_QVEL, WI_CTRL, WI_NCON, WI_ARENA, WI_STRIDE = range(8)
WI_BODY, WI_SUBSTEPS, WI_TICK, WI_IN_CONTACT, WI_CLIPS, WI_NRAY, WI_NODO, WI_RAY = range(8, 16)
WI_FORCE = 16  # mjData.actuator_force: the forward drive's force is its first entry
WI_SIZE = 17
# float64 parameters and state (``CompiledWorld.wf``)
WF_MAX_V, WF_MAX_OMEGA, WF_SCAN_Z, WF_RANGE_MIN, WF_RANGE_MAX, WF_MAX_PEN, WF_FPT = range(7)
WF_SIZE = 7
# odometry noise rows: kind, then parameters (Gaussian: sigma_v, sigma_omega;
# systematic: scale_v, scale_omega, bias_v, bias_omega)
ODO_GAUSSIAN, ODO_SYSTEMATIC = 1, 2

_VP = ctypes.c_void_p


@functools.cache
def functions() -> tuple:
    """``(mj_step1, mj_step2, memcpy, clock_gettime)`` as ctypes function pointers (the
    clock for the loop's optional per-part timing)."""
    path = os.path.join(os.path.dirname(mujoco.__file__), f"libmujoco.so.{mujoco.__version__}")
    lib, libc = ctypes.CDLL(path), ctypes.CDLL(None)
    step = ctypes.CFUNCTYPE(None, _VP, _VP)
    copy = ctypes.CFUNCTYPE(_VP, _VP, _VP, ctypes.c_size_t)
    clock = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int, _VP)
    return (step(("mj_step1", lib)), step(("mj_step2", lib)), copy(("memcpy", libc)),
            clock(("clock_gettime", libc)))  # fmt: skip


def _struct_offsets(data: mujoco.MjData) -> tuple[int, int]:
    """Byte offsets in ``mjData`` of ``ncon`` and of the ``arena`` pointer (the contacts
    are the arena's first entries), from the header's layout: ``ncon`` follows
    ``solver_fwdinv[2]``, ``warning[mjNWARNING]`` (2 ints) and ``timer[mjNTIMER]``
    (a double and an int, padded); ``arena`` is the second pointer after ``energy[2]``."""
    base = data._address
    n_warn = mujoco.mjtWarning.mjNWARNING.value
    n_timer = mujoco.mjtTimer.mjNTIMER.value
    ncon = data.solver_fwdinv.ctypes.data - base + 16 + n_warn * 8 + n_timer * 16
    arena = data.energy.ctypes.data - base + 16 + 8
    return ncon, arena


def odometry_table(noise: OdometryNoise) -> np.ndarray:
    """The noise model as rows ``(kind, p0..p3)`` applied in order (``ValueError`` for a
    model the compiled world does not know: the Python loop serves those)."""
    models = noise.models if isinstance(noise, Chain) else (noise,)
    rows = []
    if isinstance(noise, WheelOdometry):  # measured by wheels.measure, not by the table
        models = ()
    for m in models:
        if type(m) is NoNoise:
            continue
        if type(m) is Gaussian:
            rows.append((ODO_GAUSSIAN, m.sigma_v, m.sigma_omega, 0.0, 0.0))
        elif type(m) is Systematic:
            rows.append((ODO_SYSTEMATIC, m.scale_v, m.scale_omega, m.bias_v, m.bias_omega))
        else:
            raise ValueError(f"no compiled form of odometry model {type(m).__name__}")
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


class CompiledWorld:
    """The arrays :func:`world_step` steps for one :class:`MazeWorld` (see the module)."""

    def __init__(self, world) -> None:
        self.world = world
        m, d = world.model, world.data
        ncon_off, arena_off = _struct_offsets(d)
        self.wi = np.zeros(WI_SIZE, np.int64)
        self.wf = np.zeros(WF_SIZE)
        wi, wf = self.wi, self.wf
        wi[WI_M], wi[WI_D] = m._address, d._address
        wi[WI_QPOS], wi[WI_QVEL], wi[WI_CTRL] = (d.qpos.ctypes.data, d.qvel.ctypes.data,
                                                d.ctrl.ctypes.data)  # fmt: skip
        wi[WI_NCON], wi[WI_ARENA] = d._address + ncon_off, d._address + arena_off
        wi[WI_FORCE] = d.actuator_force.ctypes.data
        wi[WI_BODY], wi[WI_SUBSTEPS] = world._robot_body, world.physics.substeps
        wi[WI_NRAY] = len(world.ray_angles)
        r, cfg = world.maze.robot, world.scan_config
        wf[WF_MAX_V], wf[WF_MAX_OMEGA] = r.max_v, r.max_omega
        wf[WF_SCAN_Z] = world.physics.scan_height
        wf[WF_RANGE_MIN], wf[WF_RANGE_MAX] = cfg.range_min, cfg.range_max
        wf[WF_FPT] = cfg.rate_hz * TICK_S  # camera frames per tick
        self.scan = np.zeros(len(world.ray_angles))  # the camera's current frame
        self.colour = np.zeros(len(world.ray_angles), np.int64)
        self.local = np.ascontiguousarray(world._local)
        self.grid = world._raygrid.args()  # the scan's ray grid (world/raycast.py)
        self.odo = odometry_table(world.odometry_noise)
        wi[WI_NODO] = len(self.odo)
        self.wheel = world._wheel_params  # empty: the table's models instead
        self.cam = world._depth_params  # empty: the exact scan
        self.qbuf = np.zeros(8)  # qpos (3), qvel (3), scratch
        self.ibuf = np.zeros(2, np.int64)
        self.onsets = np.zeros(0, np.int64)  # onset ticks since the last push
        self._check_offsets()
        self.pull()

    def _check_offsets(self) -> None:
        """The struct offsets must read what the bindings report (else refuse)."""
        d = self.world.data
        n = ctypes.c_int32.from_address(int(self.wi[WI_NCON])).value
        arena = ctypes.c_void_p.from_address(int(self.wi[WI_ARENA])).value
        stride = int(d.contact.dist.strides[0]) if d.ncon else _contact_stride(self.world)
        self.wi[WI_STRIDE] = stride
        if n != d.ncon or (d.ncon and arena != d.contact.dist.ctypes.data):
            raise SimulationError(
                f"CompiledWorld: mjData layout of MuJoCo {mujoco.__version__} is not the "
                "one this code reads (ncon / contact offsets); run with the Python loop"
            )

    def pull(self) -> None:
        """Python world -> arrays (after a reset or ``set_state``)."""
        w, wi = self.world, self.wi
        wi[WI_TICK], wi[WI_IN_CONTACT], wi[WI_CLIPS] = w.tick, int(w._in_contact), w.clip_count
        self.wf[WF_MAX_PEN] = w.max_penetration
        self.rng = w.rng  # set_state and reset make a new generator
        self.camera_rng = w.camera_rng
        self.odo_state = w.odometry_state  # shared: the world checkpoints it
        wi[WI_RAY] = w._ray_id
        self.scan[:], self.colour[:] = w._frame

    def push(self, onsets: np.ndarray) -> None:
        """Arrays -> Python world; ``onsets`` are the contact-onset ticks stepped since."""
        w, wi = self.world, self.wi
        w.tick, w._in_contact, w.clip_count = (
            int(wi[WI_TICK]),
            bool(wi[WI_IN_CONTACT]),
            int(wi[WI_CLIPS]),
        )
        w.max_penetration = float(self.wf[WF_MAX_PEN])
        w._collisions.extend(int(t) for t in onsets)
        w._frame = (self.scan.copy(), self.colour.copy())
        w._ray_id = int(wi[WI_RAY])

    def args(self) -> tuple:
        """The arguments of :func:`world_step` after the function pointers: the first
        ten, then (after the command) the frame arrays ``scan`` and ``colour`` (then, after
        the odometry buffer, :meth:`camera`)."""
        return (self.wi, self.wf, self.local, self.grid, self.odo, self.wheel,
                self.odo_state, self.rng, self.qbuf, self.ibuf, self.scan,
                self.colour)  # fmt: skip

    def camera(self) -> tuple:
        """The last two arguments of :func:`world_step`: the camera noise's parameters
        (empty: none) and its generator."""
        return self.cam, self.camera_rng


def _contact_stride(world) -> int:
    """``sizeof(mjContact)``: read off a contact made on a scratch copy of the data."""
    m = world.model
    d = mujoco.MjData(m)
    box = next(g for g in range(m.ngeom) if m.geom_contype[g] == 1)
    d.qpos[:2] = m.geom_pos[box][:2]
    mujoco.mj_forward(m, d)
    if d.ncon == 0:  # pragma: no cover - a world always has a wall
        raise SimulationError("CompiledWorld: could not make a contact to size mjContact")
    return int(d.contact.dist.strides[0])


@njit(cache=True, nogil=True)
def world_step(s1, s2, mc, wi, wf, local, grid, odo, wheel, wstate, rng, q, ib, v, omega, scan,
               colour, odometry, cam, crng):  # fmt: skip  # pragma: no cover
    """One tick of :meth:`MazeWorld.step`: writes ``scan``, ``colour`` and ``odometry``
    (measured v, omega, and the forward drive's load in newtons); returns ``1`` for a
    contact onset + ``2`` if the command was clipped + ``4`` if the camera delivered a
    new frame + ``8`` while touching a wall."""
    vm, wm = wf[WF_MAX_V], wf[WF_MAX_OMEGA]
    vc = min(max(v, -vm), vm)
    wc = min(max(omega, -wm), wm)
    flags = 0
    if vc != v or wc != omega:
        wi[WI_CLIPS] += 1
        flags = 2
    q[0], q[1], q[2] = vc, 0.0, wc
    mc(wi[WI_CTRL], q.ctypes.data, 24)
    for _ in range(wi[WI_SUBSTEPS]):
        s2(wi[WI_M], wi[WI_D])
        s1(wi[WI_M], wi[WI_D])
    wi[WI_TICK] += 1
    # contacts (every contact involves the robot): onset and penetration
    ib[0] = 0
    mc(ib.ctypes.data, wi[WI_NCON], 4)  # an int32 into the low half (little-endian)
    n = ib[0]
    contact = n > 0
    if contact:
        mc(ib.ctypes.data, wi[WI_ARENA], 8)
        base = ib[0]
        lo = np.inf
        for k in range(n):
            mc(q.ctypes.data + 48, base + k * wi[WI_STRIDE], 8)
            lo = min(lo, q[6])
        if -lo > wf[WF_MAX_PEN]:
            wf[WF_MAX_PEN] = -lo
        if not wi[WI_IN_CONTACT]:
            flags += 1
    wi[WI_IN_CONTACT] = 1 if contact else 0
    if contact:
        flags += 8
    mc(q.ctypes.data, wi[WI_QPOS], 24)
    mc(q.ctypes.data + 24, wi[WI_QVEL], 24)
    mc(q.ctypes.data + 56, wi[WI_FORCE], 8)  # the forward drive's force (Observation.load)
    fpt, t = wf[WF_FPT], wi[WI_TICK]
    if math.floor(t * fpt + 1e-9) != math.floor((t - 1) * fpt + 1e-9):  # frame_due
        gp, ptr, idx, centre, au, av, half, col, stamp = grid
        raycast.scan(q[0], q[1], q[2], local, wf[WF_RANGE_MIN], wf[WF_RANGE_MAX], wi[WI_RAY],
                     gp, ptr, idx, centre, au, av, half, col, stamp, scan, colour)  # fmt: skip
        wi[WI_RAY] += local.shape[0]
        if cam.size:  # the camera's range noise and dropouts (world/depth_noise.py)
            depth_noise.apply(scan, colour, cam, crng, wf[WF_RANGE_MIN], wf[WF_RANGE_MAX])
        flags += 4
    # odometry: the body's forward speed and yaw rate, through the noise model
    om = q[5]
    vv = q[3] * math.cos(q[2]) + q[4] * math.sin(q[2])
    if wheel.size:
        vv, om = measure(wheel, wstate, vv, om, vc, wc, contact, rng)
    for k in range(odo.shape[0]):
        if odo[k, 0] == ODO_GAUSSIAN:
            n0 = rng.standard_normal()
            n1 = rng.standard_normal()
            vv = vv + odo[k, 1] * n0
            om = om + odo[k, 2] * n1
        else:
            vv = odo[k, 1] * vv + odo[k, 3]
            om = odo[k, 2] * om + odo[k, 4]
    odometry[0], odometry[1], odometry[2] = vv, om, q[7]
    return flags
