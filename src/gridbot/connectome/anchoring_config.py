"""The anchoring section of the connectome configuration (``anchoring:``): the wall
compass and the wall memory (``gridbot.connectome.anchoring``), off by default."""

from __future__ import annotations

from dataclasses import dataclass

from gridbot.connectome.sections import POS, PROB, _Section
from gridbot.errors import ConfigTypeError


@dataclass(frozen=True)
class AnchoringConfig(_Section):
    """The wall compass (``gridbot.connectome.anchoring``; off by default).

    span, flat, chord_max, range_max: the chord transduction (rays per chord - 1, how far
    (m) the inner rays may lie off the chord, its longest length (m), the farthest range
    used (m)); A: the rate of the wall-normal -> visual head-direction synapses (STDP,
    soft-bounded at 1); match_fraction, match_min: a visual head-direction cell fires
    when its learned synapses from the wall-normal cells firing now exceed
    ``match_fraction`` of how many fire by ``match_min``; window: the comparator's reach
    each side of the ring's bump (HDC cells); imbalance: by how many cells one side must
    outnumber the other; correction_deg: rotation charge per comparator spike (degrees).
    """

    enabled: bool = False
    heading: bool = True
    position: bool = True
    min_votes: int = 2
    span: int = 4
    flat: float = 0.004
    chord_max: float = 0.2
    range_max: float = 2.0
    tau_memory: float = 10.0
    memory_rate: float = 0.2
    memory_exclusion: int = 0
    window: int = 6
    imbalance: float = 1.0
    correction_deg: float = 0.01
    position_min_votes: int = 3
    position_range: float = 1.0
    position_A: float = 0.02
    position_recall: float = 0.5
    position_window: int = 2
    position_imbalance: float = 1.0
    correction_m: float = 0.0005
    _checks = (
        ("min_votes", {"low": 1, "integer": True}),
        ("span", {"low": 2, "integer": True}),
        ("flat", POS),
        ("chord_max", POS),
        ("range_max", POS),
        ("tau_memory", POS),
        ("memory_rate", PROB),
        ("memory_exclusion", {"low": 0, "integer": True}),
        ("window", {"low": 1, "integer": True}),
        ("imbalance", POS),
        ("correction_deg", POS),
        ("position_min_votes", {"low": 1, "integer": True}),
        ("position_range", POS),
        ("position_A", PROB),
        ("position_recall", POS),
        ("position_window", {"low": 1, "integer": True}),
        ("position_imbalance", POS),
        ("correction_m", POS),
    )

    def _extra(self) -> None:
        for name in ("enabled", "heading", "position"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigTypeError(
                    f"AnchoringConfig.{name}: must be true or false (got {getattr(self, name)!r})"
                )
