"""The robot: a MuJoCo world, its sensor faults, and the connectome running on the engine.

One :meth:`Agent.tick` is one 10 ms step of the closed loop::

    obs = world.step(v, omega)                      # physics, depth scan, odometry
    v, omega = brain.step(scan, colour, odometry,   # encoders -> SNN -> motor decoding
                          decision.drive, decision.recruit)
    decision = strategy.decide(activity)            # reads network activity only

Ground truth (true pose, the unfaulted scan) is read here only to record and score.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from gridbot.connectome import Brain, Connectome, decode
from gridbot.connectome.head_direction import FWD
from gridbot.experiment.decision import Activity, Decision, Strategy
from gridbot.experiment.protocol import Protocol, Stage
from gridbot.experiment.recorder import Recorder
from gridbot.seeding import derive_int

if TYPE_CHECKING:
    from gridbot.world import ScanConfig

#: columns of the per-tick table ``tick`` in the recording
TICK_COLUMNS = ["x", "y", "heading_deg", "odo_v", "odo_omega", "cmd_v", "cmd_omega", "stage"]


class Agent:
    def __init__(self, maze: Any, protocol: Protocol, seed: int, connectome_config: Any = None):
        from gridbot.world import MazeWorld

        self.maze = maze
        self.protocol = protocol
        self.conn = Connectome(connectome_config)
        maze.check_extent(self.conn.unique_range())  # the grid code must be unique over it
        cfg = self.conn.config
        self.base = MazeWorld(
            maze,
            seed=derive_int(seed, "world"),
            odometry=protocol.odometry.model(),
            scan=scan_for(cfg.sensory.fov_deg),
        )
        self.brain = Brain(
            self.conn,
            backend=protocol.backend,
            seed=derive_int(seed, "brain"),
            n_rays=len(self.base.ray_angles),
            ray_angles_deg=np.degrees(self.base.ray_angles),
        )
        self.sim = self.brain.sim
        self.n_pc = cfg.place.n_cells
        self.border_near_m = float(cfg.sensory.band_edges[1])
        self.goal_near_m = float(cfg.sensory.band_edges[1]) + 0.15
        self.clearance_m = self.border_near_m - maze.robot.radius
        self.n_bc = cfg.border.n_directions
        self.world: Any = self.base
        self._stage_k = 0
        self.decode_every = 10  # ticks between decoded-pose samples (0.1 s)
        self.blind_sample_every = 50  # ticks between samples of the map in use (0.5 s)
        self.wrappers: list[Any] = []
        self.v = self.omega = 0.0
        self.decision = Decision(np.zeros(cfg.step.n_directions), 0.0)
        self._n_events = 0  # recruitment events seen so far (to flag a new one)
        b = self.sim.built
        self._spiked = b.spiked
        sl = b.pop_slices
        self._sl = sl
        self._n_near = len(self.conn.sbc_offsets_deg)
        self._left = self.conn.sbc_offsets_deg > 0  # near band, CCW (left) of the heading
        self._right = self.conn.sbc_offsets_deg < 0
        self._ray_deg = np.degrees(self.base.ray_angles)
        self._i_fwd = sl["speed"].start + FWD  # the forward speed cell

    # ---- lifecycle ----------------------------------------------------------------------
    def start(self) -> None:
        self.base.reset()
        s = self.maze.start
        xmin, ymin, xmax, ymax = self.maze.bounds()
        self.brain.reset(
            heading_deg=math.degrees(s.heading),
            position=(s.x, s.y),
            decode_centre=((xmin + xmax) / 2, (ymin + ymax) / 2),
        )

    def enter_stage(self, stage: Stage) -> None:
        """Build this stage's fault wrappers around the world (stateless; idempotent)."""
        from gridbot.world import SectorLoss, VisionOff

        w: Any = self.base
        self.wrappers = []
        if stage.dead_sectors:
            w = SectorLoss(w, [tuple(math.radians(a) for a in s) for s in stage.dead_sectors])
            self.wrappers.append(w)
        if not stage.vision:
            w = VisionOff(w)
            self.wrappers.append(w)
        self.world = w
        self._stage_k = [s.name for s in self.protocol.stages].index(stage.name)

    def declare_recording(self, rec: Recorder) -> None:
        rec.series("tick", (len(TICK_COLUMNS),), np.float64)
        rec.attrs("tick")["columns"] = json.dumps(TICK_COLUMNS)
        rec.series("decoded/tick", (), np.int64)
        rec.series("decoded/pose", (3,))
        rec.declare_events("spikes")
        rec.series("collisions", (), np.int64)
        layers = {k: [s.start, s.stop] for k, s in self._sl.items()}
        rec.attrs()["layers"] = json.dumps(layers)

    # ---- one tick -----------------------------------------------------------------------
    def tick(
        self, tick: int, strategy: Strategy, stage: Stage, counters: Any, rec: Recorder
    ) -> None:
        """Robot tick ``tick`` (0-based; row ``tick`` of every per-tick series)."""
        raw = self.base.step(self.v, self.omega)
        obs = raw
        for w in self.wrappers:
            obs = w.observation(obs)
        brain = self.brain
        v, omega = brain.step(
            obs.scan, obs.colour, obs.odometry, self.decision.drive, self.decision.recruit
        )
        act = self._activity(tick)
        self.decision = strategy.decide(act)
        self.v, self.omega = v, omega
        true = self.base.true_pose()
        buf = rec.buffer("tick")
        row = buf.row()
        row[0], row[1], row[2] = true[0], true[1], math.degrees(true[2]) % 360.0
        row[3], row[4] = obs.odometry
        row[5], row[6] = v, omega
        row[7] = self._stage_k
        buf.commit()
        if tick % self.decode_every == 0:
            pos = brain.position()
            rec.buffer("decoded/tick").put(tick)
            pose_buf = rec.buffer("decoded/pose")
            row = pose_buf.row()
            row[0], row[1], row[2] = pos[0], pos[1], brain.heading_deg()
            pose_buf.commit()
        rec.events("spikes", tick, np.flatnonzero(self._spiked))
        if raw.new_collisions:
            counters.collisions[stage.name] += 1
            counters.collision_ticks.append(tick)
            rec.append("collisions", tick)
        if not stage.vision:
            self._score_blind(raw, true, counters)
            if tick % self.blind_sample_every == 0:  # the recalled map where the robot is
                bc = tuple(np.flatnonzero(self._spiked[self._sl["bc"]]).tolist())
                counters.blind_samples.append((tick, float(true[0]), float(true[1]), bc))

    def _activity(self, tick: int) -> Activity:
        sp, sl = self._spiked, self._sl
        n_events = len(self.brain.recruitment.events)
        recruited = n_events > self._n_events
        self._n_events = n_events
        active = self.brain.pc_types[np.flatnonzero(sp[sl["pc"]])]
        near = sp[sl["sbc"]][: self._n_near]
        return Activity(
            tick=tick,
            heading=self.brain.heading_deg,
            sdc=sp[sl["sdc"]],
            bc=sp[sl["bc"]],
            pc0_active=bool((active == 0).any()),
            pc1_active=bool((active == 1).any()),
            pc_recruited=recruited,
            border_near=bool(near.any()),
            lmc=bool(sp[sl["lmc"]][0]),
            near_left=bool(near[self._left].any()),
            near_right=bool(near[self._right].any()),
            moved=bool(sp[self._i_fwd]),
        )

    def _score_blind(self, raw: Any, true: np.ndarray, counters: Any) -> None:
        """Recalled BCs now against what vision would have given (true scan, true heading),
        compared in the directions the camera covers (vision says nothing about the rest)."""
        tp, fp, fn = _blind_agreement(math.degrees(true[2]), self._ray_deg, raw.scan,
                                      self.border_near_m, self._spiked[self._sl["bc"]])  # fmt: skip
        counters.blind_tp += tp
        counters.blind_fp += fp
        counters.blind_fn += fn

    # ---- state --------------------------------------------------------------------------
    def get_state(self) -> dict:
        return {
            "world": self.base.get_state(),
            "brain": self.brain.get_state(),
            "v": self.v,
            "omega": self.omega,
            "decision": (self.decision.drive.copy(), self.decision.recruit),
            "n_events": self._n_events,
        }

    def set_state(self, s: dict) -> None:
        self.base.set_state(s["world"])
        self.brain.set_state(s["brain"])
        self.v, self.omega = s["v"], s["omega"]
        self.decision = Decision(s["decision"][0].copy(), s["decision"][1])
        self._n_events = s["n_events"]

    def snapshot_weights(self, rec: Recorder, tick: int) -> None:
        for name, proj in self.conn.network.projections.items():
            if proj.plasticity is not None:
                W = self.sim.weights(name)
                rec.snapshot(f"weights/{name}@{tick}", W.astype(np.float32), tick=tick)

    # ---- analysis (the connectome's own decoders on the learned weights) ----------------
    def pc_counts(self) -> tuple[int, int]:
        types = self.brain.pc_types
        return int((types == 0).sum()), int((types == 1).sum())

    def out_of_cells_events(self) -> int:
        return int(self.brain.recruitment.exhausted)

    def place_cells_at(self, points: np.ndarray) -> np.ndarray:
        return decode.pc_firing(self.conn, self.sim, points)

    def border_cells_at(self, points: np.ndarray) -> np.ndarray:
        return decode.bc_recall(self.conn, self.sim, points)

    def goal_cells_at(self, points: np.ndarray) -> np.ndarray:
        return decode.goal_recall(self.conn, self.sim, points)

    def place_field_summary(self, resolution: float = 0.025):
        """Per recruited PC: centre (k, 2) and equivalent radius (k,) of its largest field
        blob in the reachable free space, type (k,) and recruitment tick (k,)."""
        from scipy import ndimage

        from gridbot.world import geometry

        fs = geometry.free_space_mask(self.maze, resolution, 0.0)
        gx, gy = np.meshgrid(fs.xs, fs.ys)
        pts = np.stack([gx[fs.mask], gy[fs.mask]], axis=1)
        types = self.brain.pc_types
        pcs = np.flatnonzero(types >= 0)
        fire = self.place_cells_at(pts)[:, pcs]
        centres = np.full((pcs.size, 2), np.nan)
        radii = np.zeros(pcs.size)
        grid = np.zeros(fs.mask.shape, bool)
        for j in range(pcs.size):  # analysis only, once per run
            grid[:] = False
            grid[fs.mask] = fire[:, j]
            labels, n = ndimage.label(grid, structure=np.ones((3, 3)))
            if n == 0:
                continue
            sizes = np.bincount(labels.ravel())[1:]
            big = labels == 1 + int(np.argmax(sizes))
            centres[j] = gx[big].mean(), gy[big].mean()
            radii[j] = np.sqrt(big.sum() * resolution**2 / np.pi)
        recruit_tick = np.full(self.n_pc, -1, np.int64)
        for t, pc, _ in self.brain.recruitment.events:  # analysis only, once per run
            recruit_tick[pc] = t
        return centres, radii, types[pcs], recruit_tick[pcs]


def scan_for(fov_deg: float) -> ScanConfig:
    """The camera scan for the connectome's field of view (one source of truth): the
    default 64 rays up to 64°, one ray per degree beyond, so every 1° SBC offset of a
    wider view still gets a ray."""
    from gridbot.world import ScanConfig

    n = ScanConfig().n_rays
    return ScanConfig(fov_deg=float(fov_deg), n_rays=max(n, int(math.ceil(fov_deg)) + 1))


@njit(cache=True, nogil=True)
def _blind_agreement(heading_deg, ray_deg, scan, near_m, bc):  # pragma: no cover
    """``(tp, fp, fn)`` of the BC spikes ``bc`` against the walls the scan sees nearer
    than ``near_m``, over the BC directions the rays cover (10° bins of true heading +
    ray angle)."""
    n = bc.size
    width = 360.0 / n
    seen = np.zeros(n, np.bool_)
    truth = np.zeros(n, np.bool_)
    for i in range(ray_deg.size):
        b = int(((heading_deg + ray_deg[i]) % 360.0) // width) % n
        seen[b] = True
        if scan[i] < near_m:
            truth[b] = True
    tp = fp = fn = 0
    for b in range(n):
        if not seen[b]:
            continue
        if bc[b]:
            if truth[b]:
                tp += 1
            else:
                fp += 1
        elif truth[b]:
            fn += 1
    return tp, fp, fn
