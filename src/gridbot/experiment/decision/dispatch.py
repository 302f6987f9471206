"""One entry for the compiled loop: :func:`decide` by kind, and :func:`make_strategy`."""

from __future__ import annotations

from dataclasses import fields

from numba import njit

from gridbot.errors import check_keys
from gridbot.experiment.decision.base import KIND_EXPLORE, KIND_WALL_FOLLOW, N_DIRECTIONS, Strategy
from gridbot.experiment.decision.blind import Blind, blind_rule
from gridbot.experiment.decision.explore import Explore, explore_rule
from gridbot.experiment.decision.wall_follow import WallFollow, wall_follow_rule

STRATEGIES = {"wall_follow": WallFollow, "explore": Explore, "blind": Blind}


@njit(cache=True, nogil=True)
def decide(kind, p, st, rng, act, sdc, bc, heading, tick, drive, clear,
           scratch):  # fmt: skip  # pragma: no cover
    """The rule of strategy ``kind`` (``Strategy.KIND``): writes the SDC drive into
    ``drive`` and returns the recruitment drive."""
    if kind == KIND_EXPLORE:
        return explore_rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear, scratch)
    if kind == KIND_WALL_FOLLOW:
        return wall_follow_rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear, scratch)
    return blind_rule(p, st, rng, act, sdc, bc, heading, tick, drive, clear, scratch)


def make_strategy(
    name: str,
    seed: int,
    vision: bool = True,
    params: dict | None = None,
    where: str = "",
    n_directions: int = N_DIRECTIONS,
    hd_cells: int = 360,
    spike_m: float = 0.003,
    block_deg: float = 30.0,
) -> Strategy:
    """The strategy ``name``; without vision it never asks for recruitment (the map is
    what was learned with vision). ``params`` set its fields (checked: unknown names are
    an error naming ``where`` and the valid ones); ``n_directions``, ``hd_cells`` and
    ``spike_m`` are the connectome's ``step.n_directions``, ``head_direction.n_cells`` and
    ``odometry.distance_per_spike``."""
    cls = STRATEGIES[name]
    kw: dict = {} if vision else {"recruit": 0.0}
    if cls is WallFollow:
        kw["vision"] = vision
    if params:
        fixed = ("seed", "vision", "n_directions", "hd_cells", "spike_m", "block_deg")
        allowed = [f.name for f in fields(cls) if f.name not in fixed]
        check_keys(f"{where or name}.params", params, allowed)
        kw.update(params)
    return cls(
        seed=seed,
        n_directions=n_directions,
        hd_cells=hd_cells,
        spike_m=spike_m,
        block_deg=block_deg,
        **kw,
    )
