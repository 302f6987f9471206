"""``gridbot bench run`` and ``gridbot bench batch``: the closed loop's speed, measured.

``bench run`` runs the protocol (default: the paper's full 3 robot hours) of one robot in
a temporary folder and prints the wall time, the real-time factor and where a tick's time
goes: world (physics, scan, odometry), encoders, network (the engine's tick, recruitment
log, motor read-out), decision, recording, scoring, and the Python around them (flushes
to HDF5, checkpoints, progress). ``--loop python`` times the reference loop the same way
(its parts wrapped with ``perf_counter_ns``).

``bench batch --robots 64`` steps 64 robots (seeds 1..64) together through the first
stage for ``--seconds`` robot seconds each and prints ``robot_ticks_per_s`` and the core
time per robot-tick of each part (``world_us_per_robot_tick``, ...).

Both print ``python_loop_ns``, the time of a fixed pure-Python loop, so figures from
machines of different speed can be compared.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``bench run`` or of ``bench batch`` (``parser.prog`` ends in the
    subcommand's name): each lists only its own."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    if parser.prog.split()[-1] == "batch":
        parser.set_defaults(quick=False, loop="compiled", seed=1)
        parser.add_argument(
            "--robots", type=int, default=64, help="robots (seeds 1..N) stepped as one batch"
        )
        parser.add_argument("--seconds", type=float, default=30.0, help="robot seconds per robot")
        parser.add_argument(
            "--threads", type=int, default=None, help="threads (default: one per core)"
        )
        return
    parser.set_defaults(robots=64, seconds=30.0, threads=None)
    parser.add_argument(
        "--quick",
        action="store_true",
        help="the 10-minute quick protocol (default: the paper's 3 hours)",
    )
    parser.add_argument("--seed", type=int, default=1, help="run seed")
    parser.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="YAML with a connectome: section (e.g. anchoring: {enabled: true})",
    )
    parser.add_argument(
        "--loop",
        choices=["compiled", "python"],
        default="compiled",
        help="the compiled loop, or the Python reference loop",
    )
    parser.add_argument(
        "--world",
        metavar="FILE",
        default=None,
        help="world file (YAML or ROS map YAML) (default: the double T-maze)",
    )


def machine() -> dict:
    """Versions and a speed reference (a fixed pure-Python loop, in ns)."""
    import mujoco
    import numba
    import numpy

    t = time.perf_counter_ns()
    s = 0
    for i in range(1_000_000):
        s += i
    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "mujoco": mujoco.__version__,
        "cpus": os.cpu_count(),
        "python_loop_ns": time.perf_counter_ns() - t,
    }


def _wrap_python_loop(run, totals: dict) -> None:
    """Time the reference loop's parts (instance attributes shadow the methods)."""
    agent = run.agent

    def timed(obj, name, label):
        f = getattr(obj, name)

        def g(*a, **k):
            t = time.perf_counter_ns()
            out = f(*a, **k)
            totals[label] = totals.get(label, 0) + time.perf_counter_ns() - t
            return out

        setattr(obj, name, g)

    timed(agent.world, "step", "world")
    timed(agent.brain, "step", "brain")
    timed(agent.brain.sim, "step", "network")
    timed(agent.brain, "activity", "activity")
    for s in run.strategies:
        timed(s, "decide", "decide")
    timed(run.recording, "tick", "recording")
    timed(run.scorer, "tick", "scoring")


def _connectome(path):
    """The ``connectome:`` section of a ``--config`` file (None: the default)."""
    if path is None:
        return None
    from gridbot.connectome.config import read_connectome_section

    return read_connectome_section(path)[0]


def bench_run(args: argparse.Namespace) -> dict:
    from dataclasses import replace

    from gridbot.experiment.loop.compiled import PARTS
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol
    from gridbot.world import Maze

    protocol = replace(Protocol.quick() if args.quick else Protocol.paper(), loop=args.loop)
    connectome = _connectome(getattr(args, "config", None))
    world = getattr(args, "world", None)
    # the run checks the world against its place code, as gridbot run does
    maze = Maze.from_yaml(world, max_extent=math.inf) if world else Maze.default()
    tmp = Path(tempfile.mkdtemp(prefix="gridbot-bench-"))
    try:
        run = Run(tmp / "run", maze, protocol, args.seed, connectome_config=connectome,
                  progress=False)  # fmt: skip
        run.timing = True
        totals: dict = {}
        if args.loop == "python":
            run._begin()
            _wrap_python_loop(run, totals)
        t = time.perf_counter()
        robot = {}
        if args.loop == "compiled":
            make = run._compiled

            def keep():
                robot["r"] = make()
                return robot["r"]

            run._compiled = keep
        rep = run.execute()
        total = time.perf_counter() - t
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    ticks = run.tick
    loop_s = rep["wall_seconds"]
    if args.loop == "compiled":
        parts = dict(zip(PARTS, (int(v) for v in robot["r"].parts), strict=True))
    else:
        parts = {
            "world": totals["world"],
            "encoders": totals["brain"] - totals["network"],
            "network": totals["network"],
            "decision": totals["activity"] + totals["decide"],
            "recording": totals["recording"],
            "scoring": totals["scoring"],
        }
    us = {k: round(v / ticks / 1e3, 3) for k, v in parts.items()}
    other = loop_s * 1e6 / ticks - sum(us.values())
    return {
        "protocol": "quick" if args.quick else "paper",
        "loop": args.loop,
        "seed": args.seed,
        "config": getattr(args, "config", None),
        "world": getattr(args, "world", None) or "default",
        "ticks": ticks,
        "robot_seconds": rep["robot_seconds"],
        "wall_seconds": round(loop_s, 3),
        "real_time_factor": round(rep["real_time_factor"], 2),
        "us_per_tick": round(loop_s * 1e6 / ticks, 3),
        "parts_us_per_tick": us,
        "python_us_per_tick": round(other, 3),
        "report_and_figures_seconds": round(total - loop_s, 2),
        **machine(),
    }


def bench_batch(args: argparse.Namespace) -> dict:
    from dataclasses import replace

    from gridbot.errors import ValidationError
    from gridbot.experiment.loop.compiled import PARTS
    from gridbot.experiment.loop.execute import execute_runs
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol
    from gridbot.world import Maze

    if args.robots < 1:
        raise ValidationError(f"--robots: at least 1 (got {args.robots})")
    paper = Protocol.paper()
    protocol = replace(paper, stages=(replace(paper.stages[0], seconds=float(args.seconds)),),
                       checkpoint_every_s=1e9, weight_snapshot_every_s=1e9)  # fmt: skip
    tmp = Path(tempfile.mkdtemp(prefix="gridbot-bench-"))
    robots = []
    try:
        t = time.perf_counter()
        runs = [Run(tmp / f"seed-{n}", Maze.default(), protocol, n, progress=False)
                for n in range(1, args.robots + 1)]  # fmt: skip
        for r in runs:
            r.timing = True
            make = r._compiled

            def keep(make=make):
                robots.append(make())
                return robots[-1]

            r._compiled = keep
        build_s = time.perf_counter() - t
        execute_runs(runs, progress=False, report=False, threads=args.threads)
        wall = runs[0].wall_seconds
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    robot_ticks = sum(r.tick for r in runs)
    parts = {k: sum(int(rb.parts[i]) for rb in robots) for i, k in enumerate(PARTS)}
    per = {f"{k}_us_per_robot_tick": round(v / robot_ticks / 1e3, 3) for k, v in parts.items()}
    core = sum(parts.values()) / robot_ticks / 1e3
    return {
        "robots": args.robots,
        "threads": args.threads or os.cpu_count(),
        "robot_seconds_each": args.seconds,
        "robot_ticks": robot_ticks,
        "wall_seconds": round(wall, 3),
        "robot_ticks_per_s": round(robot_ticks / wall, 1),
        "real_time_factor_per_robot": round(robot_ticks * 0.01 / args.robots / wall, 2),
        **per,
        "compiled_us_per_robot_tick": round(core, 3),
        "build_seconds": round(build_s, 2),
        **machine(),
    }


def main(args: argparse.Namespace) -> int:
    sub = getattr(args, "subcommand", "run")
    result = bench_batch(args) if sub == "batch" else bench_run(args)
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))
    sys.stdout.flush()
    return 0
