"""Descriptions of the engine's sparse items: :class:`Conjunction` (products of two
sparse codes addressed by a table) and :class:`MapMemory` (a map of the world held in
synapses, written and read round a position). Their cost follows the active neurons,
not the size of what they address (``docs/engine.md``, *Sparse products and map
memories*). Validated here; checked against the network in ``Network.add``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from gridbot.engine.checks import check_choice, check_name, check_number, frozen_array
from gridbot.errors import ValidationError

Sign = Literal["exc", "inh"]


@dataclass(frozen=True)
class Conjunction:
    """Products of two sparse codes addressed by a table: each tick, for every active B
    neuron ``b`` and active A neuron ``a`` (ascending, b-major) with ``table[b, a] >= 0``,
    post ``table[b, a]`` receives ``(weight * xa[a]) * xb[b]``.

    The sparse form of multiplicative trees (eq. 4) with one tree per (A, B) pair: its
    cost follows the active pairs, not the trees (e.g. an egocentric view rotated by the
    head direction into allocentric cells). The traces are this tick's spikes (tau 0,
    delay 0), so ``a_pre`` and ``b_pre`` update before ``post``.

    table: int array ``(b_pre.size, a_pre.size)`` of post indices, -1 for none.
    """

    name: str
    post: str
    a_pre: str
    b_pre: str
    table: np.ndarray
    weight: float = 1.0
    sign: Sign = "exc"

    def __post_init__(self) -> None:
        check_name("Conjunction", self.name)
        w = f"Conjunction {self.name!r}"
        table = frozen_array(self.table, np.int64, f"{w}: table")
        if table.ndim != 2:
            raise ValidationError(f"{w}: table must be 2-D (b_pre.size, a_pre.size) "
                                  f"(got shape {table.shape})")  # fmt: skip
        object.__setattr__(self, "table", table)
        check_number(f"{w}: weight", self.weight, low=0)
        object.__setattr__(self, "weight", float(self.weight))
        check_choice(f"{w}: sign", self.sign, ("exc", "inh"))


@dataclass(frozen=True)
class MapMemory:
    """A map of the world held in synapses, written and read relative to a position.

    A map of ``shape = (nx, ny)`` cells, all 0 at the start, wraps round both axes (a
    torus, as the grid code's range). The position is the active neurons of ``x_pre``
    (``nx`` cells) and ``y_pre`` (``ny``). ``post`` is a window of ``window = (wx, wy)``
    cells, cell ``o = ox * wy + oy`` lying at map cell ``((jx + ox - wx // 2) mod nx,
    (jy + oy - wy // 2) mod ny)`` from position ``(jx, jy)``; ``teach`` a window of
    ``teach_window`` cells (default: ``window``), laid out the same way.

    - Read, each tick: post ``o`` receives ``g[cell] * ((weight * xx[jx]) * xy[jy])``
      summed over the active ``jx``, then ``jy`` (ascending); the traces are this tick's
      spikes, so ``x_pre`` and ``y_pre`` update before ``post``.
    - ``pool`` (optional, ``(wx * wy, post.size)``, >= 0): the read pooled into ``post``
      instead of one post per window cell: post ``i`` receives ``pool[o, i] * (g[cell] *
      f)`` summed over the window cells ``o`` (ascending) of each active position
      (``f = (weight * xx[jx]) * xy[jy]``), e.g. the held cells round the robot by the
      direction they lie in.
    - ``gate`` (optional, a population of one neuron): on a tick it spiked, nothing is
      read (e.g. while vision reports what the map would recall); it updates before
      ``post``.
    - Write, at the end of each tick: for every ``teach`` spike ``o`` (ascending) and
      active position ``(jx, jy)``: ``g[cell] += A * (wmax - g[cell])`` (eq. 3's soft
      bound, the pre trace being the position cell's spike).
    - ``clear`` (optional, a window of ``teach_window`` cells laid out as ``teach``):
      before the teach spikes, for every ``clear`` spike ``o`` (ascending) and active
      position: ``g[cell] += B * (0 - g[cell])`` (depression toward 0, e.g. the cells a
      sensor saw through), so that a cell both cleared and taught in one tick ends taught.

    - ``probe`` (optional, a window of ``teach_window`` cells laid out as ``teach``) into
      ``probe_post``: each tick, for every ``probe`` spike ``o`` (ascending) and active
      position, for each shift ``k`` of ``probe_shifts`` (``(k, 2)`` cells), post ``i``
      gains ``(g[cell + shift_k] * f) * probe_weights[k, i]`` (``f`` as the read's), the
      map as it was before this tick's write; not gated. With shifts 0 and one cell each
      way and signed weights, ``probe_post`` compares how well what is seen now (the
      probe spikes) lies on the map where the position says against one cell off: a
      scan matcher in the map's own synapses.

    Every pair of a position cell and a window cell has its synapse; the pairs that point
    at one map cell share one weight (the teacher potentiates them together), so the
    map costs ``nx * ny`` weights, and a tick visits the window of the active position
    only.
    """

    name: str
    post: str
    x_pre: str
    y_pre: str
    teach: str
    shape: tuple[int, int]
    window: tuple[int, int]
    teach_window: tuple[int, int] | None = None
    weight: float = 1.0
    A: float = 1.0
    wmax: float = 1.0
    sign: Sign = "exc"
    gate: str | None = None
    pool: np.ndarray | None = None
    clear: str | None = None
    B: float = 1.0
    probe: str | None = None
    probe_post: str | None = None
    probe_shifts: np.ndarray | None = None
    probe_weights: np.ndarray | None = None

    def __post_init__(self) -> None:
        check_name("MapMemory", self.name)
        w = f"MapMemory {self.name!r}"
        given = [f for f in ("probe", "probe_post", "probe_shifts", "probe_weights")
                 if getattr(self, f) is not None]  # fmt: skip
        if given and len(given) != 4:
            raise ValidationError(f"{w}: a probe needs probe, probe_post, probe_shifts and "
                                  f"probe_weights (got only {given})")  # fmt: skip
        if given:
            sh = frozen_array(self.probe_shifts, np.int64, f"{w}: probe_shifts")
            pw = frozen_array(self.probe_weights, np.float64, f"{w}: probe_weights")
            bad = sh.ndim != 2 or sh.shape[1] != 2 or pw.ndim != 2
            if bad or pw.shape[0] != sh.shape[0]:
                raise ValidationError(
                    f"{w}: probe_shifts must be (k, 2) and probe_weights (k, probe_post.size) "
                    f"(got {sh.shape}, {pw.shape})"
                )
            object.__setattr__(self, "probe_shifts", sh)
            object.__setattr__(self, "probe_weights", pw)
        if self.pool is not None:
            pool = frozen_array(self.pool, np.float64, f"{w}: pool")
            if pool.ndim != 2 or np.any(pool < 0):
                raise ValidationError(f"{w}: pool must be 2-D (window cells, post.size) "
                                      f"and >= 0 (got shape {pool.shape})")  # fmt: skip
            object.__setattr__(self, "pool", pool)
        if self.teach_window is None:
            object.__setattr__(self, "teach_window", self.window)
        for fld in ("shape", "window", "teach_window"):
            val = getattr(self, fld)
            if not (isinstance(val, tuple | list) and len(val) == 2):
                raise ValidationError(f"{w}: {fld} must be two integers (got {val!r})")
            for v in val:
                check_number(f"{w}: {fld}[]", v, low=1, integer=True)
            object.__setattr__(self, fld, (int(val[0]), int(val[1])))
        cells = self.window[0] * self.window[1]
        if self.pool is not None and self.pool.shape[0] != cells:
            raise ValidationError(
                f"{w}: pool has {self.pool.shape[0]} rows; it needs one per window cell ({cells})"
            )
        for fld in ("window", "teach_window"):
            win = getattr(self, fld)
            if win[0] > self.shape[0] or win[1] > self.shape[1]:
                raise ValidationError(f"{w}: {fld} {win} is larger than the map "
                                      f"{self.shape}; give a smaller window")  # fmt: skip
        check_number(f"{w}: weight", self.weight, low=0)
        check_number(f"{w}: A", self.A, low=0, low_open=True)
        if self.A > 1:
            raise ValidationError(f"{w}: A must be <= 1 so g never passes wmax (got {self.A})")
        check_number(f"{w}: wmax", self.wmax, low=0, low_open=True)
        check_number(f"{w}: B", self.B, low=0, low_open=True)
        if self.B > 1:
            raise ValidationError(f"{w}: B must be <= 1 so g never passes 0 (got {self.B})")
        for fld in ("weight", "A", "wmax", "B"):
            object.__setattr__(self, fld, float(getattr(self, fld)))
        check_choice(f"{w}: sign", self.sign, ("exc", "inh"))

    @property
    def size(self) -> int:
        """Neurons of ``post``: the read window's cells, or the pool's columns."""
        return self.window[0] * self.window[1] if self.pool is None else self.pool.shape[1]

    @property
    def teach_size(self) -> int:
        """Cells of the teach window (``teach``)."""
        return self.teach_window[0] * self.teach_window[1]
