"""Every size, gain and time constant of the connectome, in one validated configuration.

``ConnectomeConfig()`` is the default connectome; ``ConnectomeConfig.from_dict(d)`` and
``ConnectomeConfig.from_yaml(path)`` override any subset. Unknown keys are errors with a
close-name suggestion; bad values name the field, the value and the fix.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from os import PathLike
from pathlib import Path
from typing import Any

from gridbot.connectome.anchoring_config import AnchoringConfig
from gridbot.connectome.fine_map_config import FineMapConfig
from gridbot.connectome.sections import (
    BorderConfig,
    GoalConfig,
    GridConfig,
    HeadDirectionConfig,
    MotorConfig,
    OdometryConfig,
    PlaceConfig,
    SensoryConfig,
    StepConfig,
)
from gridbot.constants import TICK_S
from gridbot.errors import ConfigTypeError, GridbotError, ValidationError, check_keys, read_yaml

#: the sections of a configuration, by field name
_SECTIONS: dict[str, type] = {
    "odometry": OdometryConfig,
    "head_direction": HeadDirectionConfig,
    "grid": GridConfig,
    "sensory": SensoryConfig,
    "border": BorderConfig,
    "place": PlaceConfig,
    "goal": GoalConfig,
    "step": StepConfig,
    "motor": MotorConfig,
    "anchoring": AnchoringConfig,
    "fine_map": FineMapConfig,
}


@dataclass(frozen=True)
class ConnectomeConfig:
    """The whole connectome's parameters (defaults = the documented connectome).

    The tick is not a field: every population updates once per ``gridbot.constants.TICK_S``
    (10 ms), the tick the world, the decoders and the recording share; :attr:`dt` reads it.
    """

    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    head_direction: HeadDirectionConfig = field(default_factory=HeadDirectionConfig)
    grid: GridConfig = field(default_factory=GridConfig)
    sensory: SensoryConfig = field(default_factory=SensoryConfig)
    border: BorderConfig = field(default_factory=BorderConfig)
    place: PlaceConfig = field(default_factory=PlaceConfig)
    goal: GoalConfig = field(default_factory=GoalConfig)
    step: StepConfig = field(default_factory=StepConfig)
    motor: MotorConfig = field(default_factory=MotorConfig)
    anchoring: AnchoringConfig = field(default_factory=AnchoringConfig)
    fine_map: FineMapConfig = field(default_factory=FineMapConfig)

    @property
    def dt(self) -> float:
        """Seconds per tick (``gridbot.constants.TICK_S``, not configurable)."""
        return TICK_S

    def __post_init__(self) -> None:
        for name, cls in _SECTIONS.items():
            if not isinstance(getattr(self, name), cls):
                raise ConfigTypeError(
                    f"ConnectomeConfig.{name}: must be a {cls.__name__} "
                    f"(got {type(getattr(self, name)).__name__})"
                )
        w, n = self.place.layer_weights, len(self.grid.spacings)
        if w is not None and len(w) != n:
            raise ValidationError(
                f"PlaceConfig.layer_weights: {len(w)} weights for {n} GC layers "
                f"(grid.spacings {list(self.grid.spacings)}); give one weight per layer, "
                f"or null for equal weights"
            )
        g = self.place.gate_layer
        if g is not None:
            if isinstance(g, bool) or not isinstance(g, int) or not 0 <= g < n:
                raise ValidationError(
                    f"PlaceConfig.gate_layer: {g!r} is not a GC module (grid.spacings has "
                    f"{n}: 0 .. {n - 1}), or null for no gate"
                )
            if w is None or w[g] != 0:
                raise ValidationError(
                    f"PlaceConfig.gate_layer: module {g} counts in the place score "
                    f"(place.layer_weights {None if w is None else list(w)}); give it weight 0"
                )

    @property
    def pc_layer_weights(self) -> tuple[float, ...]:
        """Normalised GC -> PC weight of each GC layer (sums to 1)."""
        w = self.place.layer_weights or (1.0,) * len(self.grid.spacings)
        return tuple(v / sum(w) for v in w)

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None, where: str | None = None) -> ConnectomeConfig:
        """Build from a nested dict; missing keys take their defaults. ``where`` (e.g.
        ``"run.yaml: connectome"``) goes before every error, naming the file."""
        if where is None:
            return cls._from_dict(data)
        try:
            return cls._from_dict(data)
        except GridbotError as exc:
            raise type(exc)(f"{where}: {exc}") from None
        except TypeError as exc:  # e.g. a list where a number belongs
            raise ConfigTypeError(f"{where}: {exc}") from None

    @classmethod
    def _from_dict(cls, data: dict[str, Any] | None) -> ConnectomeConfig:
        if data is not None and not isinstance(data, dict):
            raise ConfigTypeError(
                f"ConnectomeConfig: expected a mapping (got {type(data).__name__})"
            )
        data = dict(data or {})
        if data.get("dt", TICK_S) != TICK_S:
            raise ValidationError(
                f"ConnectomeConfig.dt: the tick is fixed at {TICK_S} s (got {data['dt']!r}): "
                f"the world's physics, the counters' quanta and the recording all step at "
                f"it (gridbot.constants.TICK_S); remove 'dt' from the config"
            )
        data.pop("dt", None)  # written by earlier versions, always the fixed tick
        check_keys("ConnectomeConfig", data, list(_SECTIONS))
        _own_spacings(data)
        kwargs: dict[str, Any] = {}
        for name, sec in _SECTIONS.items():
            if name not in data:
                continue
            sub = data[name]
            if not isinstance(sub, dict):
                raise ConfigTypeError(f"ConnectomeConfig.{name}: expected a mapping (got {sub!r})")
            allowed = [f.name for f in fields(sec)]
            check_keys(f"ConnectomeConfig.{name}", sub, allowed)
            vals = {k: tuple(v) if isinstance(v, list) else v for k, v in sub.items()}
            kwargs[name] = sec(**vals)
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path: str | PathLike) -> ConnectomeConfig:
        """Read a YAML file of sections; every error names the file (and the line, for a
        YAML syntax error)."""
        p = Path(path)
        if not p.exists():
            raise ValidationError(f"ConnectomeConfig.from_yaml: no such file {str(p)!r}")
        data = read_yaml(p) or {}
        if not isinstance(data, dict):
            raise ValidationError(f"{p}: the top level must be a mapping of sections")
        return cls.from_dict(data, where=str(p))

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        return {k: ({kk: list(vv) if isinstance(vv, tuple) else vv for kk, vv in v.items()}
                    if isinstance(v, dict) else v) for k, v in out.items()}  # fmt: skip


def read_connectome_section(path: str | PathLike) -> tuple[ConnectomeConfig, dict]:
    """``(config, the section as given)`` from a ``--config`` file that holds only a
    ``connectome:`` section (``gridbot map``, ``gridbot bench run``); every error names
    the file."""
    p = Path(path)
    data = read_yaml(p, "--config") or {}
    if not isinstance(data, dict):
        raise ValidationError(f"--config {p}: must be a mapping with a connectome: section")
    check_keys(f"--config {p}", data, ["connectome"])
    section = data.get("connectome") or {}
    return ConnectomeConfig.from_dict(section, where=f"--config {p}: connectome"), section


#: the place score's weights of the four modules before the gate module (0.25 / 0.7 / 1.0 /
#: 7 m): what a config with its own ``grid.spacings`` gets unless it says otherwise
WEIGHTS_WITHOUT_GATE = (0.0, 0.2, 0.2, 0.6)


def _own_spacings(data: dict[str, Any]) -> None:
    """The gate module's defaults (a 20 x 20 torus, ``place.gate_layer`` 4, its weight 0)
    belong to the default spacings: a config that gives its own ``grid.spacings`` gets, for
    what it leaves unsaid, one 10 x 10 torus per module, no gate and the weights
    ``WEIGHTS_WITHOUT_GATE`` (as before the gate existed). Spacings that are the default
    ones, written out, are the default: they keep the gate."""
    grid, place = data.get("grid"), data.get("place", {})
    if not isinstance(grid, dict) or "spacings" not in grid or not isinstance(place, dict):
        return
    given = grid["spacings"]
    if isinstance(given, list | tuple) and list(given) == list(GridConfig().spacings):
        return
    data["grid"] = {"n_side": 10, **grid}
    data["place"] = {"gate_layer": None, "layer_weights": list(WEIGHTS_WITHOUT_GATE), **place}
