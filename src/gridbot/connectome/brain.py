"""``Brain``: the connectome running in the loop (encoders in, motor decoding out).

>>> from gridbot.connectome import Brain
>>> brain = Brain(backend="numpy")
>>> brain.reset(heading_deg=90.0, position=(0.0, 0.3))
>>> v, omega = brain.step(scan, colour, (0.1, 0.0), decision_drive, recruit_drive=0.0)
... # doctest: +SKIP
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gridbot.connectome import decode
from gridbot.connectome.activity import Activity
from gridbot.connectome.anchoring import (
    anchor_params,
    sense_walls,
)
from gridbot.connectome.connectome import Connectome
from gridbot.connectome.encode import Encoder, EncoderStats
from gridbot.connectome.grid import cell_index
from gridbot.connectome.head_direction import CCW, CW, FWD, fine_offsets
from gridbot.connectome.motor import AMC_CCW, AMC_CW
from gridbot.connectome.units import HYSTERESIS
from gridbot.engine import Simulator
from gridbot.errors import SimulationError, ValidationError


@dataclass
class Recruitment:
    """PC recruitment log: ``events`` rows are (tick, pc, type 0/1)."""

    events: list[tuple[int, int, int]] = field(default_factory=list)
    exhausted: int = 0  # a relay fired but no free PC was left
    types: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # -1/0/1 per PC

    @property
    def n_pc0(self) -> int:
        return sum(1 for e in self.events if e[2] == 0)

    @property
    def n_pc1(self) -> int:
        return sum(1 for e in self.events if e[2] == 1)


@dataclass
class BrainState:
    sim: object
    motor_trace: np.ndarray
    stats: EncoderStats
    recruitment: Recruitment
    token_prev: int
    centre: tuple[float, float]


class Brain:
    """Run ``connectome`` on the engine: ``reset(heading_deg, position)`` then ``step``.

    ``step(scan, colour, odometry, decision_drive, recruit_drive) -> (v, omega)``:
    scan/colour per ray (see :mod:`~gridbot.connectome.encode`), odometry ``(v, omega)``,
    ``decision_drive`` (n_sdc,) graded drive to the step decision cells, ``recruit_drive``
    (>= 0.5 asks for a PC1 where no PC fires). Vision off = a scan of NaN.
    """

    def __init__(self, connectome: Connectome | None = None, backend: str = "numba",
                 seed: int = 0, n_rays: int = 64, ray_angles_deg=None) -> None:  # fmt: skip
        self.conn = connectome if connectome is not None else Connectome()
        self.sim = Simulator(self.conn.network, backend=backend, seed=seed)
        self.encoder = Encoder(self.conn, n_rays=n_rays, ray_angles_deg=ray_angles_deg)
        cfg = self.conn.config
        self._initial = self.sim.get_state()
        self._decay = math.exp(-cfg.dt / cfg.motor.tau_readout) if cfg.motor.tau_readout else 0
        self._mt = [0.0, 0.0, 0.0]  # readout traces of LMC, AMC CW, AMC CCW
        self.recruitment = self._new_log()
        self.centre = (0.0, 0.0)
        self._token_prev = -1
        b = self.sim.built
        self._fine = cfg.head_direction.fine_steps - 1  # extra rotation counter pairs
        ports = ("speed", "rot", "sbc", "gdc", "sdc", "sdc_race")
        load_cell = cfg.motor.load_cell  # else none (ideal odometry; before report v12)
        ports += ("load",) if load_cell else ()
        ports += ("rot_fine",) if self._fine else ()
        self._anchoring = "wnb" in b.pop_slices  # the wall compass (anchoring.enabled)
        ports += ("wnb",) if self._anchoring else ()
        ports += ("ewd",) if "ewd" in b.pop_slices else ()
        ports += ("fwp",) if "fwp" in b.pop_slices else ()  # the fine map (fine_map.enabled)
        self._sl = {k: b.pop_slices[k] for k in ("relay0", "relay1", "token", "lmc", "amc", *ports)}
        self._ext = b.ext  # live view of the engine's external currents (input ports)
        start = b.pop_slices["wnb"].start if self._anchoring else 0
        walls = b.pop_slices["ewd"].start if "ewd" in b.pop_slices else -1
        self.anchor = anchor_params(cfg, start, self.encoder.ray_angles_deg, walls)
        self._spiked = b.spiked
        deg_max = 360.0 / cfg.head_direction.n_cells
        self._omega_max = min(cfg.motor.max_omega, math.radians(deg_max) / cfg.dt)
        self._v_max = cfg.motor.max_v
        self._gain = ((1.0 - self._decay) * cfg.motor.kv, (1.0 - self._decay) * cfg.motor.komega)
        self._i_relay0, self._i_relay1 = self._sl["relay0"].start, self._sl["relay1"].start
        self._i_lmc = self._sl["lmc"].start
        self._i_cw, self._i_ccw = self._sl["amc"].start + AMC_CW, self._sl["amc"].start + AMC_CCW
        self.n_sdc = cfg.step.n_directions
        # what activity() reads (views of the spike vector: no copies per tick)
        self._sp_views = {k: self._spiked[b.pop_slices[k]] for k in ("sdc", "bc", "pc", "rot")}
        self._i_tag = (b.pop_slices["pc0_tag"].start, b.pop_slices["pc1_tag"].start)
        n_near = len(self.conn.sbc_offsets_deg)  # band 0 of the SBC grid
        self._sp_views["near"] = self._spiked[b.pop_slices["sbc"]][:n_near]
        self._near_left = self.conn.sbc_offsets_deg > 0  # CCW (left) of the heading
        self._near_right = self.conn.sbc_offsets_deg < 0
        self._i_fwd = b.pop_slices["speed"].start + FWD  # the forward speed cell
        self._i_load = self._sl["load"].start if load_cell else -1
        self._load_gain = 1.0 / cfg.motor.load_threshold if load_cell else 0.0  # N -> current
        self._recruited = False  # a PC was recruited on the last tick
        self._ready = False

    def _new_log(self) -> Recruitment:
        return Recruitment(types=np.full(self.conn.config.place.pool, -1, np.int64))

    @property
    def pc_types(self) -> np.ndarray:
        """Per PC: -1 free, 0 PC0, 1 PC1 (kept from the recruitment log; equals
        ``decode.pc_types`` without reading the weight masks)."""
        return self.recruitment.types

    # ---- episode ---------------------------------------------------------------------
    def reset(self, heading_deg: float = 90.0, position=(0.0, 0.0), decode_centre=None,
              token: int = 0) -> None:  # fmt: skip
        """A fresh brain (initial state, no learned synapses) calibrated to the start
        pose: one calibration tick lights the HDC cell, the GC discs and the token (cell
        ``token``: the next free PC; -1 for none).

        ``decode_centre``: centre of the window (``unique_range()`` wide per axis) over
        which :meth:`position` decodes the GC code; default the start position. Give the
        world's centre when the start is off-centre (the default maze spans y 0..5 m).
        """
        conn, sim = self.conn, self.sim
        sim.set_state(copy.deepcopy(self._initial))
        self._ext[:] = 0.0  # the ports are not part of the state: no drive leaks in
        self.encoder.reset()
        self._mt = [0.0, 0.0, 0.0]
        self.recruitment = self._new_log()
        self._recruited = False
        x, y = (float(position[0]), float(position[1]))
        c = (x, y) if decode_centre is None else decode_centre
        self.centre = (float(c[0]), float(c[1]))
        half = conn.unique_range() / 2
        if abs(x - self.centre[0]) >= half or abs(y - self.centre[1]) >= half:
            raise ValidationError(
                f"Brain.reset: start {position} is outside the decoding window of "
                f"{2 * half} m around decode_centre {self.centre}; move the centre"
            )
        deg = conn.deg_per_hdc
        h = float(heading_deg) / deg
        c = math.floor(h + 0.5)  # r in [-0.5, 0.5): no counter at threshold
        r = h - c
        v = sim.voltage("rot")
        v[CCW], v[CW] = (0.5 + r) * deg, (0.5 - r - HYSTERESIS) * deg
        inputs = {}
        if self._fine:  # pair j fires when the residual r crosses its offset o_j
            o = fine_offsets(conn.config)
            vf = sim.voltage("rot_fine")
            ccw = ((r - o) % 1.0) * deg
            vf[2 * np.arange(o.size) + CCW] = ccw
            vf[2 * np.arange(o.size) + CW] = (1.0 - HYSTERESIS) * deg - ccw
            inputs["hd_fine"] = (r > o).astype(float)
        delta = conn.config.odometry.distance_per_spike
        sim.voltage("speed")[:] = (0.5 * delta, (0.5 - HYSTERESIS) * delta)
        inputs |= {"hdc": np.zeros(conn.hdc_deg.size)}
        inputs["hdc"][c % conn.hdc_deg.size] = 1.0
        if token >= 0:  # its self-hold (d1) lights it on the calibration tick
            sim.set_previous_spikes("token", [token])
        vx, vy = sim.voltage("gc_vx"), sim.voltage("gc_vy")
        for k, name in enumerate(conn.gc_layers):
            n = int(conn.n_sides[k])
            phase = np.array([x, y]) / conn.gc_width[k]
            cell = np.floor(phase + 0.5).astype(np.int64)
            res = phase - cell
            vx[2 * k], vx[2 * k + 1] = 0.5 + res[0], 0.5 - res[0] - HYSTERESIS
            vy[2 * k], vy[2 * k + 1] = 0.5 + res[1], 0.5 - res[1] - HYSTERESIS
            pat = np.zeros(n * n)
            pat[cell_index(cell[0] + conn.disc[:, 0], cell[1] + conn.disc[:, 1], n)] = 1.0
            inputs[name] = pat
        sim.step(inputs)
        self._ext[:] = 0.0
        self._token_prev = int(token)
        self._ready = True

    def recalibrate(self, heading_deg: float, position, decode_centre=None) -> None:
        """Move the head-direction and grid bumps to a new pose, keeping everything
        learned: every weight and synapse, the recruitment log, the next free PC and the
        encoder counts (a saved map used with the robot placed elsewhere)."""
        learned = self.sim.get_state()
        log, stats = copy.deepcopy(self.recruitment), copy.deepcopy(self.encoder.stats)
        self.reset(heading_deg, position, decode_centre, token=self._token_prev)
        state = self.sim.get_state()
        state.W, state.exists = learned.W, learned.exists
        self.sim.set_state(state)
        self.recruitment, self.encoder.stats = log, stats

    def port_values(
        self,
        scan: np.ndarray,
        colour: np.ndarray,
        odometry,
        decision_drive=None,
        recruit_drive: float = 0.0,
        load: float = 0.0,
    ) -> dict[str, object]:
        """The input-port currents of one tick (encoders applied; clipping counted)."""
        enc = self.encoder
        d, rot, dd, rec = self._inputs(odometry, decision_drive, recruit_drive)
        st = self.conn.config.step
        out = {"rot_fine": np.tile(rot, self._fine)} if self._fine else {}
        if self._anchoring:
            scan_f = np.asarray(scan, dtype=float)
            enc._check(scan_f, "scan")
            ext = np.zeros(self._ext.size)
            sense_walls(ext, self.anchor, scan_f)
            for port in ("wnb", "ewd"):
                if port in self._sl:
                    out[port] = ext[self._sl[port]]
        if self._i_load >= 0:
            out["load"] = self._load_current(load)
        if "fwp" in self._sl:
            out["fwp"] = enc.wall_points(scan)
        return out | {
            "speed": d,
            "rot": rot,
            "sbc": enc.scan(scan),
            "gdc": enc.colour(colour, scan),
            "sdc_race": dd * st.drive_gain,
            "sdc": dd * st.hold_drive,
            "relay1": rec,
        }

    def step_ports(self, ports: dict[str, object]) -> tuple[float, float]:
        """One tick from :meth:`port_values` output (written in place, as
        ``Simulator.step(inputs)`` would, without its per-call name and shape checks)."""
        if not self._ready:
            raise SimulationError("Brain.step: call reset(heading_deg, position) first")
        ext, sl = self._ext, self._sl
        for name, value in ports.items():
            ext[sl[name]] = value
        self.sim.step(None)
        self._after_tick()
        return self.command()

    def step(self, scan: np.ndarray, colour: np.ndarray, odometry, decision_drive=None,
             recruit_drive: float = 0.0, load: float = 0.0) -> tuple[float, float]:  # fmt: skip
        """One 10 ms tick; returns the motor command ``(v, omega)``. Writes the same
        currents as :meth:`port_values` straight into the input ports. ``load``: the
        forward drive's force in newtons (``Observation.load``; 0 when unknown)."""
        if not self._ready:
            raise SimulationError("Brain.step: call reset(heading_deg, position) first")
        enc, ext, sl = self.encoder, self._ext, self._sl
        d, rot, dd, rec = self._inputs(odometry, decision_drive, recruit_drive)
        st = self.conn.config.step
        ext[sl["speed"]] = d
        ext[sl["rot"]] = rot
        if self._fine:
            ext[sl["rot_fine"]].reshape(-1, 2)[:] = rot
        enc.scan_into(scan, ext[sl["sbc"]])
        enc.colour_into(colour, scan, ext[sl["gdc"]])
        if self._anchoring:
            sense_walls(ext, self.anchor, np.asarray(scan, dtype=float))
        if "fwp" in sl:
            enc.wall_points_into(scan, ext[sl["fwp"]])
        np.multiply(dd, st.drive_gain, out=ext[sl["sdc_race"]])
        np.multiply(dd, st.hold_drive, out=ext[sl["sdc"]])
        ext[self._i_relay1] = rec
        if self._i_load >= 0:
            ext[self._i_load] = self._load_current(load)
        self.sim.step(None)
        self._after_tick()
        return self.command()

    def _load_current(self, load: float) -> float:
        """The load cell's input: the drive's force over ``motor.load_threshold`` (the
        cell fires at 1); a reading that is not finite counts as no load."""
        load = float(load)
        return load * self._load_gain if math.isfinite(load) else 0.0

    def _inputs(self, odometry, decision_drive, recruit_drive):
        """``(speed, rot, drive, recruit)``: odometry encoded, drives checked."""
        d, rot = self.encoder.odometry(float(odometry[0]), float(odometry[1]))
        if decision_drive is None:
            dd = np.zeros(self.n_sdc)
        else:
            dd = np.asarray(decision_drive, float)
            if dd.shape != (self.n_sdc,) or not np.isfinite(dd).all():
                raise ValidationError(
                    f"Brain.step: decision_drive must be {self.n_sdc} finite numbers (got {dd!r})"
                )
        rec = float(recruit_drive)
        if not math.isfinite(rec):
            raise ValidationError(f"Brain.step: recruit_drive must be finite (got {rec})")
        return d, rot, dd, rec

    def _after_tick(self) -> None:
        sp = self._spiked
        r0, r1 = sp[self._i_relay0], sp[self._i_relay1]
        self._recruited = False
        if r0 or r1:
            if self._token_prev >= 0:
                self._recruited = True
                kind = 0 if r0 else 1
                self.recruitment.events.append((self.sim.tick - 1, self._token_prev, kind))
                self.recruitment.types[self._token_prev] = kind
            else:
                self.recruitment.exhausted += 1
        tok = sp[self._sl["token"]]
        k = int(tok.argmax())
        self._token_prev = k if tok[k] else -1
        d, m = self._decay, self._mt
        m[0] = m[0] * d + (1.0 if sp[self._i_lmc] else 0.0)
        m[1] = m[1] * d + (1.0 if sp[self._i_cw] else 0.0)
        m[2] = m[2] * d + (1.0 if sp[self._i_ccw] else 0.0)

    @property
    def motor_trace(self) -> np.ndarray:
        """The readout traces (LMC, AMC CW, AMC CCW), a copy; assign to replace them."""
        return np.array(self._mt)

    @motor_trace.setter
    def motor_trace(self, value) -> None:
        self._mt = [float(x) for x in np.asarray(value, float).reshape(3)]

    def command(self) -> tuple[float, float]:
        """The linear motor readout of the smoothed LMC / AMC activity, clipped."""
        m, g = self._mt, self._gain
        v = min(max(g[0] * m[0], 0.0), self._v_max)
        w = g[1] * (m[2] - m[1])
        return v, max(-self._omega_max, min(self._omega_max, w))

    # ---- reading ---------------------------------------------------------------------
    def activity(self, tick: int) -> Activity:
        """What the decision module may read of the last tick (see :class:`Activity`);
        its arrays are views of the live spike vector, valid until the next step."""
        v, sp = self._sp_views, self._spiked
        near = v["near"]
        return Activity(
            tick=tick,
            heading=self.spike_heading_deg,
            sdc=v["sdc"],
            bc=v["bc"],
            pc0_active=bool(sp[self._i_tag[0]]),  # the PC0 tag: a PC0 fires
            pc1_active=bool(sp[self._i_tag[1]]),
            pc_recruited=self._recruited,
            border_near=bool(near.any()),
            lmc=bool(sp[self._i_lmc]),
            near_left=bool(near[self._near_left].any()),
            near_right=bool(near[self._near_right].any()),
            moved=bool(sp[self._i_fwd]),
            turn=int(v["rot"][CCW]) - int(v["rot"][CW]),
            first_pc=int(np.argmax(v["pc"])) if v["pc"].any() else -1,
            loaded=self._i_load >= 0 and bool(sp[self._i_load]),
        )

    @property
    def spiked(self) -> np.ndarray:
        """The whole network's spikes of the last tick (a live bool view, flat in the
        order of :meth:`layer_slices`)."""
        return self._spiked

    def plastic_projections(self) -> list[str]:
        """Names of the projections that learn (STDP), in network order."""
        return [n for n, p in self.conn.network.projections.items() if p.plasticity is not None]

    def layer_slices(self) -> dict[str, tuple[int, int]]:
        """``population -> (start, stop)`` in :attr:`spiked` (for recordings)."""
        return {k: (s.start, s.stop) for k, s in self.sim.built.pop_slices.items()}

    def spikes(self, population: str) -> np.ndarray:
        """Which cells of ``population`` fired on the last tick."""
        return self.sim.spikes(population)

    def last_spikes(self) -> dict[str, np.ndarray]:
        return {p: self.sim.spikes(p) for p in self.conn.populations}

    def heading_deg(self) -> float:
        return decode.heading_deg(self.conn, self.sim)

    def spike_heading_deg(self) -> float:
        """The heading from the HDC spikes alone (what the decision module reads)."""
        return decode.hdc_heading_deg(self.conn, self.sim)

    def position(self, track: bool = False) -> np.ndarray:
        """Decoded ``(x, y)`` (m): the GC code read in the window ``unique_range()`` wide
        per axis around :attr:`centre`. The code itself repeats every
        ``unique_range()``; with ``track=True`` the window then moves to this estimate, so
        a path decoded at least once per half that range of travel is read unwrapped (as
        the network's own, continuous estimate) instead of jumping by the range where it
        leaves the window (a run's recording decodes this way every ``decode_every``
        ticks)."""
        xy = decode.position(self.conn, self.sim, self.centre)
        if track and np.isfinite(xy).all():
            self.centre = (float(xy[0]), float(xy[1]))
        return xy

    @property
    def stats(self) -> EncoderStats:
        return self.encoder.stats

    def get_state(self) -> BrainState:
        return BrainState(self.sim.get_state(), self.motor_trace,
                          copy.deepcopy(self.encoder.stats), copy.deepcopy(self.recruitment),
                          self._token_prev, self.centre)  # fmt: skip

    def save(self, path) -> Path:
        """Write the simulator state (weights, synapses, voltages) to ``path`` (.npz, read
        by ``gridbot census --state``) and the brain's own bookkeeping (recruitment log,
        clipping counts, motor readout, decode centre) next to it (``.brain.json``)."""
        out = self.sim.save(path)
        extra = {
            "events": [list(map(int, e)) for e in self.recruitment.events],
            "exhausted": self.recruitment.exhausted,
            "stats": self.encoder.stats.as_dict(),
            "motor_trace": list(self._mt),
            "centre": list(self.centre),
            "token_prev": self._token_prev,
        }
        out.with_suffix(".brain.json").write_text(json.dumps(extra))
        return out

    def restore(self, path) -> None:
        """Continue from files written by :meth:`save`."""
        p = Path(path)
        self.sim.restore(p)
        side = p.with_suffix(".brain.json")
        if not side.exists():
            raise SimulationError(f"Brain.restore: {side} is missing (written by Brain.save)")
        extra = json.loads(side.read_text())
        log = self._new_log()
        log.events = [tuple(e) for e in extra["events"]]
        log.exhausted = int(extra["exhausted"])
        for _, pc, kind in log.events:
            log.types[pc] = kind
        self.recruitment = log
        self.encoder.stats = EncoderStats(**extra["stats"])
        self.motor_trace = extra["motor_trace"]
        self.centre = tuple(extra["centre"])
        self._token_prev = int(extra["token_prev"])
        self._ready = True

    def set_state(self, state: BrainState) -> None:
        self.sim.set_state(state.sim)
        self.motor_trace = state.motor_trace
        self.encoder.stats = copy.deepcopy(state.stats)
        self.recruitment = copy.deepcopy(state.recruitment)
        self._token_prev = state.token_prev
        self.centre = state.centre
        self._ready = True
