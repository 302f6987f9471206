"""A run's checkpoint, as data only: ``checkpoint.npz``, safe to load from anyone.

One place knows the file: :class:`~gridbot.experiment.loop.run.Run` writes it every few
robot-minutes and at the end; ``Run.resume`` and :class:`~gridbot.experiment.runfolder.rundata.
RunData` read it. The state (nested dicts, lists, tuples, numbers, numpy arrays and a
few known dataclasses) is written as a JSON skeleton plus the arrays in an ``.npz``
read with ``allow_pickle=False``: loading runs no code, whatever the file holds. On load
every array's dtype is checked against a short list of plain types, every float must be
finite (but for the camera's last frame, where NaN and inf are readings), the dataclasses
named must be the known ones, and the file must belong to the folder's ``config.yaml``
and ``world.yaml`` (their SHA-256). Anything else is a :class:`ValidationError` that
names the file and what is wrong. Writes are atomic (a temporary file, then
``os.replace``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from gridbot.errors import ValidationError

CHECKPOINT = "checkpoint.npz"
#: 4: large, mostly-zero arrays stored sparsely (a pool of place cells costs what it has
#: learned, on disk too); 3: data only (npz + JSON), checked on load, still read; 2 was a
#: pickle (no longer read)
VERSION = 4
READS = (3, 4)
#: an array of at least this many entries with at most a quarter of them non-zero is
#: written as its non-zero positions (and values)
SPARSE_MIN = 1 << 16
_SAFE_DTYPES = {np.dtype(t) for t in ("bool", "uint8", "int32", "int64", "float32", "float64")}
#: key paths whose arrays hold readings that may be NaN or inf
_NONFINITE_OK = ("frame",)


def _classes() -> dict[str, type]:
    """The dataclasses a checkpoint may hold, by name (nothing else is rebuilt)."""
    from gridbot.connectome.brain import BrainState, Recruitment
    from gridbot.connectome.encode import EncoderStats
    from gridbot.engine.simulator import SimState
    from gridbot.experiment.scoring.tallies import Counters

    return {c.__name__: c for c in (SimState, BrainState, EncoderStats, Recruitment, Counters)}


def config_hash(out: Path) -> str:
    """SHA-256 of the folder's ``config.yaml`` and ``world.yaml``."""
    h = hashlib.sha256()
    for name in ("config.yaml", "world.yaml"):
        h.update((Path(out) / name).read_bytes())
    return h.hexdigest()


def _encode(obj: Any, arrays: list, classes: dict) -> Any:
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    if isinstance(obj, np.ndarray):
        if obj.size >= SPARSE_MIN and obj.dtype.kind in "bif":
            flat = np.ravel(obj)
            idx = np.flatnonzero(flat)
            if 4 * idx.size <= flat.size:
                node = {"__sparse__": [int(n) for n in obj.shape], "dtype": str(obj.dtype)}
                arrays.append(idx.astype(np.int64))
                node["index"] = len(arrays) - 1
                if obj.dtype != np.bool_:
                    arrays.append(np.ascontiguousarray(flat[idx]))
                    node["values"] = len(arrays) - 1
                return node
        arrays.append(np.ascontiguousarray(obj))
        return {"__array__": len(arrays) - 1}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, tuple):
        return {"__tuple__": [_encode(v, arrays, classes) for v in obj]}
    if isinstance(obj, list):
        return [_encode(v, arrays, classes) for v in obj]
    if isinstance(obj, dict):
        if all(isinstance(k, str) and not k.startswith("__") for k in obj):
            return {k: _encode(v, arrays, classes) for k, v in obj.items()}
        return {"__items__": [[_encode(k, arrays, classes), _encode(v, arrays, classes)]
                              for k, v in obj.items()]}  # fmt: skip
    if dataclasses.is_dataclass(obj) and type(obj).__name__ in classes:
        fields = {f.name: _encode(getattr(obj, f.name), arrays, classes)
                  for f in dataclasses.fields(obj)}  # fmt: skip
        return {"__dataclass__": type(obj).__name__, "fields": fields}
    raise TypeError(f"checkpoint: cannot store a {type(obj).__name__}")


def _decode(obj: Any, arrays: dict, classes: dict, where: str, path: str) -> Any:
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    if isinstance(obj, list):
        return [_decode(v, arrays, classes, where, f"{path}[{i}]") for i, v in enumerate(obj)]
    if not isinstance(obj, dict):
        raise ValidationError(f"{where}: unexpected {type(obj).__name__} at {path}")
    if "__array__" in obj:
        key = f"a{obj['__array__']}"
        if key not in arrays:
            raise ValidationError(f"{where}: array {key} (at {path}) is missing")
        a = arrays[key]
        if a.dtype not in _SAFE_DTYPES:
            raise ValidationError(f"{where}: array at {path} has dtype {a.dtype}, not plain data")
        readings = any(p in path for p in _NONFINITE_OK)
        if a.dtype.kind == "f" and not readings and not np.isfinite(a).all():
            raise ValidationError(f"{where}: array at {path} holds NaN or infinite values")
        return a
    if "__sparse__" in obj:
        return _decode_sparse(obj, arrays, where, path)
    if "__tuple__" in obj:
        return tuple(_decode(v, arrays, classes, where, f"{path}[{i}]")
                     for i, v in enumerate(obj["__tuple__"]))  # fmt: skip
    if "__items__" in obj:
        return {_decode(k, arrays, classes, where, path): _decode(v, arrays, classes, where,
                                                                  f"{path}[{k!r}]")
                for k, v in obj["__items__"]}  # fmt: skip
    if "__dataclass__" in obj:
        name = obj["__dataclass__"]
        if name not in classes:
            raise ValidationError(
                f"{where}: {path} names {name!r}, not one of the state classes "
                f"{sorted(classes)}; the file was not written by Gridbot"
            )
        cls, fields = classes[name], obj.get("fields", {})
        names = {f.name for f in dataclasses.fields(cls)}
        # a field added since the file was written takes its default; none may be unknown
        required = {f.name for f in dataclasses.fields(cls)
                    if f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING}  # fmt: skip
        if not isinstance(fields, dict) or not required <= set(fields) <= names:
            raise ValidationError(f"{where}: {path} ({name}) has fields {sorted(fields)}")
        return cls(**{k: _decode(v, arrays, classes, where, f"{path}.{k}")
                      for k, v in fields.items()})  # fmt: skip
    if any(k.startswith("__") for k in obj):
        raise ValidationError(f"{where}: unknown tag at {path}: {sorted(obj)}")
    return {k: _decode(v, arrays, classes, where, f"{path}.{k}") for k, v in obj.items()}


def _decode_sparse(obj: dict, arrays: dict, where: str, path: str) -> np.ndarray:
    """A sparsely stored array (``_encode``), checked like a dense one."""
    shape, dtype = obj.get("__sparse__"), obj.get("dtype")
    if (not isinstance(shape, list) or not all(isinstance(n, int) and n >= 0 for n in shape)
            or dtype not in {str(t) for t in _SAFE_DTYPES}):  # fmt: skip
        raise ValidationError(f"{where}: sparse array at {path}: bad shape or dtype")
    size = int(np.prod(shape, dtype=np.int64))
    idx = _decode({"__array__": obj.get("index")}, arrays, {}, where, path)
    if (
        idx.dtype != np.int64
        or idx.ndim != 1
        or (idx.size and (idx.min() < 0 or idx.max() >= size))
    ):
        raise ValidationError(f"{where}: sparse array at {path}: positions out of range")
    out = np.zeros(size, np.dtype(dtype))
    if out.dtype == np.bool_:
        out[idx] = True
    else:
        vals = _decode({"__array__": obj.get("values")}, arrays, {}, where, path)
        if vals.shape != idx.shape or vals.dtype != out.dtype:
            raise ValidationError(f"{where}: sparse array at {path}: values do not match")
        out[idx] = vals
    return out.reshape(shape)


def write(out: Path, state: dict[str, Any], name: str = CHECKPOINT) -> Path:
    """Write ``state`` as ``out / name``, atomically; returns the path."""
    arrays: list = []
    skeleton = _encode(state, arrays, _classes())
    meta = {"version": VERSION, "config_sha256": config_hash(out), "state": skeleton}
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), np.uint8),
             **{f"a{i}": a for i, a in enumerate(arrays)})  # fmt: skip
    path = Path(out) / name
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(buf.getvalue())
    os.replace(tmp, path)
    return path


def read(out: Path, what: str = "--resume", name: str = CHECKPOINT) -> dict[str, Any]:
    """The checkpoint of the run folder ``out``, checked (see the module docstring);
    ``what`` names the caller in errors."""
    out = Path(out)
    path = out / name
    if not path.exists():
        old = out / "checkpoint.pkl"
        if old.exists():
            raise ValidationError(
                f"{what} {out}: its checkpoint is a pickle (checkpoint.pkl, Gridbot before "
                f"data-only checkpoints), which is not loaded: it could run code; re-run"
            )
        raise ValidationError(f"{what} {out}: no {name} in that folder; start a new run instead")
    try:
        with np.load(path, allow_pickle=False) as z:
            files = {k: z[k] for k in z.files}
        meta = json.loads(bytes(files.pop("meta")).decode())
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        raise ValidationError(f"{path}: not a readable Gridbot checkpoint ({exc})") from None
    if not isinstance(meta, dict) or meta.get("version") not in READS:
        version = meta.get("version") if isinstance(meta, dict) else None
        raise ValidationError(
            f"{path}: checkpoint version {version} is not supported by this Gridbot (it "
            f"reads versions {list(READS)}); re-run with the version that wrote it"
        )
    if meta.get("config_sha256") != config_hash(out):
        raise ValidationError(
            f"{path}: the checkpoint does not belong to this folder's config.yaml and "
            f"world.yaml (they were changed); restore them or start a new run"
        )
    state = _decode(meta.get("state"), files, _classes(), str(path), "state")
    if not isinstance(state, dict):
        raise ValidationError(f"{path}: the state is not a mapping")
    return state
