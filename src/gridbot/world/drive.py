"""A seeded random-walk driver (for soaks, benchmarks and demos; not the SNN's policy).

It drives forward at a random cruising speed while its yaw rate follows an
Ornstein-Uhlenbeck process. When the middle third of the scan reports a wall closer
than ``avoid_distance`` it usually turns away towards the more open side, but with
probability ``p_ignore`` per encounter it keeps going, and it never sees walls outside
the camera's field of view, so it hits walls now and then, as a careless robot would.
"""

from __future__ import annotations

import math

import numpy as np

from gridbot.seeding import derive
from gridbot.world.observation import Observation


class RandomWalk:
    def __init__(
        self,
        max_v: float,
        max_omega: float,
        seed: int = 0,
        *,
        avoid_distance: float = 0.35,
        p_ignore: float = 0.1,
        tau: float = 1.0,
    ) -> None:
        self.max_v, self.max_omega = max_v, max_omega
        self.rng = derive(seed, "drive", "random_walk")
        self.avoid_distance = avoid_distance
        self.p_ignore = p_ignore
        self.decay = math.exp(-0.01 / tau)  # OU yaw rate: correlation time tau (s)
        # per-tick kick so that the stationary std of omega is 0.35 max_omega
        self.kick = 0.35 * max_omega * math.sqrt(1.0 - self.decay**2)
        self.omega = 0.0
        self.v = 0.6 * max_v
        self._avoiding = 0  # ticks left in an avoidance turn (+/- sign = direction)
        self._ignoring = 0

    def __call__(self, obs: Observation) -> tuple[float, float]:
        rng = self.rng
        # OU yaw rate and occasional new cruising speed
        noise = rng.standard_normal()
        self.omega = self.decay * self.omega + self.kick * noise
        if rng.random() < 0.002:
            self.v = rng.uniform(0.3, 1.0) * self.max_v
        if self._avoiding:
            step = 1 if self._avoiding > 0 else -1
            self._avoiding -= step
            return 0.1 * self.max_v, step * self.max_omega
        scan = obs.scan
        n = len(scan)
        mid = scan[n // 3 : n - n // 3]
        near = np.nanmin(mid) if np.isfinite(mid).any() else math.inf
        if self._ignoring:
            self._ignoring -= 1
        elif near < self.avoid_distance:
            if rng.random() < self.p_ignore:
                self._ignoring = 100
            else:
                left = np.nan_to_num(scan[n // 2 :], nan=0.0, posinf=10.0).mean()
                right = np.nan_to_num(scan[: n // 2], nan=0.0, posinf=10.0).mean()
                turn = 1 if left >= right else -1
                self._avoiding = turn * int(rng.integers(60, 200))
                self.omega = 0.0
        omega = float(np.clip(self.omega, -self.max_omega, self.max_omega))
        return self.v, omega
