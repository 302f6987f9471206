"""The connectome in the loop, compiled: :func:`brain_step` is
:meth:`Brain.step <gridbot.connectome.brain.Brain.step>` in numba, plus the
:meth:`~gridbot.connectome.brain.Brain.activity` read-out and the heading / position
decoders, on the arrays of one :class:`CompiledBrain`.

The same operations in the same order as the Python methods (encoders, ports, the
engine's tick kernel, the recruitment log, the motor read-out), so both give the same
spikes, weights and commands (tested). :meth:`CompiledBrain.pull` copies the Python-side
bookkeeping in, :meth:`~CompiledBrain.push` back out, so ``Brain.get_state`` stays the
one checkpoint of the brain. Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gridbot.connectome.anchoring import sense_walls
from gridbot.connectome.decode import _combine, _phases
from gridbot.connectome.encode import BAD_FACTOR, _colour_bins, _scan_bins, _wall_bins
from gridbot.connectome.head_direction import BACK, CCW, CW, FWD
from gridbot.connectome.motor import AMC_CCW, AMC_CW
from gridbot.engine.layout import H_EXT, H_HCNT, H_HLST, H_N, H_NPOP, H_R, H_SPK
from gridbot.engine.numba_backend import tick_kernel

# int64 parameters and state of one brain (``CompiledBrain.bi``)
(BI_EXT, BI_SPK, BI_SPEED, BI_ROT, BI_ROT_FINE, BI_N_FINE, BI_SBC, BI_N_SBC, BI_GDC,
 BI_N_GDC, BI_SDC_RACE, BI_SDC, BI_N_SDC, BI_RELAY0, BI_RELAY1, BI_TOKEN, BI_N_PC, BI_PC,
 BI_LMC, BI_CW, BI_CCW, BI_BC, BI_N_BC, BI_N_NEAR, BI_HDC, BI_N_HDC, BI_GC, BI_N_GC_LAYERS,
 BI_GC_VX, BI_GC_VY, BI_SPEED_V, BI_ROT_V, BI_TICK, BI_TOKEN_PREV, BI_RECRUITED,
 BI_N_EVENTS, BI_EXHAUSTED, BI_N_BANDS, BI_N_OFFSETS, BI_PC0_TAG,
 BI_PC1_TAG, BI_TOKEN_POP, BI_PC_POP, BI_LOAD, BI_N_COLOURS,
 BI_COLOUR_NEAREST, BI_FWP, BI_N_FWK) = range(48)  # fmt: skip
BI_SIZE = 48
# float64 parameters and state (``CompiledBrain.bf``)
(BF_DT, BF_DELTA, BF_DEG_SPIKE, BF_DECAY, BF_GAIN_V, BF_GAIN_W, BF_V_MAX, BF_W_MAX,
 BF_DRIVE_GAIN, BF_HOLD_DRIVE, BF_MT_LMC, BF_MT_CW, BF_MT_CCW, BF_TURN_K, BF_UNIQUE,
 BF_CX, BF_CY, BF_BAD, BF_LOAD_GAIN, BF_FWP_CELL, BF_FWP_MIN) = range(21)  # fmt: skip
BF_SIZE = 21
# encoder statistics (``CompiledBrain.stats``), as EncoderStats' fields
ST_TICKS, ST_SPEED_CLIPPED, ST_SPEED_NEGATIVE, ST_OMEGA_CLIPPED = range(4)
ST_LOST_DISTANCE, ST_LOST_TURN, ST_BAD, ST_LAST_D, ST_LAST_TURN = 4, 5, 6, 7, 8
ST_SIZE = 9


class CompiledBrain:
    """The arrays the compiled functions step for one :class:`Brain` (see the module)."""

    def __init__(self, brain) -> None:
        self.brain = brain
        conn, sim, enc = brain.conn, brain.sim, brain.encoder
        cfg, b = conn.config, sim.built
        sl = b.pop_slices
        self.fb, self.ib, self.bb, self.im, self.fm = b.fbuf, b.ibuf, b.bbuf, b.imeta, b.fmeta
        if int(b.views["v"].ctypes.data) != int(b.fbuf.ctypes.data):
            raise ValueError("CompiledBrain: the voltages must lead the float buffer")
        self.bi = bi = np.zeros(BI_SIZE, np.int64)
        self.bf = bf = np.zeros(BF_SIZE)
        bi[BI_EXT], bi[BI_SPK] = b.imeta[H_EXT], b.imeta[H_SPK]
        bi[BI_SPEED], bi[BI_ROT] = sl["speed"].start, sl["rot"].start
        fine = cfg.head_direction.fine_steps - 1
        bi[BI_ROT_FINE], bi[BI_N_FINE] = (sl["rot_fine"].start if fine else 0), fine
        bi[BI_SBC], bi[BI_N_SBC] = sl["sbc"].start, sl["sbc"].stop - sl["sbc"].start
        bi[BI_GDC], bi[BI_N_GDC] = sl["gdc"].start, sl["gdc"].stop - sl["gdc"].start
        bi[BI_N_COLOURS] = cfg.goal.n_colours  # gdc: N_GDC / N_COLOURS cells per colour
        bi[BI_COLOUR_NEAREST] = enc.colour_nearest  # an offset holds its nearest ray's colour
        # the fine map's wall points (fine_map.enabled; else no port, 0 bins)
        bi[BI_FWP] = sl["fwp"].start if "fwp" in sl else 0
        bi[BI_N_FWK] = enc.fwp_bins
        bi[BI_SDC_RACE], bi[BI_SDC] = sl["sdc_race"].start, sl["sdc"].start
        bi[BI_N_SDC] = cfg.step.n_directions
        bi[BI_RELAY0], bi[BI_RELAY1] = sl["relay0"].start, sl["relay1"].start
        bi[BI_TOKEN], bi[BI_N_PC], bi[BI_PC] = sl["token"].start, cfg.place.pool, sl["pc"].start
        # their populations' rows in the engine's spike lists (the first spike of a layer
        # is read there, not by scanning the pool)
        bi[BI_TOKEN_POP], bi[BI_PC_POP] = b.order.index("token"), b.order.index("pc")
        bi[BI_LMC], bi[BI_LOAD] = sl["lmc"].start, brain._i_load  # -1: no load cell
        bi[BI_PC0_TAG], bi[BI_PC1_TAG] = sl["pc0_tag"].start, sl["pc1_tag"].start
        bi[BI_CW], bi[BI_CCW] = sl["amc"].start + AMC_CW, sl["amc"].start + AMC_CCW
        bi[BI_BC], bi[BI_N_BC] = sl["bc"].start, sl["bc"].stop - sl["bc"].start
        bi[BI_N_NEAR] = len(conn.sbc_offsets_deg)
        bi[BI_HDC], bi[BI_N_HDC] = sl["hdc"].start, conn.hdc_deg.size
        bi[BI_GC], bi[BI_N_GC_LAYERS] = sl[conn.gc_layers[0]].start, len(conn.gc_layers)
        for a, c in zip(conn.gc_layers, conn.gc_layers[1:], strict=False):  # one block
            if sl[c].start != sl[a].stop:
                raise ValueError("CompiledBrain: the GC layers must be contiguous")
        bi[BI_GC_VX], bi[BI_GC_VY] = sl["gc_vx"].start, sl["gc_vy"].start
        bi[BI_SPEED_V], bi[BI_ROT_V] = sl["speed"].start, sl["rot"].start
        bi[BI_N_BANDS], bi[BI_N_OFFSETS] = enc._n_bands, enc.n_offsets
        bf[BF_DT], bf[BF_DELTA], bf[BF_DEG_SPIKE] = enc.dt, enc.delta, enc.deg_per_spike
        bf[BF_DECAY] = brain._decay
        bf[BF_GAIN_V], bf[BF_GAIN_W] = brain._gain
        bf[BF_V_MAX], bf[BF_W_MAX] = brain._v_max, brain._omega_max
        bf[BF_DRIVE_GAIN], bf[BF_HOLD_DRIVE] = cfg.step.drive_gain, cfg.step.hold_drive
        bf[BF_TURN_K] = float(cfg.grid.turn_inhibition)
        bf[BF_UNIQUE] = conn.unique_range()
        self.search = np.ascontiguousarray(enc._search)
        self.in_fov = np.ascontiguousarray(enc._in_fov)
        self.offset = np.ascontiguousarray(enc._offset)
        self.near_left = np.ascontiguousarray(conn.sbc_offsets_deg > 0)
        self.near_right = np.ascontiguousarray(conn.sbc_offsets_deg < 0)
        self.gc_width = np.asarray(conn.gc_width, float)
        self.gc_spacing = np.asarray(conn.gc_spacing, float)
        self.gc_sides = np.asarray(conn.n_sides, np.int64)
        self.stats = np.zeros(ST_SIZE)
        bf[BF_BAD], bf[BF_LOAD_GAIN] = BAD_FACTOR, brain._load_gain
        bf[BF_FWP_CELL], bf[BF_FWP_MIN] = enc.fwp_cell, enc._edges[0]
        self.types = np.zeros(cfg.place.pool, np.int64)
        self.events = np.zeros((cfg.place.pool + 1, 3), np.int64)
        self.drive = np.zeros(cfg.step.n_directions)
        self.phases = np.zeros((len(conn.gc_layers), 2))
        self.xy = np.zeros(2)
        self.anchor = np.ascontiguousarray(brain.anchor)
        self.pull()

    def pull(self) -> None:
        """Python brain -> arrays (after ``reset``, ``set_state`` or ``restore``)."""
        br, bi, bf = self.brain, self.bi, self.bf
        st = br.encoder.stats
        self.stats[:] = (st.ticks, st.speed_clipped, st.speed_negative, st.omega_clipped,
                         st.lost_distance, st.lost_turn_deg, st.bad_ticks, st.last_d,
                         st.last_turn)  # fmt: skip
        bf[BF_MT_LMC], bf[BF_MT_CW], bf[BF_MT_CCW] = br._mt
        bf[BF_CX], bf[BF_CY] = br.centre
        self.types[:] = br.recruitment.types
        bi[BI_TICK] = br.sim.tick
        bi[BI_TOKEN_PREV], bi[BI_RECRUITED] = br._token_prev, int(br._recruited)
        bi[BI_N_EVENTS], bi[BI_EXHAUSTED] = 0, br.recruitment.exhausted

    def push(self) -> None:
        """Arrays -> Python brain: the log's new events, counters, traces, tick."""
        br, bi, bf = self.brain, self.bi, self.bf
        st = br.encoder.stats
        st.ticks, st.speed_clipped, st.speed_negative, st.omega_clipped = (
            int(v) for v in self.stats[:4]
        )
        st.lost_distance, st.lost_turn_deg = float(self.stats[4]), float(self.stats[5])
        st.bad_ticks = int(self.stats[ST_BAD])
        st.last_d, st.last_turn = float(self.stats[ST_LAST_D]), float(self.stats[ST_LAST_TURN])
        br._mt = [float(bf[BF_MT_LMC]), float(bf[BF_MT_CW]), float(bf[BF_MT_CCW])]
        br.centre = (float(bf[BF_CX]), float(bf[BF_CY]))  # the decoding window
        log = br.recruitment
        log.events.extend(tuple(int(x) for x in e) for e in self.events[: bi[BI_N_EVENTS]])
        bi[BI_N_EVENTS] = 0
        log.types[:] = self.types
        log.exhausted = int(bi[BI_EXHAUSTED])
        br.sim.tick = int(bi[BI_TICK])
        br._token_prev, br._recruited = int(bi[BI_TOKEN_PREV]), bool(bi[BI_RECRUITED])

    def args(self) -> tuple:
        """The arguments of :func:`brain_step` (and the decoders)."""
        return (self.fb, self.ib, self.bb, self.im, self.fm, self.bi, self.bf, self.search,
                self.in_fov, self.offset, self.stats, self.types, self.events, self.drive,
                self.near_left, self.near_right, self.gc_width, self.gc_spacing,
                self.gc_sides, self.phases,
                self.xy, self.anchor)  # fmt: skip


@njit(cache=True, nogil=True)
def brain_step(fb, ib, bb, im, fm, bi, bf, search, in_fov, offset, stats, types, events,
               drive, near_left, near_right, gc_width, gc_spacing, gc_sides, phases, xy, anchor,
               scan,
               colour, odo_v, odo_w, recruit):  # fmt: skip  # pragma: no cover
    """One tick of ``Brain.step`` (``drive`` holds the decision drive); returns
    ``(v, omega, bad)``: the motor command and -1, or the first neuron whose input was
    not finite (nothing was changed then)."""
    encode(fb, bi, bf, search, in_fov, offset, stats, drive, scan, colour, odo_v, odo_w,
           recruit, anchor)  # fmt: skip
    return network_tick(fb, ib, bb, im, fm, bi, bf, types, events)


@njit(cache=True, nogil=True)
def encode(fb, bi, bf, search, in_fov, offset, stats, drive, scan, colour, odo_v, odo_w,
           recruit, anchor, load):  # fmt: skip  # pragma: no cover
    """The encoders of ``Brain.step``: odometry, scan, colour, the anchoring's wall cells
    (``anchor``: ``Brain.anchor``), drives and the drive's load into the ports."""
    e = bi[BI_EXT]
    # odometry encoder (Encoder.odometry)
    stats[ST_TICKS] += 1
    d = odo_v * bf[BF_DT]
    turn = math.degrees(odo_w) * bf[BF_DT]
    delta, dps = bf[BF_DELTA], bf[BF_DEG_SPIKE]
    if not (
        math.isfinite(d)
        and math.isfinite(turn)
        and abs(d) <= bf[BF_BAD] * delta
        and abs(turn) <= bf[BF_BAD] * dps
    ):
        stats[ST_BAD] += 1
        d, turn = stats[ST_LAST_D], stats[ST_LAST_TURN]
    else:
        if d < 0:
            stats[ST_SPEED_NEGATIVE] += 1
        if abs(d) > delta:
            stats[ST_SPEED_CLIPPED] += 1
            stats[ST_LOST_DISTANCE] += abs(d) - delta
            d = math.copysign(delta, d)
        if abs(turn) > dps:
            stats[ST_OMEGA_CLIPPED] += 1
            clipped = math.copysign(dps, turn)
            stats[ST_LOST_TURN] += abs(turn - clipped)
            turn = clipped
        stats[ST_LAST_D], stats[ST_LAST_TURN] = d, turn
    # ports
    fb[e + bi[BI_SPEED]], fb[e + bi[BI_SPEED] + 1] = d, -d
    fb[e + bi[BI_ROT] + CW], fb[e + bi[BI_ROT] + CCW] = -turn, turn
    for j in range(bi[BI_N_FINE]):
        fb[e + bi[BI_ROT_FINE] + 2 * j] = -turn
        fb[e + bi[BI_ROT_FINE] + 2 * j + 1] = turn
    o = e + bi[BI_SBC]
    _scan_bins(scan, search, bi[BI_N_BANDS], in_fov, offset, bi[BI_N_OFFSETS],
               fb[o : o + bi[BI_N_SBC]])  # fmt: skip
    o, ng, nc = e + bi[BI_GDC], bi[BI_N_GDC], bi[BI_N_COLOURS]
    # gdc cells per colour: 1 (goal.pairing any) or one per SBC offset (nearest, ray)
    _colour_bins(colour, scan, nc, ng // nc, bi[BI_COLOUR_NEAREST] != 0, in_fov, offset,
                 fb[o : o + ng])  # fmt: skip
    sense_walls(fb[e:], anchor, scan)  # the wall cells' ports (nothing without anchoring)
    nk = bi[BI_N_FWK]
    if nk > 0:  # the fine map's wall points
        o = e + bi[BI_FWP]
        _wall_bins(scan, bf[BF_FWP_MIN], bf[BF_FWP_CELL], nk, in_fov, offset,
                   fb[o : o + bi[BI_N_OFFSETS] * nk])  # fmt: skip
    for i in range(bi[BI_N_SDC]):
        fb[e + bi[BI_SDC_RACE] + i] = drive[i] * bf[BF_DRIVE_GAIN]
        fb[e + bi[BI_SDC] + i] = drive[i] * bf[BF_HOLD_DRIVE]
    fb[e + bi[BI_RELAY1]] = recruit
    if bi[BI_LOAD] >= 0:
        fb[e + bi[BI_LOAD]] = load * bf[BF_LOAD_GAIN] if math.isfinite(load) else 0.0


@njit(cache=True, nogil=True, inline="always")
def _first_spike(ib, im, tick, off, pop):  # pragma: no cover
    """The first neuron of population ``pop`` (at neuron offset ``off``) that spiked on
    ``tick`` (-1: none), from the engine's ascending spike list of that tick."""
    now = tick % im[H_R]
    if ib[im[H_HCNT] + now * im[H_NPOP] + pop] == 0:
        return -1
    return ib[im[H_HLST] + now * im[H_N] + off]


@njit(cache=True, nogil=True)
def network_tick(fb, ib, bb, im, fm, bi, bf, types, events):  # pragma: no cover
    """The engine's tick, the recruitment log and the motor read-out of ``Brain.step``;
    returns ``(v, omega, bad)`` as :func:`brain_step`."""
    bad = tick_kernel(fb, ib, bb, im, fm, bi[BI_TICK])
    if bad >= 0:
        return 0.0, 0.0, bad
    bi[BI_TICK] += 1
    # the recruitment log and the motor read-out (Brain._after_tick)
    s = bi[BI_SPK]
    r0, r1 = bb[s + bi[BI_RELAY0]], bb[s + bi[BI_RELAY1]]
    bi[BI_RECRUITED] = 0
    if r0 or r1:
        if bi[BI_TOKEN_PREV] >= 0:
            bi[BI_RECRUITED] = 1
            kind = 0 if r0 else 1
            k = bi[BI_N_EVENTS]
            events[k, 0], events[k, 1], events[k, 2] = bi[BI_TICK] - 1, bi[BI_TOKEN_PREV], kind
            bi[BI_N_EVENTS] = k + 1
            types[bi[BI_TOKEN_PREV]] = kind
        else:
            bi[BI_EXHAUSTED] += 1
    bi[BI_TOKEN_PREV] = _first_spike(ib, im, bi[BI_TICK] - 1, bi[BI_TOKEN], bi[BI_TOKEN_POP])
    dec = bf[BF_DECAY]
    bf[BF_MT_LMC] = bf[BF_MT_LMC] * dec + (1.0 if bb[s + bi[BI_LMC]] else 0.0)
    bf[BF_MT_CW] = bf[BF_MT_CW] * dec + (1.0 if bb[s + bi[BI_CW]] else 0.0)
    bf[BF_MT_CCW] = bf[BF_MT_CCW] * dec + (1.0 if bb[s + bi[BI_CCW]] else 0.0)
    v = min(max(bf[BF_GAIN_V] * bf[BF_MT_LMC], 0.0), bf[BF_V_MAX])
    w = bf[BF_GAIN_W] * (bf[BF_MT_CCW] - bf[BF_MT_CW])
    return v, max(-bf[BF_W_MAX], min(bf[BF_W_MAX], w)), -1


@njit(cache=True, nogil=True)
def activity(bb, ib, im, bi, near_left, near_right, out):  # pragma: no cover
    """``Brain.activity`` into ``out`` (int64): pc0 active, pc1 active (the PC0 / PC1 tag
    cells' spikes), recruited, border near, LMC, near left, near right, moved, turn (CCW
    minus CW rotation spikes), the first PC that fired (-1: none), the load cell (the SDC
    and BC spikes are read in place: ``bb[spk + sdc ...]``)."""
    s = bi[BI_SPK]
    pc0 = 1 if bb[s + bi[BI_PC0_TAG]] else 0
    pc1 = 1 if bb[s + bi[BI_PC1_TAG]] else 0
    near = left = right = 0
    o = s + bi[BI_SBC]
    for i in range(bi[BI_N_NEAR]):
        if bb[o + i]:
            near = 1
            if near_left[i]:
                left = 1
            if near_right[i]:
                right = 1
    out[0], out[1], out[2], out[3] = pc0, pc1, bi[BI_RECRUITED], near
    out[4] = 1 if bb[s + bi[BI_LMC]] else 0
    out[5], out[6] = left, right
    out[7] = 1 if bb[s + bi[BI_SPEED] + FWD] else 0
    r = s + bi[BI_ROT]
    out[8] = (1 if bb[r + CCW] else 0) - (1 if bb[r + CW] else 0)
    out[9] = _first_spike(ib, im, bi[BI_TICK] - 1, bi[BI_PC], bi[BI_PC_POP])
    out[10] = 1 if bi[BI_LOAD] >= 0 and bb[s + bi[BI_LOAD]] else 0


@njit(cache=True, nogil=True)
def _hdc_cell(bb, bi):  # pragma: no cover
    """The circular centre of the active HDC cell(s), in degrees in [0, 360) (NaN: none),
    as ``decode._circ_centre`` computes it."""
    s, n = bi[BI_SPK], bi[BI_N_HDC]
    re = im_ = 0.0
    count = 0
    for i in range(n):
        if bb[s + bi[BI_HDC] + i]:
            a = 2 * math.pi * float(i) / n
            re += math.cos(a)
            im_ += math.sin(a)
            count += 1
    if count == 0:
        return np.nan
    scl = 1.0 / count  # numpy's complex mean divides by a real as z * (1 / n)
    return (math.atan2(im_ * scl, re * scl) * n / (2 * math.pi)) % n * (360.0 / n)


@njit(cache=True, nogil=True)
def spike_heading_deg(bb, bi):  # pragma: no cover
    """``decode.hdc_heading_deg``: the active HDC cell(s) alone."""
    return _hdc_cell(bb, bi) % 360.0


@njit(cache=True, nogil=True)
def heading_deg(fb, bb, bi):  # pragma: no cover
    """``decode.heading_deg``: the active HDC cell(s) + the rotation counters' charge."""
    cell = _hdc_cell(bb, bi)
    if np.isnan(cell):
        return np.nan
    s, deg = bi[BI_SPK], 360.0 / bi[BI_N_HDC]
    rv = bi[BI_ROT_V]
    ccw = fb[rv + CCW] + (deg if bb[s + rv + CW] else 0.0)
    return (cell + ccw - 0.5 * deg) % 360.0


@njit(cache=True, nogil=True)
def position(fb, bb, bi, bf, gc_width, gc_spacing, gc_sides, phases, xy):  # pragma: no cover
    """``decode.position`` into ``xy`` (NaN when a GC layer has no bump)."""
    s = bi[BI_SPK]
    nl = bi[BI_N_GC_LAYERS]
    g0 = s + bi[BI_GC]
    vx, vy = bi[BI_GC_VX], bi[BI_GC_VY]
    cells = 0
    for k in range(nl):
        cells += gc_sides[k] * gc_sides[k]
    _phases(bb[g0 : g0 + cells], gc_sides, fb[vx : vx + 2 * nl], fb[vy : vy + 2 * nl],
            bb[s + vx : s + vx + 2 * nl], bb[s + vy : s + vy + 2 * nl], bf[BF_TURN_K],
            phases)  # fmt: skip
    for k in range(nl):
        if np.isnan(phases[k, 0]) or np.isnan(phases[k, 1]):
            xy[0] = xy[1] = np.nan
            return
    _combine(phases, gc_sides, gc_width, gc_spacing, bf[BF_UNIQUE], bf[BF_CX], bf[BF_CY], xy)
    h = heading_deg(fb, bb, bi) * (math.pi / 180.0)
    if np.isfinite(h):
        delta = bf[BF_DELTA]
        sp = bi[BI_SPEED_V]
        fwd = fb[sp + FWD] + (delta if bb[s + sp + BACK] else 0.0)
        xy[0] += (fwd - 0.5 * delta) * math.cos(h)
        xy[1] += (fwd - 0.5 * delta) * math.sin(h)
