"""Assemble every layer into one engine :class:`~gridbot.engine.Network`.

>>> from gridbot.connectome import Connectome
>>> conn = Connectome()            # the default connectome
>>> conn.network.n_neurons > 2000
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gridbot.connectome.anchoring import add_anchoring
from gridbot.connectome.config import ConnectomeConfig
from gridbot.connectome.fine_map import add_fine_map
from gridbot.connectome.goal import add_goal
from gridbot.connectome.grid import add_grid, disc_offsets, gc_names
from gridbot.connectome.head_direction import add_head_direction, add_odometry
from gridbot.connectome.motor import add_motor
from gridbot.connectome.place import add_place, field_weights
from gridbot.connectome.sensory import add_border_learning, add_sensory
from gridbot.engine import Network
from gridbot.errors import ConfigTypeError


@dataclass(frozen=True)
class Layer:
    """A named layer of the paper and the engine populations that implement it."""

    name: str
    populations: tuple[str, ...]
    paper: str


class Connectome:
    """The navigational connectome: ``.network`` plus layer lists and index maps.

    Index maps (all plain numpy, the same arrays the build uses):

    - ``hdc_deg``: preferred heading of each HDC cell (degrees, CCW from +x);
    - ``gc_layers``: the GC population names; ``gc_width[L]`` cell width (m),
      ``disc``: bump offsets (cells);
    - ``sbc_offsets_deg``, ``sbc_bands``: the SBC grid (band-major);
    - ``bc_deg``, ``sdc_deg``: preferred allocentric directions;
    - ``gc_pc``: the plastic GC -> PC projections (one per GC layer of nonzero
      ``place.layer_weights``; ``gc_pc_layer`` their layer indices); ``tonic_pc`` is the
      PC1 excitability synapse.
    """

    def __init__(self, config: ConnectomeConfig | dict | None = None) -> None:
        if config is None:
            config = ConnectomeConfig()
        elif isinstance(config, dict):
            config = ConnectomeConfig.from_dict(config)
        elif not isinstance(config, ConnectomeConfig):
            raise ConfigTypeError(
                f"Connectome: config must be a ConnectomeConfig, a dict or None "
                f"(got {type(config).__name__})"
            )
        self.config = cfg = config
        net = Network(dt=cfg.dt)
        layers = [
            Layer("odometry", tuple(add_odometry(net, cfg)), "speed cell, CW/CCW cells"),
            Layer("hdc", tuple(add_head_direction(net, cfg)), "HDC ring"),
            Layer("gc", tuple(add_grid(net, cfg)), "rectangular GC + velocity integrators"),
            Layer("sensory", tuple(add_sensory(net, cfg)), "SBC, ABC, BC"),
            Layer("place", tuple(add_place(net, cfg)), "PC pool, token chain, relays"),
        ]
        learning = tuple(add_border_learning(net, cfg))
        if learning:
            layers[3] = Layer("sensory", layers[3].populations + learning, "SBC, ABC, BC")
        layers.append(Layer("goal", tuple(add_goal(net, cfg)), "GDC, GoalC"))
        layers.append(Layer("motor", tuple(add_motor(net, cfg)), "SDC, HD8/HD36, LMC, AMC"))
        anchoring = tuple(add_anchoring(net, cfg))
        if anchoring:  # a departure from the paper: on with a real robot's odometry
            layers.append(Layer("anchoring", anchoring, "wall compass (not in the paper)"))
        fine = tuple(add_fine_map(net, cfg))
        if fine:  # a departure from the paper: off by default
            what = (
                "fine recalled map" if cfg.fine_map.enabled else "fine map, probed by the anchoring"
            )
            layers.append(Layer("fine_map", fine, f"{what} (not in the paper)"))
        self.network = net
        self.layers: dict[str, Layer] = {lay.name: lay for lay in layers}
        # ---- index maps
        n_hd = cfg.head_direction.n_cells
        self.deg_per_hdc = 360.0 / n_hd
        self.hdc_deg = np.arange(n_hd) * self.deg_per_hdc
        self.gc_layers = gc_names(cfg)
        self.gc_width = np.array(cfg.grid.cell_widths)
        self.gc_spacing = np.array(cfg.grid.spacings)
        self._unique_range: float | None = None
        self.n_side = cfg.grid.n_side  # as configured: one number, or one per module
        #: the torus side of each GC module (``grid.n_side`` per module)
        self.n_sides = np.asarray(cfg.grid.sides, np.int64)
        self.disc = disc_offsets(cfg.grid.bump_radius)
        s = cfg.sensory
        self.sbc_offsets_deg = s.offsets_deg
        self.sbc_bands = np.array(s.band_edges)
        self.bc_deg = np.arange(cfg.border.n_directions) * 360.0 / cfg.border.n_directions
        self.sdc_deg = np.arange(cfg.step.n_directions) * 360.0 / cfg.step.n_directions
        self.w_gc_pc, self.w_tonic_pc = field_weights(cfg)
        #: GC layer index of each plastic GC -> PC projection (layers of weight 0 have none)
        self.gc_pc_layer = [k for k, w in enumerate(self.w_gc_pc) if w > 0]
        self.gc_pc = [f"{self.gc_layers[k]}_pc" for k in self.gc_pc_layer]

    @property
    def populations(self) -> list[str]:
        return list(self.network.populations)

    @property
    def n_neurons(self) -> int:
        return self.network.n_neurons

    def layer_sizes(self) -> dict[str, int]:
        """Neurons per population, in layer order."""
        pops = self.network.populations
        return {p: pops[p].size for lay in self.layers.values() for p in lay.populations}

    def unique_range(self) -> float:
        """Per-axis range (m) over which the GC layers' joint code is unique (computed
        once: the position decoder asks for it on every call)."""
        if self._unique_range is None:
            self._unique_range = _lcm(self.gc_spacing)
        return self._unique_range

    def place_range(self) -> float:
        """Per-axis range (m) over which a place field is unique (:func:`place_range`)."""
        return place_range(self.config)


def place_range(config: ConnectomeConfig) -> float:
    """Per-axis range (m) over which a place field of ``config`` is unique: the least
    common multiple of the GC modules the place code reads (``place.layer_weights`` above
    0) and of its gate module (``place.gate_layer``: 35 m by default). Another module of
    weight 0 widens the decoder's range, not the place fields': they repeat at this
    range. No world may be larger. Read from the config alone (no network is built)."""
    return _lcm(place_modules(config))


def place_modules(config: ConnectomeConfig) -> list[float]:
    """The spacings (m) of the GC modules that keep ``config``'s place fields unique: those
    the place code reads (``place.layer_weights`` above 0) and the gate module."""
    gate = config.place.gate_layer  # the gate module keeps the fields unique too
    pairs = zip(config.grid.spacings, config.pc_layer_weights, strict=True)
    return [s for k, (s, w) in enumerate(pairs) if w > 0 or k == gate]


def _lcm(spacings) -> float:
    """The least common multiple (m) of GC module spacings given in metres."""
    from fractions import Fraction
    from math import lcm

    fr = [Fraction(float(s)).limit_denominator(1000) for s in spacings]
    den = lcm(*[f.denominator for f in fr])
    return float(lcm(*[int(f * den) for f in fr])) / den
