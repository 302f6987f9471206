"""``gridbot bench world --json [--soak-ticks N]``: time the world per tick and soak it.

``us_per_tick`` is the median wall time of one :meth:`MazeWorld.step` (physics, the
64-ray scan, contacts and odometry) over ``--ticks`` ticks of random driving, timed
tick by tick with ``perf_counter_ns``. The soak drives the seeded :class:`RandomWalk`
for ``--soak-ticks`` ticks (default 360,000 = one robot hour) and reports collisions,
the deepest penetration and the number of ticks with NaN in the true pose or odometry
(the scan's LaserScan NaNs do not count).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time

import numpy as np


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--ticks", type=int, default=20000, help="timed ticks (default: 20000)")
    parser.add_argument(
        "--soak-ticks", type=int, default=360_000, help="soak length (default: 360000 = 1 h)"
    )
    parser.add_argument("--seed", type=int, default=0, help="run seed (default: 0)")
    parser.add_argument("--file", help="world file (default: the double T-maze)")
    parser.add_argument(
        "--substeps", type=int, default=1, help="mj_step calls per 10 ms tick (default: 1)"
    )
    parser.add_argument("--solref", help="contact solref 'timeconst,dampratio' (tuning runs)")
    parser.add_argument("--solimp", help="contact solimp 'dmin,dmax,width' (tuning runs)")


def physics_options(args: argparse.Namespace):
    """PhysicsOptions from the tuning flags (defaults when none given)."""
    from gridbot.errors import ValidationError
    from gridbot.world.mjcf import PhysicsOptions

    kwargs: dict = {"substeps": args.substeps, "timestep": 0.01 / args.substeps}
    for name, n in (("solref", 2), ("solimp", 3)):
        text = getattr(args, name)
        if text:
            try:
                values = tuple(float(x) for x in text.split(","))
            except ValueError:
                values = ()
            if len(values) != n:
                raise ValidationError(f"--{name}: must be {n} comma-separated numbers")
            kwargs[name] = values
    return PhysicsOptions(**kwargs)


def time_ticks(world, driver, n: int) -> np.ndarray:
    """Per-tick wall times (s) of ``world.step`` (the driver is not timed)."""
    times = np.empty(n)
    clock = time.perf_counter_ns
    obs = world.reset()
    for k in range(n):
        v, w = driver(obs)
        t0 = clock()
        obs = world.step(v, w)
        times[k] = clock() - t0
    return times * 1e-9


def soak(world, driver, n: int) -> dict:
    """Drive ``n`` ticks; collisions, deepest penetration, NaN ticks, ticks/s."""
    obs = world.reset()
    nan_ticks = 0
    t0 = time.perf_counter()
    for _ in range(n):
        obs = world.step(*driver(obs))
        odo = obs.odometry
        finite = math.isfinite(odo[0]) and math.isfinite(odo[1])
        if not finite or not np.isfinite(world.data.qpos).all():
            nan_ticks += 1
    elapsed = time.perf_counter() - t0
    return {
        "soak_ticks": n,
        "soak_seconds_robot": n * 0.01,
        "soak_ticks_per_s": n / elapsed,
        "soak_collisions": len(world.collisions),
        "soak_max_penetration_m": world.max_penetration,
        "soak_nan_count": nan_ticks,
        "soak_clipped_commands": world.clip_count,
    }


def run(
    ticks: int = 20000, soak_ticks: int = 360_000, seed: int = 0, file=None, physics=None
) -> dict:
    from gridbot.world.drive import RandomWalk
    from gridbot.world.model import Maze
    from gridbot.world.mujoco_world import MazeWorld

    maze = Maze.from_yaml(file) if file else Maze.default()
    world = MazeWorld(maze, seed=seed, physics=physics)
    r = maze.robot
    times = time_ticks(world, RandomWalk(r.max_v, r.max_omega, seed), ticks)
    result = {
        "world": maze.name,
        "n_rays": len(world.ray_angles),
        "timestep_s": world.physics.timestep,
        "substeps": world.physics.substeps,
        "solref": list(world.physics.solref),
        "solimp": list(world.physics.solimp),
        "timed_ticks": ticks,
        "us_per_tick": float(np.median(times) * 1e6),
        "us_per_tick_p90": float(np.percentile(times, 90) * 1e6),
        "us_per_tick_mean": float(times.mean() * 1e6),
    }
    result.update(soak(world, RandomWalk(r.max_v, r.max_omega, seed + 1), soak_ticks))
    import mujoco

    result["mujoco"] = mujoco.__version__
    result["python"] = platform.python_version()
    return result


def main(args: argparse.Namespace) -> int:
    result = run(args.ticks, args.soak_ticks, args.seed, args.file, physics_options(args))
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>24}: {value}")
    return 0


if __name__ == "__main__":  # python -m gridbot.world.<module>, independent of gridbot.cli
    import sys

    _parser = argparse.ArgumentParser(prog=f"python -m {__spec__.name}")
    add_arguments(_parser)
    sys.exit(main(_parser.parse_args()))
