"""The connectome before the coarse GC module, for tests designed around its fields.

A module with a name unique among the test directories (see ``tests/engine/engine_nets.py``).
"""

from __future__ import annotations

#: the paper's three GC layers with equal weights and exact-match fields (small
#: single-blob fields), untyped recruitment
EXACT = {"grid": {"spacings": [0.25, 0.7, 1.0]},
         "place": {"layer_weights": None, "pc0_fraction": 0.95, "pc1_fraction": 0.85,
                   "border_recruit_in_pc1": False, "general_recruit_in_pc0": False}}  # fmt: skip


def exact_config(**sections: dict) -> dict:
    """``EXACT`` with ``sections`` merged in (``place={"n_cells": 2000}``, ...)."""
    out = {k: dict(v) for k, v in EXACT.items()}
    for k, v in sections.items():
        out.setdefault(k, {}).update(v)
    return out
