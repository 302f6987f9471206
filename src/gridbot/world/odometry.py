"""Odometry noise models: small composable objects ``(v, omega, rng) -> (v, omega)``.

The world measures the robot's true body velocity each tick (forward speed ``v`` in m/s,
yaw rate ``omega`` in rad/s) and passes it through its noise model, drawing randomness
only from the generator it is given (the world's seeded odometry stream). Compose with
``+`` (applied left to right) or :class:`Chain`::

    Systematic(scale_v=1.02, bias_omega=0.001) + Gaussian(sigma_v=0.005, sigma_omega=0.01)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gridbot.errors import ValidationError


class OdometryNoise:
    """Base class: the identity (no noise)."""

    def __call__(self, v: float, omega: float, rng: np.random.Generator) -> tuple[float, float]:
        return v, omega

    def __add__(self, other: OdometryNoise) -> Chain:
        return Chain((*_parts(self), *_parts(other)))


def _parts(model: OdometryNoise) -> tuple[OdometryNoise, ...]:
    return model.models if isinstance(model, Chain) else (model,)


@dataclass(frozen=True)
class NoNoise(OdometryNoise):
    """Perfect odometry."""


@dataclass(frozen=True)
class Gaussian(OdometryNoise):
    """Independent zero-mean Gaussian noise on each tick's ``v`` and ``omega``."""

    sigma_v: float = 0.0
    sigma_omega: float = 0.0

    def __post_init__(self) -> None:
        for name in ("sigma_v", "sigma_omega"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValidationError(f"Gaussian.{name}: must be a number >= 0 (got {value!r})")

    def __call__(self, v: float, omega: float, rng: np.random.Generator) -> tuple[float, float]:
        n = rng.standard_normal(2)
        return v + self.sigma_v * float(n[0]), omega + self.sigma_omega * float(n[1])


@dataclass(frozen=True)
class Systematic(OdometryNoise):
    """A fixed scale error and bias: ``v' = scale_v * v + bias_v`` (same for omega)."""

    scale_v: float = 1.0
    scale_omega: float = 1.0
    bias_v: float = 0.0
    bias_omega: float = 0.0

    def __post_init__(self) -> None:
        for name in ("scale_v", "scale_omega", "bias_v", "bias_omega"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value)):
                raise ValidationError(f"Systematic.{name}: must be a finite number (got {value!r})")

    def __call__(self, v: float, omega: float, rng: np.random.Generator) -> tuple[float, float]:
        return self.scale_v * v + self.bias_v, self.scale_omega * omega + self.bias_omega


@dataclass(frozen=True)
class Chain(OdometryNoise):
    """Noise models applied in order."""

    models: tuple[OdometryNoise, ...] = ()

    def __call__(self, v: float, omega: float, rng: np.random.Generator) -> tuple[float, float]:
        for model in self.models:
            v, omega = model(v, omega, rng)
        return v, omega
