"""The compiled closed loop gives the run the Python reference loop gives: the same
report (but for wall-clock fields) and the same recording, dataset by dataset."""

import dataclasses

import numpy as np
import pytest

from gridbot.experiment.loop.run import Run
from gridbot.experiment.protocol import OdometryNoise, Protocol, Stage
from gridbot.world import Maze

TIMING = ("wall_seconds", "real_time_factor")


def _both(tmp_path, protocol, seed=2):
    reps = {}
    for loop in ("python", "compiled"):
        p = dataclasses.replace(protocol, loop=loop)
        reps[loop] = Run(tmp_path / loop, Maze.default(), p, seed, progress=False).execute()
        for k in TIMING:
            reps[loop].pop(k)
    return reps


STAGES = (
    Stage("wall_follow", 4.0, "wall_follow"),
    Stage("explore", 3.0, "explore"),
    Stage("blind", 3.0, "blind", vision=False),
)


@pytest.mark.parametrize(
    "protocol",
    [
        Protocol(stages=STAGES, checkpoint_every_s=3.0, weight_snapshot_every_s=2.5),
        Protocol(  # odometry noise (draws in the loop), a dead half of the view, a 30 Hz
            # camera and its frames recorded
            stages=(dataclasses.replace(STAGES[0], dead_sectors=((0.0, 29.0),)), *STAGES[1:]),
            odometry=OdometryNoise("gaussian", 0.02, 0.02),
            checkpoint_every_s=3.0,
            camera_hz=30.0,
            record_scan=True,
        ),
        Protocol(
            stages=STAGES,
            odometry=OdometryNoise("wheel"),
            checkpoint_every_s=3.0,
            depth_noise="d435",
            record_scan=True,
        ),  # fmt: skip
    ],
    ids=["default", "noise+dead-fov+30Hz+scans", "wheel+depth-noise+scans"],
)
def test_compiled_loop_equals_the_python_loop(tmp_path, protocol, read_datasets):
    reps = _both(tmp_path, protocol)
    assert reps["compiled"] == reps["python"]
    assert reps["python"]["stages"][0]["distance_m"] > 0.3  # it drove
    a = read_datasets(tmp_path / "python" / "recording.h5")
    b = read_datasets(tmp_path / "compiled" / "recording.h5")
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert a["spikes/tick"].size > 1000
    if protocol.record_scan:  # a frame per 1 / camera_hz s, vision off (NaN) when blind
        ticks = a["scan/tick"]
        frames = protocol.camera_hz * 10  # 10 robot seconds
        assert abs(ticks.size - frames) <= 1 and a["scan/range"].shape == (ticks.size, 64)
        blind = ticks >= 700
        assert (
            np.isnan(a["scan/range"][blind]).all() and not np.isnan(a["scan/range"][~blind]).all()
        )
        from gridbot.experiment.runfolder.rundata import RunData

        data = RunData(tmp_path / "compiled")
        t, r, c = data.scans(100, 400)
        if protocol.depth_noise != "none":  # the camera drops rays while it sees
            seen = np.isfinite(r)
            assert np.isnan(r[~np.isinf(r)]).any() and seen.sum() > 1000
        assert t.min() >= 100 and t.max() < 400 and r.shape == (t.size, 64) == c.shape
        assert data.ray_angles_deg.size == 64 and abs(data.ray_angles_deg[-1] - 29.0) < 1e-9


def test_compiled_loop_equals_the_python_loop_with_the_carved_fine_map(tmp_path, read_datasets):
    """The fine map with its free bins (``fine_map.carve``): the compiled loop's encoder
    writes the same ``fwf`` currents as the Python one, so the same map and run."""
    from gridbot.connectome.config import ConnectomeConfig

    cfg = ConnectomeConfig.from_dict({"fine_map": {"enabled": True, "carve": 3, "B": 0.5}})
    maps, reps = {}, {}
    for loop in ("python", "compiled"):
        p = Protocol(stages=STAGES, checkpoint_every_s=3.0, loop=loop)
        run = Run(tmp_path / loop, Maze.default(), p, 2, cfg, progress=False)
        reps[loop] = run.execute()
        for k in TIMING:
            reps[loop].pop(k)
        from gridbot.experiment.runfolder.rundata import RunData

        maps[loop] = RunData(tmp_path / loop).brain.sim.built.map_block("fine_map").copy()
    assert reps["compiled"] == reps["python"]
    assert np.array_equal(maps["compiled"], maps["python"])
    assert (maps["python"] > 0).sum() > 50 and ((maps["python"] > 0) & (maps["python"] < 1)).any()
    a = read_datasets(tmp_path / "python" / "recording.h5")
    b = read_datasets(tmp_path / "compiled" / "recording.h5")
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_compiled_loop_needs_the_numba_backend():
    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match="loop: python"):
        Protocol(stages=STAGES, backend="numpy")
    assert Protocol(stages=STAGES, backend="numpy", loop="python").loop == "python"
