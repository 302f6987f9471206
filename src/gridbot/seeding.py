"""Seeds: every random stream is derived from one run seed.

``derive(run_seed, "world", "odometry")`` always gives the same generator for the same
names, independent of the order in which streams are created. No global ``np.random``.
"""

from __future__ import annotations

import hashlib

import numpy as np


def _name_key(names: tuple[str, ...]) -> list[int]:
    digest = hashlib.sha256("/".join(names).encode()).digest()
    return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4)]


def seed_sequence(run_seed: int, *names: str) -> np.random.SeedSequence:
    """A :class:`numpy.random.SeedSequence` for the stream called ``names``."""
    if not isinstance(run_seed, int | np.integer) or run_seed < 0:
        from gridbot.errors import ValidationError

        raise ValidationError(f"seed: must be a non-negative integer (got {run_seed!r})")
    return np.random.SeedSequence([int(run_seed), *_name_key(names)])


def derive(run_seed: int, *names: str) -> np.random.Generator:
    """A fresh :class:`numpy.random.Generator` for the stream called ``names``."""
    return np.random.Generator(np.random.PCG64(seed_sequence(run_seed, *names)))


def derive_int(run_seed: int, *names: str) -> int:
    """A 32-bit integer seed for libraries that want an int (e.g. Gymnasium)."""
    return int(seed_sequence(run_seed, *names).generate_state(1)[0])
