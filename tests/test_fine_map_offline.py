"""The offline fine border-map memory (gridbot.analysis.fine_map, issue 22 step 1): it
recalls walls within a field where a field-constant map cannot, for walls of any
orientation, only through the PCs that hold them, nothing when fed nothing, and it is
scored by metrics.map_quality itself."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from gridbot.analysis import fine_map
from gridbot.experiment.scoring import metrics
from gridbot.experiment.scoring.groundtruth import ray_distances, true_border_directions
from gridbot.world import Maze
from gridbot.world.geometry import sample_free_poses
from gridbot.world.model import Pose, Wall

NEAR = 0.35
RAYS = np.linspace(-29.0, 29.0, 64)  # the closed loop's camera: 64 rays over 58 degrees


def _box() -> Maze:
    """A 2 m square room with one oblique (30 degree) wall inside."""
    walls = [Wall((0, 0), (2, 0)), Wall((2, 0), (2, 2)), Wall((2, 2), (0, 2)),
             Wall((0, 2), (0, 0)), Wall((1.2, 0.6), (1.2 + 0.5 * math.cos(0.52),
                                                    0.6 + 0.5 * math.sin(0.52)))]  # fmt: skip
    return Maze(walls=tuple(walls), start=Pose(0.3, 0.3), name="box")


def _quadrants(points: np.ndarray) -> np.ndarray:
    """Four coarse 1 m place fields (the quadrants of the room)."""
    q = (points[:, 0] >= 1.0).astype(int) + 2 * (points[:, 1] >= 1.0)
    return np.eye(4, dtype=bool)[q]


def _frames(maze: Maze, n: int = 2000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    poses = sample_free_poses(maze, np.random.default_rng(seed), n, maze.robot.radius)
    poses[:, 2] = np.rad2deg(poses[:, 2])
    ranges = ray_distances(maze, poses[:, :2], np.deg2rad(poses[:, 2:3] + RAYS), 4.0)
    return poses, ranges


@pytest.fixture(scope="module")
def box():
    maze = _box()
    poses, ranges = _frames(maze)
    pts = metrics.free_points(maze, 0.05)
    truth = true_border_directions(maze, pts, 36, NEAR)
    return maze, poses, ranges, pts, truth


def test_fine_memory_recalls_walls_a_coarse_map_misses(box):
    maze, poses, ranges, pts, truth = box
    mem = fine_map.build_memory(poses, ranges, RAYS, _quadrants(poses[:, :2]))
    fire = _quadrants(pts)
    fine = fine_map.recall(mem, pts, fire, 36, NEAR)
    p, r = metrics.score(fine, truth)
    assert p > 0.9 and r > 0.9
    # the best field-constant maps of the same fields: each holds the bins true at >= q of it
    share = (fire.T.astype(float) @ truth) / fire.sum(axis=0)[:, None]
    for q in (0.3, 0.4, 0.5, 0.6, 0.7):
        cp, cr = metrics.score(fire.astype(float) @ (share >= q) >= 1, truth)
        assert min(cp or 0.0, cr) < 0.45  # one set of directions per 1 m quadrant cannot
    # the oblique wall: points straight across from its face recall its normal's bin
    mid = np.array([1.2 + 0.25 * math.cos(0.52), 0.6 + 0.25 * math.sin(0.52)])
    at = mid + 0.2 * np.array([-math.sin(0.52), math.cos(0.52)])  # 0.2 m off its upper face
    b = int(((0.52 - math.pi / 2) % (2 * math.pi)) // (2 * math.pi / 36))
    (row,) = fine_map.recall(mem, at[None], _quadrants(at[None]), 36, NEAR)
    assert row[b] and true_border_directions(maze, at[None], 36, NEAR)[0, b]


def test_segments_by_normal_hold_the_same_map_in_a_few_segments(box):
    maze, poses, ranges, pts, truth = box
    seg, owner = fine_map.build_segments(poses, ranges, RAYS, _quadrants(poses[:, :2]))
    # 4 PCs, each seeing at most the 4 sides and the oblique wall's 2 faces and 2 ends:
    # a few long segments each, plus crumbs at the corners (hits whose rays straddle one)
    length = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    assert (length > 0.05).sum() <= 4 * 8 and set(owner) == {0, 1, 2, 3}
    assert length[length > 0.05].sum() > 0.9 * length.sum()
    mem = fine_map.segment_memory(seg, owner, 4)
    p, r = metrics.score(fine_map.recall(mem, pts, _quadrants(pts), 36, NEAR), truth)
    assert p > 0.9 and r > 0.9
    # the oblique wall is held along its own normal (30 + 90 degrees, its upper face)
    normals = np.rad2deg(np.arctan2(*(seg[:, 1] - seg[:, 0]).T[::-1])) % 180
    assert np.any(np.abs(normals - 30.0) < 5.0) and np.any(normals < 1.0)


def test_recall_varies_within_one_field():
    mem = fine_map.WallMemory(np.array([[1.0, 0.0]]), np.array([[True]]))  # one wall point
    x = np.array([[0.8, 0.0], [0.5, 0.0], [1.0, 0.3], [1.2, 0.0]])
    rec = fine_map.recall(mem, x, np.ones((4, 1), bool), 36, NEAR)
    assert rec[0, 0] and rec[0].sum() == 1  # east, 0.2 m: recalled in bin 0 only
    assert not rec[1].any()  # 0.5 m: beyond the near band
    assert rec[2, 27] and rec[2].sum() == 1  # 0.3 m south of the robot: bin 27 (270-280)
    assert rec[3, 18] and rec[3].sum() == 1  # west of the robot


def test_a_point_is_recalled_only_where_a_pc_holding_it_fires():
    mem = fine_map.WallMemory(np.array([[1.0, 0.0]]), np.array([[True, False]]))
    x = np.array([[0.8, 0.0], [0.8, 0.0], [0.8, 0.0]])
    fire = np.array([[True, False], [False, True], [False, False]])
    rec = fine_map.recall(mem, x, fire, 36, NEAR)
    assert rec[0, 0] and not rec[1].any() and not rec[2].any()


def test_a_memory_fed_nothing_recalls_nothing(box):
    maze, poses, ranges, pts, truth = box
    fire = _quadrants(pts)
    blank = np.full_like(ranges, np.inf)  # frames with no wall in view
    for mem in (fine_map.build_memory(poses, blank, RAYS, _quadrants(poses[:, :2])),
                fine_map.build_memory(poses, ranges, RAYS, np.zeros((len(poses), 4), bool)),
                fine_map.build_memory(poses, ranges, RAYS, _quadrants(poses[:, :2]),
                                      store_m=0.05)):  # fmt: skip
        assert mem.n_held == 0
        assert not fine_map.recall(mem, pts, fire, 36, NEAR).any()
    seg, owner = fine_map.build_segments(poses, blank, RAYS, _quadrants(poses[:, :2]))
    assert len(seg) == 0 and fine_map.segment_memory(seg, owner, 4).n_held == 0


def test_the_coarse_recall_fills_in_only_where_the_memory_holds_nothing():
    mem = fine_map.WallMemory(np.array([[1.0, 0.0]]), np.array([[True, False]]))
    x = np.array([[0.8, 0.0], [0.8, 0.0]])
    fire = np.array([[True, False], [False, True]])
    coarse = np.zeros((2, 36), bool)
    coarse[:, 9] = True  # the coarse map says "north" at both
    rec = fine_map.recall(mem, x, fire, 36, NEAR, coarse=coarse, fallback_m=math.inf)
    assert rec[0, 0] and rec[0].sum() == 1  # PC 0 holds a point: the fine recall alone
    assert rec[1, 9] and rec[1].sum() == 1  # PC 1 holds nothing: the coarse recall
    # per bin within 1 m: bin 0 is known from the point, bin 9 is not
    rec = fine_map.recall(mem, x, fire, 36, NEAR, coarse=coarse, fallback_m=1.0)
    assert rec[0, 0] and rec[0, 9]
    assert not fine_map.recall(mem, x, fire, 36, NEAR, coarse=coarse)[1].any()  # no fallback


class _FakeRun:
    """What map_quality and fine_map.frames read of a RunData, for the box room."""

    def __init__(self, maze: Maze, poses: np.ndarray, ranges: np.ndarray, shift: float):
        from gridbot.connectome.config import ConnectomeConfig
        from gridbot.experiment.runfolder.rundata import StageSpan

        self.maze, self.connectome_config, self.border_near_m = maze, ConnectomeConfig(), NEAR
        n = len(poses)
        self.n_ticks, self.ray_angles_deg = 2 * n, RAYS
        self.stages = [StageSpan("see", 0, n, True, "explore"),
                       StageSpan("blind", n, 2 * n, False, "blind")]  # fmt: skip
        self.table = np.concatenate([poses, poses])
        self._ranges = ranges
        self._decoded = self.table + [shift, 0.0, 0.0]  # a decoder off by `shift` in x
        self.pc_types = np.ones(4, int)

    def decoded(self):
        return np.arange(self.n_ticks), self._decoded

    def scans(self):
        return np.arange(len(self._ranges)), self._ranges, None

    def place_cells_at(self, points):
        return _quadrants(np.asarray(points))

    def border_cells_at(self, points):
        return np.zeros((len(points), 36), bool)

    def goal_cells_at(self, points):
        return np.zeros((len(points), 0), bool)


def test_score_is_map_quality_of_the_replayed_memory(box):
    maze, poses, ranges, pts, truth = box
    run = _FakeRun(maze, poses, ranges, shift=0.0)
    (row,) = fine_map.score(run, "true")
    mem, _ = fine_map.replay(run, "true")
    p, r = metrics.score(fine_map.recall(mem, pts, _quadrants(pts), 36, NEAR), truth)
    assert (row["precision"], row["recall"]) == (p, r) and p > 0.9 and r > 0.9
    assert 0.9 < row["precision_tol"] <= 1.0 and row["near_recall"] > 0.9
    assert row["held"] == mem.n_held > 0
    # only the frames with vision: the blind half of the recording is never replayed
    assert len(fine_map.frames(run, "true")[0]) == len(poses)
    # a decoder 10 cm off puts the walls 10 cm off: the map gets worse, and is scored so
    (off,) = fine_map.score(_FakeRun(maze, poses, ranges, shift=0.1), "decoded")
    assert off["precision"] < p - 0.1
    with pytest.raises(Exception, match="pose must be"):
        fine_map.frames(run, "odometry")


@pytest.fixture(scope="module")
def scanned_run(tmp_path_factory):
    """A finished tiny run (tests/conftest.py's stages) of the default maze with its scans."""
    from tests.conftest import TINY_STAGES

    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import Protocol

    protocol = Protocol.from_dict({"stages": TINY_STAGES, "record_scan": True})
    out = tmp_path_factory.mktemp("fine") / "run"
    Run(out, Maze.default(), protocol, seed=3, progress=False).execute()
    return out


@pytest.mark.slow  # the tiny run itself (~15-25 s: building and compiling the brain)
def test_a_recorded_run_replays_and_prints(scanned_run, capsys):
    from gridbot.experiment.runfolder.rundata import RunData

    data = RunData(scanned_run)
    true, dec = fine_map.score(data, "true")[0], fine_map.score(data, "decoded")[0]
    assert true["held"] > 0 and dec["held"] > 0
    # true pose, exact ranges: every held point is on a wall (strict misses: 2 cm cells at
    # the band's edge)
    assert true["precision_tol"] == 1.0 and true["precision"] > 0.85
    assert all(v is None or 0.0 <= v <= 1.0 for v in (*true.values(), *dec.values())
               if isinstance(v, float))  # fmt: skip
    assert fine_map.main([str(scanned_run), "--pose", "true", "--fallback", "inf"]) == 0
    out = capsys.readouterr().out
    assert "| learned (report.json) |" in out and "| points, true pose | no point held |" in out
    parser = argparse.ArgumentParser()  # the way `gridbot analyse` would call it
    fine_map.add_arguments(parser)
    args = parser.parse_args([str(scanned_run), "--pose", "decoded", "--memory", "segments"])
    assert fine_map.main(args) == 0
    assert "| segments, decoded pose | none |" in capsys.readouterr().out
