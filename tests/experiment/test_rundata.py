"""RunData reads everything a run leaves, by name, and the figures come from it."""

import json

import numpy as np
import pytest

from gridbot.errors import ValidationError
from gridbot.experiment.runfolder.layout import TICK_COLUMNS
from gridbot.experiment.runfolder.rundata import RunData


def test_rundata_reads_the_report_config_and_tick_table(finished_run):
    data = RunData(finished_run)
    assert data.report == json.loads((finished_run / "report.json").read_text())
    assert data.seed == 3 and [s.name for s in data.stages] == ["wall_follow", "explore", "blind"]
    assert data.n_ticks == 2400 and data.dt == 0.01
    blind = data.stage("blind")
    assert (blind.start, blind.stop, blind.vision) == (1800, 2400, False)
    traj = data.trajectory("blind")
    assert traj.shape == (600, 3) and np.array_equal(traj[:, 0], data.column("x", "blind"))
    assert np.all((traj[:, 2] >= 0) & (traj[:, 2] < 360))
    assert set(np.unique(data.stage_index)) == {0, 1, 2}
    step = np.hypot(np.diff(traj[:, 0]), np.diff(traj[:, 1])).sum()
    assert step == pytest.approx(data.report["stages"][2]["distance_m"], rel=0.02)
    with pytest.raises(ValidationError, match="did you mean 'odo_v'"):
        data.column("odo_vv")
    assert len(TICK_COLUMNS) == data.table.shape[1]


def test_spikes_by_layer_and_window_match_the_whole(finished_run):
    data = RunData(finished_run)
    t_all, i_all = data.spikes()
    assert np.all(np.diff(t_all) >= 0) and t_all.size > 10_000
    a, b = data.layers["hdc"]
    t, c = data.spikes("hdc", 100, 300)
    sel = (t_all >= 100) & (t_all < 300) & (i_all >= a) & (i_all < b)
    assert np.array_equal(t, t_all[sel]) and np.array_equal(c, i_all[sel] - a)
    assert c.max() < b - a
    per_tick = np.bincount(t - 100, minlength=200)
    assert np.all(per_tick >= 1)  # the HDC bump holds: at least one cell every tick
    with pytest.raises(ValidationError, match="no layer 'hcd'.*'hdc'"):
        data.spikes("hcd")
    # several layers in one pass: the same as one by one
    both = data.spikes_of(["hdc", "bc", None], 100, 300)
    for layer in ("hdc", "bc", None):
        one = data.spikes(layer, 100, 300)
        assert all(np.array_equal(x, y) for x, y in zip(both[layer], one, strict=True))


def test_learned_maps_and_weights(finished_run):
    data = RunData(finished_run)
    fields = data.place_fields()
    assert fields.cells.size == data.report["pc0"] + data.report["pc1"]
    assert np.all(fields.recruit_ticks >= 0) and np.all(fields.recruit_ticks < data.n_ticks)
    pts, recalled = data.border_maps()
    assert recalled.shape == (len(pts), 36) and recalled.dtype == bool
    gp, goals = data.goal_maps()
    assert goals.shape == (len(gp), 4)
    bc, goal = data.recalled_at(pts)  # the PCs' firing once, for both
    assert np.array_equal(bc, recalled)
    assert np.array_equal(goal, data.goal_cells_at(pts))
    ticks = data.weight_ticks("pc_bc")
    assert ticks[-1] == data.n_ticks
    W = data.weights("pc_bc")
    assert W.shape == (500, 36) and np.array_equal(W, data.weights("pc_bc", ticks[-1]))
    with pytest.raises(ValidationError, match="snapshots are at"):
        data.weights("pc_bc", 7)


def test_not_a_run_folder_is_a_clear_error(tmp_path):
    with pytest.raises(ValidationError, match="not a run folder"):
        RunData(tmp_path)


def test_figures_are_redrawn_from_a_run_folder(finished_run, tmp_path):
    from gridbot.experiment.report.figures import FIGURES, all_figures

    paths = all_figures(RunData(finished_run), tmp_path / "figs")
    assert [p.name for p in paths] == list(FIGURES)
    for p in paths:
        assert p.stat().st_size > 10_000
        assert p.read_bytes() == (finished_run / "figures" / p.name).read_bytes(), p.name
