"""numba's cache keyed by the package's own source (set on ``import gridbot``).

numba keys a cached function by its own file: a compiled function that calls one
defined in another file is cached with that callee linked in and is not recompiled when
only the callee's file changes (docs/performance.md, *A stale cache*). A changed engine
or connectome kernel could then run as it was, silently, or crash on a changed layout.
``make`` keys ``NUMBA_CACHE_DIR`` by a digest of ``src/``; this does the same for every
other way in (``gridbot`` on the command line, ``import gridbot``): unless
``NUMBA_CACHE_DIR`` is set, the cache lives in ``$XDG_CACHE_HOME/gridbot/numba/<stamp>``
(``~/.cache`` by default), the stamp a digest of every module's path, size and
modification time, so any edit compiles afresh. The newest :data:`KEEP` caches are
kept, older ones removed (each holds only numba's compiled files, ~7 MB).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path

#: caches kept in the cache root (the newest by modification time)
KEEP = 8


def source_stamp(root: Path) -> str:
    """12 hex digits over the relative path, size and modification time of every ``.py``
    file under ``root`` (a stat per file: cheap enough for ``import gridbot``)."""
    h = hashlib.sha1()
    for p in sorted(root.rglob("*.py")):
        st = p.stat()
        h.update(f"{p.relative_to(root).as_posix()}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:12]


def use_source_keyed_cache(root: Path | None = None, env=os.environ) -> str | None:
    """Point numba's cache at the directory of this source's stamp, unless
    ``NUMBA_CACHE_DIR`` is set already (then None: the caller's choice stands)."""
    if env.get("NUMBA_CACHE_DIR"):
        return None
    root = Path(__file__).resolve().parent if root is None else Path(root)
    base = Path(env.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gridbot" / "numba"
    path = base / source_stamp(root)
    env["NUMBA_CACHE_DIR"] = str(path)
    if "numba" in sys.modules:  # numba read its config already: tell it too
        sys.modules["numba"].config.CACHE_DIR = str(path)
    _prune(base, path)
    return str(path)


def _prune(base: Path, current: Path) -> None:
    """Remove all but the newest :data:`KEEP` caches (the current one always stays)."""
    try:
        dirs = [d for d in base.iterdir() if d.is_dir() and d != current]
    except OSError:
        return
    dirs.sort(key=lambda d: d.stat().st_mtime, reverse=True)
    for d in dirs[KEEP - 1 :]:
        shutil.rmtree(d, ignore_errors=True)
