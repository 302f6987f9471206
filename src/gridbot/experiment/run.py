"""The closed loop of the paper's experiment: world <-> encoders <-> connectome <-> decoder.

``Run(out_dir, maze, protocol, seed).execute()`` runs every stage, writes the recording as it
goes, checkpoints every few robot-minutes and leaves a report. ``Run.resume(out_dir)`` picks
a stopped run up from its last checkpoint and continues to the result an uninterrupted run
would have produced (same recording, same report but for wall-clock fields). ``Run`` writes
into the folder it is given; :func:`gridbot.run` and ``gridbot run`` choose and check it
(:mod:`gridbot.experiment.folders`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gridbot.constants import TICK_S
from gridbot.experiment import checkpoint
from gridbot.experiment.agent import Agent
from gridbot.experiment.decision import Strategy, make_strategy
from gridbot.experiment.protocol import Protocol, Stage
from gridbot.experiment.recorder import Recorder
from gridbot.experiment.recording import RunRecording
from gridbot.experiment.rundata import RECORDING
from gridbot.experiment.scoring import Counters, Scorer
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

        self.out = Path(out_dir)
        self.maze = maze
        self.protocol = protocol
        self.seed = int(seed)
        self.connectome_config = connectome_config
        self.progress = progress
        self.stop_after_ticks = stop_after_ticks  # for tests: simulate a kill mid-way
        self.dt = TICK_S
        self.stage_ticks = [int(round(s.seconds / self.dt)) for s in protocol.stages]
        self.total_ticks = sum(self.stage_ticks)
        cfg = connectome_config or ConnectomeConfig()
        self.strategies: list[Strategy] = [  # first: a bad strategy parameter fails fast
            make_strategy(
                s.strategy,
                derive_int(seed, "decision", s.name),
                s.vision,
                s.params,
                where=f"protocol.stages[{s.name!r}]",
                n_directions=cfg.step.n_directions,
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

    @property
    def counters(self) -> Counters:
        return self.scorer.counters

    # ---- files ------------------------------------------------------------------------------
    def _write_inputs(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        cfg = {"seed": self.seed, "protocol": self.protocol.to_dict()}
        if self.connectome_config is not None:
            cfg["connectome"] = self.connectome_config.to_dict()
        (self.out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        self.maze.to_yaml(self.out / "world.yaml")

    def _new_recording(self) -> RunRecording:
        import json

        recording = RunRecording(Recorder(self.out / RECORDING, "w"))
        stages = [{"name": s.name, "ticks": n}
                  for s, n in zip(self.protocol.stages, self.stage_ticks, strict=True)]  # fmt: skip
        attrs = {"seed": self.seed, "dt": self.dt, "stages": json.dumps(stages)}
        recording.declare(self.agent.brain, attrs)
        return recording

    # ---- checkpoints ------------------------------------------------------------------------
    def checkpoint(self) -> None:
        assert self.recording is not None
        self.recording.rec.flush()
        checkpoint.write(
            self.out,
            {
                "tick": self.tick,
                "agent": self.agent.get_state(),
                "strategies": [s.get_state() for s in self.strategies],
                "counters": self.counters,
                "recorder": self.recording.rec.position(),
                "wall_seconds": self.wall_seconds,
            },
        )

    @classmethod
    def resume(cls, out_dir: str | Path, *, progress: bool = True) -> Run:
        """A run restored from ``out_dir``'s config, world and last checkpoint, its
        recording cut back to the checkpoint, ready to :meth:`execute` on."""
        run, state = cls._restore(Path(out_dir), progress)
        run.recording = RunRecording(Recorder(run.out / RECORDING, "a"))
        run.recording.rec.truncate(state["recorder"], keep_snapshots_before=run.tick)
        return run

    @classmethod
    def _restore(cls, out: Path, progress: bool) -> tuple[Run, dict]:
        from gridbot.experiment.rundata import RunData

        state = checkpoint.read(out)
        data = RunData(out)
        cc = data.connectome_config if data.config.get("connectome") is not None else None
        run = cls(out, data.maze, data.protocol, data.seed, cc, progress=progress)
        run.tick = state["tick"]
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

    def execute(self) -> dict:
        """Run (or continue) to the end; returns the report dict. Ctrl-C stops cleanly."""
        from gridbot.experiment.report import write_report

        if self.recording is None:
            self._write_inputs()
            self.recording = self._new_recording()
            self.agent.start()
        agent, recording, scorer = self.agent, self.recording, self.scorer
        dt = self.dt
        every_ck = max(1, int(round(self.protocol.checkpoint_every_s / dt)))
        every_w = max(1, int(round(self.protocol.weight_snapshot_every_s / dt)))
        every_p = max(1, int(round(self.protocol.progress_every_s / dt)))
        bar = _Progress(self) if self.progress else None
        status = "complete"
        t_wall = time.perf_counter()
        wall_before = self.wall_seconds
        try:
            while self.tick < self.total_ticks:
                k, stage = self.stage_at(self.tick)
                end = min(sum(self.stage_ticks[: k + 1]), self.total_ticks)
                agent.enter_stage(stage)
                strategy = self.strategies[k]
                while self.tick < end:
                    tick = self.tick
                    obs = agent.tick(tick, strategy)
                    recording.tick(tick, agent, obs, k)
                    scorer.tick(tick, stage, agent, obs, agent.activity)
                    self.tick = tick = tick + 1
                    if tick % every_w == 0:
                        recording.snapshot_weights(agent.brain, tick)
                    if bar is not None and tick % every_p == 0:
                        self.wall_seconds = wall_before + time.perf_counter() - t_wall
                        bar.update(stage)
                    if tick % every_ck == 0:
                        self.wall_seconds = wall_before + time.perf_counter() - t_wall
                        self.checkpoint()
                    if self.stop_after_ticks is not None and tick >= self.stop_after_ticks:
                        raise KeyboardInterrupt
        except KeyboardInterrupt:
            status = "interrupted"
        finally:
            self.wall_seconds = wall_before + time.perf_counter() - t_wall
            if bar is not None:
                bar.update(self.stage_at(max(self.tick - 1, 0))[1])
                bar.close()
        if status == "interrupted":
            recording.rec.flush()
            if self.progress:
                print(
                    f"interrupted at tick {self.tick}; everything so far is flushed to "
                    f"{self.out}; continue with: gridbot run --resume {self.out}",
                    file=sys.stderr,
                )
            return {"status": status, "tick": self.tick}
        recording.snapshot_weights(agent.brain, self.tick)
        recording.rec.flush()
        report = write_report(self, status)
        self.checkpoint()
        recording.rec.close()
        return report


class _Progress:
    """A tqdm bar of robot minutes, with the real-time factor, PC counts and collisions."""

    def __init__(self, run: Run) -> None:
        from tqdm.auto import tqdm

        self.run = run
        minutes = run.total_ticks * run.dt / 60
        self.bar = tqdm(
            total=round(minutes, 2),
            initial=round(run.tick * run.dt / 60, 2),
            unit="robot-min",
            bar_format="{desc} {percentage:3.0f}%|{bar:20}| {n:.1f}/{total:.1f} robot-min "
            "[{elapsed}<{remaining}{postfix}]",
            dynamic_ncols=True,
            mininterval=0,  # updated every protocol.progress_every_s of robot time
        )

    def update(self, stage: Stage) -> None:
        run = self.run
        robot_s = run.tick * run.dt
        types = run.agent.brain.pc_types
        self.bar.set_description(f"[{stage.name}]", refresh=False)
        self.bar.set_postfix_str(
            f"RTF {robot_s / max(run.wall_seconds, 1e-9):.0f}x, PC0 {int((types == 0).sum())}, "
            f"PC1 {int((types == 1).sum())}, collisions {sum(run.counters.collisions.values())}",
            refresh=False,
        )
        self.bar.update(round(robot_s / 60, 2) - self.bar.n)

    def close(self) -> None:
        self.bar.close()
