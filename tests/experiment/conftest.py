import h5py
import pytest

from gridbot.experiment.protocol import Protocol, Stage


@pytest.fixture
def tiny_protocol() -> Protocol:
    """About 24 robot-seconds over the three stages, checkpoints every 4 s."""
    return Protocol(
        stages=(
            Stage("wall_follow", 10.0, "wall_follow"),
            Stage("explore", 8.0, "explore"),
            Stage("blind", 6.0, "blind", vision=False),
        ),
        checkpoint_every_s=4.0,
        weight_snapshot_every_s=5.0,
        progress_every_s=100.0,
    )


@pytest.fixture
def read_datasets():
    """``read_datasets(path)``: every dataset of an HDF5 recording, by name (for comparing
    two recordings dataset by dataset)."""

    def read(path):
        out = {}
        with h5py.File(path) as f:
            f.visititems(
                lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None
            )
        return out

    return read
