import pytest

from gridbot.errors import ConfigTypeError, ValidationError
from gridbot.experiment.protocol import Protocol, Stage


def test_defaults_follow_the_paper():
    p = Protocol()
    assert [s.seconds for s in p.stages] == [1800.0, 1800.0, 7200.0]
    assert [s.vision for s in p.stages] == [True, True, False]
    assert 540 <= Protocol.quick().total_seconds <= 660


def test_round_trip_through_dict():
    p = Protocol.quick()
    assert Protocol.from_dict(p.to_dict()) == p


@pytest.mark.parametrize(
    "data, match",
    [
        ({"stagse": []}, r"unknown key 'stagse' \(did you mean 'stages'\?\)"),
        ({"stages": [{"name": "a", "seconds": -1, "strategy": "explore"}]}, "seconds must be > 0"),
        (
            {"stages": [{"name": "a", "seconds": 5, "strategy": "wander"}]},
            "strategy must be one of",
        ),
        (
            {"stages": [{"name": "a", "seconds": 5, "strategy": "blind", "vison": False}]},
            "did you mean 'vision'",
        ),
        ({"checkpoint_every_s": 0}, "checkpoint_every_s: must be > 0"),
        ({"odometry": {"kind": "gauss"}}, "OdometryNoise.kind"),
        ({"stages": []}, "at least one stage"),
    ],
)
def test_bad_protocols_name_the_field(data, match):
    with pytest.raises(ValidationError, match=match):
        Protocol.from_dict(data)


def test_stage_names_unique():
    with pytest.raises(ValidationError, match="unique"):
        Protocol(stages=(Stage("a", 1, "explore"), Stage("a", 1, "blind")))


def test_stage_params_reach_the_strategy_and_round_trip():
    from gridbot.experiment.decision import make_strategy

    data = {"stages": [{"name": "b", "seconds": 5, "strategy": "blind", "vision": False,
                        "params": {"avoid_deg": 60, "away_steps": 0}}]}  # fmt: skip
    p = Protocol.from_dict(data)
    assert Protocol.from_dict(p.to_dict()) == p
    s = p.stages[0]
    strat = make_strategy(s.strategy, 1, s.vision, s.params)
    assert (strat.avoid_deg, strat.away_steps, strat.recruit) == (60, 0, 0.0)


def test_bad_stage_params_name_the_field():
    from gridbot.experiment.decision import make_strategy

    with pytest.raises(ValidationError, match=r"stages\['b'\].params: unknown key 'avoid'"):
        make_strategy("blind", 1, False, {"avoid": 60}, where="protocol.stages['b']")
    with pytest.raises(ConfigTypeError, match="params.avoid_deg must be a number"):
        Stage("b", 5, "blind", params={"avoid_deg": "wide"})


def test_the_camera_scan_follows_the_connectome_field_of_view(tiny_protocol):
    import numpy as np

    from gridbot.connectome.config import ConnectomeConfig
    from gridbot.experiment.loop.agent import Agent
    from gridbot.world import Maze

    default = Agent(Maze.default(), tiny_protocol, 1)
    assert default.base.scan_config.fov_deg == 58.0 and len(default.base.ray_angles) == 64
    wide = Agent(Maze.default(), tiny_protocol, 1,
                 ConnectomeConfig.from_dict({"sensory": {"fov_deg": 87.0}}))  # fmt: skip
    span = np.degrees(np.ptp(wide.base.ray_angles))
    assert abs(span - 87.0) < 1e-9 and len(wide.base.ray_angles) == 88
    assert np.allclose(wide.brain.encoder.ray_angles_deg, np.degrees(wide.base.ray_angles))


def test_a_real_robots_odometry_comes_with_a_real_camera(tiny_protocol):
    """``depth_noise: auto`` (the default): the D435's noise under ``wheel`` and
    ``wheel-poor``, the exact scan under ``ideal``; an explicit name wins either way, and
    the agent's world gets that camera."""
    import dataclasses

    from gridbot.connectome import ConnectomeConfig
    from gridbot.experiment.loop.agent import Agent
    from gridbot.experiment.protocol import OdometryNoise, depth_noise_name
    from gridbot.world import Maze

    assert Protocol().depth_noise == "auto"
    for kind, want in (("ideal", "none"), ("wheel", "d435"), ("wheel-poor", "d435")):
        p = dataclasses.replace(tiny_protocol, odometry=OdometryNoise(kind))
        assert depth_noise_name(p) == want
        assert depth_noise_name(dataclasses.replace(p, depth_noise="none")) == "none"
        assert depth_noise_name(dataclasses.replace(p, depth_noise="d435")) == "d435"
        agent = Agent(Maze.default(), p, 3, ConnectomeConfig())
        assert (agent.base.depth_noise is not None) == (want == "d435")
    with pytest.raises(ValidationError, match="Protocol.depth_noise.*auto"):
        Protocol(depth_noise="realsense")
    assert Protocol.from_dict(Protocol().to_dict()).depth_noise == "auto"


def test_a_real_robots_odometry_comes_with_the_anchoring(tiny_protocol, tmp_path):
    """``anchoring.enabled: auto`` (the default): a run with ``wheel`` or ``wheel-poor``
    odometry builds the anchoring and records ``enabled: true`` in its config.yaml (a
    resume rebuilds the same network); ``ideal`` runs the paper's network and records no
    connectome; an explicit ``false`` wins under ``wheel``."""
    import dataclasses

    import yaml

    from gridbot.connectome import ConnectomeConfig
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.protocol import OdometryNoise, anchoring_for
    from gridbot.experiment.runfolder.rundata import RunData
    from gridbot.world import Maze

    wheel = dataclasses.replace(tiny_protocol, odometry=OdometryNoise("wheel"))
    assert anchoring_for(None, tiny_protocol) is None
    assert anchoring_for(None, wheel).anchoring.enabled is True
    assert anchoring_for(None, dataclasses.replace(wheel, odometry=OdometryNoise("wheel-poor"))
                         ).anchoring.on  # fmt: skip
    off = ConnectomeConfig.from_dict({"anchoring": {"enabled": False}})
    assert anchoring_for(off, wheel) is off
    short = (dataclasses.replace(tiny_protocol.stages[0], seconds=2.0),)
    for name, p in (("ideal", tiny_protocol), ("wheel", wheel)):
        p = dataclasses.replace(p, stages=short)
        Run(tmp_path / name, Maze.default(), p, 2, progress=False).execute()
    saved = yaml.safe_load((tmp_path / "wheel" / "config.yaml").read_text())
    assert saved["connectome"]["anchoring"]["enabled"] is True
    assert "hd_cmp" in RunData(tmp_path / "wheel").layers
    # every run records the network it builds (since the gate module): ideal, anchoring off
    saved = yaml.safe_load((tmp_path / "ideal" / "config.yaml").read_text())
    assert saved["connectome"]["anchoring"]["enabled"] is False
    assert saved["connectome"]["place"]["gate_layer"] == 4
    ideal = RunData(tmp_path / "ideal")
    assert "hd_cmp" not in ideal.layers and not ideal.connectome_config.anchoring.on
    assert "veto" in ideal.layers and ideal.brain.conn.n_neurons == 3457 + 4 * 58  # GDC per ray
    assert saved["connectome"]["goal"]["pairing"] == "nearest"
    assert "load" not in ideal.layers and "load" in RunData(tmp_path / "wheel").layers
    assert saved["connectome"]["motor"]["load_threshold"] is None  # auto, resolved: ideal
    wheel_saved = yaml.safe_load((tmp_path / "wheel" / "config.yaml").read_text())
    assert wheel_saved["connectome"]["motor"]["load_threshold"] == 5.0
    # a config of before report v12 (no motor.load_threshold) reads without it
    del saved["connectome"]["motor"]["load_threshold"]
    (tmp_path / "ideal" / "config.yaml").write_text(yaml.safe_dump(saved))
    assert RunData(tmp_path / "ideal").connectome_config.motor.load_threshold is None
    # ... and one of before report v13 (no goal.pairing) with one GDC per colour
    del saved["connectome"]["goal"]["pairing"]
    (tmp_path / "ideal" / "config.yaml").write_text(yaml.safe_dump(saved))
    assert RunData(tmp_path / "ideal").connectome_config.goal.pairing == "any"
    # ... and a fine map of before report v15 (no fine_map.carve) did not carve
    assert saved["connectome"]["fine_map"]["carve"] == 3  # recorded (the default)
    saved["connectome"]["fine_map"] = {"enabled": True, "shrink": 0.3}
    (tmp_path / "ideal" / "config.yaml").write_text(yaml.safe_dump(saved))
    assert RunData(tmp_path / "ideal").connectome_config.fine_map.carve == 0
    # an anchoring of before v16 (no position_from) took it from the wall memory, and one
    # of before v17 (no map_probe_range_m) probed every point the map was taught
    anc = wheel_saved["connectome"]["anchoring"]
    assert anc["position_from"] == "walls" and anc["map_probe_range_m"] == 0.9  # recorded
    del anc["position_from"], anc["map_probe_range_m"]
    (tmp_path / "wheel" / "config.yaml").write_text(yaml.safe_dump(wheel_saved))
    restored = RunData(tmp_path / "wheel").connectome_config.anchoring
    assert restored.position_from == "walls" and restored.map_probe_range_m == 1.0
    # a folder of before (no connectome section) ran the four modules, the token port
    del saved["connectome"]
    (tmp_path / "ideal" / "config.yaml").write_text(yaml.safe_dump(saved))
    old = RunData(tmp_path / "ideal").connectome_config
    assert old.grid.spacings == (0.25, 0.7, 1.0, 7.0) and old.place.gate_layer is None
    assert old.place.token_port and not old.anchoring.on and old.motor.load_threshold is None
    assert old.goal.pairing == "any"


def test_the_pool_is_sized_from_the_world(tiny_protocol, tmp_path, capsys):
    """``place.n_cells: auto`` (the default): the paper's 500 in the default maze (the
    config stays ``auto``: the paper's network), more in a world with more outline and
    area, recorded in config.yaml; a fixed number wins; a run whose pool runs out says so
    while it runs and counts it in the report."""
    import dataclasses
    import json

    import numpy as np
    import yaml

    from gridbot.connectome import ConnectomeConfig
    from gridbot.experiment.loop.run import Run
    from gridbot.experiment.sizing import place_cells_for, pool_for
    from gridbot.world import Maze

    assert pool_for(Maze.default())[0] == 500 and place_cells_for(None, Maze.default()) is None
    # a 6.6 m square room: outline ~26 m, area ~42 m2 -> more than 500
    grid = np.ones((140, 140), bool)
    grid[4:136, 4:136] = False
    wide = Maze.from_grid(grid, 0.05, (0.0, 0.0))
    n, area, outline = pool_for(wide)
    assert n > 500 and n % 100 == 0 and 38 < area < 44 and 23 < outline < 27
    assert place_cells_for(None, wide).place.n_cells == n
    fixed = ConnectomeConfig.from_dict({"place": {"n_cells": 300}})
    assert place_cells_for(fixed, wide) is fixed
    # a pool of 2 fills in seconds: the warning, and the count in the report
    small = ConnectomeConfig.from_dict({"place": {"n_cells": 2}})
    short = dataclasses.replace(tiny_protocol, progress_every_s=1.0,
                                stages=(dataclasses.replace(tiny_protocol.stages[0],
                                                            seconds=8.0),))  # fmt: skip
    Run(tmp_path / "full", Maze.default(), short, 2, small, progress=False).execute()
    err = capsys.readouterr().err
    assert "all 2 place cells are recruited" in err and "connectome.place.n_cells" in err
    rep = json.loads((tmp_path / "full" / "report.json").read_text())
    assert rep["pc_out_of_cells_events"] > 0 and rep["pc0"] + rep["pc1"] == 2
    saved = yaml.safe_load((tmp_path / "full" / "config.yaml").read_text())
    assert saved["connectome"]["place"]["n_cells"] == 2
