"""The robot: a MuJoCo world behind its sensor faults, and the connectome on the engine.

One :meth:`Agent.tick` is one 10 ms step of the closed loop::

    obs = world.step(v, omega)                      # physics, depth scan, odometry, faults
    v, omega = brain.step(scan, colour, odometry,   # encoders -> SNN -> motor decoding
                          decision.drive, decision.recruit)
    decision = strategy.decide(brain.activity())    # reads network activity only

The fault wrappers (:mod:`gridbot.world.faults`) are one stack built per run, switched on
and off per stage, seeded from the run seed and checkpointed with the world. Recording
(:mod:`~gridbot.experiment.runfolder.recording`) and ground-truth scoring
(:mod:`~gridbot.experiment.scoring.tallies`) read the agent after its tick; the agent itself
never looks at the true pose.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gridbot.connectome import Activity, Brain, Connectome, ConnectomeConfig
from gridbot.experiment.decision import Decision, Strategy
from gridbot.experiment.protocol import (
    Protocol,
    Stage,
    depth_noise_for,
    odometry_defaults,
    scan_for,
)
from gridbot.experiment.sizing import place_cells_for
from gridbot.seeding import derive_int


class Agent:
    """World stack + brain of one run (``seed`` is the run seed)."""

    def __init__(self, maze: Any, protocol: Protocol, seed: int, connectome_config: Any = None):
        from gridbot.world import MazeWorld

        self.maze = maze
        self.protocol = protocol
        connectome_config = odometry_defaults(connectome_config, protocol)  # auto: odometry
        connectome_config = place_cells_for(connectome_config, maze)  # auto: by the world
        fov = (connectome_config or ConnectomeConfig()).sensory.fov_deg
        scan = scan_for(fov, protocol.camera_hz)  # first: a field of view it cannot produce
        self.conn = Connectome(connectome_config)
        cfg = self.conn.config

        check_world_size(maze, self.conn.config)
        self.base = MazeWorld(
            maze,
            seed=derive_int(seed, "world"),
            odometry=protocol.odometry.model(),
            scan=scan,
            depth_noise=depth_noise_for(protocol),
        )
        self.world, self._faults = build_fault_stack(
            self.base, protocol, derive_int(seed, "faults")
        )
        self.brain = Brain(
            self.conn,
            backend=protocol.backend,
            seed=derive_int(seed, "brain"),
            n_rays=len(self.base.ray_angles),
            ray_angles_deg=np.degrees(self.base.ray_angles),
        )
        self.v = self.omega = 0.0
        self.decision = Decision(np.zeros(cfg.step.n_directions), 0.0)
        self.activity: Activity | None = None

    # ---- lifecycle ----------------------------------------------------------------------
    def start(self) -> None:
        """Reset the world stack and calibrate a fresh brain to the start pose."""
        self.world.reset()
        s = self.maze.start
        xmin, ymin, xmax, ymax = self.maze.bounds()
        self.brain.reset(
            heading_deg=math.degrees(s.heading),
            position=(s.x, s.y),
            decode_centre=((xmin + xmax) / 2, (ymin + ymax) / 2),
        )

    def enter_stage(self, stage: Stage) -> None:
        """Switch the fault wrappers to this stage's: vision off, dead sectors."""
        for key, wrapper in self._faults.items():
            wrapper.enabled = (not stage.vision) if key == "vision_off" else (
                key == ("sectors", stage.dead_sectors))  # fmt: skip

    # ---- one tick -----------------------------------------------------------------------
    def tick(self, tick: int, strategy: Strategy) -> Any:
        """Robot tick ``tick``; returns the (faulted) observation the brain received."""
        obs = self.world.step(self.v, self.omega)
        brain = self.brain
        v, omega = brain.step(obs.scan, obs.colour, obs.odometry, self.decision.drive,
                              self.decision.recruit, obs.load)  # fmt: skip
        self.activity = act = brain.activity(tick)
        self.decision = strategy.decide(act)
        self.v, self.omega = v, omega
        return obs

    # ---- ground truth (for recording and scoring only) ---------------------------------
    def true_pose(self) -> np.ndarray:
        return self.base.true_pose()

    def unfaulted_observation(self) -> Any:
        """This tick's observation before the fault wrappers (the true scan)."""
        return self.base.last_observation

    # ---- state --------------------------------------------------------------------------
    def get_state(self) -> dict:
        return {
            "world": self.world.get_state(),
            "brain": self.brain.get_state(),
            "v": self.v,
            "omega": self.omega,
            "decision": (self.decision.drive.copy(), self.decision.recruit),
        }

    def set_base_state(self, s: dict) -> None:
        """:meth:`set_state` for the world under the fault stack only (the wrappers of the
        state's run may differ from this run's), the brain and the command."""
        world = s["world"]
        while "inner" in world:
            world = world["inner"]
        self.base.set_state(world)
        self.brain.set_state(s["brain"])
        self.v, self.omega = s["v"], s["omega"]
        self.decision = Decision(s["decision"][0].copy(), s["decision"][1])

    def set_state(self, s: dict) -> None:
        self.world.set_state(s["world"])
        self.brain.set_state(s["brain"])
        self.v, self.omega = s["v"], s["omega"]
        self.decision = Decision(s["decision"][0].copy(), s["decision"][1])


def build_fault_stack(base: Any, protocol: Protocol, seed: int) -> tuple[Any, dict]:
    """The run's world stack: one :class:`~gridbot.world.SectorLoss` per distinct set of
    dead sectors in the protocol, then :class:`~gridbot.world.VisionOff` on top, all off
    until :meth:`Agent.enter_stage` switches them. Returns ``(top, wrappers by key)``."""
    from gridbot.world import SectorLoss, VisionOff

    world: Any = base
    faults: dict = {}
    for stage in protocol.stages:
        key = ("sectors", stage.dead_sectors)
        if stage.dead_sectors and key not in faults:
            rad = [tuple(math.radians(a) for a in s) for s in stage.dead_sectors]
            world = faults[key] = SectorLoss(world, rad, seed=seed, enabled=False)
    world = faults["vision_off"] = VisionOff(world, seed=seed, enabled=False)
    return world, faults


def check_world_size(maze: Any, config: ConnectomeConfig) -> None:
    """Refuse a world larger than the place code's unique range (``place_range``) of
    ``config``, naming the settings that give it: place fields would repeat inside the
    world."""
    from gridbot.connectome.connectome import place_modules, place_range
    from gridbot.errors import WorldError

    limit = place_range(config)
    try:
        maze.check_extent(limit)
    except WorldError as exc:
        gate = config.place.gate_layer
        used = place_modules(config)
        gated = "no gate module" if gate is None else f"its gate module, layer {gate}"
        raise WorldError(
            f"{exc}: place fields repeat every {limit:g} m, the least common "
            f"multiple of the GC modules the place code reads ({used} m: "
            f"connectome.grid.spacings {list(config.grid.spacings)} with place.layer_weights "
            f"{[round(w, 6) for w in config.pc_layer_weights]} and place.gate_layer {gate}, "
            f"{gated}); give a world within {limit:g} m (crop the map), or change those "
            "settings"
        ) from None
