"""``gridbot.run``: the paper's experiment from Python, in one call.

    import gridbot
    result = gridbot.run(protocol="quick")          # the default maze and connectome
    result.report["map_precision"], result.out     # report.json as a dict, the run folder
    result.trajectory("blind"); result.place_fields(); result.border_maps()

The result is a :class:`~gridbot.experiment.runfolder.rundata.RunData` of the run folder, the same
reader the report and the figures use; ``gridbot.load(folder)`` gives one for a run made
earlier (by the command line or by Python).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gridbot.errors import ConfigTypeError, ValidationError
from gridbot.experiment.runfolder.rundata import RunData

#: the largest run seed: seeds are stored as unsigned 64-bit integers (the recording's
#: attributes, numpy's SeedSequence entropy)
SEED_MAX = 2**64 - 1


def check_seed(seed: Any, flag: str = "seed") -> int:
    """``seed`` as an int, or a :class:`ValidationError` naming ``flag`` when it is not a
    whole number from 0 to :data:`SEED_MAX`."""
    import numbers

    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise ConfigTypeError(f"{flag}: must be a whole number (got {seed!r})")
    if not 0 <= int(seed) <= SEED_MAX:
        raise ValidationError(
            f"{flag} {seed}: must be a whole number from 0 to 2^64 - 1 = {SEED_MAX} (a seed "
            f"is stored as an unsigned 64-bit integer)"
        )
    return int(seed)


def _world(world: Any):
    import math

    from gridbot.world import Maze

    if world is None:
        return Maze.default()
    if isinstance(world, Maze):
        return world
    if isinstance(world, str | Path):
        return Maze.from_yaml(world, max_extent=math.inf)  # the run checks its grid code
    raise ConfigTypeError(
        f"run: world must be a Maze, a world file (YAML or ROS map YAML) or None for the "
        f"default double T-maze (got {type(world).__name__})"
    )


def _brain(brain: Any):
    from gridbot.connectome import Connectome, ConnectomeConfig

    if brain is None or isinstance(brain, ConnectomeConfig):
        return brain
    if isinstance(brain, Connectome):
        return brain.config
    if isinstance(brain, dict):
        return ConnectomeConfig.from_dict(brain)
    raise ConfigTypeError(
        f"run: brain must be a Connectome, a ConnectomeConfig, a dict of its sections or "
        f"None for the default connectome (got {type(brain).__name__})"
    )


def _protocol(protocol: Any):
    from gridbot.experiment.protocol import Protocol

    if protocol is None:
        return Protocol.paper()
    if isinstance(protocol, Protocol):
        return protocol
    if isinstance(protocol, str):
        return Protocol.named(protocol)
    raise ConfigTypeError(
        f"run: protocol must be a Protocol, 'paper', 'quick' or 'sized' "
        f"(got {type(protocol).__name__})"
    )


def run(
    world: Any = None,
    brain: Any = None,
    *,
    protocol: Any = None,
    seed: int = 1,
    out: str | Path | None = None,
    progress: bool = False,
    force: bool = False,
    load_map: str | Path | None = None,
    stages: Any = None,
    start: Any = None,
) -> RunData:
    """Run the protocol with ``brain`` in ``world`` and return the run, read.

    world: a :class:`~gridbot.world.Maze`, a world file, or ``None`` (the default maze).
    brain: a :class:`~gridbot.connectome.Connectome`, a
        :class:`~gridbot.connectome.ConnectomeConfig` (or a dict of its sections), or
        ``None`` (the default connectome).
    protocol: a :class:`~gridbot.experiment.protocol.Protocol`, ``"paper"`` (the default:
        30 + 30 + 120 robot-minutes), ``"quick"`` (about 10 robot-minutes) or ``"sized"``
        (stages ended from spikes, sized to the world: :meth:`Protocol.sized`).
    seed: the run seed every random stream is derived from.
    out: the run folder; ``None`` makes a new one under ``runs/`` and points
        ``runs/latest`` at it. A folder that already holds anything is refused (nothing
        in it changes) unless ``force=True``, which replaces the run files in it.
    progress: show a progress bar.
    load_map: start from a saved map, ``"RUN"`` or ``"RUN:STAGE"``: the network RUN had
        learned by the end of STAGE (default: its last stage with vision), the protocol and
        connectome of RUN, and unless ``world`` or ``start`` (``(x, y, heading_deg)``) say
        otherwise the world as it was then; ``stages`` picks RUN's stages to run (default:
        those after the map's); ``brain`` and ``protocol`` must then be left out.

    A run stopped by Ctrl-C raises ``KeyboardInterrupt`` after flushing everything; it
    continues with ``gridbot run --resume FOLDER``.
    """
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.runfolder import folders

    seed = check_seed(seed)
    inputs = {"world": world if isinstance(world, str | Path) else None,
              "load_map": map_source(load_map)[0] if load_map is not None else None}  # fmt: skip
    if out is not None:  # checked before anything is read, built or written
        folders.check_claim(out, force=force, flag="out", inputs=inputs)
    start_from = None
    if load_map is not None:
        if brain is not None or protocol is not None:
            raise ConfigTypeError(
                "run: load_map takes the map's connectome and protocol; leave out brain and "
                "protocol (pick stages with stages=)"
            )
        m = from_map(load_map, stages=stages, world=world, start=start, seed=seed)
        maze, config, proto, seed = m["maze"], m["connectome_config"], m["protocol"], m["seed"]
        start_from = m["start_from"]
    else:
        maze, config, proto = _world(world), _brain(brain), _protocol(protocol)
    r = Run(out or folders.DEFAULT_ROOT, maze, proto, seed, config, progress=progress)
    r.start_from = start_from
    if out is not None:  # only now, when the run is built: --force removes the old run
        folders.claim(out, force=force, flag="out", inputs=inputs)
    else:  # made only now: a run that cannot be built leaves no empty folder
        r.out = folders.new_run_folder(seed)
        folders.point_latest(r.out)
    folder = r.out
    report = r.execute()
    if report.get("status") != "complete":
        raise KeyboardInterrupt(r.stopped_message())
    return RunData(folder)


def load(out: str | Path) -> RunData:
    """A run folder written earlier (``gridbot run`` or :func:`run`), read."""
    return RunData(out)


def map_source(source: str | Path) -> tuple[Path, str]:
    """``(folder, stage)`` of a saved map's ``RUN`` or ``RUN:STAGE`` (stage ``""``: the
    default)."""
    text = str(source)
    if ":" in text and not Path(text).exists():
        folder, _, stage = text.rpartition(":")
        return Path(folder), stage
    return Path(text), ""


def from_map(source: str | Path, *, stages: Any = None, world: Any = None, start: Any = None,
             seed: int | None = None, kidnap: bool = False) -> dict:  # fmt: skip
    """What a run started from a saved map needs: ``source`` is a run folder, optionally
    ``FOLDER:STAGE`` (default: its last stage with vision); ``stages`` the stage names of
    the source's protocol to run (default: those after the map's); ``world`` another
    world and ``start`` another start pose ``(x, y, heading_deg)`` (the brain's bumps move
    there, what it learned stays; with ``kidnap`` they stay where the map left them, so the
    brain believes it is still there); ``seed`` (default: the source's). Returns the keyword
    arguments of :class:`~gridbot.experiment.loop.run.Run` plus ``start_from``."""
    import dataclasses
    import math

    from gridbot.errors import ValidationError, suggest
    from gridbot.experiment.runfolder import checkpoint
    from gridbot.world.model import Pose
    from gridbot.world.where import pose_arg

    text = str(source)
    folder, stage = map_source(source)
    data = RunData(folder)
    if seed is not None:
        seed = check_seed(seed, "--seed")
    names = [s.name for s in data.protocol.stages]
    if not stage:
        with_vision = [s.name for s in data.protocol.stages if s.vision]
        saved = [n for n in with_vision if (data.out / "maps" / f"{n}.npz").exists()]
        if not saved:
            raise ValidationError(
                f"--load-map {folder}: no saved map of a stage with vision (maps/<stage>.npz); "
                f"the run was made before saved maps existed or stopped before a stage ended"
            )
        stage = saved[-1]
    if stage not in names:
        raise ValidationError(
            f"--load-map {text}: no stage {stage!r} in that run{suggest(stage, names)}; "
            f"its stages are {names}"
        )
    state = checkpoint.read(data.out, what="--load-map", name=f"maps/{stage}.npz")
    if stages is None:
        chosen = data.protocol.stages[names.index(stage) + 1 :]
    else:
        wanted = [s.strip() for s in (stages.split(",") if isinstance(stages, str) else stages)]
        for w in wanted:
            if w not in names:
                raise ValidationError(
                    f"--stages: no stage {w!r} in {folder}{suggest(w, names)}; its stages are "
                    f"{names}"
                )
        chosen = [data.protocol.stages[names.index(w)] for w in wanted]
    if not chosen:
        raise ValidationError(
            f"--load-map {text}: no stage left to run after {stage!r}; name them with --stages"
        )
    maze = _world(world) if world is not None else data.maze
    if kidnap and start is None:
        raise ValidationError("from_map: kidnap needs start, the pose the robot is carried to")
    if start is not None:
        x, y, h = pose_arg("--start", start)
        _check_start(maze, x, y, h)
        maze = dataclasses.replace(maze, start=Pose(x, y, math.radians(h)))
    protocol = dataclasses.replace(data.protocol, stages=tuple(chosen))
    return {
        "maze": maze,
        "protocol": protocol,
        "seed": data.seed if seed is None else int(seed),
        "connectome_config": data.connectome_config,
        "start_from": {
            "agent": state["agent"],
            "exact": world is None and start is None,
            "kidnap": bool(kidnap),
            "source": str(data.out),
            "stage": stage,
        },  # fmt: skip
    }


def _check_start(maze: Any, x: float, y: float, heading_deg: float) -> None:
    """Refuse a ``--start`` where the robot cannot be: touching a wall, or outside the
    free space it can reach from the world's own start."""
    import numpy as np

    where = f"--start {x:g},{y:g},{heading_deg:g}"
    point = np.array([[x, y]])
    r = maze.robot.radius
    xmin, ymin, xmax, ymax = maze.bounds()
    span = f"the world {maze.name!r} spans x {xmin:.2f}..{xmax:.2f} m, y {ymin:.2f}..{ymax:.2f} m"
    clearance = float(maze.distance_to_walls(point)[0])
    if not maze.is_free(point, 0.0)[0]:
        raise ValidationError(
            f"{where}: a bad start: ({x:g}, {y:g}) is not in the free space the robot can "
            f"reach from the world's start ({maze.start.x:g}, {maze.start.y:g}); {span}. "
            f"Give a position inside the maze"
        )
    if clearance <= r:
        raise ValidationError(
            f"{where}: a bad start: the robot (radius {r:g} m) at ({x:g}, {y:g}) would touch a "
            f"wall (clearance {clearance:.3f} m); move it at least {r:g} m from every wall"
        )
