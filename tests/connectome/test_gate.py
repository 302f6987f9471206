"""The gate: a 35 m GC module that vetoes place cells away from where they were learned,
so the place code is unique over 35 m (worlds up to 30 m) without changing the score."""

from __future__ import annotations

import numpy as np
import pytest

from gridbot.analysis.aliasing import farthest_firing, map_open_room
from gridbot.connectome import Connectome, ConnectomeConfig


def test_no_place_cell_fires_more_than_2_m_from_where_it_was_learned_in_a_30_m_room():
    """The default connectome (the gate on): of the 200 or more PCs a 30 m room recruits,
    none fires more than 2 m from its learning point; without the gate (the same modules,
    ``place.gate_layer: null``) the place code repeats every 7 m and every PC fires again
    far away. The decoder follows the robot over the whole room."""
    conn = Connectome()
    assert conn.place_range() == pytest.approx(35.0)
    room = map_open_room(conn)  # a lawn-mower, rows 3 m apart, over an open 30 m room
    assert len(room.learned) >= 200
    far, _ = farthest_firing(conn, room)
    assert far.max() <= 2.0, f"{np.count_nonzero(far > 2)} PCs fire up to {far.max():.1f} m away"
    assert np.hypot(*(room.brain.position() - room.poses[-1][:2])) < 0.1
    open_gate = Connectome(ConnectomeConfig.from_dict({"place": {"gate_layer": None}}))
    assert open_gate.place_range() == pytest.approx(7.0)
    far, _ = farthest_firing(open_gate, map_open_room(open_gate))
    assert np.mean(far > 2.0) > 0.9 and far.max() > 20.0  # the 7 m copies, up to ~28 m off


def test_the_gate_must_be_a_module_of_weight_0():
    from gridbot.errors import ValidationError

    with pytest.raises(ValidationError, match=r"gate_layer: module 3 counts in the place score"):
        ConnectomeConfig.from_dict({"place": {"gate_layer": 3}})
    with pytest.raises(ValidationError, match=r"gate_layer: 7 is not a GC module"):
        ConnectomeConfig.from_dict({"place": {"gate_layer": 7}})
