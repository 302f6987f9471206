"""Anchoring, position: a per-place memory of where the walls are, in the finest grid
module's own phase, whose mismatch with what is seen now moves every GC module
(``anchoring.position``; part of ``anchoring.enabled``).

A wall seen at perpendicular distance ``D`` along an axis lies at ``x + D`` (east of
the robot) or ``x - D`` (west): in the finest module's phase, ``col_x + D / w`` or
``col_x - D / w`` (mod the module's 10 columns), the same from anywhere along the wall
and anywhere in a place field. Each place cell learns that phase while it fires; when
the robot comes back, the phase seen now is compared with the one the active place cells
recall, and the difference is path-integration error, corrected as odometry would be
(Hardcastle, Ganguli & Giocomo 2015: grid error is corrected at boundaries; Pollock et
al. 2018: border -> grid weights reset drifting grid phases).

- ``ewd`` (``n_eb x n_db``, input port; **sensory transduction**, with ``wnb``'s
  chords): one cell per (egocentric wall-normal sector of ``EWD_SECTOR_DEG``,
  perpendicular distance in bins of the finest module's cell width).
- ``awd`` (4 sides E, N, W, S x ``n_db``): ``AWD[side, d] = sum_h HDC[h] x
  EWD[sector(side - h), d]``, the allocentric wall distances (trees as the ABCs').
- ``gcol_x`` / ``gcol_y`` (n_side each): the finest module's bump centre column / row
  (the column holding 3 of the disc's 5 cells).
- ``wnow_E``, ``wnow_N``, ``wnow_W``, ``wnow_S`` (n_side each, one per side, so two
  walls on opposite sides are never confused): the seen wall's phase, trees
  ``AWD[E, d] x gcol_x[(p - d) mod n]`` (west: ``p + d``; north / south the same with
  ``gcol_y``), for walls up to ``position_range``.
- ``theta`` (1): fires every other tick (bias and self-inhibition, d1), splitting the
  ticks into encoding (it fires) and retrieval (it does not; Hasselmo, Bodelon & Wyble
  2002), so that a memory is never compared with its own teacher.
- ``wteach_*``: ``wnow`` on encoding ticks; ``wmem_*`` (n_side each): ``pc -> wmem``
  STDP (starts empty, gated by ``wteach``, taught by it): what the active place cells
  recall of the walls' phases on that side.
- ``perr_x`` / ``perr_y`` (2: -, +): on retrieval ticks, ``sum_side sum_p
  sum_{k=1..position_window} WNOW[p] x (WMEM[p + k] - WMEM[p - k])`` over the axis's two
  sides, >= ``position_imbalance``, fires ``+`` (the memory lies ahead: the estimate
  lags) and its mirror ``-``; each spike is ``correction_m`` metres of charge on every
  module's ``gc_vx`` (``gc_vy``) pair, as the speed cell's spikes are.

Abbreviations: ``docs/glossary.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gridbot.connectome.units import identity, threshold_unit
from gridbot.engine import STDP, Multiply, Network, Population, Projection

if TYPE_CHECKING:
    from gridbot.connectome.config import ConnectomeConfig

#: the sides of a wall seen, by the allocentric bearing (degrees) of its normal pointing
#: at the robot: a wall east of the robot faces west (180), and so on
SIDES = {"E": 180.0, "N": 270.0, "W": 0.0, "S": 90.0}
#: teacher and gate strengths (far above anything else these cells receive)
STRONG = 100.0


def add_wall_memory(net: Network, cfg: ConnectomeConfig, sector_deg: float, n_db: int
                    ) -> list[str]:  # fmt: skip
    """The position memory (module docstring); ``ewd`` has ``360 / sector_deg`` sectors of
    ``n_db`` distance bins."""
    a, dt, g = cfg.anchoring, cfg.dt, cfg.grid
    n_hd = cfg.head_direction.n_cells
    n_eb = int(round(360 / sector_deg))
    net.add(threshold_unit("ewd", n_eb * n_db, dt, threshold=a.position_min_votes - 0.5,
                           input_port=True))  # fmt: skip
    net.add(threshold_unit("awd", 4 * n_db, dt))
    h = np.arange(n_hd) * 360.0 / n_hd
    a_idx = np.zeros((n_hd, 4 * n_db), np.int64)
    d = np.arange(n_db)
    for s, normal in enumerate(SIDES.values()):
        sector = np.rint(((normal - h) % 360.0) / sector_deg).astype(np.int64) % n_eb
        a_idx[:, s * n_db : (s + 1) * n_db] = sector[:, None] * n_db + d[None, :]
    net.add(Multiply("awd_from_ewd", "awd", "ewd", a_idx, "hdc", np.arange(n_hd)))
    fine = f"gc{int(np.argmin(g.cell_widths))}"
    n = g.sides[int(np.argmin(g.cell_widths))]  # that module's torus side
    ix, iy = np.divmod(np.arange(n * n), n)
    for axis, idx in (("x", ix), ("y", iy)):
        member = np.zeros((n * n, n))
        member[np.arange(n * n), idx] = 1.0
        net.add(threshold_unit(f"gcol_{axis}", n, dt, threshold=2.5))  # 3 of the 5 cells
        net.add(Projection(f"{fine}_gcol_{axis}", fine, f"gcol_{axis}", member))
    net.add(Population("theta", 1, tau_m=dt, threshold=0.5, reset="zero", leak=True, bias=1.0))
    net.add(Projection("theta_self", "theta", "theta", 1.0, delay=1, sign="inh"))
    names = ["ewd", "awd", "gcol_x", "gcol_y", "theta"]
    p = np.arange(n)
    q = np.repeat(p, a.position_window)
    k = np.tile(np.arange(1, a.position_window + 1), n)
    around = np.stack([(q - k) % n, (q + k) % n], axis=1)  # post -: wmem[p-k], +: [p+k]
    for axis, sides in (("x", (("E", -1), ("W", 1))), ("y", (("N", -1), ("S", 1)))):
        cmp = f"perr_{axis}"
        net.add(threshold_unit(cmp, 2, dt, threshold=a.position_imbalance))
        for side, sgn in sides:
            # the seen wall's phase: tree d (b = AWD[side, d]) gives post p gcol[p + sgn d]
            s = list(SIDES).index(side)
            now, teach, mem = f"wnow_{side}", f"wteach_{side}", f"wmem_{side}"
            near = np.arange(n_db)  # the wall-distance bins, cut at position_range
            trees = np.stack([(p + sgn * d) % n for d in near])
            net.add(threshold_unit(now, n, dt))
            net.add(Multiply(f"{now}_trees", now, f"gcol_{axis}", trees, "awd",
                             s * n_db + near))  # fmt: skip
            net.add(threshold_unit(teach, n, dt, threshold=1.5))
            net.add(Projection(f"{now}_{teach}", now, teach, identity(n)))
            net.add(Projection(f"theta_{teach}", "theta", teach, np.ones((1, n))))
            net.add(threshold_unit(mem, n, dt, threshold=a.position_recall))
            net.add(Projection(f"{teach}_{mem}", teach, mem, identity(n, STRONG)))
            net.add(
                Projection(
                    f"pc_{mem}",
                    "pc",
                    mem,
                    1.0,
                    plasticity=STDP(
                        A=a.position_A, wmax=1.0, tau_pre=0.0, start_empty=True, gate=teach
                    ),
                )
            )
            # the comparator, on retrieval ticks: the memory ahead of what is seen (+)
            net.add(Multiply(f"{cmp}_{side}_more", cmp, mem, around, now, q))
            net.add(Multiply(f"{cmp}_{side}_less", cmp, mem, around[:, ::-1], now, q,
                             sign="inh"))  # fmt: skip
            names += [now, teach, mem]
        net.add(Projection(f"theta_{cmp}", "theta", cmp, np.full((1, 2), STRONG), sign="inh"))
        correct_position(net, cfg, cmp, axis, 0, a.correction_m)
        names.append(cmp)
    return names


def correct_position(net: Network, cfg: ConnectomeConfig, cmp: str, axis: str, first: int,
                     metres: float) -> None:  # fmt: skip
    """Cells ``first`` (-) and ``first + 1`` (+) of ``cmp`` move every GC module along
    ``axis``: each spike ``metres`` of charge on the module's pair (``metres / cell
    width``, d1), as a speed spike's; + to the E (N) cell and its partner held back."""
    widths = np.array(cfg.grid.cell_widths)
    L, n = widths.size, net.populations[cmp].size
    same, other = np.zeros((n, 2 * L)), np.zeros((n, 2 * L))
    for m in range(L):
        c = metres / widths[m]
        same[first + 1, 2 * m], same[first, 2 * m + 1] = c, c  # + -> E (N), - -> W (S)
        other[first + 1, 2 * m + 1], other[first, 2 * m] = c, c
    tag = "" if n == 2 else f"_{axis}"
    net.add(Projection(f"{cmp}{tag}_gc", cmp, f"gc_v{axis}", same, delay=1))
    net.add(Projection(f"{cmp}{tag}_gc_partner", cmp, f"gc_v{axis}", other, delay=1, sign="inh"))
