"""Shared helpers: a default connectome and synthetic-input runners (no MuJoCo)."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.connectome import Brain, Connectome

N_RAYS = 64
BLIND = np.full(N_RAYS, np.nan)
NO_COLOUR = np.full(N_RAYS, -1)


@pytest.fixture(scope="session")
def conn() -> Connectome:
    return Connectome()


@pytest.fixture()
def brain(conn) -> Brain:
    return Brain(conn, backend="numba", seed=0)


def run_odometry(brain: Brain, vs, ws) -> None:
    """Drive ``brain`` blind with exact odometry."""
    zero = np.zeros(brain.n_sdc)
    for v, w in zip(vs, ws, strict=True):
        brain.step(BLIND, NO_COLOUR, (v, w), zero, 0.0)


@pytest.fixture()
def drive():
    """The ``run_odometry`` helper, as a fixture (test files are not a package)."""
    return run_odometry
