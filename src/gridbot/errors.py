"""One exception hierarchy for Gridbot.

Every error raised at a boundary names the object, the field, the bad value and the fix.
Each subclass also inherits the matching builtin so callers can catch ``ValueError`` etc.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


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
