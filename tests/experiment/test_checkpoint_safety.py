"""A checkpoint is data only: crafted files cannot run code or crash the loader; every
failure is a ValidationError naming the file."""

import io
import json
import pickle
import shutil

import numpy as np
import pytest

from gridbot.errors import ValidationError
from gridbot.experiment.loop.run import Run
from gridbot.experiment.runfolder import checkpoint


@pytest.fixture
def run_copy(finished_run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(finished_run, out)
    return out


def _rewrite(out, mutate):
    """Load the checkpoint's raw parts, let ``mutate(meta, arrays)`` change them, save."""
    with np.load(out / checkpoint.CHECKPOINT, allow_pickle=False) as z:
        files = {k: z[k] for k in z.files}
    meta = json.loads(bytes(files.pop("meta")).decode())
    mutate(meta, files)
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), np.uint8), **files)
    (out / checkpoint.CHECKPOINT).write_bytes(buf.getvalue())


def test_a_checkpoint_round_trips_exactly(run_copy):
    state = checkpoint.read(run_copy)
    checkpoint.write(run_copy, state, name="again.npz")
    again = checkpoint.read(run_copy, name="again.npz")
    a, b = [], []
    assert checkpoint._encode(state, a, checkpoint._classes()) == checkpoint._encode(
        again, b, checkpoint._classes()
    )
    assert len(a) == len(b) > 10 and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert Run.resume(run_copy, progress=False).tick == state["tick"]


PWNED = "/tmp/gridbot-checkpoint-pwned"


class _Boom:
    """Unpickling this creates a file: the proof that a loader ran code."""

    def __reduce__(self):
        return (open, (PWNED, "w"))


@pytest.mark.parametrize("craft, message", [
    ("pickle", "not a readable Gridbot checkpoint"),
    ("object-array", "not a readable Gridbot checkpoint"),
    ("class", "not one of the state classes"),
    ("nan", "NaN or infinite"),
    ("dtype", "not plain data"),
    ("version", "version 2 is not supported"),
    ("garbage", "not a readable Gridbot checkpoint"),
])  # fmt: skip
def test_crafted_checkpoints_are_refused(run_copy, craft, message):
    import os

    if os.path.exists(PWNED):
        os.remove(PWNED)
    path = run_copy / checkpoint.CHECKPOINT
    if craft == "pickle":
        path.write_bytes(pickle.dumps(_Boom()))
    elif craft == "garbage":
        path.write_bytes(b"PK\x03\x04" + bytes(range(256)) * 8)
    elif craft == "object-array":
        np.savez(path, meta=np.array([_Boom()], dtype=object))
    elif craft == "class":
        _rewrite(run_copy, lambda m, f: m["state"].update(
            counters={"__dataclass__": "Popen", "fields": {"args": "touch /tmp/x"}}))  # fmt: skip
    elif craft == "nan":

        def poison(m, f):
            node = m["state"]["agent"]["brain"]["fields"]["sim"]["fields"]["W"]
            w = node["values"] if "__sparse__" in node else node["__array__"]  # v4: sparse
            f[f"a{w}"] = f[f"a{w}"].copy()
            f[f"a{w}"][0] = np.nan

        _rewrite(run_copy, poison)
    elif craft == "dtype":
        _rewrite(run_copy, lambda m, f: f.update(a0=np.array(["x"])))
    elif craft == "version":
        _rewrite(run_copy, lambda m, f: m.update(version=2))
    with pytest.raises(ValidationError, match=message):
        Run.resume(run_copy, progress=False)
    assert not os.path.exists(PWNED)


def test_a_checkpoint_from_another_config_is_refused(run_copy):
    (run_copy / "config.yaml").write_text((run_copy / "config.yaml").read_text() + "\n# edited\n")
    with pytest.raises(ValidationError, match="does not belong"):
        Run.resume(run_copy, progress=False)


def test_an_old_pickle_checkpoint_is_not_loaded(run_copy):
    (run_copy / checkpoint.CHECKPOINT).unlink()
    (run_copy / "checkpoint.pkl").write_bytes(pickle.dumps(_Boom()))
    with pytest.raises(ValidationError, match="is a pickle"):
        Run.resume(run_copy, progress=False)


def test_large_mostly_zero_arrays_are_stored_sparsely_and_read_back():
    """A pool of place cells costs what it has learned on disk too: an array of at least
    ``SPARSE_MIN`` entries, at most a quarter non-zero, is written as its non-zero
    positions (and values); a sparse node whose positions fall outside its shape is
    refused."""
    rng = np.random.default_rng(0)
    w = np.zeros((300, 10000))
    w[rng.integers(0, 300, 500), rng.integers(0, 101, 500)] = rng.random(500)
    exists = w != 0
    dense_small = rng.random(100)
    state = {"w": w, "exists": exists, "small": dense_small, "full": np.ones(1 << 16)}
    arrays: list = []
    skel = checkpoint._encode(state, arrays, {})
    assert "__sparse__" in skel["w"] and "__sparse__" in skel["exists"]
    assert "__array__" in skel["small"] and "__array__" in skel["full"]  # dense as before
    assert "values" not in skel["exists"]  # a bool array needs its positions only
    files = {f"a{i}": a for i, a in enumerate(arrays)}
    back = checkpoint._decode(skel, files, {}, "f", "state")
    for k, v in state.items():
        np.testing.assert_array_equal(back[k], v)
        assert back[k].dtype == v.dtype
    assert sum(a.nbytes for a in arrays) < w.nbytes / 20
    bad = dict(skel["w"], __sparse__=[300, 10])  # positions past the shape
    with pytest.raises(ValidationError, match="positions out of range"):
        checkpoint._decode(bad, files, {}, "f", "state")


def test_a_version_3_checkpoint_is_still_read(run_copy, monkeypatch):
    """Version 3 wrote every array dense; this Gridbot reads it to the same state."""
    state = checkpoint.read(run_copy)
    with monkeypatch.context() as m:  # a version-3 writer: never sparse
        m.setattr(checkpoint, "SPARSE_MIN", 1 << 62)
        m.setattr(checkpoint, "VERSION", 3)
        checkpoint.write(run_copy, state, name="v3.npz")
    with np.load(run_copy / "v3.npz") as z:
        assert json.loads(bytes(z["meta"]).decode())["version"] == 3
        assert "__sparse__" not in bytes(z["meta"]).decode()
    old = checkpoint.read(run_copy, name="v3.npz")
    a, b = [], []
    assert checkpoint._encode(old, a, checkpoint._classes()) == checkpoint._encode(
        state, b, checkpoint._classes())  # fmt: skip
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert "__sparse__" in json.dumps(checkpoint._encode(state, [], checkpoint._classes()))
