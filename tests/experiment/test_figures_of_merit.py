"""The report's figures of merit can fail: shares in [0, 1] or null with their counts, and
every metric pinned on synthetic maps and paths with known answers (an oracle map, all
on, all off, a one-cell shift, a goal cell firing everywhere, a robot that never moves)."""

import json

import numpy as np
import pytest

from gridbot.connectome.config import ConnectomeConfig
from gridbot.experiment.report.build import REPORT_VERSION
from gridbot.experiment.scoring import metrics, paths
from gridbot.experiment.scoring.groundtruth import true_border_directions
from gridbot.experiment.scoring.tallies import BLIND_SAMPLE_M, Scorer
from gridbot.world import Maze


def test_report_figures_are_shares_or_null(finished_run):
    rep = json.loads((finished_run / "report.json").read_text())
    assert rep["report_version"] == REPORT_VERSION == 17
    assert all(st["heading_corrections"] is None for st in rep["stages"])  # no anchoring
    assert all(st["position_corrections"] is None for st in rep["stages"])
    shares = [rep[k] for k in ("coverage", "coverage_pc0", "coverage_pc1", "coverage_near",
                               "coverage_near_pc0", "coverage_near_pc1", "map_precision",
                               "map_recall", "map_near_recall", "map_precision_tol")]  # fmt: skip
    shares += [*rep["goal_precision"].values(), *rep["goal_recall"].values()]
    shares += [s[k] for s in rep["stages"] for k in ("reach", "boundary_followed")]
    bp, ba = rep["blind_path_map"], rep["blind_bc_agreement"]
    shares += [bp[k] for k in ("precision", "recall", "near_recall", "in_contact")]
    shares += [ba[k] for k in ("precision", "recall", "in_contact")]
    for x in shares:
        assert x is None or 0.0 <= x <= 1.0
    assert bp["n"] == ba["n"] and ba["every_m"] == BLIND_SAMPLE_M
    assert set(rep["goal_recall"]) == {"red", "green", "blue", "yellow"}
    assert rep["goal_precision_target"] == 0.9
    for colour, g in rep["map_n"]["goals"].items():  # null exactly where nothing to count
        assert (rep["goal_precision"][colour] is None) == (g["fires"] == 0)
        assert (rep["goal_recall"][colour] is None) == (g["front"] == 0)
        assert g["front"] > 0  # every goal has free points in front of it
    assert (rep["map_precision"] is None) == (rep["map_n"]["recalled"] == 0)
    for st in rep["stages"]:
        c = rep["contacts"][st["name"]]
        assert c["onsets"] == rep["collisions"][st["name"]] and 0 <= c["events"] <= c["onsets"]
        assert 0.0 <= st["stopped_s"] <= st["seconds"] and st["longest_stop_s"] <= st["stopped_s"]
        assert st["standing_s"] + st["turning_in_place_s"] == pytest.approx(st["stopped_s"])
        assert st["longest_standing_s"] <= st["standing_s"]
        assert (st["stall_reflexes"] is None) == (st["strategy"] != "blind")
        assert (st["lost_searches"] is None) == (st["strategy"] != "blind")
        assert (st["jam_escapes"] is None) == (st["strategy"] != "blind")
        assert (st["reflex_escapes"] is None) == (st["strategy"] != "blind")
        if st["strategy"] == "blind":  # escaped reflexes are reflexes
            assert 0 <= st["reflex_escapes"] <= st["stall_reflexes"]
        # reach clear of walls: blind stages only, and no more than the reach
        assert (st["reach_clear"] is None) == st["vision"]
        if not st["vision"]:
            assert 0.0 <= st["reach_clear"] <= st["reach"] + 0.05
        for k in ("boundary_laps", "obstacle_laps", "short_laps"):
            assert (st[k] is None) == (st["strategy"] != "wall_follow")
    assert rep["stages"][0]["boundary_followed"] > 0.0  # the wall-follower follows walls
    area = rep["field_area_m2"]
    for t in ("pc0", "pc1"):  # null exactly where there is no PC of the type
        assert (area[t] is None) == (rep[t] == 0) and (area[t] is None or area[t] > 0)
    odo = rep["odometry_input"]
    assert rep["odometry"] == "ideal" and odo["bad_ticks"] == 0 and odo["ticks"] > 0
    for k in ("heading_error_deg", "position_error_m"):  # vision spans part of the run
        assert 0.0 <= rep[k]["max_with_vision"] <= rep[k]["max"]


def test_reach_clear_of_walls_leaves_out_the_samples_in_contact(finished_run):
    """``reach_clear`` counts the blind samples taken clear of walls only: all of them in
    contact reach nothing; none in contact reach what all the samples reach."""
    from gridbot.experiment.runfolder.rundata import RunData
    from gridbot.experiment.scoring.paths import stage_paths

    data = RunData(finished_run)
    samples = vars(data.checkpoint["counters"])["blind_samples"]
    assert len(samples) > 0
    touching = [(t, x, y, bc, True, *rest) for t, x, y, bc, _, *rest in samples]
    clear = [(t, x, y, bc, False, *rest) for t, x, y, bc, _, *rest in samples]
    k = next(i for i, st in enumerate(data.protocol.stages) if not st.vision)
    assert stage_paths(data, touching)[k]["reach_clear"] == 0.0
    free = metrics.free_points(data.maze)
    sp = data.stages[k]
    xy = np.array([(x, y) for t, x, y, *_ in samples if sp.start <= t < sp.stop])
    assert stage_paths(data, clear)[k]["reach_clear"] == metrics.path_reach(free, xy) > 0.0
    assert stage_paths(data)[k]["reach_clear"] is None  # without samples: not known


def test_empty_denominators_are_null():
    assert metrics.precision_recall(0, 0, 0) == (None, None)
    assert metrics.precision_recall(3, 1, 0) == (0.75, 1.0)
    assert metrics.ratio(0, 0) is None and metrics.ratio(0, 4) == 0.0


# ---- synthetic learned maps --------------------------------------------------------------
class SyntheticMap:
    """What ``metrics.map_quality`` reads of a run (the ``RunData`` interface), from
    functions of the query points: a map whose right answers are known."""

    def __init__(self, maze, place, types, borders, goals):
        self.maze, self.connectome_config = maze, ConnectomeConfig()
        self.border_near_m = float(self.connectome_config.sensory.band_edges[1])
        self.pc_types = np.asarray(types)
        self._place, self._borders, self._goals = place, borders, goals

    def place_cells_at(self, pts):
        return self._place(pts)

    def border_cells_at(self, pts):
        return self._borders(pts)

    def goal_cells_at(self, pts):
        return self._goals(pts)


N_BC = ConnectomeConfig().border.n_directions
NEAR = float(ConnectomeConfig().sensory.band_edges[1])
MAZE = Maze.default()


def _truth(pts):
    return true_border_directions(MAZE, pts, N_BC, NEAR)


def _map(borders, place=None, types=(1,), goals=None):
    place = place or (lambda p: np.ones((len(p), 1), bool))  # one always-on PC1
    goals = goals or (lambda p: np.zeros((len(p), 4), bool))
    return metrics.map_quality(SyntheticMap(MAZE, place, types, borders, goals), 0.1)


def test_an_oracle_map_scores_one_and_one_always_on_cell_covers_everything():
    q = _map(_truth)
    assert q["precision"] == q["recall"] == q["near_recall"] == q["precision_tol"] == 1.0
    assert q["coverage"] == q["coverage_near"] == q["coverage_pc1"] == 1.0  # field size alone
    assert q["coverage_pc0"] is not None and q["coverage_near_pc0"] == 0.0  # no PC0 at all
    free_area = q["n"]["points"] * 0.1**2
    assert q["field_area_m2"] == {"pc0": None, "pc1": pytest.approx(free_area)}


def test_all_on_and_all_off_maps():
    on = _map(lambda p: np.ones((len(p), N_BC), bool))
    base = on["n"]["true"] / (on["n"]["points"] * N_BC)  # the share of true borders
    assert on["recall"] == 1.0 and on["precision"] == pytest.approx(base) and base < 0.2
    off = _map(lambda p: np.zeros((len(p), N_BC), bool))
    assert off["precision"] is None and off["precision_tol"] is None  # nothing recalled
    assert off["recall"] == 0.0 and off["near_recall"] == 0.0 and off["n"]["recalled"] == 0


def test_a_map_off_by_one_direction():
    """Every recalled border 10 degrees off: precision = recall = the share of true
    (point, direction) pairs whose neighbour is also true (a wall spans several bins)."""
    shifted = _map(lambda p: np.roll(_truth(p), 1, axis=1))
    truth = _truth(metrics.free_points(MAZE, 0.1))
    overlap = (truth & np.roll(truth, 1, axis=1)).sum() / truth.sum()
    assert shifted["precision"] == pytest.approx(overlap)
    assert shifted["recall"] == pytest.approx(overlap) and overlap < 0.95


def test_a_goal_cell_firing_everywhere_has_full_recall_and_poor_precision():
    q = _map(_truth, goals=lambda p: np.ones((len(p), 4), bool))
    pts = metrics.free_points(MAZE, 0.1)
    for goal in MAZE.goals:
        a, b, _ = metrics._patch(MAZE, goal)
        t = np.clip((pts - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        near = np.hypot(*(pts - (a + t[:, None] * (b - a))).T) <= metrics.GOAL_NEAR_M
        assert q["goal_recall"][goal.colour] == 1.0
        assert q["goal_precision"][goal.colour] == pytest.approx(near.mean())
        assert q["goal_precision"][goal.colour] < 0.2  # far below the 0.9 target


# ---- paths and the blind samples ------------------------------------------------------------
def test_stops_split_standing_from_turning():
    dt = 0.01
    moving = np.stack([np.linspace(0, 1, 201), np.zeros(201), np.zeros(201)], 1)  # 2 s
    stand = np.repeat(moving[-1:], 300, axis=0)  # 3 s standing
    turn = np.repeat(moving[-1:], 100, axis=0)
    turn[:, 2] = np.arange(1, 101) * 0.5  # 1 s turning in place at 50 deg/s
    pose = np.concatenate([moving, stand, turn])
    s = paths.stops(pose, dt)
    assert s["stopped_s"] == pytest.approx(4.0) and s["longest_stop_s"] == pytest.approx(4.0)
    assert s["standing_s"] == pytest.approx(3.0) and s["longest_standing_s"] == pytest.approx(3.0)
    assert s["turning_in_place_s"] == pytest.approx(1.0)
    assert paths.stops(pose[:1], dt)["stopped_s"] == 0.0
    maze = Maze.default()
    boundary = paths.outer_boundary(maze)
    assert len(boundary) > 400  # the double T-maze's outline, 5 cm cells
    assert paths.covered(boundary, boundary, 0.01) == 1.0
    assert paths.covered(boundary, boundary[: len(boundary) // 4], 0.01) < 0.5
    assert paths.covered(boundary, np.zeros((0, 2)), 0.35) == 0.0


class _Robot:
    """The scorer's view of a robot: a true pose, contact, an unfaulted scan."""

    def __init__(self, pose, contact=False):
        self.pose, self.base = np.asarray(pose, float), self
        self.in_contact = contact
        self.last_observation = self

    def true_pose(self):
        return self.pose

    def unfaulted_observation(self):
        self.scan = np.full(64, 0.2)  # a wall 0.2 m away in every ray
        return self


class _Obs:
    new_collisions = 0


class _Act:
    bc = np.ones(36, bool)  # every BC recalled


class _Stage:
    name, vision = "blind", False


def test_a_robot_that_never_moves_is_never_sampled_and_scores_null():
    sc = Scorer(["blind"], np.linspace(-29, 29, 64), 0.35)
    robot = _Robot([1.0, 1.0, 0.0], contact=True)
    for t in range(5000):  # 50 s pressed against a wall without moving
        sc.tick(t, _Stage, robot, _Obs, _Act)
    c = sc.counters
    assert c.blind_samples == [] and c.contact_ticks["blind"] == 5000
    assert metrics.precision_recall(c.blind_tp, c.blind_fp, c.blind_fn) == (None, None)
    assert metrics.blind_path_map(MAZE, c.blind_samples, 36, 0.35)["precision"] is None
    for t in range(5000, 5200):  # then 1 m along x in 2 s: one sample every 0.1 m
        robot.pose = robot.pose + [0.005, 0.0, 0.0]
        sc.tick(t, _Stage, robot, _Obs, _Act)
    assert len(c.blind_samples) == pytest.approx(1.0 / BLIND_SAMPLE_M, abs=1)
    assert all(s[4] for s in c.blind_samples)  # each taken in contact
    assert metrics.in_contact_share(c.blind_samples) == 1.0
    tp, fp = c.blind_tp, c.blind_fp
    # rays at -29 ... 29 deg: the 7 bins centred on -30, -20, ... 30 deg
    assert fp == 0 and tp == len(c.blind_samples) * 7
