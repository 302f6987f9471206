"""Reading and writing a run's checkpoint (``checkpoint.pkl`` in the run folder).

One place knows the file: :class:`~gridbot.experiment.run.Run` writes it every few
robot-minutes and at the end; ``Run.resume`` and :class:`~gridbot.experiment.rundata.
RunData` read it. Writes are atomic (a temporary file, then ``os.replace``).
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

from gridbot.errors import ValidationError

CHECKPOINT = "checkpoint.pkl"
#: 2: the world's fault wrappers are one stack built per run, checkpointed with it
VERSION = 2


def write(out: Path, state: dict[str, Any]) -> None:
    """Write ``state`` (plus the version) as ``out / CHECKPOINT``, atomically."""
    tmp = out / (CHECKPOINT + ".tmp")
    with open(tmp, "wb") as fh:
        pickle.dump({"version": VERSION, **state}, fh, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, out / CHECKPOINT)


def read(out: Path, what: str = "--resume") -> dict[str, Any]:
    """The checkpoint of the run folder ``out``; ``what`` names the caller in errors."""
    ck = Path(out) / CHECKPOINT
    if not ck.exists():
        raise ValidationError(
            f"{what} {out}: no {CHECKPOINT} in that folder; start a new run instead"
        )
    with open(ck, "rb") as fh:
        state = pickle.load(fh)
    if state.get("version") != VERSION:
        raise ValidationError(
            f"{ck}: checkpoint version {state.get('version')} is not supported by this "
            f"Gridbot (it reads version {VERSION}); re-run with the version that wrote it"
        )
    return state
