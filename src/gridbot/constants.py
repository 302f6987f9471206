"""Constants shared by every layer (imported by ``engine``, ``world``, ``connectome`` and
``experiment`` alike, so each is defined once).

``TICK_S``: one tick of the closed loop, 10 ms of robot time (paper §5). The world steps
its physics, the connectome updates every population and the recording writes one row
per tick; nothing else may choose a different tick.

``MAX_FOV_DEG``: the world's camera field of view must be below this (a depth camera
cannot see behind itself); the closed loop (``gridbot run``) builds its camera from the
connectome's field of view, so it refuses a wider one.

``MAX_SENSORY_FOV_DEG``: the connectome's sensory border cells cover at most this (a 360°
lidar, as replayed from a ROS bag by ``gridbot map``).
"""

TICK_S: float = 0.01
MAX_FOV_DEG: float = 180.0
MAX_SENSORY_FOV_DEG: float = 360.0
