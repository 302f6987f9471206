"""The fine recalled map (``fine_map:``; not in the paper, off by default): where the
walls are, held in synapses in the grid code's own coordinates, so that the blind BCs
recall walls as lines where the PC -> BC recall recalls ~0.7 m blocks (issue 22).

The paper's BCs are recalled from PCs (PC -> BC, learned while seeing): one set of
blocked directions per place field. Here a second memory holds the seen walls
themselves: each wall point the camera reports within ``teach_range_m`` is written into
a map of the world in cells of ``cell_m``; blind, the map round the robot's own cell is
read and pooled into the BCs' directions (Hartley et al. 2000: boundary-vector input to
place cells; Bicanski & Burgess 2018: recall runs from position to boundary cells, the
view moving with path integration).

- ``fcol{m}_x`` / ``fcol{m}_y`` (10 each, for the GC modules of 0.25, 1 and 7 m): the
  module's bump column / row (3 of the disc's 5 cells).
- ``fx10`` / ``fy10`` (70): 10 cm cells over 7 m, ``Conjunction(fcol7, fcol1)`` (unique:
  the 1 m module's 10 columns are distinct within one 0.7 m column).
- ``fx`` / ``fy`` (``7 m / cell_m``): the position cells, ``Conjunction(fcol025, fx10)``
  (the 0.25 m module's columns are distinct within a 10 cm cell); a pair that no cell
  has (a module a tick behind another at a boundary) gives no position, not a wrong one.
- ``fwp`` (SBC offsets x range bins of ``cell_m`` up to ``teach_range_m``): input port,
  **sensory transduction** of the same kind as SBC binning: 1 for each (1-degree
  offset, range bin) holding a scan point.
- ``fteach`` (a window of ``(2K + 1)^2`` cells round the robot's cell, ``K`` the teach
  range in cells): ``Conjunction(fwp, hdc)``, the point's allocentric cell: offset
  ``o`` at distance ``(k + 1/2) cell_m`` seen at head direction ``h`` lies at
  ``round((k + 1/2) (cos, sin)(h + o))`` cells from the robot's.
- ``fclear`` (``carve`` > 0; a window as ``fteach``): ``carve`` more conjunctions of
  ``fwp`` and ``hdc``, the ``j``-th mapping a wall point to the cell ``j`` range bins
  nearer on its ray: the cells the camera saw through just before the wall.
- ``fine_map`` (a ``MapMemory``, 7 m x 7 m of ``cell_m`` cells, a torus as the grid
  code): taught by ``fteach`` at the position ``(fx, fy)``, and with ``carve`` cleared
  first by ``fclear`` (LTD: ``B`` of the weight), so a cell written by one sighting's
  rounding and seen through by the next does not stay a wall; it reads the window of
  ``(2J + 1)^2`` cells round the robot's (``J`` the near band in cells), pooled by
  direction into
- ``fbc`` (the BC directions): window cell ``o`` counts for direction ``d`` when some
  point of its square, shrunk by ``shrink`` about its centre (0: its centre), lies
  within the near band (SBC band 0: 0.35 m) in ``d``'s sector; ``fbc[d]`` fires when
  its cells hold ``recall``. Nothing is read while ``seeing`` fires (the map's gate);
- ``fblind`` (1): fires while ``seeing`` does not; it holds the PC -> BC recall off as
  ``seeing`` does, and ``fbc`` comes through with the visual BCs' margin: blind, the
  BCs say what the fine map holds (the coarse recall is not a fallback: on the recorded
  runs it lowered precision, docs/results.md).

With vision the BCs and everything downstream are unchanged (nothing is read while
``seeing`` fires); only the map learns.

Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from gridbot.connectome.fine_map_config import FINE_CELL, FineMapConfig
from gridbot.connectome.units import circular_diff, threshold_unit
from gridbot.connectome.wall_memory import correct_position
from gridbot.engine import Conjunction, MapMemory, Network, Population, Projection
from gridbot.errors import ValidationError

if TYPE_CHECKING:
    from gridbot.connectome.config import ConnectomeConfig

__all__ = ["FineMapConfig", "add_fine_map", "carve_tables", "cell_centre", "map_built",
           "position_cells", "read_sectors", "teach_table", "wall_point_bins"]  # fmt: skip

#: the GC modules the position code is made of (spacing in metres: their 10 columns)
MODULES = (0.25, 1.0, 7.0)
#: the span of the position code (m): the 7 m module's period
SPAN = 7.0
#: the hold on the recalled input while blind and the margin of the fine input, in BC
#: thresholds (as ``sensory.RECALL_HOLD``)
HOLD = 40.0
#: points per side sampled in a window cell's shrunk square (which BC sectors it covers)
SAMPLES = 5


#: the probe's shifts (map cells): none, then one cell each way along x and y
PROBE_SHIFTS = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]])
#: ``fperr`` (x-, x+, y-, y+) from the probe: the map one cell off, against where the
#: position says (row: shift, column: cell)
PROBE_WEIGHTS = np.array([[-1.0, -1.0, -1.0, -1.0], [0, 1.0, 0, 0], [1.0, 0, 0, 0],
                          [0, 0, 0, 1.0], [0, 0, 1.0, 0]])  # fmt: skip


def map_built(cfg: ConnectomeConfig) -> bool:
    """Whether the network holds the fine map: for its blind recall (``fine_map.enabled``)
    or for the anchoring's position (``anchoring.position_from: map``)."""
    return cfg.fine_map.enabled or cfg.anchoring.from_map


def wall_point_bins(cfg: ConnectomeConfig) -> int:
    """Range bins per SBC offset of the ``fwp`` port."""
    return int(math.ceil(cfg.fine_map.teach_range_m / cfg.fine_map.cell_m - 1e-9))


def _modules(cfg: ConnectomeConfig) -> dict[float, tuple[str, int]]:
    """The GC population and torus side of each module of :data:`MODULES`."""
    g = cfg.grid
    out = {}
    for spacing in MODULES:
        ks = [k for k, s in enumerate(g.spacings) if abs(s - spacing) < 1e-9]
        if not ks or g.sides[ks[0]] != 10:
            raise ValidationError(
                f"fine_map: needs a GC module of {spacing:g} m with 10 x 10 cells "
                f"(grid.spacings {list(g.spacings)}, grid.n_side {g.n_side}); add it, or "
                f"set fine_map.enabled: false"
            )
        out[spacing] = (f"gc{ks[0]}", 10)
    return out


def _columns(net: Network, cfg: ConnectomeConfig, mods) -> None:
    """``fcol{m}_{x,y}``: each module's bump column and row."""
    for spacing, (gc, n) in mods.items():
        ix, iy = np.divmod(np.arange(n * n), n)
        for axis, idx in (("x", ix), ("y", iy)):
            member = np.zeros((n * n, n))
            member[np.arange(n * n), idx] = 1.0
            name = f"fcol{spacing:g}_{axis}".replace(".", "")
            net.add(threshold_unit(name, n, cfg.dt, threshold=2.5))  # 3 of the disc's 5
            net.add(Projection(f"{gc}_{name}", gc, name, member))


def _position(net: Network, cfg: ConnectomeConfig, axis: str) -> str:
    """``f{axis}10`` and ``f{axis}``: the 10 cm and the map-cell position codes.

    A module of cell width ``w`` holds column ``floor(x / w + 1/2) mod 10`` at ``x``
    (``decode.gc_pattern``): its cells are centred on multiples of ``w``. The 10 cm cell
    ``p`` (centred on ``p * 0.1 m``, mod 7 m) has the 1 m module's column ``p mod 10``
    and the 7 m module's ``round(p / 7) mod 10``; the 2.5 cm cell ``q`` (centred on ``q *
    0.025 m``) has the 0.25 m module's column ``q mod 10`` and lies in the 10 cm cell
    ``round(q / 4)`` (in both at a 10 cm cell's edge: ``q = 4p + 2``). Map cell ``r``
    holds the ``scale`` cells ``q = r * scale ...``."""
    dt, s = cfg.dt, cfg.fine_map.scale
    c7, c1, c025 = (f"fcol{m:g}_{axis}".replace(".", "") for m in (7.0, 1.0, 0.25))
    # 10 cm cell p of the pair (7 m column, 1 m column); pairs no cell has: none
    p = np.arange(70)
    t10 = np.full((10, 10), -1, np.int64)  # (b: 1 m column, a: 7 m column)
    t10[p % 10, ((p + 3) // 7) % 10] = p
    net.add(threshold_unit(f"f{axis}10", 70, dt))
    net.add(Conjunction(f"f{axis}10_from_cols", f"f{axis}10", c7, c1, t10))
    # map cell of the pair (0.25 m column, 10 cm cell): the 2.5 cm cell q of that column
    # among the five the 10 cm cell touches (q = 4p - 2 ... 4p + 2), then q // scale
    n = int(round(SPAN / cfg.fine_map.cell_m))
    tq = np.full((70, 10), -1, np.int64)  # (b: 10 cm cell, a: 0.25 m column)
    for pc in range(70):
        for q in range(4 * pc - 2, 4 * pc + 3):
            tq[pc, q % 10] = (q % 280) // s
    net.add(threshold_unit(f"f{axis}", n, dt))
    net.add(Conjunction(f"f{axis}_from_cells", f"f{axis}", c025, f"f{axis}10", tq))
    return f"f{axis}"


def position_cells(cfg: ConnectomeConfig, xy: np.ndarray) -> np.ndarray:
    """``(k, 2)`` the map cells (``fx``, ``fy``) the network holds at world points ``xy``
    (the decoder's frame, ``decode.gc_pattern``)."""
    q = np.floor(np.asarray(xy, float) / FINE_CELL + 0.5).astype(np.int64) % 280
    return q // cfg.fine_map.scale


def cell_centre(cfg: ConnectomeConfig, cells: np.ndarray) -> np.ndarray:
    """World coordinate (mod 7 m) of the centre of map cells ``cells``."""
    s = cfg.fine_map.scale
    return (np.asarray(cells) * s + (s - 1) / 2) * FINE_CELL


def teach_table(cfg: ConnectomeConfig) -> tuple[np.ndarray, int]:
    """``(table (n_hd, n_offsets * n_k), K)``: the teach window cell (``(2K+1)^2``,
    x-major) of each (head direction, wall-point cell), -1 outside the window."""
    f, s = cfg.fine_map, cfg.sensory
    n_k = wall_point_bins(cfg)
    K = int(math.ceil(f.teach_range_m / f.cell_m)) + 1
    hdc = np.arange(cfg.head_direction.n_cells) * 360.0 / cfg.head_direction.n_cells
    off = np.asarray(s.offsets_deg, float)
    r = (np.arange(n_k) + 0.5) * f.cell_m
    ang = np.radians(hdc[:, None, None] + off[None, :, None])  # (h, o, 1)
    ox = np.rint(r[None, None, :] * np.cos(ang) / f.cell_m).astype(np.int64) + K
    oy = np.rint(r[None, None, :] * np.sin(ang) / f.cell_m).astype(np.int64) + K
    w = 2 * K + 1
    ok = (ox >= 0) & (ox < w) & (oy >= 0) & (oy < w)
    table = np.where(ok, ox * w + oy, -1)
    return table.reshape(hdc.size, off.size * n_k), K


def probe_table(cfg: ConnectomeConfig, table: np.ndarray) -> np.ndarray:
    """:func:`teach_table`'s ``table`` with the wall points at or beyond
    ``anchoring.map_probe_range_m`` (their range bin's centre) left out (-1): the points the
    probe matches, inside what the map is taught, so that none is the first sighting of
    a cell at the far edge of the view (docs/results.md)."""
    n_k = wall_point_bins(cfg)
    t = table.reshape(table.shape[0], -1, n_k).copy()
    far = (np.arange(n_k) + 0.5) * cfg.fine_map.cell_m >= cfg.anchoring.map_probe_range_m
    t[:, :, far] = -1
    return t.reshape(table.shape)


def carve_tables(cfg: ConnectomeConfig, table: np.ndarray) -> list[np.ndarray]:
    """``fine_map.carve`` tables from :func:`teach_table`'s ``table``: table ``j`` (1, 2,
    ...) maps the wall point in range bin ``k`` to the teach-window cell of bin ``k - j`` on
    the same ray (-1 below bin 0): the cells the ray crossed just before the wall."""
    n_k = wall_point_bins(cfg)
    t = table.reshape(table.shape[0], -1, n_k)
    out = []
    for j in range(1, cfg.fine_map.carve + 1):
        tj = np.full_like(t, -1)
        if j < n_k:
            tj[:, :, j:] = t[:, :, :-j]
        out.append(tj.reshape(table.shape))
    return out


def read_sectors(cfg: ConnectomeConfig) -> tuple[np.ndarray, int]:
    """``(members (window cells, n_bc) 0/1, J)``: the BC directions each read-window cell
    covers (:class:`FineMapConfig` ``shrink``) within the near band."""
    f, b = cfg.fine_map, cfg.border
    near = cfg.sensory.band_edges[1]
    J = int(math.ceil(near / f.cell_m))
    w = 2 * J + 1
    ox, oy = np.divmod(np.arange(w * w), w)
    u = (np.arange(SAMPLES) + 0.5) / SAMPLES - 0.5  # -0.4 .. 0.4 of a cell
    sx = (ox[:, None, None] - J + f.shrink * u[None, :, None]) * f.cell_m
    sy = (oy[:, None, None] - J + f.shrink * u[None, None, :]) * f.cell_m
    dist, ang = np.hypot(sx, sy), np.degrees(np.arctan2(sy, sx)) % 360.0
    n_bc = b.n_directions
    centre = np.arange(n_bc) * 360.0 / n_bc
    d = circular_diff(ang[..., None], centre)  # (cell, sx, sy, n_bc)
    half = 180.0 / n_bc
    hit = (d >= -half) & (d < half) & (dist[..., None] <= near) & (dist[..., None] > 0)
    return hit.any(axis=(1, 2)).astype(float), J


def add_fine_map(net: Network, cfg: ConnectomeConfig) -> list[str]:
    """The fine map's cells (module docstring); nothing unless :func:`map_built`. Without
    ``fine_map.enabled`` (the anchoring's map alone) the blind recall is not built: the
    map reads one cell into ``fread``, a cell nothing listens to."""
    f, dt = cfg.fine_map, cfg.dt
    if not map_built(cfg):
        return []
    if f.enabled and not cfg.border.vision_overrides_recall:
        raise ValidationError(
            "fine_map: needs border.vision_overrides_recall (the recall held off while "
            "seeing); set it to true, or fine_map.enabled: false"
        )
    mods = _modules(cfg)
    _columns(net, cfg, mods)
    fx, fy = _position(net, cfg, "x"), _position(net, cfg, "y")
    n_k = wall_point_bins(cfg)
    net.add(threshold_unit("fwp", cfg.sensory.n_offsets * n_k, dt, input_port=True))
    table, K = teach_table(cfg)
    tw = 2 * K + 1
    net.add(threshold_unit("fteach", tw * tw, dt))
    net.add(Conjunction("fteach_from_fwp", "fteach", "fwp", "hdc", table))
    members, J = read_sectors(cfg)
    rw = 2 * J + 1
    n = int(round(SPAN / f.cell_m))
    clear = None
    # the bins each ray saw through before its wall point: cleared (the recall's map only:
    # the anchoring's probe alone matches against the uncarved map, whose grazing rays
    # would otherwise wear the wall's own row away; docs/results.md)
    if f.carve and f.enabled:
        net.add(threshold_unit("fclear", tw * tw, dt))
        for j, tab in enumerate(carve_tables(cfg, table), start=1):
            net.add(Conjunction(f"fclear_from_fwp{j}", "fclear", "fwp", "hdc", tab))
        clear = "fclear"
    probe, anchor = {}, []
    if cfg.anchoring.from_map:  # what is seen against the map, one cell off each way
        seen = "fteach"
        if cfg.anchoring.map_probe_range_m < f.teach_range_m:  # the nearer points only
            net.add(threshold_unit("fprobe", tw * tw, dt))
            net.add(Conjunction("fprobe_from_fwp", "fprobe", "fwp", "hdc", probe_table(cfg, table)))
            seen = "fprobe"
        net.add(threshold_unit("fperr", 4, dt, threshold=cfg.anchoring.map_imbalance))
        probe = {"probe": seen, "probe_post": "fperr", "probe_shifts": PROBE_SHIFTS,
                 "probe_weights": PROBE_WEIGHTS}  # fmt: skip
        anchor = ["fprobe", "fperr"] if seen == "fprobe" else ["fperr"]
    cols = [f"fcol{m:g}_{a}".replace(".", "") for m in MODULES for a in ("x", "y")]
    carved = ["fclear"] if clear else []
    if f.enabled:  # the read: pooled by direction into the BCs' fine input
        net.add(threshold_unit("fbc", cfg.border.n_directions, dt, threshold=f.recall))
        read = {"post": "fbc", "window": (rw, rw), "pool": members}
    else:  # the anchoring's map alone: one cell into a cell nothing listens to
        net.add(threshold_unit("fread", 1, dt))
        read = {"post": "fread", "window": (1, 1)}
    net.add(MapMemory("fine_map", x_pre=fx, y_pre=fy, teach="fteach", shape=(n, n),
                      teach_window=(tw, tw), A=f.A, gate="seeing", clear=clear, B=f.B,
                      **read, **probe))  # fmt: skip
    if anchor:  # fperr's spikes move every GC module: cells 0, 1 along x, 2, 3 along y
        for axis, first in (("x", 0), ("y", 2)):
            correct_position(net, cfg, "fperr", axis, first, cfg.anchoring.map_correction_m)
    if not f.enabled:
        return [*cols, "fx10", "fy10", fx, fy, "fwp", "fteach", *carved, "fread", *anchor]
    bt = cfg.border.threshold
    net.add(Population("fblind", 1, tau_m=dt, threshold=0.5, reset="zero", leak=True,
                       bias=1.0))  # fmt: skip
    net.add(Projection("seeing_fblind", "seeing", "fblind", HOLD, sign="inh"))
    net.add(Projection("fblind_bc", "fblind", "bc", HOLD * bt, sign="inh"))
    net.add(Projection("fbc_bc", "fbc", "bc", np.eye(cfg.border.n_directions) * (2 + HOLD) * bt))
    return [*cols, "fx10", "fy10", fx, fy, "fwp", "fteach", *carved, "fbc", "fblind", *anchor]
