"""A run folder written by an older Gridbot stays readable: its report, its recording and
its learned network, restored into the layout it ran (RunData's legacy flags).

``tests/data/run_7ba7757`` is a frozen 14-second run (40 place cells) written by commit
7ba7757, before the 35 m gate module and the single-tree token chain changed the
network's layout. It must never be regenerated: it is the older folder.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from gridbot.experiment.runfolder.rundata import RunData

FROZEN = Path(__file__).parent.parent / "data" / "run_7ba7757"


def test_a_folder_of_before_the_gate_restores_its_brain(tmp_path):
    out = tmp_path / "run"
    shutil.copytree(FROZEN, out)  # read-only use, but RunData may cache beside it
    data = RunData(out)
    rep = json.loads((out / "report.json").read_text())
    cfg = data.connectome_config
    assert cfg.place.gate_layer is None and cfg.place.token_port is True
    assert len(cfg.grid.spacings) == 4  # the four modules it ran
    types = data.pc_types
    assert int((types == 0).sum()) == rep["pc0"] and int((types == 1).sum()) == rep["pc1"]
    assert rep["pc0"] + rep["pc1"] > 0
    t, i = data.spikes("pc")
    assert t.size > 0 and i.max() < cfg.place.pool
    # the learned network answers: its place cells fire where they were learned
    fields = data.place_fields()
    assert fields.cells.size == rep["pc0"] + rep["pc1"]
    pts, recalled = data.border_maps()
    assert recalled.shape[0] == len(pts) and np.isfinite(data.weights("pc_bc")).all()
