"""MJCF (MuJoCo XML) generated from a :class:`~gridbot.world.model.Maze`.

Walls are static boxes in the world body (geom group 0, ``contype=1, conaffinity=0`` so
walls never collide with each other); goal patches are thin boxes on the wall faces
(group 1, same collision bits: touching a goal patch is touching a wall). The robot is
a body with three joints (slide x, slide y, hinge z) and a cylinder of the robot's
radius (group 2, ``contype=0, conaffinity=1``), driven by three velocity servos on the
joints. The floor is visual only (group 3). Gravity is off (the motion is planar) and
contacts are frictionless (``condim=1``): the robot slides along walls.

The RGB-D camera ``rgbd`` sits at the scan origin looking along the robot's heading
(+x of the robot body); image columns run from the robot's left to its right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from gridbot.constants import TICK_S
from gridbot.world.model import Maze

#: Geom groups (the ray scan sees groups 0 and 1; the camera hides group 2).
WALL_GROUP, GOAL_GROUP, ROBOT_GROUP, FLOOR_GROUP = 0, 1, 2, 3

#: Goal patch thickness (m); the patch lies wholly in front of its wall face.
PATCH_THICKNESS = 0.002


@dataclass(frozen=True)
class PhysicsOptions:
    """Physics and sensor-mount settings (the defaults meet the benchmark targets)."""

    timestep: float = TICK_S  # s of physics per mj_step
    substeps: int = 1  # mj_step calls per tick: timestep * substeps must be TICK_S
    servo_time_constant: float = 0.03  # s, velocity servo response (kv = mass / tau)
    #: s, the lateral (body-frame y) servo that holds the sideways velocity at zero: the
    #: robot is non-holonomic like a differential drive; with the old world-frame x/y
    #: servos the velocity lagged the heading in arcs and slipped sideways (docs/world.md)
    lateral_time_constant: float = 0.002
    max_force: float = 20.0  # N, per slide servo (bounds the push into a wall)
    max_torque: float = 1.0  # N m, yaw servo
    solref: tuple[float, float] = (0.02, 1.0)  # contact time constant (s), damping ratio
    solimp: tuple[float, float, float] = (0.99, 0.999, 0.001)  # contact impedance
    contact_margin: float = 0.0  # m: contact distance margin (0: contacts at touch)
    scan_height: float = 0.1  # m above the floor: ray scan origin and camera height

    def __post_init__(self) -> None:
        from gridbot.errors import ValidationError

        if abs(self.timestep * self.substeps - TICK_S) > 1e-12:
            raise ValidationError(
                f"PhysicsOptions: timestep * substeps must be {TICK_S} s (one tick) "
                f"(got {self.timestep} * {self.substeps})"
            )


def _f(*xs: float) -> str:
    return " ".join(f"{x:.9g}" for x in xs)


def build_mjcf(maze: Maze, options: PhysicsOptions | None = None) -> str:
    """The MJCF text for ``maze`` with the robot at the origin (set qpos for the start)."""
    o = options or PhysicsOptions()
    r = maze.robot
    xmin, ymin, xmax, ymax = maze.bounds()
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    half = max(xmax - xmin, ymax - ymin) / 2 + 1.0
    inertia_z = 0.5 * r.mass * r.radius**2
    kv = r.mass / o.servo_time_constant
    kv_lat = r.mass / o.lateral_time_constant
    kv_yaw = inertia_z / o.servo_time_constant
    force = _f(-o.max_force, o.max_force)
    contact = (
        f'solref="{_f(*o.solref)}" solimp="{_f(*o.solimp)}" '
        f'margin="{o.contact_margin:.9g}" gap="{o.contact_margin:.9g}"'
    )
    lines = [
        f"<mujoco model={quoteattr(maze.name)}>",
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{o.timestep:.9g}" integrator="implicitfast" '
        'cone="pyramidal" solver="Newton" iterations="20" ls_iterations="10">',
        '    <flag gravity="disable" equality="disable" frictionloss="disable" '
        'limit="disable" filterparent="disable"/>',
        "  </option>",
        "  <visual>",
        '    <global offwidth="1280" offheight="960"/>',
        '    <quality shadowsize="0"/>',
        '    <headlight ambient="0.45 0.45 0.45" diffuse="0.45 0.45 0.45" specular="0 0 0"/>',
        '    <map znear="0.01" zfar="50"/>',
        "  </visual>",
        "  <asset>",
        '    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" '
        'rgb2="0.35 0.4 0.5" width="64" height="64"/>',
        '    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.43 0.45" '
        'rgb2="0.36 0.37 0.39" width="64" height="64"/>',
        '    <material name="floor" texture="grid" texrepeat="2 2" texuniform="true"/>',
        "  </asset>",
        "  <default>",
        '    <geom contype="0" conaffinity="0" condim="1"/>',
        '    <default class="wall">',
        f'      <geom type="box" contype="1" conaffinity="0" group="{WALL_GROUP}" '
        f'rgba="0.78 0.76 0.72 1" {contact}/>',
        "    </default>",
        '    <default class="goal">',
        f'      <geom type="box" contype="1" conaffinity="0" group="{GOAL_GROUP}" {contact}/>',
        "    </default>",
        "  </default>",
        "  <worldbody>",
        f'    <light name="sky" directional="true" pos="{_f(cx, cy, 5)}" dir="0.3 0.2 -1" '
        'diffuse="0.5 0.5 0.5" specular="0 0 0" castshadow="false"/>',
        f'    <geom name="floor" type="plane" pos="{_f(cx, cy, 0)}" size="{_f(half, half, 0.1)}" '
        f'material="floor" group="{FLOOR_GROUP}"/>',
    ]
    for i, w in enumerate(maze.walls):
        c, d = w.centre, w.direction
        yaw = math.atan2(d[1], d[0])
        lines.append(
            f'    <geom name="wall{i}" class="wall" pos="{_f(c[0], c[1], w.height / 2)}" '
            f'size="{_f(w.length / 2, w.thickness / 2, w.height / 2)}" euler="0 0 {yaw:.12g}"/>'
        )
    for k, g in enumerate(maze.goals):
        w = maze.walls[g.wall]
        d, n = w.direction, w.normal * g.side
        s = (g.extent[0] + g.extent[1]) / 2
        c = np.asarray(w.start) + d * s + n * (w.thickness / 2 + PATCH_THICKNESS / 2)
        yaw = math.atan2(d[1], d[0])
        size = ((g.extent[1] - g.extent[0]) / 2, PATCH_THICKNESS / 2, w.height / 2)
        lines.append(
            f'    <geom name="goal{k}" class="goal" pos="{_f(c[0], c[1], w.height / 2)}" '
            f'size="{_f(*size)}" euler="0 0 {yaw:.12g}" rgba="{_f(*g.rgba)}"/>'
        )
    fovy = 45.0  # replaced at render time to match the requested aspect ratio
    lines += [
        '    <body name="robot" pos="0 0 0">',
        '      <joint name="x" type="slide" axis="1 0 0"/>',
        '      <joint name="y" type="slide" axis="0 1 0"/>',
        '      <joint name="yaw" type="hinge" axis="0 0 1"/>',
        f'      <inertial pos="0 0 {r.height / 2:.9g}" mass="{r.mass:.9g}" '
        f'diaginertia="{_f(inertia_z, inertia_z, inertia_z)}"/>',
        f'      <geom name="robot" type="cylinder" size="{_f(r.radius, r.height / 2)}" '
        f'pos="0 0 {r.height / 2:.9g}" contype="0" conaffinity="1" group="{ROBOT_GROUP}" '
        f'rgba="0.2 0.2 0.25 1" {contact}/>',
        f'      <geom name="nose" type="box" size="{_f(r.radius / 4, r.radius / 8, 0.01)}" '
        f'pos="{_f(r.radius * 0.7, 0, r.height + 0.01)}" group="{ROBOT_GROUP}" '
        'rgba="0.9 0.9 0.9 1"/>',
        f'      <site name="scan" pos="0 0 {o.scan_height:.9g}"/>',
        '      <site name="centre" pos="0 0 0"/>',
        f'      <camera name="rgbd" pos="0 0 {o.scan_height:.9g}" xyaxes="0 -1 0 0 0 1" '
        f'fovy="{fovy}"/>',
        "    </body>",
        "  </worldbody>",
        "  <actuator>",
        # body-frame servos through the robot's centre site: forward speed, sideways hold
        f'    <velocity name="forward" site="centre" gear="1 0 0 0 0 0" kv="{kv:.9g}" '
        f'forcerange="{force}"/>',
        f'    <velocity name="lateral" site="centre" gear="0 1 0 0 0 0" kv="{kv_lat:.9g}" '
        f'forcerange="{force}"/>',
        f'    <velocity name="wz" joint="yaw" kv="{kv_yaw:.9g}" '
        f'forcerange="{_f(-o.max_torque, o.max_torque)}"/>',
        "  </actuator>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"
