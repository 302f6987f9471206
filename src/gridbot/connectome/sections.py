"""The connectome configuration's sections, one per layer (odometry, head direction, grid,
sensory, border, place, goal, step, motor): sizes, gains and time constants, each
checked on construction (:class:`~gridbot.connectome.config.ConnectomeConfig` holds one
of each)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from gridbot.constants import MAX_SENSORY_FOV_DEG
from gridbot.errors import ConfigTypeError, ValidationError


def _num(where: str, value: Any, *, low: float | None = None, high: float | None = None,
         open_low: bool = False, integer: bool = False) -> None:  # fmt: skip
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds):
        raise ConfigTypeError(
            f"{where}: must be {'an integer' if integer else 'a number'} (got {value!r})"
        )
    if not math.isfinite(value):
        raise ValidationError(f"{where}: must be finite (got {value!r})")
    if low is not None and (value <= low if open_low else value < low):
        raise ValidationError(
            f"{where}: must be {'>' if open_low else '>='} {low} (got {value!r}); "
            f"give a value {'above' if open_low else 'of at least'} {low}"
        )
    if high is not None and value > high:
        raise ValidationError(f"{where}: must be <= {high} (got {value!r}); give a smaller value")


class _Section:
    """Base of the per-layer sections: ``_checks`` lists (field, kwargs for _num)."""

    _checks: tuple[tuple[str, dict], ...] = ()

    def __post_init__(self) -> None:
        name = type(self).__name__
        for fld, kw in self._checks:
            _num(f"{name}.{fld}", getattr(self, fld), **kw)
        self._extra()

    def _extra(self) -> None:
        pass


POS = {"low": 0, "open_low": True}
#: the paper's pool of place cells (``place.n_cells: auto`` without a world)
PAPER_POOL = 500
NONNEG = {"low": 0}
PROB = {"low": 0, "open_low": True, "high": 1}


@dataclass(frozen=True)
class OdometryConfig(_Section):
    """Speed cell and CW/CCW rotation cells (exact integrate-and-fire counters).

    distance_per_spike: metres of travel per speed-cell spike (max speed = this / dt).
    The rotation cells count one degree of turn per spike (the HDC ring has 360 cells).
    """

    distance_per_spike: float = 0.003  # max counted speed 0.3 m/s = the robot max_v
    _checks = (("distance_per_spike", POS),)


@dataclass(frozen=True)
class HeadDirectionConfig(_Section):
    """HDC ring; ``fine_steps`` > 1 adds the sub-cell heading for path integration.

    fine_steps: the velocity integrators read the heading to 1/``fine_steps`` of an HDC
    cell: ``fine_steps - 1`` extra rotation counters, offset by 1/``fine_steps`` of a cell,
    drive one latch each (``hd_fine``), and the latches rotate every GC layer's velocity by
    the residual (docs/connectome.md "Sub-degree heading"). 1 = the HDC cell only.
    """

    n_cells: int = 360
    fine_steps: int = 8
    _checks = (("n_cells", {"low": 8, "integer": True}),
               ("fine_steps", {"low": 1, "integer": True}))  # fmt: skip

    def _extra(self) -> None:
        if 360 % self.n_cells:
            raise ValidationError(
                f"HeadDirectionConfig.n_cells: must divide 360 (got {self.n_cells}); try 360"
            )


@dataclass(frozen=True)
class GridConfig(_Section):
    """Grid-cell layers: one n_side x n_side torus per spacing (metres); ``n_side`` one
    number for every module or one per module (e.g. ``[10, 10, 10, 10, 20]``)."""

    #: the paper's three modules (0.55 aliases at 4.98 m, docs) plus one coarse 7 m module
    #: that makes large place fields unique (docs/connectome.md "Place-field size")
    #: and a 35 m module on a 20 x 20 torus that only gates the place cells (place.gate_layer:
    #: the place code's range 35 m, docs/connectome.md "The gate")
    spacings: tuple[float, ...] = (0.25, 0.7, 1.0, 7.0, 35.0)
    n_side: int | tuple[int, ...] = (10, 10, 10, 10, 20)
    bump_radius: float = 1.0  # cells; 1.0 lights 5 cells (centre + 4 flanks), 2.0 lights 13
    turn_inhibition: float = 2.0  # x-integrator -> y-integrator hold, in thresholds
    _checks = (
        ("bump_radius", NONNEG),
        ("turn_inhibition", {"low": 2}),
    )

    def _extra(self) -> None:
        if not isinstance(self.spacings, tuple) or not self.spacings:
            raise ConfigTypeError(
                f"GridConfig.spacings: must be a non-empty list of metres (got {self.spacings!r})"
            )
        for s in self.spacings:
            _num("GridConfig.spacings[]", s, **POS)
        sides = self.n_side if isinstance(self.n_side, tuple) else (self.n_side,)
        for n in sides:
            _num("GridConfig.n_side", n, low=3, integer=True)
        if isinstance(self.n_side, tuple) and len(self.n_side) != len(self.spacings):
            raise ValidationError(
                f"GridConfig.n_side: {len(self.n_side)} torus sides for {len(self.spacings)} "
                f"spacings; give one number, or one per spacing"
            )
        n = min(self.sides)
        if self.bump_radius >= n / 2:
            raise ValidationError(
                f"GridConfig.bump_radius: {self.bump_radius} cells covers the whole "
                f"{n}x{n} torus; use less than {n / 2}"
            )

    @property
    def sides(self) -> tuple[int, ...]:
        """The torus side of each module."""
        if isinstance(self.n_side, tuple):
            return tuple(int(n) for n in self.n_side)
        return (int(self.n_side),) * len(self.spacings)

    @property
    def cell_widths(self) -> tuple[float, ...]:
        return tuple(s / n for s, n in zip(self.spacings, self.sides, strict=True))


@dataclass(frozen=True)
class SensoryConfig(_Section):
    """SBC: 1-degree angle-offset bins over the field of view x distance bands.

    The offsets run from ``-half_fov`` to ``+half_fov`` degrees; a full circle (``fov_deg``
    360, a lidar) has the 360 offsets -180 ... 179 (+180 would be the same ray as -180).
    """

    #: the sensor's field of view: the closed loop's depth camera covers exactly this
    #: (``experiment.protocol.scan_for`` builds the world's scan from it; the camera needs
    #: less than ``constants.MAX_FOV_DEG``); up to 360 for a lidar (``gridbot map``)
    fov_deg: float = 58.0
    band_edges: tuple[float, ...] = (0.1, 0.35, 0.7, 1.5, 4.0)
    _checks = (("fov_deg", {"low": 2}),)

    def _extra(self) -> None:
        if not self.fov_deg <= MAX_SENSORY_FOV_DEG:
            raise ValidationError(
                f"SensoryConfig.fov_deg: must be at most {MAX_SENSORY_FOV_DEG:g} degrees, a "
                f"full circle (got {self.fov_deg!r})"
            )
        e = self.band_edges
        if not isinstance(e, tuple) or len(e) < 2:
            raise ConfigTypeError(
                f"SensoryConfig.band_edges: need at least 2 increasing distances (got {e!r})"
            )
        for v in e:
            _num("SensoryConfig.band_edges[]", v, **POS)
        if any(b <= a for a, b in zip(e, e[1:], strict=False)):
            raise ValidationError(
                f"SensoryConfig.band_edges: must increase strictly (got {list(e)})"
            )

    @property
    def half_fov(self) -> int:
        return int(math.floor(self.fov_deg / 2))

    @property
    def full_circle(self) -> bool:
        """The offsets go all the way round (``fov_deg`` 360)."""
        return 2 * self.half_fov >= 360

    @property
    def offset_min(self) -> int:
        """The first SBC offset (degrees, CCW positive from the heading)."""
        return -self.half_fov

    @property
    def offset_max(self) -> int:
        """The last SBC offset (179 for a full circle, where +180 is -180)."""
        return 179 if self.full_circle else self.half_fov

    @property
    def offsets_deg(self):
        """The SBC angle offsets, ascending (integer degrees)."""
        import numpy as np

        return np.arange(self.offset_min, self.offset_max + 1)

    @property
    def n_offsets(self) -> int:
        return self.offset_max - self.offset_min + 1

    @property
    def n_bands(self) -> int:
        return len(self.band_edges) - 1

    def wrap_offsets(self, offsets):
        """Integer offsets into ``[offset_min, offset_max]`` round the circle (a full
        circle only; a partial field of view keeps them as they are)."""
        import numpy as np

        off = np.asarray(offsets, dtype=np.int64)
        return (off - self.offset_min) % 360 + self.offset_min if self.full_circle else off


@dataclass(frozen=True)
class BorderConfig(_Section):
    """BC: allocentric border directions; PC -> BC STDP gated by the visual BC."""

    n_directions: int = 36
    A: float = 0.25
    wmax: float = 1.0
    tau_pre: float = 0.0
    threshold: float = 0.5
    #: only PC0s learn PC -> BC (paper §6.3: PC0s anchor the episodic memories)
    pc0_anchor: bool = False
    #: with vision, BCs report what the camera sees and the PC recall is held off
    #: (measured: recall from 0.7 m PC1 fields made the wall-follower turn away from
    #: walls it had not reached, docs/connectome.md)
    vision_overrides_recall: bool = True
    _checks = (
        ("n_directions", {"low": 4, "integer": True}),
        ("A", PROB),
        ("wmax", POS),
        ("tau_pre", NONNEG),
        ("threshold", POS),
    )

    def _extra(self) -> None:
        for name in ("pc0_anchor", "vision_overrides_recall"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigTypeError(
                    f"BorderConfig.{name}: must be true or false (got {getattr(self, name)!r})"
                )


@dataclass(frozen=True)
class PlaceConfig(_Section):
    """PC pool, token chain, recruitment relays; field fractions set the field sizes.

    A PC's GC input is the weighted fraction of the GC cells it learned at recruitment that
    are active now: each GC layer counts with ``layer_weights[L]`` (normalised; ``None`` =
    equal weights; a layer of weight 0 makes no GC -> PC synapses). A PC0 fires where this
    fraction reaches ``pc0_fraction``, a PC1 where it reaches ``pc1_fraction`` (larger
    fields). With the default weights a PC1 field is the learned cell of the coarse 7 m
    module (a 0.7 m square) and a PC0 field needs the 0.7 / 1.0 m modules to agree too.

    ``n_cells``: the pool, a number or ``auto`` (the default): sized by the run from the
    world it maps (``gridbot.experiment.sizing.place_cells_for``: the paper's 500, or
    more for a world whose reachable area and outline need more); without a world (a
    standalone ``Connectome()``) ``auto`` is the paper's 500.
    """

    n_cells: int | str = "auto"
    pc0_fraction: float = 0.75
    pc1_fraction: float = 0.6
    threshold: float = 1.0
    layer_weights: tuple[float, ...] | None = (0.0, 0.2, 0.2, 0.6, 0.0)
    #: the border drive recruits a PC0 wherever no PC0 fires, also inside a PC1 field
    #: (false: any firing PC blocks it, the first design; see docs/connectome.md)
    border_recruit_in_pc1: bool = True
    #: the general drive recruits a PC1 wherever no PC1 fires, also inside a PC0 field
    #: (false: any firing PC blocks it, as in the paper's text)
    general_recruit_in_pc0: bool = True
    #: a GC module (index into grid.spacings, of layer weight 0) that gates the PCs: each
    #: PC learns the module's cells active where it is recruited, and a per-PC ``veto``
    #: cell silences it wherever fewer than ``gate_min`` of them are active (a coarse
    #: module that makes the place code unique over its range without changing the score;
    #: docs/connectome.md, *The gate*). None: no gate (the paper's network)
    gate_layer: int | None = 4
    gate_min: int = 2
    #: the token chain as run folders before 2026-12-24 hold it (an input port with a dense
    #: identity self-hold; the same spikes): set by RunData for their checkpoints only
    token_port: bool = False
    _checks = (
        ("gate_min", {"low": 1, "integer": True}),
        ("pc0_fraction", PROB),
        ("pc1_fraction", PROB),
        ("threshold", POS),
    )

    @property
    def pool(self) -> int:
        """The number of PCs (``auto`` unresolved: the paper's 500)."""
        return PAPER_POOL if self.n_cells == "auto" else int(self.n_cells)

    def _extra(self) -> None:
        n = self.n_cells
        if n != "auto" and (isinstance(n, bool) or not isinstance(n, int)):
            raise ConfigTypeError(
                f"PlaceConfig.n_cells: must be an integer or 'auto' (got {n!r}); 'auto' "
                f"sizes the pool from the world (at least {PAPER_POOL})"
            )
        if n != "auto" and n < 1:
            raise ValidationError(f"PlaceConfig.n_cells: must be >= 1 (got {n}), or 'auto'")
        for name in ("border_recruit_in_pc1", "general_recruit_in_pc0", "token_port"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigTypeError(
                    f"PlaceConfig.{name}: must be true or false (got {getattr(self, name)!r})"
                )
        w = self.layer_weights
        if w is None:
            return
        if not isinstance(w, tuple) or not w:
            raise ConfigTypeError(
                f"PlaceConfig.layer_weights: must be a list of numbers, one per GC layer, "
                f"or null for equal weights (got {w!r})"
            )
        for v in w:
            _num("PlaceConfig.layer_weights[]", v, **NONNEG)
        if sum(w) <= 0:
            raise ValidationError(
                f"PlaceConfig.layer_weights: at least one must be > 0 (got {list(w)})"
            )


#: how GoalC's visual input pairs the goal colour with a near border (GoalConfig.pairing)
GOAL_PAIRINGS = ("nearest", "ray", "any")


@dataclass(frozen=True)
class GoalConfig(_Section):
    """GDC, GoalC. ``pairing``: ``"nearest"`` (the default since report v14): the goal is
    close when its colour and a near border (SBC band 0) are seen in the same SBC offset,
    the offset holding the colour of its nearest ray (``gdc`` one cell per (colour, SBC
    offset)); ``"ray"`` (report v13): the same network, an offset holding the colour of
    any of its rays, so at a wall's corner one ray's near border and the next ray's goal
    patch 2 m away paired; ``"any"``: the colour on some ray while a border is near on
    some ray (``gdc`` one cell per colour), which also fired far from the goal along a
    corridor's side walls (the network before report v13, which run folders written
    before it restore)."""

    n_colours: int = 4
    A: float = 0.25
    wmax: float = 1.0
    tau_pre: float = 0.02
    threshold: float = 0.5
    pairing: str = "nearest"
    _checks = (
        ("n_colours", {"low": 1, "integer": True}),
        ("A", PROB),
        ("wmax", POS),
        ("tau_pre", NONNEG),
        ("threshold", POS),
    )

    def _extra(self) -> None:
        if self.pairing not in GOAL_PAIRINGS:
            raise ValidationError(
                f"GoalConfig.pairing: must be one of {list(GOAL_PAIRINGS)} (got "
                f"{self.pairing!r}); 'nearest' pairs the goal colour with a near border in "
                "the same SBC offset, the offset's nearest ray's colour; 'ray' (report v13) "
                "with any ray's colour; 'any' with a near border anywhere in view (before v13)"
            )


@dataclass(frozen=True)
class StepConfig(_Section):
    """SDC: a race re-run every ``race_ticks`` picks the highest unblocked drive.

    A clock cell fires every ``race_ticks``; its trace (time constant ``ramp_tau`` s)
    inhibits the race cells by ``ramp_gain`` x trace, a descending threshold, so the race
    cell of the highest ``drive_gain`` x drive crosses first and silences the others
    (``race_inhibit``). The output cells hold the last race winner (``hold_self`` +
    ``hold_drive`` x drive >= 1) until another race cell fires or the drive drops.
    BC d blocks direction s (race and output) when within ``block_deg``.
    """

    n_directions: int = 8
    race_ticks: int = 40
    ramp_tau: float = 0.2
    ramp_gain: float = 3.0
    drive_gain: float = 2.0
    race_inhibit: float = 4.0
    hold_self: float = 0.7
    hold_drive: float = 0.5
    block_deg: float = 30.0
    block_weight: float = 10.0
    _checks = (
        ("n_directions", {"low": 2, "integer": True}),
        ("race_ticks", {"low": 2, "integer": True}),
        ("ramp_tau", POS),
        ("ramp_gain", NONNEG),
        ("drive_gain", POS),
        ("race_inhibit", NONNEG),
        ("hold_self", {"low": 0, "high": 0.999}),
        ("hold_drive", NONNEG),
        ("block_deg", {"low": 0, "high": 180}),
        ("block_weight", NONNEG),
    )


#: newtons: the load cell's threshold with a real robot's odometry (``load_threshold:
#: auto``): above the free drive's transients, below its push against a wall at the blind
#: cruise (2 kg / 0.03 s x 0.2 m/s = 13.3 N; docs/world.md, *Drive load*)
LOAD_THRESHOLD_N = 5.0


@dataclass(frozen=True)
class MotorConfig(_Section):
    """HD down-sampling, LMC/AMC and the linear (v, omega) readout.

    lmc_window_deg: the LMC drives forward while the heading is within half this angle of
    the desired direction; ``None`` (the default) is one step direction's sector,
    ``360 / step.n_directions`` (45°: the paper's "HDC down-sampled to 8"); a narrower
    window turns (nearly) in place before driving. At least two AMC bins
    (``2 x 360 / n_fine``, 20°): the AMC stops turning up to one bin off a direction that
    lies on a bin edge, which must still be inside.

    load_threshold: newtons of forward drive force at which the ``load`` cell fires (the
    drive's load, as a velocity-servoed wheel motor reports its current; the blind stall
    reflex reads it); ``None``: no load cell (the network before report v12, which run
    folders written before it restore); ``"auto"`` (the default): 5 N with a real
    robot's odometry (``wheel``, ``wheel-poor``), whose slipping wheels hide a wall from
    the speed cell, none otherwise (``ideal``, where the speed cell already is an exact
    contact sensor); resolved by the run (:meth:`resolved`), unresolved it is none.
    """

    n_fine: int = 36
    kv: float = 0.2
    komega: float = 1.0
    tau_readout: float = 0.05
    max_v: float = 0.3
    max_omega: float = 1.5
    lmc_window_deg: float | None = None
    load_threshold: float | str | None = "auto"
    _checks = (
        ("n_fine", {"low": 2, "integer": True}),
        ("kv", NONNEG),
        ("komega", NONNEG),
        ("tau_readout", NONNEG),
        ("max_v", POS),
        ("max_omega", POS),
    )

    @property
    def load_cell(self) -> bool:
        """Whether the network has the load cell (``auto`` unresolved: no)."""
        return self.load_threshold is not None and self.load_threshold != "auto"

    def resolved(self, real_odometry: bool) -> MotorConfig:
        """``load_threshold: auto`` made 5 N (``real_odometry``) or none."""
        if self.load_threshold != "auto":
            return self
        thr = LOAD_THRESHOLD_N if real_odometry else None
        return dataclasses.replace(self, load_threshold=thr)

    def _extra(self) -> None:
        if self.load_threshold is not None and self.load_threshold != "auto":
            if isinstance(self.load_threshold, str):
                raise ValidationError(
                    f"MotorConfig.load_threshold: must be newtons, null or 'auto' (got "
                    f"{self.load_threshold!r})"
                )
            _num("MotorConfig.load_threshold", self.load_threshold, low=0, open_low=True)
        if self.lmc_window_deg is None:
            return
        _num("MotorConfig.lmc_window_deg", self.lmc_window_deg, low=0, open_low=True, high=360)
        low = 2 * 360.0 / self.n_fine  # the AMC stops up to one bin off (a direction on a
        if self.lmc_window_deg < low:  # bin edge), so the window must reach a bin each side
            raise ValidationError(
                f"MotorConfig.lmc_window_deg: {self.lmc_window_deg}° is narrower than two "
                f"AMC bins (2 x 360 / n_fine = {low:g}°): the AMC may stop turning outside "
                f"it and the robot would never drive; use at least {low:g}"
            )
