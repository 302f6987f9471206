"""The sized protocol: stages that end from the network's spikes, sized to the world.

One short run in the default maze with the shipped connectome: the wall-follow ends when
the follower has closed its lap of the enclosing boundary, the explore when no place cell
has been recruited for ``quiet_s``, the blind stage lasts ``s_per_m2`` x the area; the
same run stopped and resumed gives the same recording.
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from gridbot.errors import ValidationError
from gridbot.experiment.loop.execute import END_CHECK_S
from gridbot.experiment.loop.run import Run
from gridbot.experiment.protocol import Protocol, Stage
from gridbot.experiment.sizing import reachable_size, sized_for
from gridbot.world import Maze

CAP_S, QUIET_S = 900.0, 20.0


def _protocol() -> Protocol:
    return Protocol(
        stages=(
            Stage("wall_follow", CAP_S, "wall_follow", until="boundary_lap"),
            Stage("explore", 300.0, "explore", until="no_recruitment", quiet_s=QUIET_S),
            Stage("blind", 10.0, "blind", vision=False, s_per_m2=2.0),
        ),
        checkpoint_every_s=60.0,
        progress_every_s=30.0,
    )


@pytest.fixture(scope="module")
def sized_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sized") / "run"
    rep = Run(out, Maze.default(), _protocol(), seed=12, progress=False).execute()
    return out, rep


def _stages(out):
    with h5py.File(out / "recording.h5") as f:
        return json.loads(f.attrs["stages"])


def test_the_stages_end_from_spikes(sized_run):
    """Each stage ends as its ``until`` reads the network: the follower's lap count (from
    the place and rotation cells' spikes) and the recruitment log (the relays' spikes),
    within the 1 s between two readings; the blind stage scales with the area."""
    from gridbot.experiment.runfolder.rundata import RunData

    out, rep = sized_run
    wf, ex, bl = rep["stages"]
    # the first laps recruit on new ground; the stage ends at the first that does not
    assert wf["ended"] == "boundary_lap" and wf["boundary_laps"] >= 2
    assert 0 < wf["seconds"] < CAP_S
    assert ex["ended"] == "no_recruitment" and bl["ended"] == "time"
    area = reachable_size(Maze.default())[0]
    assert bl["seconds"] == round(2.0 * area)  # 34 s: s_per_m2 x area, above seconds
    data = RunData(out)
    spans = {s.name: s for s in data.stages}
    assert [s["ticks"] for s in _stages(out)] == [s.stop - s.start for s in data.stages]
    assert data.n_ticks == spans["blind"].stop  # the stages moved up: no gap, no overlap
    ticks = np.array([e[0] for e in data.brain.recruitment.events])
    e = spans["explore"]
    inside = ticks[(ticks >= e.start) & (ticks < e.stop)]
    last = inside.max() if inside.size else e.start
    quiet, step = round(QUIET_S / data.dt), round(END_CHECK_S / data.dt)
    assert quiet <= e.stop - last < quiet + step  # ended on the first reading after quiet_s
    assert e.stop - e.start < round(300.0 / data.dt)  # before its cap


def test_a_stopped_sized_run_resumes_to_the_same_run(sized_run, tmp_path):
    """Stopped in the explore stage (after the wall-follow ended from spikes, before the
    last checkpoint was written after it), resumed: the same stages, spikes and report."""
    out, rep = sized_run
    wf_ticks = _stages(out)[0]["ticks"]
    stop = wf_ticks + 700  # inside explore
    b = Run(tmp_path / "b", Maze.default(), _protocol(), seed=12, progress=False,
            stop_after_ticks=stop)  # fmt: skip
    assert b.execute()["status"] == "interrupted"
    rep_b = Run.resume(tmp_path / "b", progress=False).execute()
    assert _stages(tmp_path / "b") == _stages(out)
    with h5py.File(out / "recording.h5") as f, h5py.File(tmp_path / "b" / "recording.h5") as g:
        for key in ("spikes/tick", "spikes/index", "tick"):
            assert np.array_equal(f[key][:], g[key][:]), key
    skip = {"wall_seconds", "real_time_factor"}
    assert {k: v for k, v in rep.items() if k not in skip} == {
        k: v for k, v in rep_b.items() if k not in skip
    }


def test_the_sized_preset_follows_the_world():
    """``Protocol.sized()``: the paper's floors in the default maze, longer caps in a
    larger world (1 min per metre of outline, 30 s per m²), resolved once for good."""
    sized = Protocol.named("sized")
    assert [s.until for s in sized.stages] == ["boundary_lap", "no_recruitment", "time"]
    small = sized_for(sized, Maze.default())
    assert [s.seconds for s in small.stages][1:] == [1800.0, 1800.0]
    area, outline = reachable_size(Maze.default())
    assert small.stages[0].seconds == max(1800.0, round(60 * outline))
    grid = np.ones((240, 240), bool)
    grid[4:236, 4:236] = False  # an 11.6 m square room: 134 m², 46 m of outline
    room = Maze.from_grid(grid, 0.05, (0.0, 0.0))
    big = sized_for(sized, room)
    area, outline = reachable_size(room)
    assert [s.seconds for s in big.stages] == [
        max(1800.0, round(60 * outline)),
        round(30 * area),
        round(30 * area),
    ]
    assert sized_for(big, room) == big
    assert sized_for(Protocol.paper(), room) == Protocol.paper()
    # the paper's protocol records its stages as before (the new fields at their defaults)
    assert "until" not in Protocol.paper().to_dict()["stages"][0]
    assert Protocol.from_dict(big.to_dict()) == big


def test_batches_of_sized_runs_run_one_by_one(tmp_path):
    """A batch whose stages end from spikes runs each robot on its own (a batch steps its
    robots through the same stages): their stages differ, each as it would alone."""
    from gridbot.experiment.loop.execute import execute_runs

    p = Protocol(stages=(Stage("wall_follow", 40.0, "wall_follow"),
                         Stage("explore", 120.0, "explore", until="no_recruitment",
                               quiet_s=8.0)))  # fmt: skip
    runs = [Run(tmp_path / f"s{n}", Maze.default(), p, seed=n, progress=False) for n in (3, 4)]
    reps = execute_runs(runs, progress=False)
    alone = Run(tmp_path / "alone", Maze.default(), p, seed=4, progress=False).execute()
    assert all(r["status"] == "complete" for r in reps)
    assert reps[1]["stages"] == alone["stages"]
    assert [r["stages"][1]["ended"] for r in reps] == ["no_recruitment"] * 2
    assert reps[0]["stages"][1]["seconds"] != reps[1]["stages"][1]["seconds"]


@pytest.mark.parametrize(
    "stage, message",
    [
        ({"strategy": "explore", "until": "boundary_lap"}, "boundary_lap ends a wall_follow"),
        ({"until": "lap"}, "until must be one of"),
        ({"until": "no_recruitment", "quiet_s": 0}, "quiet_s must be > 0"),
        ({"s_per_m2": -1}, "s_per_m2 must be >= 0"),
        ({"s_per_m": "long"}, "s_per_m must be a number"),
    ],
)
def test_bad_stage_ends_are_refused(stage, message):
    doc = {"stages": [{"name": "a", "seconds": 60, "strategy": "wall_follow", **stage}]}
    with pytest.raises((ValidationError, TypeError)) as exc:
        Protocol.from_dict(doc, where="run.yaml: protocol")
    assert message in str(exc.value) and "run.yaml: protocol" in str(exc.value)


def test_the_command_line_names_the_sized_preset():
    """``gridbot run --protocol sized`` runs the preset (resolved for the world by the
    run); ``--protocol paper`` is the default's."""
    import argparse

    from gridbot.experiment.cli import add_arguments, protocol_and_config

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    protocol, _ = protocol_and_config(parser.parse_args(["--protocol", "sized"]))
    assert protocol == Protocol.sized() and protocol.ends_from_spikes
    protocol, _ = protocol_and_config(parser.parse_args([]))
    assert protocol == Protocol.paper() and not protocol.ends_from_spikes
