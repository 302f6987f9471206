"""Sensor faults as wrappers around a world (or another wrapper), each seeded.

A wrapper has the world's interface (``reset``, ``step``, ``true_pose``, ``ray_angles``,
``get_state``/``set_state``, ...; everything it does not change is passed through) and
only rewrites the :class:`~gridbot.world.observation.Observation`. Switch one on or off
at run time with ``wrapper.enabled``; :func:`find` finds one inside a stack::

    world = ScanNoise(RayDropout(VisionOff(MazeWorld(maze), enabled=False), 0.05, seed=1),
                      sigma=0.01, seed=2)
    find(world, VisionOff).enabled = True      # stage 3: walk blind

Lost readings follow the LaserScan convention: range ``NaN``, colour ``-1``. Each
wrapper draws from its own stream ``derive(seed, "faults", <class name>)``, restarted
on every reset (with the reset's seed when one is given).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from gridbot.errors import ValidationError
from gridbot.seeding import derive
from gridbot.world.observation import Observation


class WorldWrapper:
    """Base wrapper: passes everything through; subclasses override :meth:`observation`."""

    def __init__(self, world: Any, *, seed: int = 0, enabled: bool = True) -> None:
        self.world = world
        self.enabled = bool(enabled)
        self.seed = seed
        self.rng = derive(seed, "faults", type(self).__name__)

    def __getattr__(self, name: str) -> Any:  # only called for names not found here
        if name == "world":
            raise AttributeError(name)
        return getattr(self.world, name)

    @property
    def unwrapped(self) -> Any:
        return getattr(self.world, "unwrapped", self.world)

    def reset(self, seed: int | None = None, pose: Any = None) -> Observation:
        obs = self.world.reset(seed, pose)
        if seed is not None:
            self.seed = seed
        self.rng = derive(self.seed, "faults", type(self).__name__)
        self._on_reset()
        return self.observation(obs) if self.enabled else obs

    def step(self, v: float, omega: float) -> Observation:
        obs = self.world.step(v, omega)
        return self.observation(obs) if self.enabled else obs

    def observation(self, obs: Observation) -> Observation:
        return obs

    def _on_reset(self) -> None:
        pass

    def get_state(self) -> dict:
        return {
            "inner": self.world.get_state(),
            "enabled": self.enabled,
            "seed": self.seed,
            "rng": self.rng.bit_generator.state,
            **self._extra_state(),
        }

    def set_state(self, state: dict) -> None:
        self.world.set_state(state["inner"])
        self.enabled = bool(state["enabled"])
        self.seed = state["seed"]
        self.rng.bit_generator.state = state["rng"]
        self._set_extra_state(state)

    def _extra_state(self) -> dict:
        return {}

    def _set_extra_state(self, state: dict) -> None:
        pass

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.world!r}, enabled={self.enabled})"


def find(world: Any, cls: type) -> Any:
    """The first wrapper of type ``cls`` in a stack (``ValidationError`` if none)."""
    w = world
    while True:
        if isinstance(w, cls):
            return w
        if not isinstance(w, WorldWrapper):
            raise ValidationError(f"find: no {cls.__name__} in this world stack")
        w = w.world


def _lose(obs: Observation, mask: np.ndarray | None = None, **flags) -> Observation:
    scan, colour = obs.scan.copy(), obs.colour.copy()
    if mask is None:
        scan[:] = np.nan
        colour[:] = -1
    else:
        scan[mask] = np.nan
        colour[mask] = -1
    return dataclasses.replace(obs, scan=scan, colour=colour, **flags)


def _probability(where: str, p: float) -> float:
    if isinstance(p, bool) or not isinstance(p, int | float) or not 0.0 <= p <= 1.0:
        raise ValidationError(f"{where}.p: must be a probability in [0, 1] (got {p!r})")
    return float(p)


class VisionOff(WorldWrapper):
    """No vision: every range NaN, every colour -1, ``obs.vision = False``."""

    def __init__(self, world: Any, *, seed: int = 0, enabled: bool = True) -> None:
        super().__init__(world, seed=seed, enabled=enabled)

    def observation(self, obs: Observation) -> Observation:
        return _lose(obs, vision=False)


class SectorLoss(WorldWrapper):
    """Dead angular sectors ``[(a0, a1), ...]`` (rad, relative to heading, inclusive)."""

    def __init__(self, world: Any, sectors, *, seed: int = 0, enabled: bool = True) -> None:
        super().__init__(world, seed=seed, enabled=enabled)
        angles = np.asarray(world.ray_angles)
        mask = np.zeros(len(angles), dtype=bool)
        for i, sector in enumerate(sectors):
            try:
                a0, a1 = (float(a) for a in sector)
            except (TypeError, ValueError):
                raise ValidationError(
                    f"SectorLoss.sectors[{i}]: must be a pair (a0, a1) in rad (got {sector!r})"
                ) from None
            if not (math.isfinite(a0) and math.isfinite(a1) and a0 <= a1):
                raise ValidationError(
                    f"SectorLoss.sectors[{i}]: need finite a0 <= a1 (got {sector!r})"
                )
            mask |= (angles >= a0) & (angles <= a1)
        self.sectors = tuple(tuple(float(a) for a in s) for s in sectors)
        self.mask = mask

    def observation(self, obs: Observation) -> Observation:
        return _lose(obs, self.mask)


class RayDropout(WorldWrapper):
    """Each ray lost independently with probability ``p`` each tick."""

    def __init__(self, world: Any, p: float, seed: int = 0, *, enabled: bool = True) -> None:
        super().__init__(world, seed=seed, enabled=enabled)
        self.p = _probability("RayDropout", p)

    def observation(self, obs: Observation) -> Observation:
        return _lose(obs, self.rng.random(len(obs.scan)) < self.p)


class FrameDrop(WorldWrapper):
    """Whole frames lost with probability ``p``: ``mode="repeat"`` delivers the last
    frame again (NaN before the first), ``mode="none"`` delivers an all-lost frame.
    Odometry is a separate sensor and always passes."""

    def __init__(
        self, world: Any, p: float, seed: int = 0, *, mode: str = "repeat", enabled: bool = True
    ) -> None:
        super().__init__(world, seed=seed, enabled=enabled)
        self.p = _probability("FrameDrop", p)
        if mode not in ("repeat", "none"):
            raise ValidationError(f"FrameDrop.mode: must be 'repeat' or 'none' (got {mode!r})")
        self.mode = mode
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def _on_reset(self) -> None:
        self._last = None

    def observation(self, obs: Observation) -> Observation:
        if self.rng.random() >= self.p:
            self._last = (obs.scan, obs.colour)
            return obs
        if self.mode == "repeat" and self._last is not None:
            scan, colour = self._last
            return dataclasses.replace(
                obs, scan=scan.copy(), colour=colour.copy(), frame_dropped=True
            )
        return _lose(obs, frame_dropped=True)

    def _extra_state(self) -> dict:
        last = None if self._last is None else (self._last[0].copy(), self._last[1].copy())
        return {"last": last}

    def _set_extra_state(self, state: dict) -> None:
        last = state["last"]
        self._last = None if last is None else (last[0].copy(), last[1].copy())


class ScanNoise(WorldWrapper):
    """Gaussian range noise (std ``sigma`` m) on every valid reading; a noisy reading
    below ``range_min`` becomes NaN (colour -1), above ``range_max`` becomes +inf."""

    def __init__(self, world: Any, sigma: float, seed: int = 0, *, enabled: bool = True) -> None:
        super().__init__(world, seed=seed, enabled=enabled)
        if isinstance(sigma, bool) or not isinstance(sigma, int | float) or not sigma >= 0:
            raise ValidationError(f"ScanNoise.sigma: must be a number >= 0 (got {sigma!r})")
        self.sigma = float(sigma)

    def observation(self, obs: Observation) -> Observation:
        cfg = self.unwrapped.scan_config
        noise = self.rng.standard_normal(len(obs.scan)) * self.sigma
        valid = np.isfinite(obs.scan)
        scan = np.where(valid, obs.scan + noise, obs.scan)
        colour = obs.colour.copy()
        low = valid & (scan < cfg.range_min)
        scan[low] = np.nan
        colour[low] = -1
        high = valid & (scan > cfg.range_max)
        scan[high] = np.inf
        colour[high] = -1
        return dataclasses.replace(obs, scan=scan, colour=colour)
