from pathlib import Path

import numpy as np
import pytest

from gridbot.experiment.scoring.groundtruth import ray_distances, true_border_directions
from gridbot.experiment.scoring.metrics import blind_path_map, free_points, path_reach
from gridbot.world import Maze, MazeWorld
from gridbot.world.geometry import sample_free_poses

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("world", ["default", "worlds/slam_arena.yaml"])
def test_ray_caster_agrees_with_mujocos_own_multiray(world):
    """The report's ground truth (a numpy caster of its own) against MuJoCo's
    ``mj_multiRay`` (``MazeWorld.scan_mujoco``), the independent reference: not against
    the loop's grid caster, which shares its method."""
    maze = Maze.default() if world == "default" else Maze.from_yaml(ROOT / world)
    sim = MazeWorld(maze, seed=0)
    poses = sample_free_poses(maze, np.random.default_rng(3), 40, 0.15)
    errs, agree, plain_rays = [], 0, 0
    for x, y, h in poses:
        sim.place((x, y, h))
        d, colour = sim.scan_mujoco(sim.ray_angles)
        g = ray_distances(maze, [[x, y]], h + sim.ray_angles)[0]
        g = np.where(g <= sim.scan_config.range_max, g, np.inf)  # the scan's range cap
        plain = colour < 0  # goal patches stand off the wall
        agree += int((np.isfinite(d) == np.isfinite(g))[plain].sum())
        plain_rays += int(plain.sum())
        ok = np.isfinite(d) & np.isfinite(g) & plain
        errs.append(np.abs(d[ok] - g[ok]))
    errs = np.concatenate(errs)
    assert errs.size > 1000
    assert errs.max() < 1e-3
    assert agree >= 0.999 * plain_rays  # the same hits and misses


def test_true_borders_in_a_corridor_of_known_width():
    maze = Maze.default()
    s = maze.start
    near = true_border_directions(maze, [[s.x, s.y]], 36, 0.4)[0]
    dist = ray_distances(maze, [[s.x, s.y]], np.radians(np.arange(36) * 10.0))[0]
    # each 10-degree bin is near iff some ray in it is closer than 0.4 m; check the centre ray
    assert near[dist < 0.39].all()


def test_the_true_border_bins_are_the_border_cells_own():
    """Bin d holds the directions the network pools into BC d (``sensory.sector_members``:
    each 1-degree allocentric cell joins the BC whose direction is nearest), so the truth
    is a wall within the band on some ray of those cells; the bins of report v14 (from 10 d
    to 10 d + 10) differ from it."""
    from gridbot.connectome.sensory import sector_members

    maze = Maze.default()
    pts = np.random.default_rng(4).uniform([-2.9, 0.1], [2.9, 4.8], size=(400, 2))
    truth = true_border_directions(maze, pts, 36, 0.35)
    rays = np.radians(np.arange(360) + 0.5)  # a ray through each 1-degree cell
    near = ray_distances(maze, pts, rays, max_range=0.35) < 0.35
    pooled = (near @ sector_members(360, 36)) > 0
    assert truth.sum() > 500 and np.array_equal(truth, pooled)
    old = near.reshape(-1, 36, 10).any(axis=2)  # the bins from 10 d to 10 d + 10
    assert not np.array_equal(old, pooled)


def test_blind_path_map_scores_the_fired_bcs_against_the_walls_there():
    maze = Maze.default()
    s = maze.start
    x, y = s.x, s.y - 0.15  # 0.2 m above the stem's end wall
    truth = true_border_directions(maze, [[x, y]], 36, 0.35)[0]
    near = tuple(np.flatnonzero(truth).tolist())
    assert near and len(near) < 36
    far = tuple(np.flatnonzero(~truth).tolist())[:2]
    exact = blind_path_map(maze, [(0, x, y, near, k == 0) for k in range(3)], 36, 0.35)
    assert exact == {"precision": 1.0, "recall": 1.0, "near_recall": 1.0, "n": 3,
                     "in_contact": 1 / 3}  # fmt: skip
    half = near[: len(near) // 2]
    r = blind_path_map(maze, [(0, x, y, half + far)], 36, 0.35)
    assert r["precision"] == len(half) / (len(half) + len(far))
    assert r["recall"] == len(half) / len(near)
    empty = blind_path_map(maze, [], 36, 0.35)
    assert empty["n"] == 0 and empty["precision"] is None and empty["recall"] is None


def test_path_reach_is_the_share_of_free_space_near_the_path():
    maze = Maze.default()
    pts = free_points(maze)
    assert path_reach(pts, pts) == 1.0
    assert path_reach(pts, np.zeros((0, 2))) == 0.0
    s = maze.start
    one = path_reach(pts, [[s.x, s.y]])  # a disc of 0.25 m around one point
    disc = np.hypot(pts[:, 0] - s.x, pts[:, 1] - s.y) <= 0.25
    assert one == disc.mean() and 0.005 < one < 0.02
