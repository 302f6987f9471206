"""The experiment's protocol: stages, odometry noise, faults, checkpoints.

Defaults follow the paper §6.1 (30 min wall-follow, 30 min explore, 120 min blind); the
``quick`` preset shortens the same protocol to about 10 robot-minutes for demos.
All values live here, are visible in one place, and load from YAML with validation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from gridbot.errors import ConfigTypeError, GridbotError, ValidationError, check_keys, read_yaml

if TYPE_CHECKING:
    from gridbot.world import ScanConfig

Strategy = Literal["wall_follow", "explore", "blind"]
STRATEGIES = ("wall_follow", "explore", "blind")
#: what may end a stage before its ``seconds`` (then a cap), read from the network's spikes
#: (gridbot.experiment.loop.execute, docs/experiment.md, *The sized protocol*)
UNTIL = ("time", "boundary_lap", "no_recruitment")


@dataclass(frozen=True)
class Stage:
    """One stage: a decision strategy with vision on or off for ``seconds`` of robot time."""

    name: str
    seconds: float
    strategy: Strategy
    vision: bool = True
    #: dead angular sectors of the field of view during this stage, degrees (a0, a1)
    dead_sectors: tuple[tuple[float, float], ...] = ()
    #: the strategy's parameters for this stage (e.g. ``{avoid_deg: 60}`` for ``blind``;
    #: names are checked against the strategy's fields when the run is built)
    params: dict[str, float | int | bool] = field(default_factory=dict, hash=False)
    #: what ends the stage before ``seconds``, which is then its cap: ``time`` (the clock
    #: alone), ``boundary_lap`` (``wall_follow``: a lap of the enclosing boundary, as the
    #: follower reads it from spikes, has closed over known places: it recruited at most
    #: ``lap_new_share`` of the place cells recruited by its end) or ``no_recruitment`` (no
    #: place cell recruited for ``quiet_s``)
    until: Literal["time", "boundary_lap", "no_recruitment"] = "time"
    #: ``until: no_recruitment``: robot seconds without a recruitment that end the stage
    quiet_s: float = 600.0
    #: ``until: boundary_lap``: the most a closing lap may add to the map, as a share of
    #: the place cells recruited by its end (a lap round new ground recruits them all)
    lap_new_share: float = 0.05
    #: the stage lasts (or is capped at) at least this many seconds per square metre of the
    #: world's reachable area, and per metre of its outline (0: ``seconds`` alone); resolved
    #: for the world when the run is built (:func:`sized_for`)
    s_per_m2: float = 0.0
    s_per_m: float = 0.0

    def __post_init__(self) -> None:
        where = f"Stage {self.name!r}"
        if not isinstance(self.name, str) or not self.name:
            raise ValidationError(f"Stage.name: must be a non-empty string (got {self.name!r})")
        if isinstance(self.seconds, bool) or not isinstance(self.seconds, int | float):
            raise ConfigTypeError(f"{where}: seconds must be a number (got {self.seconds!r})")
        if self.seconds <= 0:
            raise ValidationError(f"{where}: seconds must be > 0 (got {self.seconds})")
        if self.strategy not in STRATEGIES:
            raise ValidationError(
                f"{where}: strategy must be one of {list(STRATEGIES)} (got {self.strategy!r})"
            )
        if not isinstance(self.vision, bool):
            raise ConfigTypeError(f"{where}: vision must be true or false (got {self.vision!r})")
        sectors = tuple(tuple(float(a) for a in s) for s in self.dead_sectors)
        for s in sectors:
            if len(s) != 2 or not s[0] < s[1]:
                raise ValidationError(
                    f"{where}: dead_sectors entries must be [a0, a1] with a0 < a1 (got {list(s)})"
                )
        object.__setattr__(self, "dead_sectors", sectors)
        if not isinstance(self.params, dict):
            raise ConfigTypeError(f"{where}: params must be a mapping (got {self.params!r})")
        for k, v in self.params.items():
            if not isinstance(k, str) or not isinstance(v, int | float | bool):
                raise ConfigTypeError(
                    f"{where}: params.{k} must be a number or true/false (got {v!r})"
                )
        object.__setattr__(self, "params", dict(self.params))
        if self.until not in UNTIL:
            raise ValidationError(
                f"{where}: until must be one of {list(UNTIL)} (got {self.until!r})"
            )
        if self.until == "boundary_lap" and self.strategy != "wall_follow":
            raise ValidationError(
                f"{where}: until: boundary_lap ends a wall_follow stage (the follower counts "
                f"its laps); this stage's strategy is {self.strategy!r}: use until: time or "
                f"no_recruitment"
            )
        for name in ("quiet_s", "lap_new_share", "s_per_m2", "s_per_m"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ConfigTypeError(f"{where}: {name} must be a number (got {v!r})")
            if v < 0 or (name == "quiet_s" and v <= 0):
                raise ValidationError(
                    f"{where}: {name} must be {'> 0' if name == 'quiet_s' else '>= 0'} (got {v})"
                )
            if name == "lap_new_share" and v > 1:
                raise ValidationError(
                    f"{where}: lap_new_share is a share of the place cells, at most 1 (got {v})"
                )


#: the stage fields that a run's config.yaml leaves out while they have their default (a
#: protocol without stages that end from spikes is recorded as before they existed)
_SIZED = ("until", "quiet_s", "lap_new_share", "s_per_m2", "s_per_m")
SIZED_FIELDS = {f.name: f.default for f in fields(Stage) if f.name in _SIZED}


#: the named odometry conditions (``gridbot run --odometry NAME``)
ODOMETRY_CONDITIONS = ("ideal", "wheel", "wheel-poor")


@dataclass(frozen=True)
class OdometryNoise:
    """The robot's odometry: a named condition or a custom noise model.

    - ``ideal``: the simulator's true body velocity (the paper's condition; ``none`` in
      earlier versions is read as ``ideal``);
    - ``wheel``: two wheel encoders and a MEMS gyro as a TurtleBot3-class robot has them
      (distance from the encoders, turning from the gyro; scale errors, slip against
      walls, gyro noise and bias: :mod:`gridbot.world.wheels`);
    - ``wheel-poor``: the encoders alone, the heading from the wheel-speed difference;
    - ``gaussian`` (per tick, ``sigma_v``, ``sigma_omega``) or ``systematic`` (scale and
      bias) from a ``--config`` file: :mod:`gridbot.world.odometry`.
    """

    kind: Literal["ideal", "wheel", "wheel-poor", "gaussian", "systematic"] = "ideal"
    sigma_v: float = 0.0  # m/s per tick (gaussian)
    sigma_omega: float = 0.0  # rad/s per tick (gaussian)
    scale_v: float = 1.0  # systematic
    scale_omega: float = 1.0
    bias_v: float = 0.0
    bias_omega: float = 0.0  # rad/s

    def __post_init__(self) -> None:
        if self.kind == "none":
            object.__setattr__(self, "kind", "ideal")
        kinds = (*ODOMETRY_CONDITIONS, "gaussian", "systematic")
        if self.kind not in kinds:
            raise ValidationError(
                f"OdometryNoise.kind: must be one of {', '.join(kinds)} (got {self.kind!r})"
            )

    def model(self):
        """The world's noise model object."""
        from gridbot.world import Gaussian, NoNoise, Systematic
        from gridbot.world.wheels import WheelOdometry

        if self.kind == "gaussian":
            return Gaussian(sigma_v=self.sigma_v, sigma_omega=self.sigma_omega)
        if self.kind == "systematic":
            return Systematic(self.scale_v, self.scale_omega, self.bias_v, self.bias_omega)
        if self.kind in ("wheel", "wheel-poor"):
            return WheelOdometry(gyro=self.kind == "wheel")
        return NoNoise()


def _default_stages() -> tuple[Stage, ...]:
    return (
        Stage("wall_follow", 30 * 60.0, "wall_follow", vision=True),
        Stage("explore", 30 * 60.0, "explore", vision=True),
        Stage("blind", 120 * 60.0, "blind", vision=False),
    )


@dataclass(frozen=True)
class Protocol:
    """Everything about a run that is not the world or the connectome."""

    stages: tuple[Stage, ...] = field(default_factory=_default_stages)
    odometry: OdometryNoise = field(default_factory=OdometryNoise)
    checkpoint_every_s: float = 180.0  # robot seconds between checkpoints
    weight_snapshot_every_s: float = 300.0
    progress_every_s: float = 30.0
    backend: Literal["numba", "numpy"] = "numba"
    #: frames per second of the camera (the depth scan): 100 = a scan every tick; the
    #: paper's RGB-D camera runs at 30 (between frames the last one is held)
    camera_hz: float = 100.0
    #: record every camera frame as the network received it (``scan/*`` in the recording:
    #: float32 ranges and int8 colours, ~0.2 kB per frame before compression), for
    #: ``gridbot export --mcap`` and replays
    record_scan: bool = False
    #: ``compiled``: many ticks per call of one compiled function (experiment/loop.py);
    #: ``python``: the readable reference loop, one Python call per part per tick. Both
    #: give the same run (tested); ``backend: numpy`` needs ``loop: python``.
    loop: Literal["compiled", "python"] = "compiled"
    #: the camera's range noise and dropouts: ``none`` (the exact scan), ``d435`` (a
    #: stereo RGB-D camera's, world/depth_noise.py) or ``auto`` (the default: ``d435``
    #: with a real robot's odometry, ``wheel`` and ``wheel-poor``; ``none`` otherwise,
    #: the paper's condition)
    depth_noise: Literal["auto", "none", "d435"] = "auto"

    def __post_init__(self) -> None:
        from gridbot.world.depth_noise import MODELS

        if self.depth_noise not in (AUTO, *MODELS):
            raise ValidationError(
                f"Protocol.depth_noise: one of {[AUTO, *MODELS]} (got {self.depth_noise!r}); "
                f"'auto' is d435 under wheel odometry"
            )
        if not self.stages:
            raise ValidationError("Protocol.stages: give at least one stage")
        names = [s.name for s in self.stages]
        if len(set(names)) != len(names):
            raise ValidationError(f"Protocol.stages: stage names must be unique (got {names})")
        for name in ("checkpoint_every_s", "weight_snapshot_every_s", "progress_every_s"):
            if getattr(self, name) <= 0:
                raise ValidationError(f"Protocol.{name}: must be > 0 (got {getattr(self, name)})")
        if self.backend not in ("numba", "numpy"):
            raise ValidationError(f"Protocol.backend: 'numba' or 'numpy' (got {self.backend!r})")
        if (
            isinstance(self.camera_hz, bool)
            or not isinstance(self.camera_hz, int | float)
            or not (0 < self.camera_hz <= 100)
        ):
            raise ValidationError(
                f"Protocol.camera_hz: frames per second in (0, 100], at most one per 10 ms "
                f"tick (got {self.camera_hz!r})"
            )
        if not isinstance(self.record_scan, bool):
            raise ConfigTypeError(
                f"Protocol.record_scan: must be true or false (got {self.record_scan!r})"
            )
        if self.loop not in ("compiled", "python"):
            raise ValidationError(f"Protocol.loop: 'compiled' or 'python' (got {self.loop!r})")
        if self.loop == "compiled" and self.backend != "numba":
            raise ValidationError(
                f"Protocol.loop: the compiled loop steps the numba backend (backend is "
                f"{self.backend!r}); set loop: python to run backend: numpy"
            )

    @property
    def total_seconds(self) -> float:
        return sum(s.seconds for s in self.stages)

    @classmethod
    def paper(cls) -> Protocol:
        """The paper's protocol (§6.1) as we run it: 30 min wall-follow (the paper's), 30
        min explore (the paper gives no length) and 120 min blind (the paper: "more than
        2 hours"): 3 h in all, where the paper reports a 2.5 h experiment."""
        return cls()

    @classmethod
    def named(cls, name: str) -> Protocol:
        """A preset by name: ``"paper"``, ``"quick"`` or ``"sized"``."""
        presets = {"paper": cls.paper, "quick": cls.quick, "sized": cls.sized}
        if name not in presets:
            from gridbot.errors import suggest

            raise ValidationError(
                f"protocol: no preset {name!r}{suggest(name, presets)}; give 'paper', "
                f"'quick', 'sized' or a Protocol"
            )
        return presets[name]()

    @classmethod
    def quick(cls) -> Protocol:
        """About 10 robot-minutes: 3 min wall-follow, 3 min explore, 4 min blind."""
        return cls(
            stages=(
                Stage("wall_follow", 180.0, "wall_follow"),
                Stage("explore", 180.0, "explore"),
                Stage("blind", 240.0, "blind", vision=False),
            ),
            checkpoint_every_s=60.0,
            weight_snapshot_every_s=60.0,
            progress_every_s=10.0,
        )

    @classmethod
    def sized(cls) -> Protocol:
        """The paper's three stages, ended from the network's spikes and sized to the world
        (opt-in; ``paper`` stays the default). Wall-follow until a lap of the enclosing
        boundary closes over known places (recruiting at most 5 % of the place cells), at
        most 30 min or 1 min per metre of outline; explore until no
        place cell has been recruited for 10 min, at most 30 min or 30 s per m² of
        reachable area; blind for 30 min or 30 s per m², whichever is longer. The lengths
        are resolved for the world when the run is built (:func:`sized_for`)."""
        return cls(
            stages=(
                Stage("wall_follow", 30 * 60.0, "wall_follow", until="boundary_lap", s_per_m=60.0),
                Stage(
                    "explore",
                    30 * 60.0,
                    "explore",
                    until="no_recruitment",
                    quiet_s=600.0,
                    s_per_m2=30.0,
                ),
                Stage("blind", 30 * 60.0, "blind", vision=False, s_per_m2=30.0),
            )
        )

    @property
    def ends_from_spikes(self) -> bool:
        """Whether a stage may end before its ``seconds`` (``until`` other than ``time``)."""
        return any(s.until != "time" for s in self.stages)

    # ---- (de)serialisation ----------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["stages"] = [
            {k: [list(x) for x in v] if k == "dead_sectors" else v for k, v in s.items()
             if not (k in SIZED_FIELDS and v == SIZED_FIELDS[k])}
            for s in d["stages"]
        ]  # fmt: skip
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "protocol") -> Protocol:
        """Build from a mapping (a YAML ``protocol:`` section); every error starts with
        ``where`` (e.g. ``"run.yaml: protocol"``), naming the file and the field."""
        try:
            return cls._from_dict(data, where)
        except GridbotError as exc:
            text = str(exc)
            raise type(exc)(text if text.startswith(where) else f"{where}: {text}") from None
        except TypeError as exc:  # e.g. a number where a list belongs
            raise ConfigTypeError(f"{where}: {exc}") from None

    @classmethod
    def _from_dict(cls, data: dict[str, Any], where: str) -> Protocol:
        if not isinstance(data, dict):
            raise ConfigTypeError(f"{where}: expected a mapping (got {type(data).__name__})")
        check_keys(where, data, [f.name for f in fields(cls)])
        kwargs: dict[str, Any] = dict(data)
        if "stages" in data:
            if not isinstance(data["stages"], list):
                raise ConfigTypeError(
                    f"{where}.stages: must be a list of stages (got {data['stages']!r})"
                )
            stages = []
            for i, s in enumerate(data["stages"]):
                at = f"{where}.stages[{i}]"
                if not isinstance(s, dict):
                    raise ConfigTypeError(f"{at}: must be a mapping (got {s!r})")
                check_keys(at, s, [f.name for f in fields(Stage)])
                for key in ("name", "seconds", "strategy"):
                    if key not in s:
                        raise ValidationError(f"{at}: missing required key {key!r}")
                s = dict(s)
                if "dead_sectors" in s:
                    s["dead_sectors"] = tuple(tuple(x) for x in s["dead_sectors"])
                try:
                    stages.append(Stage(**s))
                except GridbotError as exc:
                    raise type(exc)(f"{at}: {exc}") from None
            kwargs["stages"] = tuple(stages)
        if "odometry" in data:
            if not isinstance(data["odometry"], dict):
                raise ConfigTypeError(
                    f"{where}.odometry: must be a mapping (got {data['odometry']!r})"
                )
            check_keys(
                f"{where}.odometry", data["odometry"], [f.name for f in fields(OdometryNoise)]
            )
            kwargs["odometry"] = OdometryNoise(**data["odometry"])
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path: str | Path) -> Protocol:
        """Read a YAML file of protocol fields; every error names the file (and the line,
        for a YAML syntax error)."""
        path = Path(path)
        return cls.from_dict(read_yaml(path) or {}, where=f"{path}: protocol")


#: ``protocol.depth_noise``'s default: the camera of the odometry's robot
AUTO = "auto"
#: the odometry conditions of a real robot, whose camera is a real one too (``auto``)
REAL_ROBOT_ODOMETRY = ("wheel", "wheel-poor")


def depth_noise_name(protocol: Protocol) -> str:
    """The camera noise model ``protocol`` runs with (``auto`` resolved: ``d435`` under
    ``wheel`` and ``wheel-poor`` odometry, ``none`` otherwise)."""
    if protocol.depth_noise != AUTO:
        return protocol.depth_noise
    return "d435" if protocol.odometry.kind in REAL_ROBOT_ODOMETRY else "none"


def anchoring_for(connectome_config: Any, protocol: Protocol | None, real: bool | None = None):
    """``connectome_config`` (None: the default) with ``anchoring.enabled: auto`` resolved
    for ``protocol``: on under ``wheel`` and ``wheel-poor`` odometry (``real`` overrides:
    a recorded bag's odometry is a real robot's), off otherwise. A config that resolves
    to the paper's network stays as given (None stays None)."""
    from gridbot.connectome.config import ConnectomeConfig

    cfg = connectome_config if connectome_config is not None else ConnectomeConfig()
    if real is None:
        real = protocol.odometry.kind in REAL_ROBOT_ODOMETRY
    anchoring = cfg.anchoring.resolved(real)
    if anchoring is cfg.anchoring or (connectome_config is None and not anchoring.on):
        return connectome_config
    return dataclasses.replace(cfg, anchoring=anchoring)


def odometry_defaults(connectome_config: Any, protocol: Protocol):
    """``connectome_config`` (None: the default) with the settings that follow the
    odometry resolved for ``protocol``: ``anchoring.enabled: auto`` (:func:`anchoring_for`)
    and ``motor.load_threshold: auto`` (5 N under ``wheel`` and ``wheel-poor``, whose
    slipping wheels hide a wall from the speed cell; no load cell otherwise). A config
    that resolves to the paper's network stays as given (None stays None)."""
    from gridbot.connectome.config import ConnectomeConfig

    cfg = anchoring_for(connectome_config, protocol)
    base = cfg if cfg is not None else ConnectomeConfig()
    motor = base.motor.resolved(protocol.odometry.kind in REAL_ROBOT_ODOMETRY)
    if motor is base.motor or (cfg is None and not motor.load_cell):
        return cfg
    return dataclasses.replace(base, motor=motor)


def depth_noise_for(protocol: Protocol):
    """The world's camera noise model for ``protocol`` (None: the exact scan)."""
    from gridbot.world.depth_noise import model

    return model(depth_noise_name(protocol))


def scan_for(fov_deg: float, rate_hz: float = 100.0) -> ScanConfig:
    """The camera scan for the connectome's field of view (one source of truth): the
    default 64 rays up to 64°, one ray per degree beyond, so every 1° SBC offset of a
    wider view still gets a ray; ``rate_hz`` frames per second. The world's depth camera
    cannot see behind itself: a field of view of ``MAX_FOV_DEG`` (180°) or more, which
    the connectome takes from a lidar (``gridbot map``), is refused here, naming the field.
    """
    from gridbot.constants import MAX_FOV_DEG
    from gridbot.errors import ValidationError
    from gridbot.world import ScanConfig

    if not fov_deg < MAX_FOV_DEG:
        raise ValidationError(
            f"connectome.sensory.fov_deg = {fov_deg:g}: the closed loop's depth camera covers "
            f"less than {MAX_FOV_DEG:g} degrees, so `gridbot run` cannot give the connectome "
            f"this field of view; use a fov_deg below {MAX_FOV_DEG:g} (58 by default), or "
            f"replay a lidar bag with `gridbot map BAG` for wider ones"
        )
    n = ScanConfig().n_rays
    return ScanConfig(fov_deg=float(fov_deg), n_rays=max(n, int(math.ceil(fov_deg)) + 1),
                      rate_hz=float(rate_hz))  # fmt: skip
