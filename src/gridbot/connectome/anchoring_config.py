"""The anchoring section of the connectome configuration (``anchoring:``): the wall
compass and the wall memory (``gridbot.connectome.anchoring``): ``enabled: auto``
(the default) is on with a real robot's odometry and off in the paper's condition;
``enabled: false`` gives the paper's network exactly."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from gridbot.connectome.sections import NONNEG, POS, PROB, _Section
from gridbot.errors import ConfigTypeError

#: ``enabled``'s default: resolved by the run from its odometry
AUTO = "auto"


@dataclass(frozen=True)
class AnchoringConfig(_Section):
    """The wall compass and the wall memory (``gridbot.connectome.anchoring``,
    ``gridbot.connectome.wall_memory``, ``gridbot.connectome.heading_drift``).

    enabled: ``true``, ``false`` (the paper's network exactly) or ``auto`` (the default):
    a run resolves ``auto`` from its odometry, on with a real robot's (``wheel``,
    ``wheel-poor``; ``gridbot map``: a recorded bag's) and off with ``ideal`` (the paper's
    condition, where nothing drifts), and records what it resolved; a ``Connectome``
    built alone from ``auto`` is the paper's network.

    heading, position: which of the two correct (the ablations; with ``heading`` off the
    compass still compares, but its spikes reach no counter). The transduction: span, flat,
    chord_max, range_max (rays per chord - 1, how far (m) the inner rays may lie off the
    chord, its longest length (m), the farthest range used (m)); min_votes: chords a wall-
    normal bearing cell needs to fire. The compass: tau_memory, memory_rate (a bearing is
    remembered once seen in that share of the frames over about ``tau_memory`` seconds);
    memory_exclusion (cells each side a remembered bearing keeps from latching; 0: none);
    boot_s (for that long after reset, while the calibrated heading is exact, what is
    seen is remembered faster; 0: off); boot_gain (a bearing seen during the boot is
    counted that many times faster; 0: it latches at once); window (the comparator's
    reach each side of the ring's bump, HDC cells); imbalance (by how many matches one
    side must outnumber the other); correction_deg (rotation charge per comparator
    spike, degrees); fast_imbalance, fast_correction_deg (a second comparator at that
    imbalance, with that charge; 0: none).
    The drift term (``gridbot.connectome.heading_drift``): drift_levels (latches per
    direction; 0: none), drift_step (degrees per metre driven the first level adds),
    drift_growth (each further level's step is the previous one's times this),
    drift_count (net comparator spikes one way per level set or cleared),
    drift_correction_deg (rotation charge per output spike, degrees).
    The wall memory: position_min_votes (chords a wall-distance cell needs), position_range
    (the farthest wall used, m), position_A (the place cells' learning rate),
    position_recall (the recalled weight a wall phase needs), position_window (the
    comparator's reach, cells of the 0.25 m module), position_imbalance, correction_m
    (charge per comparator spike, metres).
    position_from: ``walls`` (the wall memory above) or ``map``: the seen wall points
    matched against the fine map's cells (``gridbot.connectome.fine_map``, whose map is
    then built even with ``fine_map.enabled: false``, without its blind recall), any wall
    orientation; map_imbalance (by how much the map must hold what is seen better one cell
    off than where the position says), map_correction_m (charge per spike, metres),
    map_probe_range_m (the probe matches the wall points nearer than this, m; the map is
    taught out to ``fine_map.teach_range_m``, and at or beyond it the probe matches every
    point taught).
    """

    enabled: bool | str = AUTO
    heading: bool = True
    position: bool = True
    #: the compass memory's one-to-one links as the dense 360 x 360 projections of run
    #: folders before 66752e8 (the same currents, their checkpoints' layout): set by
    #: RunData for those folders only
    dense_links: bool = False
    min_votes: int = 2
    span: int = 4
    flat: float = 0.004
    chord_max: float = 0.2
    range_max: float = 2.0
    tau_memory: float = 10.0
    memory_rate: float = 0.2
    memory_exclusion: int = 0
    boot_s: float = 3.0
    boot_gain: float = 20.0
    window: int = 6
    imbalance: float = 1.0
    correction_deg: float = 0.01
    fast_imbalance: float = 0.0
    fast_correction_deg: float = 0.05
    drift_levels: int = 60
    drift_step: float = 0.05
    drift_growth: float = 1.0
    drift_count: int = 50
    drift_correction_deg: float = 0.05
    position_min_votes: int = 3
    position_range: float = 1.0
    position_A: float = 0.02
    position_recall: float = 0.5
    position_window: int = 2
    position_imbalance: float = 1.0
    correction_m: float = 0.0005
    position_from: str = "walls"
    map_imbalance: float = 1.0
    map_correction_m: float = 0.0005
    map_probe_range_m: float = 0.9
    _checks = (
        ("min_votes", {"low": 1, "integer": True}),
        ("span", {"low": 2, "integer": True}),
        ("flat", POS),
        ("chord_max", POS),
        ("range_max", POS),
        ("tau_memory", POS),
        ("memory_rate", PROB),
        ("memory_exclusion", {"low": 0, "integer": True}),
        ("boot_s", NONNEG),
        ("boot_gain", NONNEG),
        ("window", {"low": 1, "integer": True}),
        ("imbalance", POS),
        ("correction_deg", POS),
        ("fast_imbalance", NONNEG),
        ("fast_correction_deg", POS),
        ("drift_levels", {"low": 0, "integer": True}),
        ("drift_step", POS),
        ("drift_growth", {"low": 1.0}),
        ("drift_count", {"low": 1, "integer": True}),
        ("drift_correction_deg", POS),
        ("position_min_votes", {"low": 1, "integer": True}),
        ("position_range", POS),
        ("position_A", PROB),
        ("position_recall", POS),
        ("position_window", {"low": 1, "integer": True}),
        ("position_imbalance", POS),
        ("correction_m", POS),
        ("map_imbalance", POS),
        ("map_correction_m", POS),
        ("map_probe_range_m", POS),
    )

    @property
    def from_map(self) -> bool:
        """Whether the position is corrected from the fine map's cells (on, position on)."""
        return self.on and self.position and self.position_from == "map"

    @property
    def on(self) -> bool:
        """Whether the network has the anchoring (``auto`` unresolved: no)."""
        return self.enabled is True

    def resolved(self, real_odometry: bool) -> AnchoringConfig:
        """``enabled: auto`` made ``real_odometry`` (true or false: unchanged)."""
        if self.enabled != AUTO:
            return self
        return dataclasses.replace(self, enabled=bool(real_odometry))

    def _extra(self) -> None:
        if self.enabled is not True and self.enabled is not False and self.enabled != AUTO:
            raise ConfigTypeError(
                f"AnchoringConfig.enabled: must be true, false or 'auto' (got "
                f"{self.enabled!r}); 'auto' is on with wheel odometry, off with ideal"
            )
        if self.position_from not in ("walls", "map"):
            raise ConfigTypeError(
                f"AnchoringConfig.position_from: 'walls' or 'map' (got "
                f"{self.position_from!r}); 'map' matches what is seen against the fine map"
            )
        for name in ("heading", "position", "dense_links"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigTypeError(
                    f"AnchoringConfig.{name}: must be true or false (got {getattr(self, name)!r})"
                )
