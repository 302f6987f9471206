"""``gridbot run``: the paper's experiment end to end (paper §6; docs/experiment.md).

Every run gets a folder that is never overwritten: without ``--out`` a new one under
``runs/`` (``runs/latest`` links to the newest); ``--out DIR`` must be empty or new, and
a DIR that holds anything is refused unless ``--force``, which replaces only a run's own
files (see :mod:`gridbot.experiment.runfolder.folders`). Every argument is checked
(:func:`check_arguments`) and every run built before a folder is made or emptied.
``--seeds 1-10`` runs the seeds as one batch
(:func:`gridbot.experiment.loop.execute.execute_runs`), one complete run folder per seed.
``--resume`` of a finished run says so and changes nothing.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--world",
        metavar="FILE",
        help="world file (YAML or ROS map YAML) (default: the double T-maze)",
    )
    parser.add_argument(
        "--config",
        metavar="FILE",
        help="YAML with a protocol: and/or a connectome: section; a protocol: section "
        "cannot go with --quick. A run folder's config.yaml works as it is (its seed: is "
        "the default --seed), to run a run again",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=None,
        help="run seed, 0 to 2^64 - 1 (default: 1, or the saved map's with --load-map)",
    )
    parser.add_argument(
        "--seeds",
        metavar="LIST",
        help="run several seeds as one batch, e.g. 1-10 or 1,3,5-7: one complete run "
        "folder per seed, DIR/seed-N",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        help="run folder, new or empty (default: a new folder under runs/, linked as runs/latest)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="with --out: replace the run already in DIR (only the files a run writes; a "
        "folder that also holds anything else is refused)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="the ~10 robot-minute preset for demos (default: the paper's 3-hour protocol)",
    )
    parser.add_argument(
        "--protocol",
        choices=("paper", "quick", "sized"),
        default=None,
        help="a preset by name: paper (the default: 30/30/120 min), quick (= --quick) or "
        "sized (stages that end from the network's spikes, capped and sized to the world: "
        "docs/experiment.md)",
    )
    parser.add_argument(
        "--load-map",
        metavar="RUN[:STAGE]",
        help="start from a saved map: the network learned by the end of STAGE of RUN "
        "(default: its last stage with vision), the world as it was then",
    )
    parser.add_argument(
        "--stages",
        metavar="NAMES",
        help="with --load-map: the stages of RUN's protocol to run, comma-separated "
        "(default: those after the map's)",
    )
    parser.add_argument(
        "--start",
        metavar="X,Y,DEG",
        help="with --load-map: place the robot there instead, e.g. --start -2.4,3.6,90 "
        "(the brain re-anchors its position code; what it learned stays)",
    )
    parser.add_argument(
        "--kidnap",
        action="store_true",
        help="with --load-map and --start: carry the robot to --start without telling the "
        "brain, which keeps the pose the map left it in (a kidnap: does the anchoring snap "
        "onto a wrong place?)",
    )
    parser.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the stopped run (or batch of seeds) in DIR; a finished run is left as it is",
    )
    parser.add_argument(
        "--odometry",
        choices=["ideal", "wheel", "wheel-poor"],
        default=None,
        help="the robot's odometry: ideal (the simulator's true velocity, the paper's "
        "condition; default), wheel (encoders + gyro), wheel-poor (encoders alone); a "
        "custom gaussian or systematic model from --config. wheel and wheel-poor come with "
        "a real camera's noise (protocol.depth_noise: auto) and the anchoring "
        "(connectome.anchoring.enabled: auto)",
    )
    parser.add_argument(
        "--dead-fov",
        action="store_true",
        help="half of the field of view dead during stages with vision",
    )
    parser.add_argument(
        "--record-scan",
        action="store_true",
        help="record every camera frame (for gridbot export --mcap and replays)",
    )
    parser.add_argument(
        "--no-progress", action="store_true", help="no progress bar (messages still print)"
    )


def protocol_and_config(args: argparse.Namespace):
    """The protocol and connectome config that ``args`` ask for (``--quick``,
    ``--config``, ``--odometry``, ``--dead-fov``)."""
    from dataclasses import replace

    from gridbot.errors import ValidationError, check_keys, read_yaml
    from gridbot.experiment.protocol import OdometryNoise, Protocol

    preset = getattr(args, "protocol", None)
    if args.quick and preset not in (None, "quick"):
        raise ValidationError(
            f"--quick and --protocol {preset}: both name the protocol; give one of them"
        )
    preset = "quick" if args.quick else preset
    protocol = Protocol.named(preset or "paper")
    connectome_config = None
    if args.config:
        path = Path(args.config)
        data = read_yaml(path, "--config") or {}
        if not isinstance(data, dict):
            raise ValidationError(
                f"--config {path}: must be a mapping with protocol: and/or connectome: "
                f"sections (got {type(data).__name__})"
            )
        check_keys(f"--config {path}", data, ["protocol", "connectome", "seed"])
        if "seed" in data:  # a run folder's own config.yaml: its seed is the default
            from gridbot.experiment.api import check_seed

            seed = check_seed(data["seed"], f"--config {path}: seed")
            if args.seed is None and getattr(args, "seeds", None) is None:
                args.seed = seed
        if "protocol" in data:
            protocol = Protocol.from_dict(data["protocol"], where=f"--config {path}: protocol")
            if preset:  # never run the file's protocol when --quick asked for 10 minutes
                flag = "--quick" if args.quick else f"--protocol {preset}"
                raise ValidationError(
                    f"{flag} and --config {path}: both set the protocol (the file has a "
                    f"protocol: section, {protocol.total_seconds / 60:g} robot-minutes); give "
                    f"one: leave out {flag} to run the file's, or take the protocol: "
                    f"section out of the file to run the preset"
                )
        if "connectome" in data:
            from gridbot.connectome.config import ConnectomeConfig

            connectome_config = ConnectomeConfig.from_dict(
                data["connectome"], where=f"--config {path}: connectome"
            )
    if args.odometry is not None:
        protocol = replace(protocol, odometry=OdometryNoise(args.odometry))
    if getattr(args, "record_scan", False):
        protocol = replace(protocol, record_scan=True)
    if args.dead_fov:  # the left half of the view (0 to 29 degrees) in stages with vision
        protocol = replace(
            protocol,
            stages=tuple(
                replace(st, dead_sectors=((0.0, 29.0),)) if st.vision else st
                for st in protocol.stages
            ),
        )
    return protocol, connectome_config


#: the most seeds one ``--seeds`` batch may hold (each is a whole robot in memory)
MAX_BATCH = 10_000


def parse_seeds(text: str) -> list[int]:
    """``"1-10"``, ``"1,3,5-7"`` -> a sorted list of distinct seeds (errors name the flag)."""
    from gridbot.errors import ValidationError
    from gridbot.experiment.api import SEED_MAX

    seeds: set[int] = set()
    for part in str(text).split(","):
        a, _, b = part.strip().partition("-")
        try:
            lo, hi = int(a), int(b) if b else int(a)
        except ValueError:
            raise ValidationError(
                f"--seeds: {part.strip()!r} is not a seed or a range; write e.g. 1-10 or 1,3,5-7"
            ) from None
        if lo < 0 or hi < lo or hi > SEED_MAX:
            raise ValidationError(
                f"--seeds: {part.strip()!r} must be N or LO-HI with 0 <= LO <= HI <= 2^64 - 1"
            )
        if hi - lo >= MAX_BATCH or len(seeds) + hi - lo >= MAX_BATCH:
            raise ValidationError(
                f"--seeds {text}: more than {MAX_BATCH} seeds in one batch; split it into "
                f"several runs (or use gridbot sweep)"
            )
        seeds.update(range(lo, hi + 1))
    return sorted(seeds)


#: what ``--resume DIR`` takes from DIR, so it goes with no other option (but --no-progress)
_NOT_WITH_RESUME = ("world", "config", "seed", "seeds", "out", "force", "quick", "protocol",
                    "load_map", "stages", "start", "odometry", "dead_fov",
                    "record_scan")  # fmt: skip
#: what ``--load-map RUN`` takes from RUN
_NOT_WITH_LOAD_MAP = ("quick", "protocol", "config", "seeds", "odometry", "dead_fov", "record_scan")


def _flags(args: argparse.Namespace, names: tuple[str, ...]) -> list[str]:
    """The options of ``names`` that were given."""
    given = [n for n in names if getattr(args, n, None) not in (None, False)]
    return ["--" + n.replace("_", "-") for n in given]


def check_arguments(args: argparse.Namespace) -> None:
    """Refuse every bad or clashing argument before anything is read, built or written."""
    from gridbot.errors import ValidationError
    from gridbot.experiment.api import check_seed
    from gridbot.world.where import pose_arg

    if args.resume:
        clash = _flags(args, _NOT_WITH_RESUME)
        if clash:
            raise ValidationError(
                f"--resume {args.resume} continues the run as DIR's config.yaml and "
                f"world.yaml describe it; leave out {', '.join(clash)}"
            )
        return
    if args.force and not args.out:
        raise ValidationError("--force replaces the run in --out DIR; give --out DIR with it")
    if args.seed is not None:
        check_seed(args.seed, "--seed")
    if args.seeds is not None:
        if args.seed is not None:
            raise ValidationError(
                f"--seed {args.seed} and --seeds {args.seeds}: give one (--seeds N runs a "
                f"batch of one)"
            )
        parse_seeds(args.seeds)
    if args.load_map:
        clash = _flags(args, _NOT_WITH_LOAD_MAP)
        if clash:
            raise ValidationError(
                f"--load-map takes the protocol and connectome of the saved map's run; leave "
                f"out {', '.join(clash)} (pick stages with --stages)"
            )
        if args.start is not None:
            pose_arg("--start", args.start)
        if getattr(args, "kidnap", False) and args.start is None:
            raise ValidationError(
                "--kidnap: give the pose the robot is carried to, --start X,Y,DEG"
            )
    elif args.stages or args.start or getattr(args, "kidnap", False):
        raise ValidationError("--stages, --start and --kidnap go with --load-map RUN")


def main(args: argparse.Namespace) -> int:
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.report.build import done_line
    from gridbot.experiment.runfolder import folders
    from gridbot.world import Maze

    check_arguments(args)
    progress = not args.no_progress
    if args.resume:
        runs = _resumable(Path(args.resume), progress)
        print(f"gridbot run: resuming {args.resume} at robot minute "
              f"{runs[0].tick * runs[0].dt / 60:.1f}"
              + (f" ({len(runs)} seeds)" if len(runs) > 1 else ""))  # fmt: skip
        for r in runs[1:]:  # one interrupt message for the batch, naming its folder
            r.say_stopped = False
        if len(runs) > 1:
            runs[0].resume_folder = Path(args.resume)
        return _execute(runs, progress, done_line)
    inputs = {"--config": args.config, "--world": args.world}
    if args.load_map:
        from gridbot.experiment.api import map_source

        inputs["--load-map"] = map_source(args.load_map)[0]
    if args.out:  # checked before anything is read, built or written
        folders.check_claim(args.out, force=args.force, inputs=inputs)
    start_from = None
    if args.load_map:
        from gridbot.experiment.api import from_map

        m = from_map(args.load_map, stages=args.stages, world=args.world, start=args.start,
                     seed=args.seed, kidnap=getattr(args, "kidnap", False))  # fmt: skip
        protocol, connectome_config, maze = m["protocol"], m["connectome_config"], m["maze"]
        args.seed, start_from = m["seed"], m["start_from"]
    else:
        protocol, connectome_config = protocol_and_config(args)
        maze = Maze.from_yaml(args.world, max_extent=math.inf) if args.world else Maze.default()
    args.seed = 1 if args.seed is None else args.seed
    seeds = parse_seeds(args.seeds) if args.seeds else [args.seed]
    root = Path(args.out or folders.DEFAULT_ROOT)
    batch = args.seeds is not None
    runs = [Run(root / f"seed-{n}" if batch else root, maze, protocol, n, connectome_config,
                progress=progress) for n in seeds]  # fmt: skip
    for r in runs:
        r.start_from = start_from
    if args.out:  # only now that every run is built: --force removes the old run's files
        folders.claim(args.out, force=args.force, inputs=inputs)
    else:  # made only now: a run that cannot be built leaves no empty folder
        top = folders.new_run_folder(args.seeds.replace(",", "_") if batch else args.seed,
                                     prefix="seeds" if batch else "seed")  # fmt: skip
        for r in runs:
            r.out = top / f"seed-{r.seed}" if batch else top
        root = top
    if batch:  # one interrupt message for the batch, naming its folder
        runs[0].resume_folder = root
        for r in runs[1:]:
            r.say_stopped = False
    latest = folders.point_latest(root) if not args.out else None
    where = f"{root}" + (f" ({latest} links to it)" if latest else "")
    what = f"seeds {args.seeds} ({len(runs)} robots as one batch)" if batch else f"seed {args.seed}"
    minutes = runs[0].protocol.total_seconds / 60  # resolved for the world
    up_to = "up to " if protocol.ends_from_spikes else ""
    print(f"gridbot run: {up_to}{minutes:.1f} robot-minutes, {what}, writing to {where}")
    return _execute(runs, progress, done_line)


def _execute(runs: list, progress: bool, done_line) -> int:
    """Run ``runs`` to their end; a Ctrl-C says where they stopped and how to go on, also
    one that comes before the loop's own handling of it (e.g. while compiling)."""
    from gridbot.experiment.loop.execute import execute_runs

    try:
        reps = execute_runs(runs, progress)
    except KeyboardInterrupt:
        print(runs[0].stopped_message(), file=sys.stderr)
        return 130
    return _done(runs, reps, done_line)


def _resumable(folder: Path, progress: bool) -> list:
    """The stopped run in ``folder``, or the stopped runs of a batch folder (seed-N); a
    finished run (or batch) is refused, saying it is complete, and left as it is."""
    from gridbot.errors import ValidationError
    from gridbot.experiment.loop.run import Run

    if not folder.is_dir():
        raise ValidationError(f"--resume {folder}: no such folder; give a run folder")
    if (folder / "config.yaml").exists():
        from gridbot.experiment.loop.replay import is_open_loop

        if is_open_loop(folder):
            raise ValidationError(
                f"--resume {folder}: the folder holds an open-loop run of a bag (gridbot "
                f"map), which has no closed loop to continue; run gridbot map again"
            )
        if (folder / "report.json").exists():
            raise ValidationError(
                f"--resume {folder}: the run is complete (it has its report.json): there is "
                f"nothing to continue, and nothing was changed; see {folder}/report.md"
            )
        return [Run.resume(folder, progress=progress)]
    seeds = sorted(p for p in folder.glob("seed-*") if (p / "config.yaml").exists())
    todo = [p for p in seeds if not (p / "report.json").exists()]
    if not seeds:
        raise ValidationError(
            f"--resume {folder}: no checkpoint.npz (a stopped run) and no seed-N runs in "
            f"that folder; start a new run instead"
        )
    if not todo:
        raise ValidationError(
            f"--resume {folder}: every run of the batch has finished ({len(seeds)} complete): "
            f"there is nothing to continue, and nothing was changed"
        )
    return [Run.resume(p, progress=progress) for p in todo]


def _done(runs: list, reports: list[dict], done_line) -> int:
    if any(r.get("status") != "complete" for r in reports):
        return 130
    for run, rep in zip(runs, reports, strict=True):
        prefix = f"seed {run.seed}: " if len(runs) > 1 else ""
        print(prefix + done_line(rep, run.out))
    return 0
