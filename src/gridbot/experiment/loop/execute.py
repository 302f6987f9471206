"""Runs to their end, stage by stage: :func:`execute_runs`, one driver for both loops.

The driver enters each stage, steps the runs (the compiled loop in spans up to the next
thing due, or the reference loop tick by tick), snapshots weights, checkpoints, saves a
map at the end of every stage, shows progress and turns Ctrl-C into a clean stop. The
runs are :class:`~gridbot.experiment.loop.run.Run` objects (taken as they come: this
module sits below ``run.py``, which calls it).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from gridbot.errors import ValidationError
from gridbot.experiment.loop.reference import reference_tick


def execute_runs(
    runs: list[Any], progress: bool = True, report: bool = True, threads: int | None = None
) -> list[dict]:
    """Run (or continue) ``runs`` to their end together, stage by stage; returns their
    reports. With ``loop: compiled`` the robots are stepped as one batch
    (:func:`gridbot.experiment.loop.compiled.step_robots`), each exactly as it would run alone; in a
    batch every report's ``wall_seconds`` is the batch's. The runs must share the
    protocol's timing (stages, checkpoint and snapshot intervals) and be at the same tick.
    Ctrl-C stops every run cleanly (each can be resumed). ``report=False`` (benchmarks)
    leaves the recordings without reports; ``threads`` caps the compiled batch's threads."""
    r0 = runs[0]
    if len(runs) > 1 and r0.protocol.ends_from_spikes:  # each run's stages end on its own
        return _one_by_one(runs, progress, report, threads)
    for r in runs:
        r._begin()
    timing = [(r.stage_ticks, r.protocol.checkpoint_every_s, r.protocol.weight_snapshot_every_s,
               r.protocol.loop, r.tick) for r in runs]  # fmt: skip
    if any(t != timing[0] for t in timing):
        raise ValidationError(
            "execute_runs: the runs of a batch must share stage lengths, checkpoint and "
            "snapshot intervals and the loop, and be at the same tick"
        )
    dt, proto = r0.dt, r0.protocol
    every_ck = max(1, int(round(proto.checkpoint_every_s / dt)))
    every_w = max(1, int(round(proto.weight_snapshot_every_s / dt)))
    every_p = max(1, int(round(proto.progress_every_s / dt)))
    every_e = max(1, int(round(END_CHECK_S / dt)))
    bar = _Progress(runs) if progress else None
    status = "complete"
    t_wall = time.perf_counter()
    wall_before = [r.wall_seconds for r in runs]

    def clock() -> None:
        for r, w in zip(runs, wall_before, strict=True):
            r.wall_seconds = w + time.perf_counter() - t_wall

    compiled = [r._compiled() for r in runs] if proto.loop == "compiled" else None
    warned: set[int] = set()  # the runs whose pool of place cells ran out (said once)
    stop_after = r0.stop_after_ticks
    try:
        while r0.tick < r0.total_ticks:
            k, stage = r0.stage_at(r0.tick)
            end = min(sum(r0.stage_ticks[: k + 1]), r0.total_ticks)
            for i, r in enumerate(runs):
                if compiled is not None:
                    compiled[i].enter(k)
                else:
                    r.agent.enter_stage(stage)
            due = (every_w, every_p, every_ck) + ((every_e,) if stage.until != "time" else ())
            while r0.tick < end:
                tick = r0.tick
                if compiled is not None:  # up to the next tick where something is due
                    stop = min(end, *(tick - tick % e + e for e in due))
                    if stop_after is not None:
                        stop = min(stop, max(stop_after, tick + 1))
                    r0._step_compiled(compiled, stop, threads)
                else:
                    for r in runs:
                        reference_tick(r, k, stage)
                tick = r0.tick
                if stage.until != "time" and tick % every_e == 0 and tick < end:
                    why = stage_over(r0, k, stage, sum(r0.stage_ticks[:k]))
                    if why is not None:  # ended from spikes: the next stages move up
                        r0.end_stage(k, why)
                        end = tick
                if tick % every_w == 0:
                    for r in runs:
                        r.recording.snapshot_weights(r.agent.brain, tick)
                if tick % every_p == 0:
                    _warn_full_pools(runs, warned, bar)
                    if bar is not None:
                        clock()
                        bar.update(stage)
                if tick % every_ck == 0:
                    clock()
                    for r in runs:
                        r.checkpoint()
                if stop_after is not None and tick >= stop_after:
                    raise KeyboardInterrupt
            for r in runs:  # the learned network at the end of each stage
                if r.stage_ended[k] is None:
                    r.end_stage(k, "time")
                r.save_map(stage.name)
    except KeyboardInterrupt:
        status = "interrupted"
    finally:
        clock()
        if bar is not None:
            bar.update(r0.stage_at(max(r0.tick - 1, 0))[1])
            bar.close()
    return [r._finish(status, report) for r in runs]


#: robot seconds between two readings of a stage's ``until`` (its end, read from spikes)
END_CHECK_S = 1.0


def stage_over(run: Any, k: int, stage: Any, start: int) -> str | None:
    """Whether stage ``k`` (begun at tick ``start``) is over before its cap: its ``until``
    when the network's spikes say so, else None. ``boundary_lap``: the wall-follower has
    closed a lap of the enclosing boundary (its count of them, kept from the place and
    rotation cells' spikes, :func:`~gridbot.experiment.decision.wall_follow._lap`) that
    recruited at most ``lap_new_share`` of the PCs recruited by then: a lap over places
    already known (the first lap, or one that went round part of the boundary only,
    recruits on new ground);
    ``no_recruitment``: no place cell has been recruited (a relay's spike taking a free
    PC, the recruitment log) for ``quiet_s``, counted from the stage's start."""
    from gridbot.experiment.decision.base import S_BOUNDARY_LAPS

    events = run.agent.brain.recruitment.events
    if stage.until == "boundary_lap":
        mark = run.stage_mark
        if mark is None or mark["stage"] != k:  # the stage's first reading
            mark = run.stage_mark = {"stage": k, "laps": 0, "pcs": len(events)}
        laps = int(run.strategies[k].st[S_BOUNDARY_LAPS])
        if laps <= mark["laps"]:
            return None
        new = len(events) - mark["pcs"]  # recruited since the last lap closed
        if new <= stage.lap_new_share * len(events):
            return "boundary_lap"
        mark["laps"], mark["pcs"] = laps, len(events)
        return None
    if stage.until == "no_recruitment":
        last = max(start, events[-1][0] if events else 0)
        quiet = int(round(stage.quiet_s / run.dt))
        return "no_recruitment" if run.tick - last >= quiet else None
    return None


def _one_by_one(runs: list[Any], progress: bool, report: bool, threads: int | None) -> list[dict]:
    """Runs whose stages end from spikes, one after the other (a batch steps its robots
    through the same stages together). After a Ctrl-C the runs not yet run are written at
    their start, so that ``--resume`` of the batch folder continues every one."""
    reps: list[dict] = []
    for i, r in enumerate(runs):
        r.say_stopped, r.resume_folder = True, runs[0].resume_folder
        reps.append(execute_runs([r], progress, report, threads)[0])
        if reps[-1].get("status") != "complete":
            for rest in runs[i + 1 :]:
                rest._begin()
                rest.checkpoint()
                rest.recording.rec.close()
                reps.append({"status": "interrupted", "tick": 0})
            break
    return reps


def _warn_full_pools(runs: list[Any], warned: set[int], bar: Any) -> None:
    """Say once per run, while it runs, that its pool of place cells ran out: a relay
    fired with no free PC left, so that place went unlearned."""
    for i, r in enumerate(runs):
        n = r.agent.brain.recruitment.exhausted
        if n and i not in warned:
            warned.add(i)
            pool = r.agent.conn.config.place.pool
            msg = (f"gridbot run: warning: {r.out}: all {pool} place cells are recruited "
                   f"(t = {r.tick * r.dt:.0f} s); places from now on go unlearned "
                   f"(pc_out_of_cells_events in the report); give a larger "
                   f"connectome.place.n_cells")  # fmt: skip
            if bar is not None:
                bar.bar.write(msg, file=sys.stderr)
            else:
                print(msg, file=sys.stderr)


class _Progress:
    """A tqdm bar of robot minutes, with the real-time factor, PC counts and collisions
    (summed over the runs of a batch)."""

    def __init__(self, runs: list[Any]) -> None:
        from tqdm.auto import tqdm

        self.runs = runs
        run = runs[0]
        minutes = run.total_ticks * run.dt / 60
        label = "robot-min" + (f" x {len(runs)} robots" if len(runs) > 1 else "")
        self.bar = tqdm(
            total=round(minutes, 2),
            initial=round(run.tick * run.dt / 60, 2),
            unit="robot-min",
            bar_format="{desc} {percentage:3.0f}%|{bar:20}| {n:.1f}/{total:.1f} "
            + label
            + " [{elapsed}<{remaining}{postfix}]",
            dynamic_ncols=True,
            mininterval=0,  # updated every protocol.progress_every_s of robot time
        )

    def update(self, stage: Any) -> None:
        runs, run = self.runs, self.runs[0]
        robot_s = run.tick * run.dt
        types = [r.agent.brain.pc_types for r in runs]
        rtf = robot_s * len(runs) / max(run.wall_seconds, 1e-9)
        self.bar.set_description(f"[{stage.name}]", refresh=False)
        self.bar.set_postfix_str(
            f"RTF {rtf:.0f}x, PC0 {sum(int((t == 0).sum()) for t in types)}, "
            f"PC1 {sum(int((t == 1).sum()) for t in types)}, "
            f"collisions {sum(sum(r.counters.collisions.values()) for r in runs)}",
            refresh=False,
        )
        self.bar.total = round(run.total_ticks * run.dt / 60, 2)  # a stage may end early
        self.bar.update(round(robot_s / 60, 2) - self.bar.n)

    def close(self) -> None:
        self.bar.close()
