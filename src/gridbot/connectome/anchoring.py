"""Anchoring, heading: a wall compass that corrects the head-direction ring from what
the camera sees (``anchoring.enabled``: ``auto``, the default, is on with a real robot's
odometry; off, the connectome is the paper's exactly).
The position part, the wall memory, is :mod:`gridbot.connectome.wall_memory`.

The paper's network has no correction: its HDC ring integrates odometry alone, so a
gyro's bias drifts it without bound. This layer anchors the ring to the walls, as
visual landmarks anchor head-direction cells (Taube 1990; Knierim, Kudrimoti &
McNaughton 1995): the orientations of the walls seen are remembered in the world's
frame, and a view that lies turned against the memory turns the ring back.

- ``wnb`` (n_hd, input port; **sensory transduction**, as the SBC binning): egocentric
  wall-normal bearing cells. Each frame, every *chord* of ``span + 1`` consecutive rays
  (all within ``range_max``, at most ``chord_max`` long) whose inner rays lie within
  ``flat`` of it votes for the bearing of its wall normal (pointing at the robot, in
  the robot's frame, one cell per HDC cell's width); a cell fires on ``min_votes``
  votes. A chord, not a fitted line: ragged SLAM walls and round pillars give short
  flat pieces where a straight-line detector finds none (``docs/connectome.md``).
- ``abn`` (n_hd): the same bearings in the world's frame, ``ABN[k] = sum_h HDC[h] x
  WNB[k - h]`` (one multiplicative tree per head direction, as the ABCs').
- ``wom_count`` (n_hd): leaky integrators (``tau_memory``) of ``abn``; one reaching
  ``memory_rate`` sets its latch in ``wom`` (n_hd, self-excitation d1): the remembered
  wall orientations. Options: ``memory_exclusion`` (a latch holds its neighbours'
  counts down), ``boot_s`` (``wom_boot``, ``wom_boot_timer``, ``wom_boot_off``: for
  that long after reset every bearing seen latches at once; with ``boot_gain`` > 0 it
  is counted that many times faster instead).
- ``hd_cmp`` (2: CW, CCW): the comparator. ``hd_cmp[CCW] = sum_q sum_{s=1..window}
  ABN[q] x (WOM[q+s] - WOM[q-s])`` (d1 memory; excitatory and inhibitory trees): it
  fires when more seen bearings match the memory turned CCW than turned CW, by at
  least ``imbalance``: the heading lies further CCW than the ring holds; ``hd_cmp[CW]``
  the mirror. ``hd_cmp_fast`` (only with ``fast_imbalance`` > 0): the same trees at a
  higher threshold, each spike ``fast_correction_deg``.
- ``hdd_*`` (only with ``drift_levels`` > 0; :mod:`gridbot.connectome.heading_drift`):
  the odometry's heading drift per metre, learned from the comparator's corrections and
  given back as rotation charge per metre driven.
- ``hd_cmp -> rot`` and ``rot_fine`` (d1; not with ``heading: false``): each
  comparator spike is ``correction_deg`` degrees of extra rotation charge, given as the
  odometry encoder gives a turn (+ to one counter of each signed pair, - to its
  partner), so the ring and its sub-degree residual move as on a real turn, and every
  GC module with them (they integrate the speed along the ring's heading).

Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from gridbot.connectome.heading_drift import add_heading_drift
from gridbot.connectome.units import counter, identity, threshold_unit
from gridbot.connectome.wall_memory import add_wall_memory
from gridbot.engine import Multiply, Network, Population, Projection

if TYPE_CHECKING:
    from gridbot.connectome.config import ConnectomeConfig

#: the header of :func:`anchor_params` (then the ray angles, radians)
(A_ON, A_PORT, A_BINS, A_SPAN, A_FLAT, A_CHORD, A_RANGE, A_RAYS, A_PORT_WALLS, A_NEB, A_NDB,
 A_BIN_M) = range(12)  # fmt: skip
A_HEAD = 12
#: the width (degrees) of the egocentric wall-normal sectors of the ``ewd`` cells
EWD_SECTOR_DEG = 10.0
#: the inhibition a remembered bearing gives its neighbours' counts (per tick, in counts
#: x tau_memory / dt): it drives their counts down by about one threshold per tick
EXCLUDE = 1000.0


def add_anchoring(net: Network, cfg: ConnectomeConfig) -> list[str]:
    """The wall compass (module docstring); nothing when ``anchoring.enabled`` is off."""
    a, dt = cfg.anchoring, cfg.dt
    if not a.on:
        return []
    n = cfg.head_direction.n_cells
    net.add(threshold_unit("wnb", n, dt, threshold=a.min_votes - 0.5, input_port=True))
    # the view, allocentric: ABN[k] = sum_h HDC[h] x WNB[k - h] (as the ABCs from the SBCs)
    net.add(threshold_unit("abn", n, dt))
    h, k = np.arange(n)[:, None], np.arange(n)[None, :]
    net.add(Multiply("abn_from_wnb", "abn", "wnb", (k - h) % n, "hdc", np.arange(n)))
    # the memory: a leaky count of each bearing's frames, latching its memory cell
    net.add(Population("wom_count", n, tau_m=a.tau_memory, threshold=a.memory_rate,
                       reset="zero", leak=True))  # fmt: skip
    # one-to-one links as single-tree products with the always-on ``tonic`` cell: the
    # same current (w x s x 1), but the engine visits only the cells that spiked, not a
    # dense 360 x 360 matrix (30 or more latched bearings: docs/performance.md)
    ones, every = np.arange(n)[None, :], np.array([0])
    if a.dense_links:  # the layout of folders before 66752e8
        net.add(Projection("abn_wom_count", "abn", "wom_count", identity(n)))
        net.add(threshold_unit("wom", n, dt))
        net.add(Projection("wom_hold", "wom", "wom", identity(n), delay=1))
        net.add(Projection("wom_count_wom", "wom_count", "wom", identity(n)))
    else:
        net.add(Multiply("abn_wom_count", "wom_count", "abn", ones, "tonic", every))
        net.add(threshold_unit("wom", n, dt))
        net.add(Multiply("wom_hold", "wom", "wom", ones, "tonic", every, a_delay=1))
        net.add(Multiply("wom_count_wom", "wom", "wom_count", ones, "tonic", every))
    r = a.memory_exclusion
    if r:  # a remembered bearing keeps its neighbours from latching: one cell per wall
        d = np.abs((np.arange(n)[:, None] - np.arange(n)[None, :] + n // 2) % n - n // 2)
        band = ((d >= 1) & (d <= r)).astype(float) * EXCLUDE
        net.add(Projection("wom_exclude", "wom", "wom_count", band, delay=1, sign="inh"))
    if a.boot_s > 0:  # the first seconds after reset: every bearing seen latches at once
        net.add(Population("wom_boot", 1, tau_m=dt, threshold=0.5, reset="zero", leak=True,
                           bias=1.0))  # fmt: skip
        net.add(counter("wom_boot_timer", 1, dt, threshold=round(a.boot_s / dt)))
        net.add(Projection("wom_boot_count", "wom_boot", "wom_boot_timer", 1.0))
        net.add(threshold_unit("wom_boot_off", 1, dt))
        net.add(Projection("wom_boot_timer_off", "wom_boot_timer", "wom_boot_off", 1.0))
        net.add(Projection("wom_boot_off_hold", "wom_boot_off", "wom_boot_off", 1.0, delay=1))
        net.add(Projection("wom_boot_stop", "wom_boot_off", "wom_boot", EXCLUDE, delay=1,
                           sign="inh"))  # fmt: skip
        if a.boot_gain > 0:  # counted faster: a bearing seen in a few frames latches
            net.add(Multiply("wom_boot_latch", "wom_count", "abn", np.arange(n)[None, :],
                             "wom_boot", np.array([0]), a_weight=a.boot_gain))  # fmt: skip
        else:  # at once
            net.add(Multiply("wom_boot_latch", "wom", "abn", np.arange(n)[None, :], "wom_boot",
                             np.array([0])))  # fmt: skip
    # the comparator: the view's bearings matched against the memory shifted each way
    net.add(threshold_unit("hd_cmp", 2, dt, threshold=a.imbalance))
    q = np.repeat(np.arange(n), a.window)
    s = np.tile(np.arange(1, a.window + 1), n)
    sides = np.stack([(q - s) % n, (q + s) % n], axis=1)  # post CW: wom[q-s], CCW: wom[q+s]
    net.add(Multiply("hd_cmp_more", "hd_cmp", "wom", sides, "abn", q, a_delay=1))
    net.add(Multiply("hd_cmp_less", "hd_cmp", "wom", sides[:, ::-1], "abn", q, a_delay=1,
                     sign="inh"))  # fmt: skip
    names = ["wnb", "abn", "wom_count", "wom", "hd_cmp"]
    if a.boot_s > 0:
        names += ["wom_boot", "wom_boot_timer", "wom_boot_off"]
    if a.position and not a.from_map:  # from the map: the fine map's probe (fine_map.py)
        names += add_wall_memory(net, cfg, EWD_SECTOR_DEG, wall_bins(cfg)[1])
    if not a.heading:  # the ablation: the compass compares but does not correct
        return names
    cmps = [("hd_cmp", a.correction_deg)]
    if a.fast_imbalance > 0:  # a graded comparator: more charge for a larger imbalance
        net.add(threshold_unit("hd_cmp_fast", 2, dt, threshold=a.fast_imbalance))
        net.add(Multiply("hd_cmp_fast_more", "hd_cmp_fast", "wom", sides, "abn", q, a_delay=1))
        net.add(Multiply("hd_cmp_fast_less", "hd_cmp_fast", "wom", sides[:, ::-1], "abn", q,
                         a_delay=1, sign="inh"))  # fmt: skip
        cmps.append(("hd_cmp_fast", a.fast_correction_deg))
        names.insert(5, "hd_cmp_fast")
    if a.drift_levels:  # the slow term: the odometry's drift per metre, learned
        drift, out = add_heading_drift(net, cfg)
        cmps.append((out, a.drift_correction_deg))
        names += drift
    m = cfg.head_direction.fine_steps - 1
    for cmp, g in cmps:
        same, other = identity(2, g), np.ones((2, 2)) * g - identity(2, g)
        net.add(Projection(f"{cmp}_rot", cmp, "rot", same, delay=1))
        net.add(Projection(f"{cmp}_rot_partner", cmp, "rot", other, delay=1, sign="inh"))
        if m:
            net.add(Projection(f"{cmp}_rot_fine", cmp, "rot_fine", np.tile(same, m), delay=1))
            net.add(Projection(f"{cmp}_rot_fine_partner", cmp, "rot_fine", np.tile(other, m),
                               delay=1, sign="inh"))  # fmt: skip
    return names


def anchor_params(cfg: ConnectomeConfig, port: int, ray_angles_deg, port_walls: int = -1
                  ) -> np.ndarray:  # fmt: skip
    """The transduction's parameters as one array (header ``A_*``, then the ray angles in
    radians): ``[0]`` when anchoring is off. ``port`` / ``port_walls``: the first ``wnb``
    / ``ewd`` cell's index in the engine's external-current buffer (-1: no ``ewd``)."""
    a = cfg.anchoring
    if not a.on:
        return np.zeros(1)
    ang = np.radians(np.asarray(ray_angles_deg, dtype=np.float64))
    n_eb, n_db, bin_m = wall_bins(cfg)
    head = [1.0, port, cfg.head_direction.n_cells, a.span, a.flat, a.chord_max,
            a.range_max, ang.size, port_walls, n_eb, n_db, bin_m]  # fmt: skip
    return np.concatenate([np.array(head, dtype=np.float64), ang])


def wall_bins(cfg: ConnectomeConfig) -> tuple[int, int, float]:
    """``(n_eb, n_db, bin_m)`` of the ``ewd`` cells: egocentric wall-normal sectors
    (``EWD_SECTOR_DEG`` wide), perpendicular-distance bins of the finest GC module's cell
    width (``bin_m``) up to ``position_range``."""
    bin_m = min(cfg.grid.cell_widths)
    n_db = int(cfg.anchoring.position_range / bin_m + 1e-9) + 1
    return int(round(360 / EWD_SECTOR_DEG)), n_db, bin_m


@njit(cache=True, nogil=True)
def sense_walls(ext, anc, scan):  # pragma: no cover
    """The ``wnb`` (and ``ewd``) ports' currents (votes per cell) from one scan, into
    ``ext`` (the engine's external currents); nothing when anchoring is off."""
    if anc[A_ON] == 0.0:
        return
    o, n = int(anc[A_PORT]), int(anc[A_BINS])
    ow, n_eb, n_db = int(anc[A_PORT_WALLS]), int(anc[A_NEB]), int(anc[A_NDB])
    walls = ext[ow : ow + n_eb * n_db] if ow >= 0 else ext[0:0]
    _chords(scan, anc[A_HEAD:], int(anc[A_SPAN]), anc[A_FLAT], anc[A_CHORD], anc[A_RANGE],
            ext[o : o + n], walls, n_eb, n_db, anc[A_BIN_M])  # fmt: skip


@njit(cache=True, nogil=True)
def chord_votes(rng, ang, span, flat, chord_max, r_max, hist):  # pragma: no cover
    """``hist`` (n bins over 360 degrees) <- wall-normal bearings (egocentric, pointing at
    the robot) of the flat chords of one frame; returns how many voted."""
    return _chords(rng, ang, span, flat, chord_max, r_max, hist, hist[0:0], 1, 1, 1.0)


@njit(cache=True, nogil=True)
def _chords(rng, ang, span, flat, chord_max, r_max, hist, walls, n_eb, n_db, bin_m):
    # pragma: no cover
    """:func:`chord_votes`, and with a non-empty ``walls`` (n_eb x n_db, sector-major)
    one vote per chord for (its normal's sector, its perpendicular distance's bin)."""
    hist[:] = 0.0
    walls[:] = 0.0
    cnt = 0
    for i in range(rng.size - span):
        a, b = rng[i], rng[i + span]
        if not (0.0 < a <= r_max and 0.0 < b <= r_max):
            continue
        x0, y0 = a * math.cos(ang[i]), a * math.sin(ang[i])
        dx, dy = b * math.cos(ang[i + span]) - x0, b * math.sin(ang[i + span]) - y0
        length = math.hypot(dx, dy)
        if length < 1e-6 or length > chord_max:
            continue
        ux, uy = dx / length, dy / length
        ok = True
        for j in range(i + 1, i + span):
            r = rng[j]
            if not (0.0 < r <= r_max):
                ok = False
                break
            px, py = r * math.cos(ang[j]) - x0, r * math.sin(ang[j]) - y0
            if abs(px * uy - py * ux) > flat:
                ok = False
                break
        if ok:
            deg = vote(hist, -uy, ux, x0, y0)
            cnt += 1
            if walls.size:
                dist = abs(-uy * x0 + ux * y0)  # the chord's line from the robot
                k = int(dist / bin_m + 0.5)
                if k < n_db:
                    sector = int(deg * n_eb / 360.0 + 0.5) % n_eb
                    walls[sector * n_db + k] += 1.0
    return cnt


@njit(cache=True, nogil=True)
def vote(hist, nx, ny, px, py):  # pragma: no cover
    """One vote for the bearing of the normal ``(nx, ny)`` of a wall through ``(px, py)``,
    turned to point at the robot (the origin), in ``hist.size`` bins over 360 degrees;
    returns the bearing (degrees)."""
    if nx * px + ny * py > 0:
        nx, ny = -nx, -ny
    n = hist.size
    deg = math.degrees(math.atan2(ny, nx)) % 360.0
    hist[int(deg * n / 360.0 + 0.5) % n] += 1.0
    return deg
