"""Test 7: a goal colour seen with a near border fires its GoalC; after learning, GC input
alone (vision off) fires it at the same place."""

import numpy as np
import pytest
from exact_fields import exact_config

from gridbot.connectome import Brain, Connectome
from gridbot.connectome.synthetic import Box, integrate, segments_odometry

#: config -> (connectome, farthest recall from where vision fired (m), min share recalled)
CONFIGS = {"default": (None, 0.12, 0.9), "exact": (exact_config(), 0.05, 0.9)}


@pytest.mark.parametrize("config", CONFIGS)
def test_goal_cells_learn_and_recall(config):
    cfg, far, hit_min = CONFIGS[config]
    conn = Connectome(cfg)
    brain = Brain(conn, backend="numba", seed=0)
    # a red patch (colour 0) on the east wall; a blue one (2) on the west wall, far away
    box = Box(0.0, 0.0, 4.0, 2.0, goals=((4.0, 0.5, 4.0, 1.5, 0), (0.0, 0.5, 0.0, 1.5, 2)))
    start = (3.0, 1.0, 0.0)
    segs = [(0.0, 0.85), (180.0, 0.85), (180.0, 0.0)]  # to 0.15 m from the wall and back
    vs, ws = segments_odometry(segs, dt=conn.config.dt, v=0.2, turn_deg_per_tick=1.0)
    poses = integrate(start, vs, ws, dt=conn.config.dt)
    brain.reset(heading_deg=start[2], position=start[:2])
    angles = brain.encoder.ray_angles_deg
    zero = np.zeros(brain.n_sdc)
    rec = {}
    for vision in (True, True, False):
        vis, goal = [], []
        for k in range(len(vs)):
            if vision:
                scan, colour = box.scan(poses[k], angles)
            else:
                scan, colour = np.full(64, np.nan), np.full(64, -1)
            brain.step(scan, colour, (vs[k], ws[k]), zero, 0.0)
            vis.append(brain.spikes("goal_vis").copy())
            goal.append(brain.spikes("goalc").copy())
        rec[len(rec)] = (np.array(vis), np.array(goal))
    vis_on, goal_on = rec[1]
    _, goal_off = rec[2]
    # vision on: red seen with a near border fires GoalC 0 (and never the blue one)
    assert vis_on[:, 0].sum() > 20 and not vis_on[:, 2].any()
    assert np.all(goal_on[vis_on[:, 0], 0])
    # vision off: GoalC 0 fires from PCs at the places where it fired with vision
    where_on = poses[vis_on[:, 0], :2]
    where_off = poses[goal_off[:, 0], :2]
    assert where_off.shape[0] > 0 and not goal_off[:, 1:].any()
    dist = np.min(np.linalg.norm(where_off[:, None] - where_on[None], axis=2), axis=1)
    hit = np.mean(goal_off[vis_on[:, 0], 0])
    print(f"GoalC recall: {hit:.2f} of the vision-on ticks, max distance {dist.max():.3f} m")
    assert dist.max() <= far
    assert hit >= hit_min


def test_a_goal_far_away_is_not_close_because_a_side_wall_is():
    """The goal is close when its colour and a near border are in the same direction
    (``goal.pairing: nearest``, and ``ray`` of report v13): facing a red patch 2.8 m away
    along a wall 0.15 m to the side (near, at the view's edge) fires no goal_vis; with
    ``pairing: any`` (report v12) the side wall made it fire; facing the patch from 0.2 m
    fires it in both."""
    from dataclasses import replace

    box = Box(0.0, 0.0, 4.0, 2.0, goals=((4.0, 0.0, 4.0, 1.0, 0),))
    for pairing, far_fires in (("nearest", False), ("ray", False), ("any", True)):
        cfg = Connectome().config
        conn = Connectome(replace(cfg, goal=replace(cfg.goal, pairing=pairing)))
        for pose, want in (((1.2, 0.15, 0.0), far_fires), ((3.8, 0.5, 0.0), True)):
            brain = Brain(conn, backend="numba", seed=0)
            brain.reset(heading_deg=0.0, position=pose[:2])
            scan, colour = box.scan(pose, brain.encoder.ray_angles_deg)
            assert (colour == 0).any() and np.nanmin(scan) < 0.35  # seen, a wall near
            fired = False
            for _ in range(3):
                brain.step(scan, colour, (0.0, 0.0), np.zeros(brain.n_sdc), 0.0)
                fired |= bool(brain.spikes("goal_vis")[0])
            assert fired == want, (pairing, pose)
