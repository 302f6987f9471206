"""Small constructors for the two kinds of unit the connectome uses, and index helpers."""

from __future__ import annotations

import numpy as np

from gridbot.engine import Population


def threshold_unit(name: str, size: int, dt: float, *, threshold: float = 0.5,
                   input_port: bool = False) -> Population:  # fmt: skip
    """A memoryless threshold unit: ``tau_m = dt`` with leak, so ``v = r*I`` each tick."""
    return Population(name, size, tau_m=dt, threshold=threshold, reset="zero", leak=True,
                      input_port=input_port)  # fmt: skip


def counter(name: str, size: int, dt: float, *, threshold: float = 1.0,
            input_port: bool = False) -> Population:  # fmt: skip
    """An exact integrate-and-fire counter: no leak, subtractive reset."""
    return Population(name, size, tau_m=dt, threshold=threshold, reset="subtract", leak=False,
                      input_port=input_port)  # fmt: skip


#: A signed counter pair holds ``1 - HYSTERESIS`` thresholds in total, not exactly 1: with
#: exactly 1, a phase on a cell boundary (one cell at 0, its partner at threshold) makes
#: the pair fire back and forth forever; the tiny dead band removes that fixed point.
HYSTERESIS = 1e-6


def identity(n: int, weight: float = 1.0) -> np.ndarray:
    return np.eye(n) * weight


def circular_diff(a: np.ndarray | float, b: np.ndarray | float, period: float = 360.0):
    """``a - b`` wrapped into ``[-period/2, period/2)``."""
    return (np.asarray(a) - np.asarray(b) + period / 2) % period - period / 2
