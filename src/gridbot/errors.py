"""One exception hierarchy for Gridbot.

Every error raised at a boundary names the object, the field, the bad value and the fix.
Each subclass also inherits the matching builtin so callers can catch ``ValueError`` etc.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from os import PathLike
from pathlib import Path
from typing import Any


class GridbotError(Exception):
    """Base class of every Gridbot error."""


class ValidationError(GridbotError, ValueError):
    """A description, configuration or file has a bad value."""


class ConfigTypeError(GridbotError, TypeError):
    """A value has the wrong type."""


class BuildError(GridbotError, ValueError):
    """A network cannot be compiled (e.g. a zero-delay cycle)."""


class WorldError(GridbotError, ValueError):
    """A world description or map file is invalid."""


class SimulationError(GridbotError, RuntimeError):
    """A simulation cannot proceed (e.g. state from another network)."""


def suggest(name: str, choices: Iterable[str]) -> str:
    """Return `` (did you mean 'x'?)`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_keys(where: str, given: Iterable[str], allowed: Iterable[str]) -> None:
    """Raise :class:`ValidationError` for the first key of ``given`` not in ``allowed``."""
    allowed = list(allowed)
    for key in given:
        if key not in allowed:
            raise ValidationError(
                f"{where}: unknown key {key!r}{suggest(key, allowed)}; "
                f"allowed keys are {sorted(allowed)}"
            )


def check_positive(args: Any, names: Iterable[str]) -> None:
    """Raise :class:`ValidationError` for the first command-line option of ``names`` (the
    attributes of ``args``) that is not a number above 0, naming it as ``--name``."""
    for name in names:
        if not getattr(args, name) > 0:
            raise ValidationError(f"--{name} {getattr(args, name)}: must be > 0")


def yaml_problem(exc: Exception) -> str:
    """Where and what a YAML syntax error is, from the marks PyYAML gives:
    ``line 3, column 7: mapping values are not allowed here`` (1-based), plus the
    construct it was reading and where that starts, when PyYAML says."""
    mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None)
    if mark is None or not problem:
        return str(exc)
    text = f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    context, start = getattr(exc, "context", None), getattr(exc, "context_mark", None)
    if context and start is not None:
        text += f" ({context} that starts at line {start.line + 1}, column {start.column + 1})"
    elif context:
        text += f" ({context})"
    return text


def read_yaml(
    path: str | PathLike,
    what: str = "",
    error: type[GridbotError] = ValidationError,
    kind: str = "file",
):
    """The YAML document in ``path``; a file that cannot be read or is not valid YAML
    raises ``error`` naming the file (``what``, e.g. ``"--config"``, before it; ``kind``
    what it is, e.g. ``"world file"``) and, for a syntax error, the line and column."""
    import yaml

    name = f"{what} {path}" if what else str(path)
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise error(f"{name}: cannot read the {kind} ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise error(f"{name}: not a text file ({exc.reason} at byte {exc.start})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error(f"{name}: not valid YAML: {yaml_problem(exc)}") from None
