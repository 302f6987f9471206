"""World files (YAML): load, validate, save.

A world file::

    name: my maze                      # optional
    robot: {radius: 0.1, max_v: 0.3}   # optional, any Robot field
    start: {x: 0.0, y: 0.35, heading: 1.5708}   # heading in radians, CCW from +x
    walls:                             # straight walls (centre line from -> to)
      - {from: [-0.575, -0.025], to: [0.575, -0.025], thickness: 0.05, height: 0.5,
         name: stem_end}
    outline:                           # optional: a CCW free-space polygon -> walls
      points: [[0, 0], [1, 0], [1, 1], [0, 1]]
      thickness: 0.05
      height: 0.5
    goals:
      - {colour: red, wall: stem_end, extent: [0.025, 1.125], side: left}
      - {colour: blue, at: [2.4, 4.9], width: 1.1}   # on the wall nearest the point

``wall`` is a wall's name or index; ``side`` is ``left``/``right`` of the wall's
``from -> to`` direction, or ``auto`` (default: the face that looks into free space).
A YAML file with an ``image`` key is a ROS map_server map (:mod:`gridbot.world.rosmap`).
Every problem raises :class:`~gridbot.errors.WorldError` naming the file and the field.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from gridbot.errors import WorldError, suggest
from gridbot.world.model import DEFAULT_MAX_EXTENT, Goal, Maze, Pose, Robot, Wall

TOP_KEYS = ("name", "robot", "start", "walls", "outline", "goals")
WALL_KEYS = ("from", "to", "thickness", "height", "name")
OUTLINE_KEYS = ("points", "thickness", "height")
GOAL_KEYS = ("colour", "wall", "extent", "side", "rgba", "at", "width", "tolerance")
START_KEYS = ("x", "y", "heading")
ROBOT_KEYS = ("radius", "height", "mass", "max_v", "max_omega")


class Where:
    """Builds error messages ``file: field: problem``."""

    def __init__(self, path: str) -> None:
        self.path = path

    def error(self, fieldname: str, problem: str) -> WorldError:
        return WorldError(f"{self.path}: {fieldname}: {problem}")

    def keys(self, fieldname: str, data: object, allowed, required=()) -> dict:
        if not isinstance(data, dict):
            raise self.error(fieldname, f"must be a mapping (got {type(data).__name__})")
        for key in data:
            if key not in allowed:
                raise self.error(
                    fieldname,
                    f"unknown key {key!r}{suggest(str(key), allowed)}; "
                    f"allowed keys are {list(allowed)}",
                )
        for key in required:
            if key not in data:
                raise self.error(fieldname, f"missing required key {key!r}")
        return data

    def number(self, fieldname: str, value: object, *, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(fieldname, f"must be a number (got {type(value).__name__} {value!r})")
        if not np.isfinite(value) or (positive and value <= 0):
            need = "a finite number > 0" if positive else "a finite number"
            raise self.error(fieldname, f"must be {need} (got {value!r})")
        return float(value)

    def point(self, fieldname: str, value: object) -> tuple[float, float]:
        if not isinstance(value, list | tuple) or len(value) != 2:
            raise self.error(fieldname, f"must be a pair [x, y] (got {value!r})")
        return (self.number(f"{fieldname}[0]", value[0]), self.number(f"{fieldname}[1]", value[1]))

    def items(self, fieldname: str, value: object) -> list:
        if not isinstance(value, list):
            raise self.error(fieldname, f"must be a list (got {type(value).__name__})")
        return value


def read_yaml(path: str | Path) -> tuple[Where, dict]:
    w = Where(str(path))
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise WorldError(f"{path}: cannot read the world file ({exc.strerror})") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(data, dict):
        raise WorldError(f"{path}: a world file must be a YAML mapping of keys")
    return w, data


def load(path: str | Path, *, max_extent: float = DEFAULT_MAX_EXTENT) -> Maze:
    """Load a world file or a ROS map_server YAML."""
    w, data = read_yaml(path)
    if "image" in data:
        from gridbot.world.rosmap import load_map

        maze = load_map(path, data, w)
    else:
        w.keys("world", data, TOP_KEYS, required=("start",))
        walls = parse_walls(w, data)
        maze = assemble(w, data, walls, data.get("name", Path(path).stem))
    maze.check_extent(max_extent)
    return maze


def parse_walls(w: Where, data: dict) -> list[Wall]:
    walls: list[Wall] = []
    for i, item in enumerate(w.items("walls", data.get("walls", []))):
        f = f"walls[{i}]"
        w.keys(f, item, WALL_KEYS, required=("from", "to"))
        a, b = w.point(f"{f}.from", item["from"]), w.point(f"{f}.to", item["to"])
        if a == b:
            raise w.error(f"{f}.to", f"must differ from 'from' (both {list(a)})")
        walls.append(
            Wall(
                a,
                b,
                w.number(f"{f}.thickness", item.get("thickness", 0.05), positive=True),
                w.number(f"{f}.height", item.get("height", 0.5), positive=True),
                str(item.get("name", f"wall{i}")),
            )
        )
    if "outline" in data:
        from gridbot.world.default import walls_from_outline

        o = w.keys("outline", data["outline"], OUTLINE_KEYS, required=("points",))
        pts = [w.point(f"outline.points[{k}]", p) for k, p in enumerate(o["points"])]
        if len(pts) < 3:
            raise w.error("outline.points", f"needs at least 3 points (got {len(pts)})")
        t = w.number("outline.thickness", o.get("thickness", 0.05), positive=True)
        h = w.number("outline.height", o.get("height", 0.5), positive=True)
        names = [f"outline{k}" for k in range(len(pts))]
        walls.extend(walls_from_outline(pts, t, h, names))
    if not walls:
        raise w.error("walls", "missing: a world needs 'walls' or an 'outline'")
    return walls


def parse_start(w: Where, data: dict) -> Pose:
    s = w.keys("start", data["start"], START_KEYS, required=("x", "y"))
    return Pose(
        w.number("start.x", s["x"]),
        w.number("start.y", s["y"]),
        w.number("start.heading", s.get("heading", 0.0)),
    )


def parse_robot(w: Where, data: dict) -> Robot:
    r = w.keys("robot", data.get("robot", {}), ROBOT_KEYS)
    return Robot(**{k: w.number(f"robot.{k}", v, positive=True) for k, v in r.items()})


def assemble(w: Where, data: dict, walls: list[Wall], name: object, start: Pose | None = None):
    """Start, robot and goals on top of ``walls``: the finished, validated Maze."""
    start = parse_start(w, data) if start is None else start
    robot = parse_robot(w, data)
    bare = Maze(tuple(walls), start, (), robot, name=str(name), source=w.path)
    goals = [
        parse_goal(w, f"goals[{i}]", g, bare)
        for i, g in enumerate(w.items("goals", data.get("goals", [])))
    ]
    return Maze(tuple(walls), start, tuple(goals), robot, name=str(name), source=w.path)


def parse_goal(w: Where, f: str, g: object, maze: Maze) -> Goal:
    w.keys(f, g, GOAL_KEYS, required=("colour",))
    walls = maze.walls
    if ("wall" in g) == ("at" in g):
        raise w.error(f, "give exactly one of 'wall' (name or index) or 'at' ([x, y])")
    if "wall" in g:
        ref = g["wall"]
        names = [x.name for x in walls]
        if isinstance(ref, str):
            if ref not in names:
                raise w.error(
                    f"{f}.wall",
                    f"goal {g['colour']!r} is not on a wall: no wall named {ref!r}"
                    f"{suggest(ref, names)}",
                )
            index = names.index(ref)
        elif isinstance(ref, int) and not isinstance(ref, bool):
            if not 0 <= ref < len(walls):
                raise w.error(
                    f"{f}.wall",
                    f"goal {g['colour']!r} is not on a wall: no wall {ref} "
                    f"(walls are 0..{len(walls) - 1})",
                )
            index = ref
        else:
            raise w.error(f"{f}.wall", f"must be a wall name or index (got {ref!r})")
        length = walls[index].length
        extent = w.point(f"{f}.extent", g.get("extent", [0.0, length]))
        side_hint = 0
    else:
        at = np.array(w.point(f"{f}.at", g["at"]))
        tol = w.number(f"{f}.tolerance", g.get("tolerance", 0.05), positive=True)
        width = w.number(f"{f}.width", g.get("width", 0.5), positive=True)
        from gridbot.world.geometry import signed_distance

        d = signed_distance(maze, at[None, :])[0]
        index = int(np.argmin(d))
        if d[index] > tol:
            raise w.error(
                f"{f}.at",
                f"goal {g['colour']!r} is not on a wall: the nearest wall "
                f"({walls[index].name!r}) is {d[index]:.3f} m from {at.tolist()} "
                f"(tolerance {tol} m)",
            )
        wall = walls[index]
        s = float((at - np.asarray(wall.start)) @ wall.direction)
        extent = (max(0.0, s - width / 2), min(wall.length, s + width / 2))
        side_hint = int(np.sign((at - wall.centre) @ wall.normal))
    side = parse_side(w, f, g.get("side", "auto"), side_hint, maze, index, extent)
    rgba = g.get("rgba")
    try:
        return Goal(str(g["colour"]), index, extent, side, rgba)
    except WorldError as exc:
        raise w.error(f, str(exc)) from None


def parse_side(w: Where, f, value, hint: int, maze: Maze, index: int, extent) -> int:
    table = {"left": 1, "right": -1, 1: 1, -1: -1}
    if value in table:
        return table[value]
    if value != "auto":
        raise w.error(f"{f}.side", f"must be left, right or auto (got {value!r})")
    if hint:
        return hint
    wall = maze.walls[index]
    mid = np.asarray(wall.start) + wall.direction * (extent[0] + extent[1]) / 2
    probe = np.stack([mid + s * wall.normal * (wall.thickness / 2 + 0.02) for s in (1, -1)])
    free = maze.is_free(probe, 0.01)
    if free.all():
        raise w.error(f"{f}.side", "both faces of the wall look into free space; give left/right")
    if not free.any():
        raise w.error(f, "goal is not on a wall face that looks into the free space")
    return 1 if free[0] else -1


def dump(maze: Maze, path: str | Path | None = None) -> str:
    """World-file YAML text for ``maze`` (written to ``path`` when given)."""
    data = {
        "name": maze.name,
        "robot": {k: getattr(maze.robot, k) for k in ROBOT_KEYS},
        "start": {"x": maze.start.x, "y": maze.start.y, "heading": maze.start.heading},
        "walls": [
            {
                "from": list(x.start),
                "to": list(x.end),
                "thickness": x.thickness,
                "height": x.height,
                "name": x.name,
            }
            for x in maze.walls
        ],
        "goals": [
            {
                "colour": g.colour,
                "wall": g.wall,
                "extent": list(g.extent),
                "side": "left" if g.side == 1 else "right",
                "rgba": list(g.rgba),
            }
            for g in maze.goals
        ],
    }
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    if path is not None:
        Path(path).write_text(text)
    return text
