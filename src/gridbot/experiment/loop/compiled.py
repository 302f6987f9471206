"""The closed loop compiled: many ticks of one or many robots per call of :func:`run_robots`.

One compiled tick of robot ``b`` is exactly the Python loop's tick (``Agent.tick`` +
``RunRecording.tick`` + ``Scorer.tick``): the MuJoCo world (:mod:`gridbot.world.compiled`),
its faults, the connectome (:mod:`gridbot.connectome.compiled`), the decision
(:mod:`gridbot.experiment.decision`), then the recording rows and the ground-truth
scoring written into buffers that :class:`CompiledRobot` flushes into the run's HDF5
recording between calls. Robots are independent: :func:`step_robots` runs each one over
the span in compiled code that releases the GIL, on a thread per core, and each robot
gives what it gives alone.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit

from gridbot.connectome.compiled import (
    BF_CX,
    BF_CY,
    BI_BC,
    BI_N_BC,
    BI_N_SDC,
    BI_SDC,
    BI_SPK,
    BI_TICK,
    CompiledBrain,
    activity,
    encode,
    heading_deg,
    network_tick,
    position,
    spike_heading_deg,
)
from gridbot.engine.layout import H_HCNT, H_HLST, H_N, H_NPOP, H_POP, H_R, POP_W
from gridbot.experiment.decision import decide
from gridbot.experiment.decision.base import A_SIZE, KIND_EXPLORE, S_INIT
from gridbot.experiment.runfolder.layout import LAYOUT, TICK_COLUMNS
from gridbot.experiment.scoring.tallies import _blind_agreement
from gridbot.world.compiled import CompiledWorld, functions, world_step

# per-robot counters (``CompiledRobot.cnt``)
C_TICK, C_SPIKES, C_DECODED, C_ONSETS, C_SAMPLES, C_ROWS, C_ERROR = range(7)
C_TP, C_FP, C_FN, C_FRAMES, C_CONTACT = 7, 8, 9, 10, 11
C_SIZE = 12
#: ticks per call of robot_ticks between flushes of the recording buffers
CHUNK = 2048
#: the parts of a compiled tick timed with ``timing=True`` (``CompiledRobot.parts``)
PARTS = ("world", "encoders", "network", "decision", "recording", "scoring")


@njit(cache=True, nogil=True, inline="always")
def _clock(clk, buf):  # pragma: no cover
    """Monotonic clock in ns (clock_gettime through its function pointer)."""
    clk(1, buf.ctypes.data)
    return buf[0] * 1_000_000_000 + buf[1]


@njit(cache=True, nogil=True, inline="always")
def _lap(clk, buf, tm, part, t0):  # pragma: no cover
    """Add the time since ``t0`` to part ``part`` of ``tm``; returns now (the next t0)."""
    t1 = _clock(clk, buf)
    tm[part] += t1 - t0
    return t1


@njit(cache=True, nogil=True)
def robot_ticks(stop, stage_k, kind, vision, use_mask, decode_every, sample_m, near_m,
                 fns, R):  # fmt: skip  # pragma: no cover
    (wi, wf, local, grid, odo, wheel, wstate, wrng, qbuf, wib, raw_scan, raw_colour, cam,
     crng) = R[0]  # fmt: skip
    (
        fb,
        ib,
        bb,
        im,
        fm,
        bi,
        bf,
        search,
        in_fov,
        offset,
        stats,
        types,
        events,
        drive,
        near_left,
        near_right,
        gc_width,
        gc_spacing,
        gc_sides,
        phases,
        xy,
        anchor,
    ) = R[1]
    (p, st, srng, clear, scratch, act, vw) = R[2]
    (mask, scan, colour, odometry, ray_deg) = R[3]
    (
        cnt,
        table,
        dec_tick,
        dec_pose,
        sp_tick,
        sp_idx,
        onsets,
        samples,
        sample_bc,
        sample_st,
        bst,
        pops,
        tm,
        tbuf,
        fr_tick,
        fr_range,
        fr_colour,
    ) = R[4]
    record_frames = fr_tick.size > 0
    s1, s2, mc, clk = fns
    timing = tm.size > 0
    t0 = _clock(clk, tbuf) if timing else 0
    N, R_hist, P = im[H_N], im[H_R], im[H_NPOP]
    o_hlst, o_hcnt = im[H_HLST], im[H_HCNT]
    s_spk, n_bc = bi[BI_SPK], bi[BI_N_BC]
    bc0, sdc0, n_sdc = bi[BI_BC], bi[BI_SDC], bi[BI_N_SDC]
    cap_sp = sp_idx.size
    while cnt[C_TICK] < stop:
        if cnt[C_SPIKES] + N > cap_sp or cnt[C_ROWS] >= table.shape[0]:
            return
        tick = cnt[C_TICK]
        flags = world_step(s1, s2, mc, wi, wf, local, grid, odo, wheel, wstate, wrng, qbuf, wib,
                           vw[0], vw[1],
                           raw_scan, raw_colour, odometry, cam, crng)  # fmt: skip
        if timing:
            t0 = _lap(clk, tbuf, tm, 0, t0)
        for i in range(raw_scan.size):  # the stage's faults: dead sectors, vision off
            if not vision or (use_mask and mask[i]):
                scan[i], colour[i] = np.nan, -1
            else:
                scan[i], colour[i] = raw_scan[i], raw_colour[i]
        encode(fb, bi, bf, search, in_fov, offset, stats, drive, scan, colour, odometry[0],
               odometry[1], vw[2], anchor, odometry[2])  # fmt: skip
        if timing:
            t0 = _lap(clk, tbuf, tm, 1, t0)
        v, w, bad = network_tick(fb, ib, bb, im, fm, bi, bf, types, events)
        if bad >= 0:
            cnt[C_ERROR] = bad + 1
            return
        if timing:
            t0 = _lap(clk, tbuf, tm, 2, t0)
        activity(bb, ib, im, bi, near_left, near_right, act)
        h = spike_heading_deg(bb, bi) if (not st[S_INIT] and kind != KIND_EXPLORE) else 0.0
        sdc = bb[s_spk + sdc0 : s_spk + sdc0 + n_sdc]
        bc = bb[s_spk + bc0 : s_spk + bc0 + n_bc]
        vw[2] = decide(kind, p, st, srng, act, sdc, bc, h, tick, drive, clear, scratch)
        vw[0], vw[1] = v, w
        if timing:
            t0 = _lap(clk, tbuf, tm, 3, t0)
        # recording (RunRecording.tick): the true pose is ground truth for analysis only
        x, y, hh = qbuf[0], qbuf[1], qbuf[2]
        hw = (hh + math.pi) % (2 * math.pi) - math.pi
        r = cnt[C_ROWS]
        table[r, 0], table[r, 1], table[r, 2] = x, y, math.degrees(hw) % 360.0
        table[r, 3], table[r, 4] = odometry[0], odometry[1]
        table[r, 5], table[r, 6], table[r, 7] = v, w, stage_k
        cnt[C_ROWS] = r + 1
        if tick % decode_every == 0:
            position(fb, bb, bi, bf, gc_width, gc_spacing, gc_sides, phases, xy)
            if np.isfinite(xy[0]) and np.isfinite(xy[1]):  # Brain.position(track=True)
                bf[BF_CX], bf[BF_CY] = xy[0], xy[1]
            k = cnt[C_DECODED]
            dec_tick[k] = tick
            dec_pose[k, 0], dec_pose[k, 1], dec_pose[k, 2] = xy[0], xy[1], heading_deg(fb, bb, bi)
            cnt[C_DECODED] = k + 1
        now = (bi[BI_TICK] - 1) % R_hist  # the history row the step just wrote
        k = cnt[C_SPIKES]
        for u in range(pops.shape[0]):  # every spike, ascending neuron index
            off, tp = pops[u, 0], pops[u, 1]
            ns = ib[o_hcnt + now * P + tp]
            base = o_hlst + now * N + off
            for j in range(ns):
                sp_tick[k] = tick
                sp_idx[k] = off + ib[base + j]
                k += 1
        cnt[C_SPIKES] = k
        if flags & 1:
            onsets[cnt[C_ONSETS]] = tick
            cnt[C_ONSETS] += 1
        if flags & 8:
            cnt[C_CONTACT] += 1
        if record_frames and flags & 4:  # a new camera frame, as the network received it
            k = cnt[C_FRAMES]
            fr_tick[k] = tick
            for i in range(scan.size):
                fr_range[k, i] = scan[i]
                fr_colour[k, i] = colour[i]
            cnt[C_FRAMES] = k + 1
        if timing:
            t0 = _lap(clk, tbuf, tm, 4, t0)
        # scoring (Scorer.tick): a blind sample every sample_m of true path
        step = 0.0
        if not math.isnan(bst[1]):  # path_step: the same arithmetic as the Scorer's
            dx, dy = x - bst[1], y - bst[2]
            step = math.sqrt(dx * dx + dy * dy)
        bst[1], bst[2] = x, y
        if not vision:
            bst[0] += step
            if bst[0] >= sample_m:
                bst[0] = 0.0
                tp, fp, fn = _blind_agreement(math.degrees(hw), ray_deg, raw_scan, near_m, bc)
                cnt[C_TP] += tp
                cnt[C_FP] += fp
                cnt[C_FN] += fn
                q = cnt[C_SAMPLES]
                samples[q, 0], samples[q, 1], samples[q, 2] = tick, x, y
                for j in range(n_bc):
                    sample_bc[q, j] = bc[j]
                sample_st[q, 0] = 1 if flags & 8 else 0
                sample_st[q, 1], sample_st[q, 2], sample_st[q, 3] = tp, fp, fn
                cnt[C_SAMPLES] = q + 1
        if timing:
            t0 = _lap(clk, tbuf, tm, 5, t0)
        cnt[C_TICK] = tick + 1


class CompiledRobot:
    """One run's agent, strategies, recording and scorer as the arrays of the compiled
    loop; :meth:`flush` moves what the buffers hold into the Python objects and the HDF5
    recording (the Python objects stay the checkpointed state)."""

    def __init__(self, run, chunk: int = CHUNK, timing: bool = False) -> None:
        agent = run.agent
        self.run = run
        self.world = CompiledWorld(agent.base)
        self.brain = CompiledBrain(agent.brain)
        n_rays = len(agent.base.ray_angles)
        n_bc = agent.conn.config.border.n_directions
        n = agent.conn.config.step.n_directions
        b = agent.brain.sim.built
        im = b.imeta
        offs = [int(im[im[H_POP] + p * POP_W]) for p in range(int(im[H_NPOP]))]
        order = np.argsort(offs)  # populations in ascending neuron index: (offset, topo row)
        self.pops = np.stack([np.asarray(offs)[order], order], axis=1).astype(np.int64)
        self.chunk = int(chunk)
        self.cnt = np.zeros(C_SIZE, np.int64)
        self.table = np.zeros((self.chunk, len(TICK_COLUMNS)))
        self.dec_tick = np.zeros(self.chunk // run.recording.decode_every + 2, np.int64)
        self.dec_pose = np.zeros((self.dec_tick.size, 3))
        cap = max(64 * b.n_neurons, 200 * self.chunk)
        self.sp_tick = np.zeros(cap, np.int64)
        self.sp_idx = np.zeros(cap, np.int32)
        self.onsets = np.zeros(self.chunk, np.int64)
        n_samp = self.chunk + 2  # at most one blind sample per tick
        self.samples = np.zeros((n_samp, 3))
        self.sample_bc = np.zeros((n_samp, n_bc), np.bool_)
        self.sample_st = np.zeros((n_samp, 4), np.int64)  # in contact, tp, fp, fn
        #: the scorer's path state: travel since the last blind sample, last true x, y
        self.bst = np.full(3, np.nan)
        self.mask = np.zeros(n_rays, np.bool_)
        self.scan, self.colour = np.zeros(n_rays), np.zeros(n_rays, np.int64)
        self.odometry = np.zeros(3)  # v, omega, the drive's load
        self.ray_deg = np.ascontiguousarray(run.scorer.ray_deg)
        self.clear = np.zeros(n)
        self.scratch = np.zeros((3, n), np.int64)
        self.act = np.zeros(A_SIZE, np.int64)
        self.vw = np.zeros(3)
        self.stage_k = -1
        #: ns spent per part of the tick (``PARTS``), summed, with ``timing``
        self.parts = np.zeros(len(PARTS) if timing else 0, np.int64)
        self.tbuf = np.zeros(2, np.int64)
        frames = self.chunk + 1 if run.protocol.record_scan else 0
        self.fr_tick = np.zeros(frames, np.int64)
        self.fr_range = np.zeros((frames, n_rays), np.float32)
        self.fr_colour = np.zeros((frames, n_rays), np.int8)

    # ---- stages and state -----------------------------------------------------------------
    def enter(self, k: int) -> tuple[int, bool, bool]:
        """Take stage ``k``'s strategy and faults; returns ``(kind, vision, use_mask)``."""
        run, agent = self.run, self.run.agent
        stage = run.protocol.stages[k]
        agent.enter_stage(stage)
        strat = run.strategies[k]
        self.strategy = strat
        self.kind = strat.KIND
        self.params = strat.params()
        self.state = strat.st  # the strategy's own state array: stepped in place
        self.mask[:] = False
        use_mask = False
        for key, wrapper in agent._faults.items():
            if key != "vision_off" and wrapper.enabled:
                self.mask |= wrapper.mask
                use_mask = True
        self.vw[:] = (agent.v, agent.omega, agent.decision.recruit)
        c = run.counters
        self.bst[0] = c.blind_travel_m
        self.bst[1:] = (np.nan, np.nan) if c.last_xy is None else c.last_xy
        self.brain.drive[:] = agent.decision.drive
        self.cnt[C_TICK] = run.tick
        self.stage_k = k
        self.vision, self.use_mask = bool(stage.vision), use_mask
        return self.kind, stage.vision, use_mask

    def robot(self) -> tuple:
        w, b = self.world, self.brain
        self.run.agent.brain.sim.sync()  # voltages or weights written from Python
        return ((*w.args(), *w.camera()), b.args(),
                (self.params, self.state, self.strategy.rng, self.clear, self.scratch,
                 self.act, self.vw),
                (self.mask, self.scan, self.colour, self.odometry, self.ray_deg),
                (self.cnt, self.table, self.dec_tick, self.dec_pose, self.sp_tick,
                 self.sp_idx, self.onsets, self.samples, self.sample_bc, self.sample_st,
                 self.bst, self.pops, self.parts,
                 self.tbuf, self.fr_tick, self.fr_range, self.fr_colour))  # fmt: skip

    def flush(self) -> None:
        """Buffers -> recording, counters and the Python objects; buffers emptied."""
        run, c = self.run, self.cnt
        if c[C_ERROR]:
            from gridbot.errors import ValidationError

            raise ValidationError(
                f"compiled loop: neuron {c[C_ERROR] - 1} got a NaN or infinite input at tick "
                f"{c[C_TICK]}; give finite sensor values"
            )
        rec = run.recording.rec
        rows = int(c[C_ROWS])
        if rows:
            rec.append(LAYOUT["tick"], self.table[:rows])
        k = int(c[C_DECODED])
        if k:
            rec.append(LAYOUT["decoded_tick"], self.dec_tick[:k])
            rec.append(LAYOUT["decoded_pose"], self.dec_pose[:k])
        k = int(c[C_SPIKES])
        if k:
            rec.append(LAYOUT["spikes"] + "/tick", self.sp_tick[:k])
            rec.append(LAYOUT["spikes"] + "/index", self.sp_idx[:k])
        k = int(c[C_FRAMES])
        if k:
            rec.append(LAYOUT["scan_tick"], self.fr_tick[:k])
            rec.append(LAYOUT["scan_range"], self.fr_range[:k])
            rec.append(LAYOUT["scan_colour"], self.fr_colour[:k])
        counters = run.counters
        stage = run.protocol.stages[self.stage_k]
        k = int(c[C_ONSETS])
        onsets = self.onsets[:k].copy()
        if k:
            rec.append(LAYOUT["collisions"], onsets)
            counters.collisions[stage.name] += k
            counters.collision_ticks.extend(int(t) for t in onsets)
        counters.contact_ticks[stage.name] += int(c[C_CONTACT])
        counters.blind_tp += int(c[C_TP])
        counters.blind_fp += int(c[C_FP])
        counters.blind_fn += int(c[C_FN])
        for q in range(int(c[C_SAMPLES])):
            t, x, y = self.samples[q]
            idx = tuple(np.flatnonzero(self.sample_bc[q]).tolist())
            touch, tp, fp, fn = (int(v) for v in self.sample_st[q])
            counters.blind_samples.append((int(t), float(x), float(y), idx, bool(touch), tp,
                                           fp, fn))  # fmt: skip
        counters.blind_travel_m = float(self.bst[0])
        counters.last_xy = None if math.isnan(self.bst[1]) else (float(self.bst[1]),
                                                                  float(self.bst[2]))  # fmt: skip
        self.world.push(onsets)
        self.brain.push()
        agent = run.agent
        agent.v, agent.omega = float(self.vw[0]), float(self.vw[1])
        agent.decision.drive[:] = self.brain.drive
        agent.decision.recruit = float(self.vw[2])
        c[C_SPIKES : C_ROWS + 1] = 0
        c[C_TP] = c[C_FP] = c[C_FN] = c[C_FRAMES] = c[C_CONTACT] = 0
        run.tick = int(c[C_TICK])


def step_robots(robots: list[CompiledRobot], stop: int, decode_every: int,
                sample_m: float, near_m: float, threads: int | None = None) -> None:  # fmt: skip
    """Run every robot (all in the same stage) to tick ``stop``, flushing as buffers fill;
    robots are spread over ``threads`` threads (default: one per core, at most one per
    robot)."""
    r0 = robots[0]
    if any((r.stage_k, r.kind, r.vision, r.use_mask) != (r0.stage_k, r0.kind, r0.vision,
            r0.use_mask) for r in robots):  # fmt: skip
        raise ValueError("step_robots: the robots of a batch must be in the same stage")
    args = (r0.stage_k, r0.kind, r0.vision, r0.use_mask, decode_every, sample_m, near_m,
            functions())  # fmt: skip

    def advance(robot: CompiledRobot) -> None:
        while robot.cnt[C_TICK] < stop:
            robot_ticks(stop, *args, robot.robot())
            robot.flush()

    n = min(len(robots), threads or os.cpu_count() or 1)
    if n <= 1:
        for r in robots:
            advance(r)
        return
    with ThreadPoolExecutor(n) as pool:
        list(pool.map(advance, robots))
