"""The compiled tick must not contract a*b + c into FMA (it would round differently from
numpy and break the bit-identity of the backends). Inspected in a fresh process with an
empty numba cache, because numba cannot show the assembly of cached code."""

from __future__ import annotations

import os
import subprocess
import sys

SCRIPT = """
import re
from gridbot.engine.numba_backend import compile_kernel, tick_kernel
compile_kernel()
asm = "\\n".join(tick_kernel.inspect_asm().values())
print(len(re.findall(r"\\bvf(n?m(add|sub))", asm)), len(re.findall(r"\\bv?(mul|add)[ps]d", asm)))
"""


def test_kernel_has_no_fma(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()  # fmt: skip
    n_fma, n_arith = int(out[0]), int(out[1])
    assert n_arith > 0, "the inspection found no floating-point arithmetic at all"
    assert n_fma == 0
