"""Encoders: one observation -> the input currents of the connectome's input ports.

- ``scan`` (metres per ray, +inf no return, NaN invalid / vision off) -> ``sbc``;
- ``colour`` (per ray: -1 none, 0..3 goal colour) -> ``gdc`` (one cell per colour and
  SBC offset: the ray's, as the scan's; with ``goal.pairing: any``, one per colour);
- ``odometry`` ``(v m/s, omega rad/s)`` -> ``speed`` and ``rot`` (signed pairs, in the
  cells' own units). What the counters cannot count (more than one spike per tick) is
  clipped and counted in :attr:`Encoder.stats`, never silently lost.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from gridbot.connectome.fine_map import map_built, wall_point_bins
from gridbot.errors import ValidationError

if TYPE_CHECKING:
    from gridbot.connectome.connectome import Connectome


@dataclass
class EncoderStats:
    """Counts of clipped inputs since the last reset."""

    ticks: int = 0
    speed_clipped: int = 0
    speed_negative: int = 0  # ticks with v < 0 (counted by the backward cell, not lost)
    omega_clipped: int = 0
    lost_distance: float = 0.0  # metres the speed cell could not count
    lost_turn_deg: float = 0.0  # degrees the rotation cells could not count
    #: ticks whose odometry was not a reading (NaN, inf, or more than BAD_FACTOR times
    #: what one spike per tick counts): the last good reading was used instead
    bad_ticks: int = 0
    last_d: float = 0.0  # the last good reading, as encoded (m per tick, deg per tick)
    last_turn: float = 0.0
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "extra"}


#: an odometry reading more than this many times what one spike per tick counts is not a
#: reading (a 100x spike of a failing encoder or a bad packet): it is replaced by the last
#: good one and counted (``EncoderStats.bad_ticks``); between 1 and this factor it is
#: clipped to one spike (``speed_clipped`` / ``omega_clipped``)
BAD_FACTOR = 10.0


class Encoder:
    """Observation -> input currents for ``connectome`` (see the module docstring).

    ``ray_angles_deg``: angle of each ray (CCW positive, relative to heading); default
    ``n_rays`` rays evenly from ``-fov/2`` to ``+fov/2`` (a full circle: from -180°, one
    every ``360 / n_rays`` degrees, so no ray is counted twice).
    """

    def __init__(self, connectome: Connectome, n_rays: int = 64, ray_angles_deg=None) -> None:
        self.conn = connectome
        cfg = connectome.config
        s = cfg.sensory
        if ray_angles_deg is None and s.full_circle:
            ray_angles_deg = np.arange(n_rays) * (360.0 / n_rays) - 180.0
        elif ray_angles_deg is None:
            ray_angles_deg = np.linspace(-s.fov_deg / 2, s.fov_deg / 2, n_rays)
        self.ray_angles_deg = np.asarray(ray_angles_deg, dtype=float)
        off = s.wrap_offsets(np.rint(self.ray_angles_deg))  # a full circle: -180 ... 179
        self._offset = np.clip(off, s.offset_min, s.offset_max) - s.offset_min
        self._in_fov = (off >= s.offset_min) & (off <= s.offset_max)
        self._edges = np.asarray(s.band_edges, dtype=float)
        self._search = self._edges.copy()  # range_max itself belongs to the last band
        self._search[-1] = np.nextafter(self._edges[-1], np.inf)
        self._n_bands = s.n_bands
        self.n_sbc = s.n_bands * s.n_offsets
        self.n_offsets = s.n_offsets
        self.n_colours = cfg.goal.n_colours
        #: gdc cells per colour: one per SBC offset (``goal.pairing: nearest`` or
        #: ``ray``) or one (``any``); ``nearest``: an offset holds its nearest ray's colour
        self.gdc_per_colour = 1 if cfg.goal.pairing == "any" else self.n_offsets
        self.colour_nearest = cfg.goal.pairing == "nearest"
        #: the fine map's wall-point port (``fine_map.map_built``): range bins per offset
        #: (0: no port) of ``fwp_cell`` metres, from the first band edge
        self.fwp_bins = wall_point_bins(cfg) if map_built(cfg) else 0
        self.fwp_cell = cfg.fine_map.cell_m
        self.dt = cfg.dt
        self.delta = cfg.odometry.distance_per_spike
        self.deg_per_spike = 360.0 / cfg.head_direction.n_cells
        self.stats = EncoderStats()
        self._no_scan = np.zeros(self.ray_angles_deg.size)  # "every ray valid"

    def reset(self) -> None:
        self.stats = EncoderStats()

    def _check(self, arr: np.ndarray, name: str) -> None:
        if arr.shape != self.ray_angles_deg.shape:
            raise ValidationError(
                f"Encoder.{name}: expected {self.ray_angles_deg.size} rays (got shape "
                f"{arr.shape}); build the Encoder with the sensor's ray angles"
            )

    def scan(self, scan: np.ndarray) -> np.ndarray:
        """SBC currents: 1 for every (band, offset) bin holding a scan point."""
        out = np.zeros(self.n_sbc)
        self.scan_into(scan, out)
        return out

    def scan_into(self, scan: np.ndarray, out: np.ndarray) -> None:
        """:meth:`scan` written into ``out`` (zeroed first; e.g. the port's slice)."""
        r = np.asarray(scan, dtype=float)
        self._check(r, "scan")
        _scan_bins(r, self._search, self._n_bands, self._in_fov, self._offset,
                   self.n_offsets, out)  # fmt: skip

    def colour(self, colour: np.ndarray, scan: np.ndarray | None = None) -> np.ndarray:
        """GDC currents: 1 for each (goal colour, SBC offset) that the nearest valid ray of
        that offset sees (``goal.pairing: nearest``; ``ray``: seen on some valid ray of the
        offset; ``any``: for each goal colour seen on some ray)."""
        out = np.zeros(self.n_colours * self.gdc_per_colour)
        self.colour_into(colour, scan, out)
        return out

    def colour_into(self, colour: np.ndarray, scan: np.ndarray | None, out: np.ndarray) -> None:
        """:meth:`colour` written into ``out`` (zeroed first)."""
        c = np.asarray(colour)
        self._check(c, "colour")
        r = self._no_scan if scan is None else np.asarray(scan, dtype=float)
        _colour_bins(c.astype(np.int64, copy=False), r, self.n_colours, self.gdc_per_colour,
                     self.colour_nearest, self._in_fov, self._offset, out)  # fmt: skip

    def wall_points(self, scan: np.ndarray) -> np.ndarray:
        """``fwp`` currents (``fine_map.enabled``): 1 for every (SBC offset, range bin of
        ``fine_map.cell_m``) holding a scan point nearer than ``fine_map.teach_range_m``."""
        out = np.zeros(self.n_offsets * self.fwp_bins)
        self.wall_points_into(scan, out)
        return out

    def wall_points_into(self, scan: np.ndarray, out: np.ndarray) -> None:
        """:meth:`wall_points` written into ``out`` (zeroed first)."""
        r = np.asarray(scan, dtype=float)
        self._check(r, "scan")
        _wall_bins(r, self._edges[0], self.fwp_cell, self.fwp_bins, self._in_fov,
                   self._offset, out)  # fmt: skip

    def odometry(self, v: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """``(speed currents [FWD, BACK], rot currents [CW, CCW])``, clipped to one spike
        per tick."""
        st = self.stats
        st.ticks += 1
        d = v * self.dt
        turn = math.degrees(omega) * self.dt
        if not (
            math.isfinite(d)
            and math.isfinite(turn)
            and abs(d) <= BAD_FACTOR * self.delta
            and abs(turn) <= BAD_FACTOR * self.deg_per_spike
        ):
            st.bad_ticks += 1
            return np.array([st.last_d, -st.last_d]), np.array([-st.last_turn, st.last_turn])
        if d < 0:
            st.speed_negative += 1
        if abs(d) > self.delta:
            st.speed_clipped += 1
            st.lost_distance += abs(d) - self.delta
            d = math.copysign(self.delta, d)
        if abs(turn) > self.deg_per_spike:
            st.omega_clipped += 1
            clipped = math.copysign(self.deg_per_spike, turn)
            st.lost_turn_deg += abs(turn - clipped)
            turn = clipped
        st.last_d, st.last_turn = d, turn
        return np.array([d, -d]), np.array([-turn, turn])


@njit(cache=True, nogil=True)
def _scan_bins(r, search, n_bands, in_fov, offset, n_offsets, out):  # pragma: no cover
    """``out[(band) * n_offsets + offset] = 1`` for every ray in some band (NaN, inf,
    below the first edge or outside the FOV: none); ``search`` are the band edges with
    the last one nudged up, so ``band = #(edges <= r) - 1`` as ``searchsorted(right)``."""
    out[:] = 0.0
    n_edges = search.size
    for i in range(r.size):
        x = r[i]
        if not np.isfinite(x) or not in_fov[i]:
            continue
        b = 0
        while b < n_edges and search[b] <= x:
            b += 1
        if 1 <= b <= n_bands:
            out[(b - 1) * n_offsets + offset[i]] = 1.0


@njit(cache=True, nogil=True)
def _colour_bins(c, r, n_colours, per_colour, nearest, in_fov, offset, out):  # pragma: no cover
    """GDC currents of the colours ``c`` per ray (finite range ``r`` only): ``per_colour``
    1, ``out[c] = 1`` for each colour seen on some ray (``goal.pairing: any``); else, in
    the cell of a ray's SBC offset (``per_colour`` = the SBC offsets), for the rays in the
    FOV: with ``nearest``, ``out[c * per_colour + offset] = 1`` for the colour of the
    offset's nearest ray (a goal colour or none: the surface in front, as a camera pixel
    shows it); else for each ray's colour (``ray``)."""
    out[:] = 0.0
    if per_colour == 1 or not nearest:
        for i in range(c.size):
            if 0 <= c[i] < n_colours and np.isfinite(r[i]):
                if per_colour == 1:
                    out[c[i]] = 1.0
                elif in_fov[i]:
                    out[c[i] * per_colour + offset[i]] = 1.0
        return
    best = np.full(per_colour, np.inf)  # the nearest range so far, per offset
    ray = np.full(per_colour, -1)  # and its ray
    for i in range(c.size):
        if in_fov[i] and np.isfinite(r[i]) and r[i] < best[offset[i]]:
            best[offset[i]], ray[offset[i]] = r[i], i
    for o in range(per_colour):
        i = ray[o]
        if i >= 0 and 0 <= c[i] < n_colours:
            out[c[i] * per_colour + o] = 1.0


@njit(cache=True, nogil=True)
def _wall_bins(r, r_min, cell, n_k, in_fov, offset, out):  # pragma: no cover
    """``out[offset * n_k + floor(r / cell)] = 1`` for every ray in the FOV with a finite
    range from ``r_min`` (the first band edge) to below ``n_k`` cells (the fine map's
    wall points); nothing with ``n_k`` 0."""
    out[:] = 0.0
    if n_k == 0:
        return
    for i in range(r.size):
        x = r[i]
        if np.isfinite(x) and in_fov[i] and x >= r_min:
            k = int(x / cell)
            if k < n_k:
                out[offset[i] * n_k + k] = 1.0
