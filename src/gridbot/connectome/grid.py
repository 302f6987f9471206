"""Grid-cell layers: per layer a 10x10 torus ``gc{L}`` and its velocity integrators.

- ``gc_vx`` (2 per layer: E, W) and ``gc_vy`` (N, S): signed counters in units of one
  cell width. Input: ``speed (d0) x HDC[h] (d0)`` trees with weights ``max(±cos h, 0)``
  (``sin`` for y) times ``distance_per_spike / cell_width``, one tree per (speed cell,
  heading), a backward spike with the opposite sign; the positive part excites one
  partner and inhibits the other, and each spike gives its partner one threshold back next
  tick, so the pair is an exact signed counter (see ``head_direction``).
- Taking turns: an x spike inhibits the layer's y pair by ``turn_inhibition`` (d0) and
  gives it back next tick (d1), so x and y shifts never happen in the same tick.
- ``gc{L}``: memoryless, held by self-excitation (d1), shifted by
  ``neighbour (d1) x integrator (d0)`` trees and left by ``self (d1) x integrator (d0)``
  (inhibitory). The whole pattern (a disc with flanks) translates rigidly.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import numpy as np

from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.units import counter, identity, threshold_unit
from gridbot.engine import Multiply, Network, Projection

E, W, N, S = 0, 1, 0, 1  # offsets inside a layer's pair in gc_vx / gc_vy


def cell_index(ix, iy, n: int):
    """Flat index of torus cell ``(ix, iy)`` (x-major)."""
    return (np.asarray(ix) % n) * n + (np.asarray(iy) % n)


def disc_offsets(radius: float) -> np.ndarray:
    """``(k, 2)`` integer offsets of the bump disc (``dx² + dy² <= radius²``)."""
    r = int(np.floor(radius))
    g = np.arange(-r, r + 1)
    dx, dy = np.meshgrid(g, g, indexing="ij")
    keep = dx**2 + dy**2 <= radius**2 + 1e-9
    return np.stack([dx[keep], dy[keep]], axis=1)


def gc_names(cfg: ConnectomeConfig) -> list[str]:
    return [f"gc{k}" for k in range(len(cfg.grid.spacings))]


def _drive(cfg: ConnectomeConfig, axis: str) -> tuple[np.ndarray, np.ndarray]:
    """Exc and inh a-weights ``(n_hd, 2L)`` of the speed x HDC trees into one axis pair."""
    n_hd = cfg.head_direction.n_cells
    h = np.deg2rad(np.arange(n_hd) * 360.0 / n_hd)
    comp = np.cos(h) if axis == "x" else np.sin(h)
    comp = np.where(np.abs(comp) < 1e-12, 0.0, comp)
    L = len(cfg.grid.spacings)
    exc, inh = np.zeros((n_hd, 2 * L)), np.zeros((n_hd, 2 * L))
    for k, width in enumerate(cfg.grid.cell_widths):
        g = cfg.odometry.distance_per_spike / width
        pos, neg = np.maximum(comp, 0) * g, np.maximum(-comp, 0) * g
        exc[:, 2 * k], exc[:, 2 * k + 1] = pos, neg
        inh[:, 2 * k], inh[:, 2 * k + 1] = neg, pos
    return exc, inh


def _signed(net: Network, name: str, pre: str, post: str, w: np.ndarray, delay: int) -> None:
    for sign, part in (("exc", np.maximum(w, 0)), ("inh", np.maximum(-w, 0))):
        if part.any():
            net.add(Projection(f"{name}_{sign}", pre, post, part, delay=delay, sign=sign))


def _add_heading_correction(net: Network, cfg: ConnectomeConfig) -> None:
    """Rotate each layer's velocity by the sub-cell heading residual ``delta`` (rad):
    a y step of +1 cell adds ``-delta`` cells to x, an x step ``+delta`` to y (small-angle
    rotation of the displacement). ``delta = c0 + (1/K) sum_j hd_fine[j]`` cells of the HDC:
    the constant ``c0`` as plain projections, the latch terms as ``hd_fine x step`` trees.
    The steps are those of the finest layer (``gc_v*`` pair 0), scaled by the width ratio
    for the coarser layers: a coarse layer's own steps (0.7 m for the 7 m module) would
    sample ``delta`` far too rarely (measured: that layer drifted 15-30 cm from the others
    over a full run). The pairs are signed counters (+ cell gets +c, - cell gets -c)."""
    K = cfg.head_direction.fine_steps
    if K == 1:
        return
    L = len(cfg.grid.spacings)
    widths = np.array(cfg.grid.cell_widths)
    fine = int(np.argmin(widths))
    rad = np.deg2rad(360.0 / cfg.head_direction.n_cells)
    c0, c1 = (-0.5 + 0.5 / K) * rad, rad / K
    sgn = np.array([1.0, -1.0])  # + / - cell of a pair
    m = K - 1
    for src, dst, rot in (("gc_vy", "gc_vx", -1.0), ("gc_vx", "gc_vy", 1.0)):
        # unit[s, t]: charge on target cell t (other axis, every layer) per finest step s
        unit = np.zeros((2 * L, 2 * L))
        for k in range(L):
            block = rot * np.outer(sgn, sgn) * widths[fine] / widths[k]
            unit[2 * fine : 2 * fine + 2, 2 * k : 2 * k + 2] = block
        delay = 1 if src == "gc_vy" else 0  # gc_vx is updated before gc_vy
        _signed(net, f"{src}_{dst}_turn0", src, dst, c0 * unit, delay)
        steps = np.array([2 * fine, 2 * fine + 1])  # one tree per (latch, finest step)
        a_idx = np.repeat(np.arange(m), 2)[:, None] * np.ones((1, 2 * L), np.int64)
        b_idx = np.tile(steps, m)
        w = np.tile(c1 * unit[steps], (m, 1))  # (2m trees, 2L posts)
        for sign, part in (("exc", np.maximum(w, 0)), ("inh", np.maximum(-w, 0))):
            net.add(Multiply(f"{src}_{dst}_turn_{sign}", dst, "hd_fine", a_idx, src, b_idx,
                             a_weight=part, a_delay=1, b_delay=delay, sign=sign))  # fmt: skip


def add_grid(net: Network, cfg: ConnectomeConfig) -> list[str]:
    dt, g = cfg.dt, cfg.grid
    L = len(g.spacings)
    n_hd = cfg.head_direction.n_cells
    partner = np.kron(np.eye(L), np.array([[0.0, 1.0], [1.0, 0.0]]))
    for axis in ("x", "y"):
        name = f"gc_v{axis}"
        net.add(counter(name, 2 * L, dt))
        exc, inh = _drive(cfg, axis)
        # trees 0..n_hd-1: forward speed spikes; n_hd..2 n_hd-1: backward (signs swapped)
        a_idx = np.repeat(np.array([0, 1]), n_hd)[:, None] * np.ones((1, 2 * L), np.int64)
        b_idx = np.tile(np.arange(n_hd), 2)
        for sign, w in (("exc", np.vstack([exc, inh])), ("inh", np.vstack([inh, exc]))):
            # the heading of the last tick: this tick's distance was covered before this
            # tick's turn (measured: 2.7 vs 16 cm over 77 m of turning wall-following)
            net.add(Multiply(f"{name}_{sign}", name, "speed", a_idx, "hdc", b_idx,
                             a_weight=w, b_delay=1, sign=sign))  # fmt: skip
        net.add(Projection(f"{name}_partner", name, name, partner, delay=1))
    _add_heading_correction(net, cfg)
    turns = np.kron(np.eye(L), np.ones((2, 2))) * g.turn_inhibition
    net.add(Projection("gc_turn_hold", "gc_vx", "gc_vy", turns, sign="inh"))
    net.add(Projection("gc_turn_give", "gc_vx", "gc_vy", turns, delay=1))
    for k, (name, n) in enumerate(zip(gc_names(cfg), g.sides, strict=True)):
        ix, iy = np.divmod(np.arange(n * n), n)
        net.add(threshold_unit(name, n * n, dt, input_port=True))
        net.add(Projection(f"{name}_hold", name, name, identity(n * n), delay=1))
        for axis, (dx, dy) in (("x", (1, 0)), ("y", (0, 1))):
            src = f"gc_v{axis}"
            # tree 0: the + integrator moves the pattern by +1; tree 1: the - one by -1
            a_idx = np.stack([cell_index(ix - dx, iy - dy, n), cell_index(ix + dx, iy + dy, n)])
            b_idx = np.array([2 * k, 2 * k + 1])
            net.add(Multiply(f"{name}_shift_{axis}", name, name, a_idx, src, b_idx, a_delay=1))
            self_idx = np.stack([np.arange(n * n)] * 2)
            net.add(Multiply(f"{name}_leave_{axis}", name, name, self_idx, src, b_idx,
                             a_delay=1, sign="inh"))  # fmt: skip
    return ["gc_vx", "gc_vy", *gc_names(cfg)]
