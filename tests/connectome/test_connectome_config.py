import pytest

from gridbot.connectome import Connectome, ConnectomeConfig
from gridbot.errors import ConfigTypeError, ValidationError


def test_defaults_are_the_documented_sizes():
    cfg = ConnectomeConfig()
    assert cfg.head_direction.n_cells == 360
    assert cfg.grid.spacings == (0.25, 0.7, 1.0, 7.0, 35.0)
    assert cfg.grid.sides == (10, 10, 10, 10, 20)  # the 35 m gate module: 1.75 m cells
    assert cfg.place.layer_weights == (0.0, 0.2, 0.2, 0.6, 0.0) and cfg.place.gate_layer == 4
    assert cfg.pc_layer_weights == pytest.approx((0.0, 0.2, 0.2, 0.6, 0.0))
    # a config with its own spacings gets one 10 x 10 torus each, no gate, the old weights
    own = ConnectomeConfig.from_dict({"grid": {"spacings": [0.25, 0.7, 1.0, 7.0]}})
    assert own.grid.sides == (10,) * 4 and own.place.gate_layer is None
    assert own.place.layer_weights == (0.0, 0.2, 0.2, 0.6)
    # the default spacings written out are the default: the gate stays
    same = ConnectomeConfig.from_dict({"grid": {"spacings": [0.25, 0.7, 1.0, 7.0, 35.0]}})
    assert same == cfg
    assert cfg.place.n_cells == "auto" and cfg.place.pool == 500  # the paper's, without a world
    assert cfg.border.n_directions == 36


def test_unknown_key_suggests_close_name():
    with pytest.raises(ValidationError, match=r"unknown key 'spacing'.*did you mean 'spacings'"):
        ConnectomeConfig.from_dict({"grid": {"spacing": [0.3]}})
    with pytest.raises(ValidationError, match=r"did you mean 'place'"):
        ConnectomeConfig.from_dict({"plac": {}})


@pytest.mark.parametrize(
    "data, match",
    [
        ({"place": {"n_cells": 0}}, r"PlaceConfig.n_cells: must be >= 1 \(got 0\)"),
        ({"grid": {"spacings": [0.25, -1.0]}}, r"GridConfig.spacings\[\]: must be > 0"),
        ({"head_direction": {"n_cells": 7}}, r"n_cells: must be >= 8"),
        ({"head_direction": {"n_cells": 350}}, r"must divide 360"),
        ({"sensory": {"band_edges": [0.1, 0.5, 0.3]}}, r"must increase strictly"),
        ({"dt": 0.02}, r"ConnectomeConfig.dt: the tick is fixed at 0.01 s \(got 0.02\)"),
        ({"sensory": {"fov_deg": 361}}, r"SensoryConfig.fov_deg: must be at most 360 degrees"),
        ({"place": {"pc0_fraction": 1.5}}, r"pc0_fraction: must be <= 1"),
    ],
)
def test_bad_values_name_field_value_and_fix(data, match):
    with pytest.raises(ValidationError, match=match):
        ConnectomeConfig.from_dict(data)


def test_the_tick_is_one_constant():
    from gridbot.constants import TICK_S

    cfg = ConnectomeConfig.from_dict({"dt": TICK_S})  # what earlier versions wrote
    assert cfg.dt == TICK_S and "dt" not in cfg.to_dict()


def test_wrong_type_is_a_type_error():
    with pytest.raises(ConfigTypeError, match="PlaceConfig.n_cells: must be an integer"):
        ConnectomeConfig.from_dict({"place": {"n_cells": 2.5}})
    with pytest.raises(ConfigTypeError, match="expected a mapping"):
        ConnectomeConfig.from_dict({"grid": 3})


def test_pc1_fields_must_not_be_smaller():
    with pytest.raises(ValidationError, match="pc1_fraction"):
        Connectome({"place": {"pc0_fraction": 0.7, "pc1_fraction": 0.9}})


def test_yaml_round_trip(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(
        "grid:\n  spacings: [0.3, 0.6, 1.1]\nplace:\n  n_cells: 50\n  layer_weights: null\n"
    )
    cfg = ConnectomeConfig.from_yaml(p)
    assert cfg.grid.spacings == (0.3, 0.6, 1.1) and cfg.place.n_cells == 50
    assert ConnectomeConfig.from_dict(cfg.to_dict()) == cfg
    conn = Connectome(cfg)
    assert conn.network.populations["pc"].size == 50
    p.write_text("grid:\n  spacings: [0.3, 0.6, 1.1]\n")  # 4 default weights, 3 layers
    with pytest.raises(ValidationError, match=r"layer_weights: 4 weights for 3 GC layers"):
        ConnectomeConfig.from_yaml(p)
    with pytest.raises(ValidationError, match="no such file"):
        ConnectomeConfig.from_yaml(tmp_path / "missing.yaml")


@pytest.mark.parametrize(
    "data",
    [
        {"head_direction": {"n_cells": 180}},
        {"grid": {"spacings": [0.3, 0.5, 0.7, 1.1]}},
        {"sensory": {"fov_deg": 90, "band_edges": [0.1, 0.5, 4.0]}, "border": {"n_directions": 24},
         "step": {"n_directions": 12}, "motor": {"n_fine": 24}},
    ],
)  # fmt: skip
def test_other_sizes_build_and_integrate(data):
    import numpy as np

    from gridbot.connectome import Brain
    from gridbot.connectome.synthetic import integrate, segments_odometry

    brain = Brain(Connectome(data), backend="numba")
    brain.reset(33.0, (1.0, 1.0))
    vs, ws = segments_odometry([(37, 1.0), (-100, 0.7)], v=0.2, turn_deg_per_tick=0.5)
    blind, none = np.full(64, np.nan), np.full(64, -1)
    for v, w in zip(vs, ws, strict=True):
        brain.step(blind, none, (v, w), np.zeros(brain.n_sdc), 0.0)
    truth = integrate((1.0, 1.0, 33.0), vs, ws)[-1]
    assert abs((brain.heading_deg() - truth[2] + 180) % 360 - 180) < 1e-6
    assert np.hypot(*(brain.position() - truth[:2])) < 0.01
