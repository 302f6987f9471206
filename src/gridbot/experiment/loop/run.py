"""The closed loop of the paper's experiment: world <-> encoders <-> connectome <-> decoder.

``Run(out_dir, maze, protocol, seed).execute()`` runs every stage, writes the recording as it
goes, checkpoints every few robot-minutes and leaves a report. ``Run.resume(out_dir)`` picks
a stopped run up from its last checkpoint and continues to the result an uninterrupted run
would have produced (same recording, same report but for wall-clock fields). ``Run`` writes
into the folder it is given; :func:`gridbot.run` and ``gridbot run`` choose and check it
(:mod:`gridbot.experiment.runfolder.folders`).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gridbot.constants import TICK_S
from gridbot.experiment.decision import Strategy, make_strategy
from gridbot.experiment.loop.agent import Agent
from gridbot.experiment.protocol import Protocol, Stage
from gridbot.experiment.runfolder import checkpoint
from gridbot.experiment.runfolder.layout import RECORDING
from gridbot.experiment.runfolder.recorder import Recorder
from gridbot.experiment.runfolder.recording import RunRecording
from gridbot.experiment.scoring.tallies import Counters, Scorer
from gridbot.seeding import derive_int


class Run:
    """One run of the protocol in one world with one connectome and one seed."""

    def __init__(
        self,
        out_dir: str | Path,
        maze: Any,
        protocol: Protocol,
        seed: int = 1,
        connectome_config: Any = None,
        *,
        progress: bool = True,
        stop_after_ticks: int | None = None,
    ) -> None:
        from gridbot.connectome.config import ConnectomeConfig
        from gridbot.experiment.protocol import odometry_defaults
        from gridbot.experiment.sizing import place_cells_for, sized_for

        # anchoring.enabled and motor.load_threshold: auto, resolved from the odometry,
        # place.n_cells: auto and the stages' s_per_m2 / s_per_m from the world (and
        # recorded so)
        connectome_config = odometry_defaults(connectome_config, protocol)
        connectome_config = place_cells_for(connectome_config, maze)
        protocol = sized_for(protocol, maze)
        self.out = Path(out_dir)
        self.maze = maze
        self.protocol = protocol
        self.seed = int(seed)
        self.connectome_config = connectome_config
        self.progress = progress
        self.stop_after_ticks = stop_after_ticks  # for tests: simulate a kill mid-way
        #: a saved map to start from (``load_map``): ``{"agent": state, "exact": bool}``
        self.start_from: dict | None = None
        #: time the parts of each compiled tick (``gridbot bench run``)
        self.timing = False
        self.dt = TICK_S
        self.stage_ticks = [int(round(s.seconds / self.dt)) for s in protocol.stages]
        self.total_ticks = sum(self.stage_ticks)
        #: what ended each stage (None: not yet): "time", or its ``until`` read from spikes
        self.stage_ended: list[str | None] = [None] * len(protocol.stages)
        #: what a stage's ``until: boundary_lap`` has read so far (execute.stage_over)
        self.stage_mark: dict | None = None
        cfg = connectome_config or ConnectomeConfig()
        self.strategies: list[Strategy] = [  # first: a bad strategy parameter fails fast
            make_strategy(
                s.strategy,
                derive_int(seed, "decision", s.name),
                s.vision,
                s.params,
                where=f"protocol.stages[{s.name!r}]",
                n_directions=cfg.step.n_directions,
                hd_cells=cfg.head_direction.n_cells,
                spike_m=cfg.odometry.distance_per_spike,
                block_deg=cfg.step.block_deg,
            )  # fmt: skip
            for s in protocol.stages
        ]
        self.agent = Agent(maze, protocol, seed, connectome_config)
        self.scorer = Scorer(
            [s.name for s in protocol.stages],
            np.degrees(self.agent.base.ray_angles),
            float(cfg.sensory.band_edges[1]),
        )
        self.tick = 0
        self.wall_seconds = 0.0
        self.recording: RunRecording | None = None
        #: the folder the interrupt message's ``--resume`` names (a batch's top folder;
        #: default: this run's), and whether this run prints it (in a batch, one does)
        self.resume_folder: Path | None = None
        self.say_stopped = True
        #: the tick of the last checkpoint written (None: none yet)
        self.checkpoint_tick: int | None = None

    @property
    def counters(self) -> Counters:
        return self.scorer.counters

    def _built_config(self):
        """The connectome config this run builds, ``auto`` anchoring and load threshold
        resolved (None: the default, whose ``auto`` settings resolved off for this
        odometry)."""
        import dataclasses

        from gridbot.connectome.config import ConnectomeConfig

        if self.connectome_config is not None:
            return self.connectome_config
        cfg = ConnectomeConfig()
        return dataclasses.replace(cfg, anchoring=cfg.anchoring.resolved(False),
                                   motor=cfg.motor.resolved(False))  # fmt: skip

    # ---- files ------------------------------------------------------------------------------
    def _write_inputs(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        cfg = {"seed": self.seed, "protocol": self.protocol.to_dict()}
        # always the network the run builds (since the gate module, 2026-12-24: a folder
        # without a connectome section ran the four-module network of before, RunData)
        cfg["connectome"] = self._built_config().to_dict()
        if self.start_from is not None:  # provenance: the saved map this run started from
            keys = ("source", "stage", "exact") + (
                ("kidnap",) if self.start_from.get("kidnap") else ()
            )
            cfg["load_map"] = {k: self.start_from[k] for k in keys}
        (self.out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        self.maze.to_yaml(self.out / "world.yaml")

    def _new_recording(self) -> RunRecording:
        import json

        recording = RunRecording(Recorder(self.out / RECORDING, "w"),
                                 scans=self.protocol.record_scan)  # fmt: skip
        rays = np.degrees(self.agent.base.ray_angles)
        attrs = {"seed": self.seed, "dt": self.dt, "stages": self._stages_attr(),
                 "ray_angles_deg": json.dumps(rays.tolist())}  # fmt: skip
        recording.declare(self.agent.brain, attrs, n_rays=rays.size)
        return recording

    def _stages_attr(self) -> str:
        """The recording's ``stages``: the ticks of each stage (planned, or as it ended) and,
        once a stage may end from spikes, what ended it."""
        import json

        stages = [{"name": s.name, "ticks": n}
                  for s, n in zip(self.protocol.stages, self.stage_ticks, strict=True)]  # fmt: skip
        if self.protocol.ends_from_spikes:
            for d, ended in zip(stages, self.stage_ended, strict=True):
                d["ended"] = ended
        return json.dumps(stages)

    def end_stage(self, k: int, why: str) -> None:
        """End stage ``k`` now (``why``: what ended it): the stages after it move up, and
        the recording says how long it lasted."""
        if why != "time":
            self.stage_ticks[k] = self.tick - sum(self.stage_ticks[:k])
            self.total_ticks = sum(self.stage_ticks)
        self.stage_ended[k] = why
        if self.protocol.ends_from_spikes:
            self.recording.rec.attrs()["stages"] = self._stages_attr()

    # ---- checkpoints ------------------------------------------------------------------------
    def _state(self) -> dict:
        return {
            "tick": self.tick,
            "stage_ticks": list(self.stage_ticks),
            "stage_ended": list(self.stage_ended),
            "stage_mark": self.stage_mark,
            "agent": self.agent.get_state(),
            "strategies": [s.get_state() for s in self.strategies],
            "counters": self.counters,
            "recorder": self.recording.rec.position(),
            "wall_seconds": self.wall_seconds,
        }

    def checkpoint(self) -> None:
        assert self.recording is not None
        self.recording.rec.flush()
        checkpoint.write(self.out, self._state())
        self.checkpoint_tick = self.tick

    def save_map(self, stage: str) -> None:
        """The state at the end of ``stage``: ``maps/<stage>.npz``, a saved map a new run
        can start from (``gridbot run --load-map``)."""
        self.recording.rec.flush()
        (self.out / "maps").mkdir(exist_ok=True)
        checkpoint.write(self.out, self._state(), name=f"maps/{stage}.npz")

    @classmethod
    def resume(cls, out_dir: str | Path, *, progress: bool = True) -> Run:
        """A run restored from ``out_dir``'s config, world and last checkpoint, its
        recording cut back to the checkpoint, ready to :meth:`execute` on."""
        run, state = cls._restore(Path(out_dir), progress)
        run.recording = RunRecording(Recorder(run.out / RECORDING, "a"),
                                     scans=run.protocol.record_scan)  # fmt: skip
        run.recording.rec.truncate(state["recorder"], keep_snapshots_before=run.tick)
        if run.protocol.ends_from_spikes:  # the stages as they stood at the checkpoint
            run.recording.rec.attrs()["stages"] = run._stages_attr()
        return run

    @classmethod
    def _restore(cls, out: Path, progress: bool) -> tuple[Run, dict]:
        from gridbot.experiment.runfolder.rundata import RunData

        state = checkpoint.read(out)
        data = RunData(out)
        data.check_recording()  # a damaged recording.h5 cannot be continued: say so first
        cc = data.connectome_config  # a folder without one ran the paper's network
        run = cls(out, data.maze, data.protocol, data.seed, cc, progress=progress)
        run.tick = run.checkpoint_tick = state["tick"]
        if "stage_ticks" in state:  # stages ended from spikes (checkpoints since 2026-12-24)
            run.stage_ticks = [int(n) for n in state["stage_ticks"]]
            run.total_ticks = sum(run.stage_ticks)
            run.stage_ended = list(state["stage_ended"])
            run.stage_mark = state.get("stage_mark")
        run.agent.set_state(state["agent"])
        for strat, s in zip(run.strategies, state["strategies"], strict=True):
            strat.set_state(s)
        # rebuilt from the saved fields: a field added since the checkpoint gets its default
        run.scorer.counters = Counters(**vars(state["counters"]))
        run.wall_seconds = state["wall_seconds"]
        return run, state

    # ---- the loop ---------------------------------------------------------------------------
    def stage_at(self, tick: int) -> tuple[int, Stage]:
        acc = 0
        for k, n in enumerate(self.stage_ticks):
            acc += n
            if tick < acc:
                return k, self.protocol.stages[k]
        return len(self.stage_ticks) - 1, self.protocol.stages[-1]

    def _compiled(self):
        from gridbot.experiment.loop.compiled import CompiledRobot

        return CompiledRobot(self, timing=self.timing)

    def _step_compiled(self, robots: list, stop: int, threads: int | None = None) -> None:
        from gridbot.experiment.loop.compiled import step_robots

        step_robots(robots, stop, self.recording.decode_every, self.scorer.blind_sample_m,
                    self.scorer.border_near_m, threads)  # fmt: skip

    def execute(self) -> dict:
        """Run (or continue) to the end; returns the report dict. Ctrl-C stops cleanly."""
        from gridbot.experiment.loop.execute import execute_runs

        return execute_runs([self], progress=self.progress)[0]

    # ---- pieces of execute_runs -----------------------------------------------------------
    def _begin(self) -> None:
        if self.recording is None:
            self._write_inputs()
            self.recording = self._new_recording()
            self.agent.start()
            if self.start_from is not None:
                self._apply_start()

    def _apply_start(self) -> None:
        """Start from a saved map: the learned network and, unless the robot was placed
        in another world or pose, the world exactly as the map left it."""
        state = self.start_from["agent"]
        if self.start_from.get("exact", True):
            self.agent.set_base_state(state)
        elif self.start_from.get("kidnap"):  # carried off: the brain keeps its old pose
            self.agent.brain.set_state(state["brain"])
        else:  # the brain keeps what it learned; its bumps move to the new start pose
            s = self.maze.start
            xmin, ymin, xmax, ymax = self.maze.bounds()
            self.agent.brain.set_state(state["brain"])
            self.agent.brain.recalibrate(math.degrees(s.heading), (s.x, s.y),
                                         ((xmin + xmax) / 2, (ymin + ymax) / 2))  # fmt: skip

    def stopped_message(self) -> str:
        """What an interrupted run says: where it stopped, and how to continue it (from
        its last checkpoint) or, before the first checkpoint, that it cannot be."""
        at = f"interrupted at robot minute {self.tick * self.dt / 60:.1f} (tick {self.tick})"
        folder = self.resume_folder or self.out
        if not (self.out / checkpoint.CHECKPOINT).exists():
            return (
                f"{at}, before the run's first checkpoint: {folder} holds only its start, "
                f"which cannot be continued; run it again (with --out {folder} --force to "
                f"reuse that folder)"
            )
        ck = self.checkpoint_tick
        minute = f", robot minute {ck * self.dt / 60:.1f}" if ck is not None else ""
        return (
            f"{at}; everything so far is flushed to {self.out}; continue with: gridbot run "
            f"--resume {folder} (from the last checkpoint{minute})"
        )

    def _finish(self, status: str, report: bool = True) -> dict:
        from gridbot.experiment.report.build import write_report

        rec = self.recording
        if status == "interrupted":
            rec.rec.close()  # flushed and released: another process may resume it now
            if self.say_stopped:  # with or without a progress bar
                print(self.stopped_message(), file=sys.stderr)
            return {"status": status, "tick": self.tick}
        rec.snapshot_weights(self.agent.brain, self.tick)
        rec.rec.flush()
        if not report:  # benchmarks: the recording is complete, no report or checkpoint
            rec.rec.close()
            return {"status": status, "tick": self.tick}
        rep = write_report(self, status)
        self.checkpoint()
        rec.rec.close()
        return rep
