"""What a run records each tick, in the layout :mod:`gridbot.experiment.runfolder.rundata` reads.

:class:`RunRecording` declares the datasets of :data:`~gridbot.experiment.runfolder.rundata.LAYOUT`
on a :class:`~gridbot.experiment.runfolder.recorder.Recorder` and appends one tick at a time: the
true pose (ground truth, for analysis only), the odometry as the network received it, the
motor command, the stage, the decoded pose every ``decode_every`` ticks, every spike of
the network and the contact onsets; weight snapshots of the plastic projections on
request. Recording never changes the model.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from gridbot.experiment.runfolder.layout import LAYOUT, TICK_COLUMNS
from gridbot.experiment.runfolder.recorder import Recorder


class RunRecording:
    """The per-tick writer of one run (``decode_every``: ticks between decoded poses)."""

    def __init__(self, recorder: Recorder, decode_every: int = 10, scans: bool = False) -> None:
        self.rec = recorder
        self.decode_every = int(decode_every)
        self.scans = bool(scans)  # record every camera frame (protocol.record_scan)
        self._spikes = LAYOUT["spikes"]

    def declare(self, brain: Any, attrs: dict[str, Any], n_rays: int = 0) -> None:
        """Create every dataset (a new file) and write the run's attributes."""
        rec = self.rec
        if self.scans:
            rec.series(LAYOUT["scan_tick"], (), np.int64)
            rec.series(LAYOUT["scan_range"], (n_rays,), np.float32)
            rec.series(LAYOUT["scan_colour"], (n_rays,), np.int8)
        rec.series(LAYOUT["tick"], (len(TICK_COLUMNS),), np.float64)
        rec.attrs(LAYOUT["tick"])["columns"] = json.dumps(TICK_COLUMNS)
        rec.series(LAYOUT["decoded_tick"], (), np.int64)
        rec.series(LAYOUT["decoded_pose"], (3,))
        rec.declare_events(self._spikes)
        rec.series(LAYOUT["collisions"], (), np.int64)
        rec.attrs()["layers"] = json.dumps(brain.layer_slices())
        for k, v in attrs.items():
            rec.attrs()[k] = v

    def tick(self, tick: int, agent: Any, obs: Any, stage_k: int) -> None:
        """Row ``tick`` of every per-tick series (after the agent's tick ``tick``)."""
        rec = self.rec
        true = agent.true_pose()
        buf = rec.buffer(LAYOUT["tick"])
        row = buf.row()
        row[0], row[1], row[2] = true[0], true[1], math.degrees(true[2]) % 360.0
        row[3], row[4] = obs.odometry
        row[5], row[6] = agent.v, agent.omega
        row[7] = stage_k
        buf.commit()
        brain = agent.brain
        if tick % self.decode_every == 0:
            pos = brain.position(track=True)  # read unwrapped: the window follows
            rec.buffer(LAYOUT["decoded_tick"]).put(tick)
            pose = rec.buffer(LAYOUT["decoded_pose"])
            row = pose.row()
            row[0], row[1], row[2] = pos[0], pos[1], brain.heading_deg()
            pose.commit()
        rec.events(self._spikes, tick, np.flatnonzero(brain.spiked))
        if obs.new_collisions:
            rec.append(LAYOUT["collisions"], tick)
        if self.scans and obs.new_frame:
            rec.append(LAYOUT["scan_tick"], tick)
            rec.append(LAYOUT["scan_range"], obs.scan.astype(np.float32))
            rec.append(LAYOUT["scan_colour"], obs.colour.astype(np.int8))

    def snapshot_weights(self, brain: Any, tick: int) -> None:
        """Store the weights of every plastic projection as of ``tick``."""
        for name in brain.plastic_projections():
            W = brain.sim.weights(name, writable=False)
            self.rec.snapshot(f"{LAYOUT['weights']}/{name}@{tick}", W.astype(np.float32),
                              tick=tick)  # fmt: skip
