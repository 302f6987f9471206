"""The sensory layer up to a 360° lidar (``gridbot map``), the camera's limit in the
closed loop, and the default connectome unchanged by either."""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import pytest

from gridbot.connectome import Connectome, ConnectomeConfig
from gridbot.errors import ValidationError

#: sha256 of the default connectome's built arrays: the default network must stay byte for
#: byte what it was. First computed on the commit before the sensory layer took fields of
#: view of 180° and more (ae40af0: 23ad9983...). Changed once, on purpose, when the pool's
#: cost was made to follow the cells recruited: the token's self-hold became a single-tree
#: product with the tonic cell (no n x n matrix), the token no input port, and the engine's
#: tables gained each projection's reach and each population's awake bound. The default
#: run's recording stayed the same, every population's spikes and every other dataset
#: (quick and full protocol, seed 1: docs/performance.md). Changed again when the 35 m
#: gate module became the default (a place code unique over 35 m: a 20 x 20 GC module,
#: the veto cells): in the default maze every population of before spikes as before
#: (docs/results.md, *Worlds up to 30 m*). The load cell (report v12) is built only with
#: a real robot's odometry (``motor.load_threshold: auto``, resolved by the run): with it
#: the network is ``WITH_LOAD_CELL_SHA256``, the default's and one input cell more.
#: Changed on purpose when the goal colour was paired with a near border on the same ray
#: (report v13, ``goal.pairing: ray``: ``gdc`` one cell per colour and SBC offset, 232
#: cells more); ``goal.pairing: any`` builds the network of before byte for byte
#: (``PAIRING_ANY_*``, the two digests of report v12). No cell reads the goal cells, so
#: the rest of the network spikes as before. All four changed with the engine's layout
#: when it gained conjunctions and map memories (three more header slots in ``imeta``,
#: which moves every table offset, and two more columns per population: e1d287...,
#: b88de9..., 64b038..., 57cf11... before):
#: the same network, whose runs give the same reports (docs/performance.md, report v14).
DEFAULT_NETWORK_SHA256 = "b260c00c4be5234d6689add364e2958e57bcf05a8019ee84b6d4edd5f6f2be3e"
WITH_LOAD_CELL_SHA256 = "4b88cbae4b2c90a9385b416d17af8489377615dceea3cd36eb10ee8054b418be"
PAIRING_ANY_SHA256 = "97b2ba1b038c4c0eaa4e4ed09c1a15fef8c9a87ac9224d0820f902fd526aa837"
PAIRING_ANY_WITH_LOAD_CELL_SHA256 = (
    "6977d97bd99e1f3e04dc7ac1a7269e63349133602e1f51fdb34f5b66a4d08bd6"
)


def network_digest(conn: Connectome) -> str:
    from gridbot.engine.build import build

    b = build(conn.network)
    h = hashlib.sha256()
    for name in ("fbuf", "ibuf", "bbuf", "imeta", "fmeta"):
        a = np.ascontiguousarray(getattr(b, name))
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(a.tobytes())
    h.update(repr(b.order).encode())
    h.update(repr({k: (s.start, s.stop) for k, s in b.pop_slices.items()}).encode())
    return h.hexdigest()


def test_the_default_connectome_is_unchanged():
    conn = Connectome()
    # 2552 + the gate + 59 GDC per colour (3 more each)
    assert sum(p.size for p in conn.network.populations.values()) == 3457 + 4 * 58
    assert conn.config.sensory.n_offsets == 59 and not conn.config.sensory.full_circle
    assert network_digest(conn) == DEFAULT_NETWORK_SHA256
    cfg = conn.config
    assert network_digest(Connectome(replace(cfg, motor=replace(cfg.motor, load_threshold=None)))
                          ) == DEFAULT_NETWORK_SHA256  # fmt: skip
    wheel = Connectome(replace(cfg, motor=cfg.motor.resolved(True)))  # a real robot's
    assert wheel.n_neurons == 3458 + 4 * 58 and network_digest(wheel) == WITH_LOAD_CELL_SHA256
    anyp = replace(cfg, goal=replace(cfg.goal, pairing="any"))  # the network of report v12
    assert Connectome(anyp).n_neurons == 3457
    assert network_digest(Connectome(anyp)) == PAIRING_ANY_SHA256
    anyw = replace(anyp, motor=cfg.motor.resolved(True))
    assert network_digest(Connectome(anyw)) == PAIRING_ANY_WITH_LOAD_CELL_SHA256


def _conn(fov: float) -> Connectome:
    return Connectome(ConnectomeConfig.from_dict({"sensory": {"fov_deg": fov}}))


def test_a_full_circle_has_360_offsets_without_the_duplicate_ray():
    conn = _conn(360.0)
    s = conn.config.sensory
    assert s.full_circle and s.n_offsets == 360
    assert conn.sbc_offsets_deg[0] == -180 and conn.sbc_offsets_deg[-1] == 179
    assert conn.network.populations["sbc"].size == 360 * s.n_bands
    # every ABC tree (one per head direction) reads each near SBC exactly once
    m = conn.network.multiplies["abc_from_sbc"]
    a = np.asarray(m.a_index)
    assert (a >= 0).all()
    assert all(np.unique(a[h]).size == 360 for h in range(a.shape[0]))
    # a ray at +180 is the ray at -180: the same SBC, and no ray falls outside
    from gridbot.connectome.encode import Encoder

    enc = Encoder(conn, ray_angles_deg=np.array([-180.0, -90.0, 0.0, 179.4, 180.0]))
    out = enc.scan(np.full(5, 0.2))  # band 0
    assert enc._in_fov.all()
    assert sorted(np.flatnonzero(out)) == [0, 90, 180, 359]
    default = Encoder(conn, n_rays=720)  # the default rays of a full circle do not repeat
    assert np.unique(np.rint(default.ray_angles_deg) % 360).size == 360


@pytest.mark.parametrize("fov", [200.0, 270.0, 359.0])
def test_wide_partial_fields_of_view_build(fov):
    conn = _conn(fov)
    s = conn.config.sensory
    assert s.n_offsets == 2 * int(fov // 2) + 1 and not s.full_circle
    a = np.asarray(conn.network.multiplies["abc_from_sbc"].a_index)
    assert ((a >= 0).sum(axis=1) == s.n_offsets).all()  # each tree sees the whole view


def test_fov_beyond_a_circle_is_refused():
    with pytest.raises(ValidationError, match=r"SensoryConfig.fov_deg: must be at most 360"):
        ConnectomeConfig.from_dict({"sensory": {"fov_deg": 400}})


def test_the_closed_loop_refuses_a_view_its_camera_cannot_make():
    from gridbot.experiment.loop.agent import Agent
    from gridbot.experiment.protocol import Protocol
    from gridbot.world import Maze

    cfg = ConnectomeConfig.from_dict({"sensory": {"fov_deg": 270}})
    with pytest.raises(ValidationError, match=r"connectome.sensory.fov_deg = 270: .*below 180"):
        Agent(Maze.default(), Protocol.quick(), 1, cfg)
