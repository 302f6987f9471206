"""The library's front door: ``import gridbot`` is light, the README example runs,
``gridbot.run`` takes what it documents, and Gymnasium finds the environment."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _python(code: str, cwd: Path | None = None, timeout: float = 600) -> str:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)  # fmt: skip
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_import_gridbot_is_light():
    out = _python(
        "import sys, gridbot\n"
        "print(sorted(m for m in ('mujoco', 'numba', 'matplotlib', 'h5py', 'scipy')"
        " if m in sys.modules))\n"
        "print(gridbot.Protocol.__name__, gridbot.ConnectomeConfig.__name__)\n"
        "print(sorted(m for m in ('mujoco', 'numba', 'matplotlib') if m in sys.modules))"
    )
    assert out.splitlines() == ["[]", "Protocol ConnectomeConfig", "[]"]


def test_gymnasium_make_after_import_gridbot_in_a_fresh_interpreter():
    out = _python(
        "import gridbot\n"
        "import gymnasium as gym\n"
        "gym.register_envs(gridbot)\n"
        "env = gym.make('GridbotMaze-v0')\n"
        "obs, info = env.reset(seed=3)\n"
        "obs, reward, term, trunc, info = env.step([0.2, 0.0])\n"
        "print(obs['scan'].shape, info['tick'])\n"
        "env.close()"
    )
    assert out.strip() == "(64,) 1"


def test_readme_example_runs(tmp_path):
    """The README's Python example, verbatim, in a fresh interpreter (a quick run)."""
    text = README.read_text()
    block = re.search(r"## Python\n.*?```python\n(.*?)```", text, re.S)
    assert block, "README.md has no ## Python section with a python code block"
    code = block.group(1)
    assert len(code.strip().splitlines()) <= 5
    out = _python(code + "\nprint('folder', result.out)\n", cwd=tmp_path)
    folder = tmp_path / out.strip().splitlines()[-1].split(" ", 1)[1]
    assert (folder / "report.json").exists() and (folder / "figures" / "border_maps.png").exists()
    assert (tmp_path / "runs" / "latest").resolve() == folder.resolve()


def test_run_takes_a_connectome_or_config_and_refuses_a_used_folder(tmp_path):
    import gridbot
    from gridbot.errors import ConfigTypeError, ValidationError

    tiny = gridbot.Protocol(stages=(gridbot.Stage("wall_follow", 2.0, "wall_follow"),))
    cfg = gridbot.ConnectomeConfig.from_dict({"place": {"n_cells": 120}})
    result = gridbot.run(None, cfg, protocol=tiny, seed=4, out=tmp_path / "a")
    assert result.out == tmp_path / "a" and result.report["seed"] == 4
    assert result.report["pc0"] + result.report["pc1"] + result.report["pc_unused"] == 120
    before = sorted((p.name, p.stat().st_mtime_ns) for p in result.out.iterdir())
    with pytest.raises(ValidationError, match="holds a finished run.*force"):
        gridbot.run(brain=gridbot.Connectome(cfg), protocol=tiny, out=tmp_path / "a")
    assert sorted((p.name, p.stat().st_mtime_ns) for p in result.out.iterdir()) == before
    again = gridbot.run(brain=gridbot.Connectome(cfg), protocol=tiny, out=tmp_path / "a",
                        force=True, seed=5)  # fmt: skip
    assert again.report["seed"] == 5 and again.report["pc_unused"] <= 120
    assert gridbot.load(tmp_path / "a").report == again.report
    with pytest.raises(ValidationError, match="did you mean 'quick'"):
        gridbot.run(protocol="quik", out=tmp_path / "b")
    with pytest.raises(ConfigTypeError, match="brain must be a Connectome"):
        gridbot.run(brain=42, out=tmp_path / "b")
    assert not (tmp_path / "b").exists()  # a refused run leaves nothing behind
