"""The engine demo network: a small head-direction ring and velocity integrators, driven
for a few seconds (``gridbot demo`` draws it as a spike raster: :mod:`gridbot.plots.demo`).

The ring has 36 cells (10 degrees each) holding one bump by delay-1 self-excitation; a
CCW (CW) rotation-cell spike shifts the bump by one cell through HD(i-1) x CCW
(HD(i+1) x CW) multiplicative trees and turns the old cell off through HD(i) x rot trees.
The rotation cells are no-leak integrate-and-fire counters (one spike per 10 degrees of
turn); four velocity integrators multiply a speed cell by the heading with cosine
weights (E, N, W, S), so their rates follow the heading as it turns.
"""

from __future__ import annotations

import numpy as np

from gridbot.engine.description import Multiply, Network, Population, Probe, Projection
from gridbot.engine.simulator import Simulator

N_HD = 36


def demo_network() -> Network:
    net = Network()
    net.add(Population("rot", 2, input_port=True, leak=False, reset="subtract"))  # CW, CCW
    net.add(Population("speed", 1, input_port=True))
    net.add(Population("hdc", N_HD, input_port=True))
    net.add(Projection("hold", "hdc", "hdc", weights=np.eye(N_HD), delay=1))
    ring = np.arange(N_HD)
    for k, step in ((0, -1), (1, 1)):
        name = ("cw", "ccw")[k]
        net.add(Multiply(name, "hdc", "hdc", ((ring - step) % N_HD)[None], "rot", [k],
                         a_delay=1))  # fmt: skip
        net.add(Multiply(f"{name}_off", "hdc", "hdc", ring[None], "rot", [k], a_delay=1,
                         sign="inh"))  # fmt: skip
    theta = np.deg2rad(ring * 360 / N_HD)
    cos = np.stack([np.clip(np.cos(theta - d * np.pi / 2), 0, None) for d in range(4)], 1)
    net.add(Population("vint", 4, leak=False, reset="subtract"))
    net.add(Multiply("vel", "vint", "speed", np.zeros((N_HD, 4), np.int64), "hdc", ring,
                     a_weight=np.where(cos > 1e-9, cos, 0.0) * 0.35))  # fmt: skip
    for name in ("rot", "speed", "hdc", "vint"):
        net.add(Probe(name))
    return net


def turn_profile(n_ticks: int) -> np.ndarray:
    """Degrees turned per tick: CCW, pause, CW, then a slow CCW sweep."""
    t = np.arange(n_ticks) / n_ticks
    return np.select([t < 0.3, t < 0.4, t < 0.65], [9.0, 0.0, -6.0], 3.0)


def run_demo(seconds: float = 5.0, backend: str = "numpy", seed: int = 1) -> Simulator:
    net = demo_network()
    sim = Simulator(net, backend=backend, seed=seed)
    n = int(round(seconds / net.dt))
    turn = turn_profile(n)
    rng = np.random.default_rng(seed)
    for t in range(n):
        inputs = {
            "rot": np.array([max(-turn[t], 0.0), max(turn[t], 0.0)]) / 10.0,  # 1 spike / 10°
            "speed": np.array([2.0 * (rng.random() < 0.6)]),
        }
        if t == 0:  # calibration: the bump starts at heading 0
            inputs["hdc"] = np.isin(np.arange(N_HD), [35, 0, 1]) * 2.0
        sim.step(inputs)
    return sim
