"""Constants shared by every layer (imported by ``engine``, ``world``, ``connectome`` and
``experiment`` alike, so each is defined once).

``TICK_S``: one tick of the closed loop, 10 ms of robot time (paper §5). The world steps
its physics, the connectome updates every population and the recording writes one row
per tick; nothing else may choose a different tick.

``MAX_FOV_DEG``: a camera's field of view must be below this (a depth camera cannot see
behind itself; the connectome's sensory border cells and the world's scan use the same
bound).
"""

TICK_S: float = 0.01
MAX_FOV_DEG: float = 180.0
