"""numba's cache keyed by the package's source (``gridbot._numba_cache``): an edit to any
module gives a new cache directory, a set ``NUMBA_CACHE_DIR`` is left alone, and old
caches are pruned."""

import os
import subprocess
import sys

from gridbot import _numba_cache as nc


def test_an_edit_anywhere_gives_a_new_cache_and_a_set_dir_stands(tmp_path):
    src = tmp_path / "src"
    (src / "engine").mkdir(parents=True)
    (src / "a.py").write_text("x = 1\n")
    (src / "engine" / "b.py").write_text("y = 2\n")
    env = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    first = nc.use_source_keyed_cache(src, env)
    assert first == env["NUMBA_CACHE_DIR"] and first.startswith(str(tmp_path / "cache"))
    assert nc.use_source_keyed_cache(src, dict(env)) is None  # set already: it stands
    again = {"XDG_CACHE_HOME": env["XDG_CACHE_HOME"]}
    assert nc.use_source_keyed_cache(src, again) == first  # same source, same cache
    (src / "engine" / "b.py").write_text("y = 3\n")  # a callee's file changes
    os.utime(src / "engine" / "b.py", ns=(1, 2))
    edited = {"XDG_CACHE_HOME": env["XDG_CACHE_HOME"]}
    assert nc.use_source_keyed_cache(src, edited) != first


def test_old_caches_are_pruned_to_the_newest(tmp_path):
    base = tmp_path / "cache" / "gridbot" / "numba"
    for k in range(nc.KEEP + 3):
        d = base / f"old{k:02d}"
        d.mkdir(parents=True)
        os.utime(d, (1000 + k, 1000 + k))
    src = tmp_path / "src"
    src.mkdir()
    (src / "a.py").write_text("x = 1\n")
    path = nc.use_source_keyed_cache(src, {"XDG_CACHE_HOME": str(tmp_path / "cache")})
    left = sorted(d.name for d in base.iterdir())  # numba makes the current one on use
    assert os.path.dirname(path) == str(base) and len(left) == nc.KEEP - 1
    assert left == [f"old{k:02d}" for k in range(4, nc.KEEP + 3)]  # the oldest went


def test_import_gridbot_keys_the_cache_unless_told(tmp_path):
    code = "import os, gridbot; print(os.environ['NUMBA_CACHE_DIR'])"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip().startswith(str(tmp_path / "gridbot"))
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == str(tmp_path / "mine")
