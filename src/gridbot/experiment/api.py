"""``gridbot.run``: the paper's experiment from Python, in one call.

    import gridbot
    result = gridbot.run(protocol="quick")          # the default maze and connectome
    result.report["map_precision"], result.out     # report.json as a dict, the run folder
    result.trajectory("blind"); result.place_fields(); result.border_maps()

The result is a :class:`~gridbot.experiment.rundata.RunData` of the run folder, the same
reader the report and the figures use; ``gridbot.load(folder)`` gives one for a run made
earlier (by the command line or by Python).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gridbot.errors import ConfigTypeError
from gridbot.experiment.rundata import RunData


def _world(world: Any):
    from gridbot.world import Maze

    if world is None:
        return Maze.default()
    if isinstance(world, Maze):
        return world
    if isinstance(world, str | Path):
        return Maze.from_yaml(world)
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
        f"run: protocol must be a Protocol, 'paper' or 'quick' (got {type(protocol).__name__})"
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
) -> RunData:
    """Run the protocol with ``brain`` in ``world`` and return the run, read.

    world: a :class:`~gridbot.world.Maze`, a world file, or ``None`` (the default maze).
    brain: a :class:`~gridbot.connectome.Connectome`, a
        :class:`~gridbot.connectome.ConnectomeConfig` (or a dict of its sections), or
        ``None`` (the default connectome).
    protocol: a :class:`~gridbot.experiment.protocol.Protocol`, ``"paper"`` (the default:
        30 + 30 + 120 robot-minutes) or ``"quick"`` (about 10 robot-minutes).
    seed: the run seed every random stream is derived from.
    out: the run folder; ``None`` makes a new one under ``runs/`` and points
        ``runs/latest`` at it. A folder that already holds anything is refused (nothing
        in it changes) unless ``force=True``, which replaces the run files in it.
    progress: show a progress bar.

    A run stopped by Ctrl-C raises ``KeyboardInterrupt`` after flushing everything; it
    continues with ``gridbot run --resume FOLDER``.
    """
    from gridbot.experiment import folders
    from gridbot.experiment.run import Run

    maze, config, proto = _world(world), _brain(brain), _protocol(protocol)
    if out is not None:  # checked before anything is built or written
        folders.claim(out, force=force, flag="out")
    r = Run(out or folders.DEFAULT_ROOT, maze, proto, seed, config, progress=progress)
    if out is None:  # made only now: a run that cannot be built leaves no empty folder
        r.out = folders.new_run_folder(seed)
        folders.point_latest(r.out)
    folder = r.out
    report = r.execute()
    if report.get("status") != "complete":
        raise KeyboardInterrupt(f"run interrupted at tick {report.get('tick')}; {folder}")
    return RunData(folder)


def load(out: str | Path) -> RunData:
    """A run folder written earlier (``gridbot run`` or :func:`run`), read."""
    return RunData(out)
