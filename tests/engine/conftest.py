"""Shared fixtures for the engine tests: one ``backend`` fixture over both backends."""

from __future__ import annotations

import pytest


@pytest.fixture(params=["numpy", "numba"])
def backend(request) -> str:
    return request.param
