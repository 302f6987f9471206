"""The fine map section of the connectome configuration (``fine_map:``): the cells are
in ``gridbot.connectome.fine_map``; ``enabled: false`` (the default) is the paper's
network exactly."""

from __future__ import annotations

from dataclasses import dataclass

from gridbot.connectome.sections import POS, _Section
from gridbot.errors import ConfigTypeError, ValidationError

#: the finest GC module's cell (m): a map cell is 1, 2 or 4 of them
FINE_CELL = 0.025


@dataclass(frozen=True)
class FineMapConfig(_Section):
    """The fine recalled map (``gridbot.connectome.fine_map``).

    enabled: build it (``false``, the default: the paper's network exactly).
    cell_m: the map's and the position code's cell (m): 0.025, 0.05 or 0.1 (1, 2 or 4
    cells of the 0.25 m module). teach_range_m: the farthest wall point written (m).
    shrink: a held cell counts as its square shrunk by this factor about its centre
    (which BC sectors it covers from the robot's cell). A: the map's learning rate (a
    cell seen once holds A; recall needs ``recall`` of it). carve: the range bins before
    each wall point that the ray saw through (``fclear``), cleared in the map by ``B`` of
    their weight before the wall points are written (0: none, the map of report v14; 3
    and 0.5, the default: a cell goes after two clears without a sighting between).
    """

    enabled: bool = False
    cell_m: float = 0.025
    teach_range_m: float = 1.0
    shrink: float = 0.3
    A: float = 1.0
    recall: float = 0.5
    carve: int = 3
    B: float = 0.5
    _checks = (
        ("cell_m", POS),
        ("teach_range_m", POS),
        ("shrink", {"low": 0, "high": 1}),
        ("A", {"low": 0, "open_low": True, "high": 1}),
        ("recall", {"low": 0, "open_low": True, "high": 1}),
        ("carve", {"low": 0, "integer": True}),
        ("B", {"low": 0, "open_low": True, "high": 1}),
    )

    def _extra(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ConfigTypeError(f"FineMapConfig.enabled: must be true or false "
                                  f"(got {self.enabled!r})")  # fmt: skip
        s = self.cell_m / FINE_CELL
        if abs(s - round(s)) > 1e-9 or round(s) not in (1, 2, 4):
            raise ValidationError(
                f"FineMapConfig.cell_m: must be 0.025, 0.05 or 0.1 m (1, 2 or 4 cells of the "
                f"0.25 m GC module; got {self.cell_m!r})"
            )

    @property
    def scale(self) -> int:
        """Cells of the 0.25 m module per map cell."""
        return int(round(self.cell_m / FINE_CELL))
