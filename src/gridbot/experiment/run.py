"""The closed loop of the paper's experiment: world <-> encoders <-> connectome <-> decoder.

``Run(out_dir, maze, protocol, seed).execute()`` runs every stage, writes the recording as it
goes, checkpoints every few robot-minutes and leaves a report. ``Run.resume(out_dir)`` picks
a stopped run up from its last checkpoint and continues to the result an uninterrupted run
would have produced (same recording, same report but for wall-clock fields).
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from gridbot.errors import ValidationError
from gridbot.experiment.agent import Agent
from gridbot.experiment.decision import Strategy, make_strategy
from gridbot.experiment.protocol import Protocol, Stage
from gridbot.experiment.recorder import Recorder
from gridbot.seeding import derive_int

CHECKPOINT = "checkpoint.pkl"
RECORDING = "recording.h5"
CHECKPOINT_VERSION = 1


@dataclass
class Counters:
    """Everything the report needs that accumulates tick by tick (checkpointed)."""

    collisions: dict[str, int] = field(default_factory=dict)
    collision_ticks: list[int] = field(default_factory=list)
    blind_tp: int = 0
    blind_fp: int = 0
    blind_fn: int = 0
    #: (tick, true x, true y, firing BC indices) every ``Agent.blind_sample_every`` blind
    #: ticks: the recalled map the robot used, scored against the walls where it was
    blind_samples: list = field(default_factory=list)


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
        self.out = Path(out_dir)
        self.maze = maze
        self.protocol = protocol
        self.seed = int(seed)
        self.connectome_config = connectome_config
        self.progress = progress
        self.stop_after_ticks = stop_after_ticks  # for tests: simulate a kill mid-way
        self.dt = 0.01
        self.stage_ticks = [int(round(s.seconds / self.dt)) for s in protocol.stages]
        self.total_ticks = sum(self.stage_ticks)
        self.strategies: list[Strategy] = [  # first: a bad strategy parameter fails fast
            make_strategy(
                s.strategy,
                derive_int(seed, "decision", s.name),
                s.vision,
                s.params,
                where=f"protocol.stages[{s.name!r}]",
            )  # fmt: skip
            for s in protocol.stages
        ]
        self.agent = Agent(maze, protocol, seed, connectome_config)
        self.counters = Counters(collisions={s.name: 0 for s in protocol.stages})
        self.tick = 0
        self.wall_seconds = 0.0
        self.recorder: Recorder | None = None

    # ---- files ------------------------------------------------------------------------------
    def _write_inputs(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        cfg = {"seed": self.seed, "protocol": self.protocol.to_dict()}
        if self.connectome_config is not None:
            cfg["connectome"] = self.connectome_config.to_dict()
        (self.out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        self.maze.to_yaml(self.out / "world.yaml")

    def _open_recording(self, mode: str) -> Recorder:
        rec = Recorder(self.out / RECORDING, mode)
        if mode == "w":
            self.agent.declare_recording(rec)
            rec.attrs()["seed"] = self.seed
            rec.attrs()["dt"] = self.dt
            rec.attrs()["stages"] = json.dumps(
                [
                    {"name": s.name, "ticks": n}
                    for s, n in zip(self.protocol.stages, self.stage_ticks, strict=True)
                ]
            )
        return rec

    # ---- checkpoints ------------------------------------------------------------------------
    def checkpoint(self) -> None:
        assert self.recorder is not None
        self.recorder.flush()
        state = {
            "version": CHECKPOINT_VERSION,
            "tick": self.tick,
            "agent": self.agent.get_state(),
            "strategies": [s.get_state() for s in self.strategies],
            "counters": self.counters,
            "recorder": self.recorder.position(),
            "wall_seconds": self.wall_seconds,
        }
        tmp = self.out / (CHECKPOINT + ".tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(state, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, self.out / CHECKPOINT)

    @classmethod
    def load(cls, out_dir: str | Path, *, progress: bool = False) -> Run:
        """The run in ``out_dir`` as of its last checkpoint (for analysis: the network,
        world and strategies restored; the recording is not opened or touched)."""
        run, _ = cls._restore(Path(out_dir), progress)
        return run

    @classmethod
    def resume(cls, out_dir: str | Path, *, progress: bool = True) -> Run:
        """A run restored from ``out_dir``'s config, world and last checkpoint, its
        recording cut back to the checkpoint, ready to :meth:`execute` on."""
        run, state = cls._restore(Path(out_dir), progress)
        run.recorder = Recorder(run.out / RECORDING, "a")
        run.recorder.truncate(state["recorder"], keep_snapshots_before=run.tick)
        return run

    @classmethod
    def _restore(cls, out: Path, progress: bool) -> tuple[Run, dict]:
        from gridbot.connectome.config import ConnectomeConfig
        from gridbot.world import Maze

        ck = out / CHECKPOINT
        if not ck.exists():
            raise ValidationError(
                f"--resume {out}: no {CHECKPOINT} in that folder; start a new run instead"
            )
        cfg = yaml.safe_load((out / "config.yaml").read_text())
        protocol = Protocol.from_dict(cfg["protocol"], where=f"{out}/config.yaml: protocol")
        cc = cfg.get("connectome")
        cc = ConnectomeConfig.from_dict(cc) if cc is not None else None
        run = cls(
            out, Maze.from_yaml(out / "world.yaml"), protocol, cfg["seed"], cc, progress=progress
        )
        with open(ck, "rb") as fh:
            state = pickle.load(fh)
        if state.get("version") != CHECKPOINT_VERSION:
            raise ValidationError(
                f"{ck}: checkpoint version {state.get('version')} is not supported"
            )
        run.tick = state["tick"]
        run.agent.set_state(state["agent"])
        for strat, s in zip(run.strategies, state["strategies"], strict=True):
            strat.set_state(s)
        # rebuilt from the saved fields: a field added since the checkpoint gets its default
        run.counters = Counters(**vars(state["counters"]))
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

    def execute(self) -> dict:
        """Run (or continue) to the end; returns the report dict. Ctrl-C stops cleanly."""
        from gridbot.experiment.report import write_report

        if self.recorder is None:
            self._write_inputs()
            self.recorder = self._open_recording("w")
            self.agent.start()
        dt = self.dt
        every_ck = max(1, int(round(self.protocol.checkpoint_every_s / dt)))
        every_w = max(1, int(round(self.protocol.weight_snapshot_every_s / dt)))
        every_p = max(1, int(round(self.protocol.progress_every_s / dt)))
        status = "complete"
        t_wall = time.perf_counter()
        wall_before = self.wall_seconds
        try:
            while self.tick < self.total_ticks:
                k, stage = self.stage_at(self.tick)
                end = min(sum(self.stage_ticks[: k + 1]), self.total_ticks)
                self.agent.enter_stage(stage)
                strategy = self.strategies[k]
                while self.tick < end:
                    self.agent.tick(self.tick, strategy, stage, self.counters, self.recorder)
                    self.tick += 1
                    if self.tick % every_w == 0:
                        self.agent.snapshot_weights(self.recorder, self.tick)
                    if self.tick % every_p == 0 and self.progress:
                        self.wall_seconds = wall_before + time.perf_counter() - t_wall
                        self._print_progress(stage)
                    if self.tick % every_ck == 0:
                        self.wall_seconds = wall_before + time.perf_counter() - t_wall
                        self.checkpoint()
                    if self.stop_after_ticks is not None and self.tick >= self.stop_after_ticks:
                        raise KeyboardInterrupt
        except KeyboardInterrupt:
            status = "interrupted"
        finally:
            self.wall_seconds = wall_before + time.perf_counter() - t_wall
        if status == "interrupted":
            self.recorder.flush()
            if self.progress:
                print(
                    f"\ninterrupted at tick {self.tick}; everything so far is flushed to "
                    f"{self.out}; continue with: gridbot run --resume {self.out}",
                    file=sys.stderr,
                )
            return {"status": status, "tick": self.tick}
        self.agent.snapshot_weights(self.recorder, self.tick)
        self.recorder.flush()
        report = write_report(self, status)
        self.checkpoint()
        self.recorder.close()
        if self.progress:
            print()
        return report

    def _print_progress(self, stage: Stage) -> None:
        robot_s = self.tick * self.dt
        rtf = robot_s / max(self.wall_seconds, 1e-9)
        pc0, pc1 = self.agent.pc_counts()
        c = sum(self.counters.collisions.values())
        line = (
            f"[{stage.name:>11}] robot {robot_s / 60:6.1f}/"
            f"{self.total_ticks * self.dt / 60:.1f} min"
            f"  RTF {rtf:5.0f}x  PC0 {pc0:3d}  PC1 {pc1:3d}  collisions {c}"
        )
        end = "\r" if sys.stdout.isatty() else "\n"
        print(line, end=end, flush=True)
