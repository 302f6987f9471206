"""The spec of a sweep (``gridbot sweep SPEC.yaml``): a grid of runs, validated and expanded.

A spec file::

    protocol: quick                       # 'paper', 'quick', 'sized' or a mapping as in
                                          # --config's
    connectome: {place: {n_cells: 400}}   # optional base connectome (any ConnectomeConfig field)
    worlds: [default, mazes/t.yaml]       # 'default' (the double T-maze) or world files,
                                          # relative to the spec file; or {label: file}
    seeds: 1-3                            # an integer, a list, or ranges such as "1-3,7"
    axes:                                 # dotted paths into protocol.* or connectome.*
      connectome.place.n_cells: [300, 500]
      protocol.stages.blind.params.avoid_deg: [45, 60]   # a stage by name (or index)
      protocol.odometry:                  # values that are not numbers or words: labelled
        ideal: {kind: none}
        noisy: {kind: gaussian, sigma_v: 0.01, sigma_omega: 0.01}

The points are every combination of world x axis values x seed. An axis sets one field of
the protocol (``Protocol.to_dict()``) or the connectome (``ConnectomeConfig.to_dict()``)
by its dotted path; the result is validated by ``Protocol.from_dict`` /
``ConnectomeConfig.from_dict`` and the strategies' own checks, so a field added to either
later needs no code here. Every error names the spec key, the bad value and the fix.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from gridbot.errors import ConfigTypeError, GridbotError, ValidationError, check_keys, suggest

TOP_KEYS = ("protocol", "connectome", "worlds", "seeds", "axes")
SECTIONS = ("protocol", "connectome")
#: the characters an axis label (and so a point folder name) may hold
LABEL = re.compile(r"^[A-Za-z0-9_+-][A-Za-z0-9_.+-]*$")
Scalar = int | float | bool | str


@dataclass(frozen=True)
class Axis:
    """One axis: a dotted ``path``, its ``labels`` (used in point names) and ``values``."""

    path: str
    labels: tuple[str, ...]
    values: tuple[Any, ...]
    short: str = ""  # the shortest suffix of the path that no other axis ends with

    def column_value(self, k: int) -> Any:
        """What the table holds for value ``k``: the value when it is a scalar, else its
        label."""
        v = self.values[k]
        return v if isinstance(v, Scalar) else self.labels[k]


@dataclass(frozen=True)
class Point:
    """One run of the grid: its folder ``name`` and everything :func:`gridbot.run` takes."""

    name: str
    world: str  # the world's label
    world_file: str | None  # absolute path; None: the default maze
    seed: int
    axes: tuple[tuple[str, Any], ...]  # (path, table value) in spec order
    protocol: dict
    connectome: dict | None  # None: the default connectome (as `gridbot run` without it)


@dataclass(frozen=True)
class SweepSpec:
    """A validated spec (see the module docstring); :meth:`points` is the grid."""

    where: str
    protocol: Any  # as given: 'paper', 'quick' or a mapping
    connectome: dict | None
    worlds: tuple[tuple[str, str | None], ...]  # (label, absolute path or None)
    seeds: tuple[int, ...]
    axes: tuple[Axis, ...]
    base: dict  # {"protocol": full dict, "connectome": full dict or None}

    def canonical(self) -> dict:
        """The spec in one normal form (itself a valid spec): what a sweep folder stores
        and compares."""
        return {
            "protocol": copy.deepcopy(self.protocol),
            "connectome": copy.deepcopy(self.connectome),
            "worlds": {label: path or "default" for label, path in self.worlds},
            "seeds": list(self.seeds),
            "axes": {a.path: dict(zip(a.labels, a.values, strict=True)) for a in self.axes},
        }

    def points(self) -> list[Point]:
        """Every combination, in order: world, then each axis, then seed (the last
        varies fastest)."""
        out = []
        for (wl, wf), *ks, seed in itertools.product(
            self.worlds, *(range(len(a.values)) for a in self.axes), self.seeds
        ):
            settings = [(a.path, a.values[k]) for a, k in zip(self.axes, ks, strict=True)]
            doc = apply(self.base, settings, self.where)
            name = ",".join(
                [f"world={wl}"]
                + [f"{a.short}={a.labels[k]}" for a, k in zip(self.axes, ks, strict=True)]
                + [f"seed={seed}"]
            )
            axes = tuple((a.path, a.column_value(k)) for a, k in zip(self.axes, ks, strict=True))
            out.append(Point(name, wl, wf, seed, axes, doc["protocol"], doc["connectome"]))
        _check_sizes(out, self.where)
        return out


def _check_sizes(points: list[Point], where: str) -> None:
    """Refuse, before any folder is made, a point whose world is larger than the place
    code's unique range of its own connectome (the check each run makes, naming the
    point and the settings)."""
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.experiment.loop.agent import check_world_size
    from gridbot.world import Maze

    mazes: dict = {}
    checked: set = set()
    for p in points:
        key = (p.world_file, repr(p.connectome))
        if key in checked:
            continue
        checked.add(key)
        if p.world_file not in mazes:
            mazes[p.world_file] = (Maze.from_yaml(p.world_file, max_extent=math.inf)
                                   if p.world_file else Maze.default())  # fmt: skip
        config = ConnectomeConfig.from_dict(p.connectome) if p.connectome else ConnectomeConfig()
        try:
            check_world_size(mazes[p.world_file], config)
        except GridbotError as exc:
            raise type(exc)(f"{where}: point {p.name}: {exc}") from None


# ---- setting a field by its dotted path --------------------------------------------------------
def set_path(doc: dict, path: str, value: Any, where: str = "axes") -> None:
    """Set ``path`` (``protocol.stages.blind.params.avoid_deg``) in ``doc`` in place. A
    list is indexed by the ``name`` of its entries or by position; every key but the last
    must exist (the last may be new, e.g. a strategy parameter: it is validated with the
    whole configuration)."""
    keys = path.split(".")
    node: Any = doc
    for depth, key in enumerate(keys):
        here = ".".join(keys[:depth]) or "the spec"
        last = depth == len(keys) - 1
        if isinstance(node, list):
            key = _list_index(node, key, f"{where}[{path!r}]: {here}")
        elif isinstance(node, dict):
            if not last and key not in node:
                raise ValidationError(
                    f"{where}[{path!r}]: {here} has no {key!r}{suggest(key, node)}; "
                    f"its keys are {sorted(node)}"
                )
        else:
            raise ValidationError(
                f"{where}[{path!r}]: {here} is {node!r}, not a mapping or a list; "
                f"shorten the path to {here!r}"
            )
        if last:
            node[key] = copy.deepcopy(value)
        else:
            node = node[key]


def _list_index(node: list, key: str, where: str) -> int:
    names = [e.get("name") for e in node if isinstance(e, dict)]
    if key in names:
        return names.index(key)
    if key.isdigit() and int(key) < len(node):
        return int(key)
    named = f"an entry named {names} or " if any(names) else ""
    raise ValidationError(
        f"{where}: no entry {key!r}{suggest(key, [n for n in names if n])}; give {named}"
        f"an index 0..{len(node) - 1}"
    )


def apply(base: dict, settings: list[tuple[str, Any]], where: str) -> dict:
    """``base`` with every ``(path, value)`` set, validated; returns plain dicts
    ``{"protocol": ..., "connectome": ... or None}``."""
    from gridbot.connectome.config import ConnectomeConfig

    doc = copy.deepcopy(base)
    if doc["connectome"] is None and any(p.startswith("connectome.") for p, _ in settings):
        doc["connectome"] = ConnectomeConfig().to_dict()
    for path, value in settings:
        set_path(doc, path, value, f"{where}: axes")
    return validate(doc, f"{where}: " + ", ".join(f"axes[{p!r}] = {v!r}" for p, v in settings))


def validate(doc: dict, where: str) -> dict:
    """Build the protocol, the connectome and every stage's strategy from ``doc`` (any
    error is re-raised naming ``where``); returns ``doc`` normalised by the round trip."""
    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.experiment.decision import make_strategy
    from gridbot.experiment.protocol import Protocol, scan_for

    try:
        protocol = Protocol.from_dict(doc["protocol"], where="protocol")
        cc = doc["connectome"]
        config = ConnectomeConfig.from_dict(cc) if cc is not None else ConnectomeConfig()
        scan_for(config.sensory.fov_deg, protocol.camera_hz)  # a camera the world can make
        for s in protocol.stages:  # the strategy's parameters, as the run checks them
            make_strategy(
                s.strategy,
                0,
                s.vision,
                s.params,
                where=f"protocol.stages[{s.name!r}]",
                n_directions=config.step.n_directions,
                block_deg=config.step.block_deg,
            )
    except GridbotError as exc:
        raise type(exc)(f"{where}: {exc}") from None
    except TypeError as exc:  # a dataclass given a value of the wrong shape
        raise ConfigTypeError(f"{where}: {exc}") from None
    return {"protocol": protocol.to_dict(), "connectome": None if cc is None else config.to_dict()}


# ---- parsing ------------------------------------------------------------------------------------
def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a spec file (world files are relative to its folder)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValidationError(f"sweep spec {path}: cannot read ({exc})") from None
    return parse_spec(data if data is not None else {}, str(path), path.resolve().parent)


def parse_spec(data: Any, where: str = "sweep spec", base_dir: str | Path = ".") -> SweepSpec:
    """Validate a spec given as a mapping (see the module docstring)."""
    if not isinstance(data, dict):
        raise ConfigTypeError(f"{where}: the top level must be a mapping of {list(TOP_KEYS)}")
    check_keys(where, data, TOP_KEYS)
    protocol, base_protocol = _protocol(data.get("protocol"), where)
    connectome = data.get("connectome")
    if connectome is not None and not isinstance(connectome, dict):
        raise ConfigTypeError(f"{where}: connectome must be a mapping of sections ({connectome!r})")
    base = {"protocol": base_protocol, "connectome": connectome}
    base = validate(base, f"{where}: connectome") if connectome is not None else base
    worlds = _worlds(data.get("worlds"), where, Path(base_dir))
    seeds = _seeds(data.get("seeds", 1), where)
    axes = _axes(data.get("axes") or {}, where, base)
    return SweepSpec(where, protocol, connectome, worlds, seeds, axes, base)


def _protocol(given: Any, where: str) -> tuple[Any, dict]:
    from gridbot.experiment.protocol import Protocol

    given = "paper" if given is None else given
    try:
        if isinstance(given, str):
            return given, Protocol.named(given).to_dict()
        if isinstance(given, dict):
            return given, Protocol.from_dict(given, where="protocol").to_dict()
    except GridbotError as exc:
        raise type(exc)(f"{where}: {exc}") from None
    except TypeError as exc:
        raise ConfigTypeError(f"{where}: protocol: {exc}") from None
    raise ConfigTypeError(
        f"{where}: protocol must be 'paper', 'quick', 'sized' or a mapping as in the protocol: "
        f"section of `gridbot run --config` (got {given!r})"
    )


def _worlds(given: Any, where: str, base_dir: Path) -> tuple[tuple[str, str | None], ...]:
    from gridbot.world import Maze

    given = ["default"] if given is None else given
    if isinstance(given, str):
        given = [given]
    if isinstance(given, list):
        labels = ["default" if w == "default" else Path(str(w)).stem for w in given]
        if len(set(labels)) != len(labels):
            raise ValidationError(
                f"{where}: worlds: two worlds would share a label ({labels}); give them "
                f"labels: worlds: {{label: file, ...}}"
            )
        given = dict(zip(labels, given, strict=True))
    if not isinstance(given, dict) or not given:
        raise ConfigTypeError(
            f"{where}: worlds must be a non-empty list of 'default' and world files, or a "
            f"mapping label: file (got {given!r})"
        )
    out = []
    for label, file in given.items():
        _check_label(str(label), f"{where}: worlds", "world label")
        if not isinstance(file, str):
            raise ConfigTypeError(f"{where}: worlds.{label}: give a file name or 'default'")
        if file == "default":
            out.append((str(label), None))
            continue
        path = (base_dir / file).resolve()
        try:  # its size is checked per point, against that point's place code
            Maze.from_yaml(path, max_extent=math.inf)
        except GridbotError as exc:
            raise ValidationError(f"{where}: worlds: {file!r}: {exc}") from None
        out.append((str(label), str(path)))
    return tuple(out)


def _seeds(given: Any, where: str) -> tuple[int, ...]:
    parts = given if isinstance(given, list) else [given]
    seeds: list[int] = []
    for part in parts:
        if isinstance(part, int) and not isinstance(part, bool):
            seeds.append(part)
        elif isinstance(part, str) and re.fullmatch(
            r"\s*\d+(\s*-\s*\d+)?(\s*,\s*\d+(\s*-\s*\d+)?)*\s*", part
        ):
            for chunk in part.split(","):
                a, _, b = chunk.partition("-")
                lo, hi = int(a), int(b or a)
                if hi < lo:
                    raise ValidationError(
                        f"{where}: seeds: range {chunk.strip()!r} is empty; write low-high"
                    )
                seeds.extend(range(lo, hi + 1))
        else:
            raise ValidationError(
                f"{where}: seeds: {part!r} is not a seed; give a non-negative integer, a list "
                f'of them, or ranges such as "1-10" or "1-3,7"'
            )
    if not seeds or any(s < 0 for s in seeds):
        raise ValidationError(f"{where}: seeds: give non-negative integers (got {given!r})")
    if len(set(seeds)) != len(seeds):
        raise ValidationError(f"{where}: seeds: {given!r} names a seed twice")
    return tuple(seeds)


def _axes(given: Any, where: str, base: dict) -> tuple[Axis, ...]:
    if not isinstance(given, dict):
        raise ConfigTypeError(f"{where}: axes must be a mapping of dotted path: values")
    axes = []
    for path, values in given.items():
        path = str(path)
        head = path.split(".")[0]
        if head not in SECTIONS or "." not in path or "" in path.split("."):
            hint = {"seed": " seeds are set by seeds:", "world": " worlds are set by worlds:"}
            raise ValidationError(
                f"{where}: axes: unknown key {path!r}{suggest(head, SECTIONS)}: an axis is a "
                f"dotted path into protocol.* or connectome.* (e.g. "
                f"connectome.place.n_cells).{hint.get(head.rstrip('s'), '')}"
            )
        here = f"{where}: axes[{path!r}]"
        if isinstance(values, dict):
            labels = [str(k) for k in values]
            vals = list(values.values())
        elif isinstance(values, list):
            vals = values
            labels = []
            for v in vals:
                if not isinstance(v, Scalar):
                    raise ValidationError(
                        f"{here}: {v!r} is not a number, a word or true/false; give such "
                        f"values labels: {path}: {{label: value, ...}}"
                    )
                labels.append(_label(v))
        else:
            raise ConfigTypeError(f"{here}: give a list of values or a mapping label: value")
        if not vals:
            raise ValidationError(f"{here}: give at least one value")
        for lab in labels:
            _check_label(lab, here, "label")
        if len(set(labels)) != len(labels):
            raise ValidationError(f"{here}: a value (label) appears twice: {labels}")
        for v in vals:  # each value on its own: an error names this axis
            apply(base, [(path, v)], where)
        axes.append(Axis(path, tuple(labels), tuple(vals)))
    paths = [a.path.split(".") for a in axes]
    return tuple(
        Axis(a.path, a.labels, a.values, _short(p, [q for q in paths if q is not p]))
        for a, p in zip(axes, paths, strict=True)
    )


def _short(parts: list[str], others: list[list[str]]) -> str:
    """The shortest suffix of ``parts`` that is no suffix of any of ``others`` (nor
    'world' or 'seed')."""
    for k in range(1, len(parts) + 1):
        tail = parts[-k:]
        if ".".join(tail) not in ("world", "seed") and all(q[-k:] != tail for q in others):
            return ".".join(tail)
    return ".".join(parts)


def _label(v: Scalar) -> str:
    return ("true" if v else "false") if isinstance(v, bool) else str(v)


def _check_label(label: str, where: str, what: str) -> None:
    if not LABEL.match(label):
        raise ValidationError(
            f"{where}: {what} {label!r} cannot name a folder; use letters, digits and _ . + -"
        )
