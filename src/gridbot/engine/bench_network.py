"""A network with the paper's layer sizes and structured wiring like the connectome's, and a
plausible input driver, for timing the engine (``gridbot bench engine``).

It is not the connectome (that lives in :mod:`gridbot.connectome`); it only has the same
sizes, the same kinds of projections and trees, and similarly sparse activity:
a one-bump HDC ring shifted by rotation-cell x HDC trees, 3 grid-cell tori shifted by
velocity integrators (speed x HDC cosine trees), ABC = HDC x SBC trees, a plastic 300->500
GC->PC projection that starts empty with a recruitment drive and global PC inhibition, and
small BC / goal / decision / motor layers.
"""

from __future__ import annotations

import numpy as np

from gridbot.engine.description import STDP, Multiply, Network, Population, Projection

N_HD, GC_SIDE, N_GC_LAYERS, N_PC, N_SBC, N_BC = 360, 10, 3, 500, 36, 36
DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))  # E, N, W, S
SPACINGS = (0.25, 0.55, 1.0)  # grid spacing per layer, metres


def _ring_shift(n: int, step: int) -> np.ndarray:
    """a_index (1, n): post i reads pre (i - step) mod n."""
    return ((np.arange(n) - step) % n)[None, :]


def _torus_shift(side: int, dx: int, dy: int) -> np.ndarray:
    """(side*side,) index of the cell a bump moving by (dx, dy) comes from."""
    y, x = np.divmod(np.arange(side * side), side)
    return ((y - dy) % side) * side + (x - dx) % side


def bench_network() -> Network:
    net = Network()
    add = net.add
    # odometry encoders
    add(Population("speed", 1, input_port=True, threshold=1.0))
    add(Population("rot", 2, input_port=True, leak=False, reset="subtract"))  # 0 CW, 1 CCW
    # HDC ring: hold (delay 1) + shift trees HD(i -/+ 1) x rot, old cell inhibited by HD(i) x rot
    add(Population("hdc", N_HD, threshold=1.0))
    add(Projection("hdc_hold", "hdc", "hdc", weights=np.eye(N_HD), delay=1))
    for k, step in ((0, -1), (1, 1)):
        name = ("hdc_cw", "hdc_ccw")[k]
        add(Multiply(name, "hdc", "hdc", _ring_shift(N_HD, step), "rot", [k], a_delay=1))
        add(Multiply(name + "_off", "hdc", "hdc", _ring_shift(N_HD, 0), "rot", [k],
                     a_delay=1, sign="inh"))  # fmt: skip
    # velocity integrators: speed x HDC with cosine weights, E/W (vint_x) and N/S (vint_y)
    # per layer. They take turns: an x spike inhibits the y integrators of its layer this
    # tick and gives the charge back next tick (delay 1), so no bump moves twice at once.
    theta = np.deg2rad(np.arange(N_HD))
    step_m = 0.004  # metres per speed spike (bump of 5 HD cells shares it)
    for axis, dirs in (("x", (0, 2)), ("y", (1, 3))):
        a_w = np.zeros((N_HD, 2 * N_GC_LAYERS))
        for layer, spacing in enumerate(SPACINGS):
            for k, d in enumerate(dirs):
                cos = np.clip(np.cos(theta - d * np.pi / 2), 0, None)
                a_w[:, 2 * layer + k] = np.where(cos > 1e-9, cos, 0) * step_m / 5 / (spacing / 10)
        name = f"vint_{axis}"
        add(Population(name, 2 * N_GC_LAYERS, leak=False, reset="subtract", threshold=1.0))
        add(Multiply(f"vel_{axis}", name, "speed", np.zeros((N_HD, 2 * N_GC_LAYERS), np.int64),
                     "hdc", np.arange(N_HD), a_weight=a_w))  # fmt: skip
    turns = np.kron(np.eye(N_GC_LAYERS), np.ones((2, 2)))
    add(Projection("vint_turn", "vint_x", "vint_y", weights=turns, sign="inh"))
    add(Projection("vint_back", "vint_x", "vint_y", weights=turns, delay=1))
    # grid cells: 3 tori, hold + shift trees + inhibiting trees per cell
    n = GC_SIDE * GC_SIDE
    for layer in range(N_GC_LAYERS):
        gc = f"gc{layer}"
        add(Population(gc, n, threshold=1.0))
        add(Projection(f"{gc}_hold", gc, gc, weights=np.eye(n), delay=1))
        for axis, dirs in (("x", (0, 2)), ("y", (1, 3))):
            a_idx = np.stack([_torus_shift(GC_SIDE, *DIRS[d]) for d in dirs])
            b_idx = np.array([2 * layer, 2 * layer + 1])
            add(Multiply(f"{gc}_shift_{axis}", gc, gc, a_idx, f"vint_{axis}", b_idx, a_delay=1))
            add(Multiply(f"{gc}_off_{axis}", gc, gc, np.tile(np.arange(n), (2, 1)),
                         f"vint_{axis}", b_idx, a_delay=1, sign="inh"))  # fmt: skip
    # sensory: SBC (egocentric offsets), ABC = HDC x SBC
    add(Population("sbc", N_SBC, input_port=True))
    offs = np.arange(N_SBC) * (N_HD // N_SBC)
    abc_idx = (np.arange(N_HD)[None, :] - offs[:, None]) % N_HD
    add(Population("abc", N_HD, threshold=1.0))
    add(Multiply("abc_tree", "abc", "hdc", abc_idx, "sbc", np.arange(N_SBC), b_tau=0.0))
    # place cells: GC -> PC plastic and empty at the start; recruitment drive; inhibition
    add(Population("pc", N_PC, input_port=True, threshold=6.0, tau_m=0.01))
    for layer in range(N_GC_LAYERS):
        stdp = STDP(A=0.5, wmax=1.0, tau_pre=0.0, start_empty=True)
        add(Projection(f"gc{layer}_pc", f"gc{layer}", "pc", weights=1.0, plasticity=stdp))
    add(Projection("pc_inh", "pc", "pc", weights=1.0 - np.eye(N_PC), delay=1, sign="inh"))
    # border cells: ABC (fixed) + PC (plastic)
    add(Population("bc", N_BC, threshold=1.5))
    add(Projection("abc_bc", "abc", "bc",
                   weights=(np.arange(N_HD)[:, None] // 10 == np.arange(N_BC)) * 2.0))  # fmt: skip
    add(Projection("pc_bc", "pc", "bc", weights=1.0, tau=0.02,
                   plasticity=STDP(A=0.1, wmax=0.1, tau_pre=0.02, start_empty=True)))  # fmt: skip
    # goals: GDC x near SBC, PC -> GoalC plastic
    add(Population("gdc", 4, input_port=True))
    add(Population("goal", 4, threshold=1.5))
    add(Multiply("goal_tree", "goal", "sbc", np.tile(np.arange(4), (4, 1)) * 9, "gdc",
                 np.arange(4), a_weight=2.0))  # fmt: skip
    add(Projection("pc_goal", "pc", "goal", weights=1.0, tau=0.02,
                   plasticity=STDP(A=0.1, wmax=0.1, tau_pre=0.02, start_empty=True)))  # fmt: skip
    # decisions and motors
    add(Population("sdc", 8, input_port=True, threshold=1.0))
    add(Projection("bc_sdc", "bc", "sdc", weights=(np.arange(N_BC)[:, None] * 8 // N_BC
                                                   == np.arange(8)) * 2.0, sign="inh"))  # fmt: skip
    add(Projection("sdc_wta", "sdc", "sdc", weights=1.0 - np.eye(8), delay=1, sign="inh"))
    add(Population("lmc", 1, threshold=1.0))
    lmc_idx = np.arange(N_HD)[:, None]
    add(Multiply("lmc_tree", "lmc", "hdc", lmc_idx, "sdc", np.arange(N_HD) * 8 // N_HD))
    add(Population("amc", 2, threshold=1.0))
    sect = np.arange(N_HD) * 8 // N_HD  # heading sector of each HD cell
    amc_idx = np.full((8 * 8, 2), -1)
    b_amc = np.repeat(np.arange(8), 8)
    for j, (want, have) in enumerate(zip(b_amc, np.tile(np.arange(8), 8), strict=True)):
        if want != have:
            amc_idx[j, 0 if (want - have) % 8 > 4 else 1] = int(np.flatnonzero(sect == have)[0])
    add(Multiply("amc_tree", "amc", "hdc", amc_idx, "sdc", b_amc, a_tau=0.02))
    add(Projection("amc_inh", "amc", "amc", weights=1.0 - np.eye(2), delay=1, sign="inh"))
    return net


class BenchDriver:
    """Plausible inputs: a robot wandering with turning, speed, borders and decisions.

    ``inputs(t)`` returns the tick's input dict; everything is precomputed so the timed
    loop only indexes arrays. The first tick seeds one HDC bump and one bump per GC layer.
    """

    def __init__(self, n_ticks: int, seed: int = 0) -> None:
        rng = np.random.default_rng(seed)
        self.n = n_ticks
        turn = np.cumsum(rng.normal(0, 0.3, n_ticks)).clip(-2, 2)  # deg/tick
        self.rot = np.zeros((n_ticks, 2))
        self.rot[:, 0] = np.clip(-turn, 0, None) * 0.5
        self.rot[:, 1] = np.clip(turn, 0, None) * 0.5
        self.speed = (rng.random(n_ticks) < 0.5) * 1.5  # ~ half the ticks a speed spike
        self.sbc = np.zeros((n_ticks, N_SBC))
        centre = np.cumsum(rng.integers(-1, 2, n_ticks)) % N_SBC
        near = rng.random(n_ticks) < 0.3
        for w in range(3):
            self.sbc[np.arange(n_ticks), (centre + w) % N_SBC] = 2.0 * near
        self.gdc = (rng.random((n_ticks, 4)) < 0.01) * 2.0
        self.sdc = np.zeros((n_ticks, 8))
        self.sdc[np.arange(n_ticks), np.repeat(rng.integers(0, 8, n_ticks // 50 + 1), 50)[
            :n_ticks]] = 1.5  # fmt: skip
        self.recruit = {int(t): k % N_PC for k, t in enumerate(range(0, n_ticks, 97))}

    def inputs(self, t: int) -> dict[str, np.ndarray]:
        out = {"speed": self.speed[t : t + 1], "rot": self.rot[t], "sbc": self.sbc[t],
               "gdc": self.gdc[t], "sdc": self.sdc[t]}  # fmt: skip
        if t in self.recruit:  # the recruitment drive: one new PC every 97 ticks
            pc = np.zeros(N_PC)
            pc[self.recruit[t]] = 100.0
            out["pc"] = pc
        return out

    def arrays(self, start: int = 0, n: int | None = None) -> dict:
        """Ticks ``start .. start + n - 1`` of :meth:`inputs` as ``(ticks, size)`` arrays, for
        :meth:`Simulator.run_inputs` (the sparse recruitment drive as a scipy CSR matrix)."""
        import scipy.sparse as sp

        n = self.n - start if n is None else n
        sl = slice(start, start + n)
        rows = [t - start for t in self.recruit if start <= t < start + n]
        cols = [self.recruit[t + start] for t in rows]
        pc = sp.csr_array((np.full(len(rows), 100.0), (rows, cols)), shape=(n, N_PC))
        return {"speed": self.speed[sl, None], "rot": self.rot[sl], "sbc": self.sbc[sl],
                "gdc": self.gdc[sl], "sdc": self.sdc[sl], "pc": pc}  # fmt: skip


def seed_bumps(sim) -> None:
    """Start one HDC bump (5 cells) and one disc bump (5 cells) per GC torus, as if they
    had spiked on the previous tick (the delay-1 hold projections carry them on)."""
    sim.set_previous_spikes("hdc", [358, 359, 0, 1, 2])
    for layer in range(N_GC_LAYERS):
        c = 4 + layer
        disc = [c * GC_SIDE + c, c * GC_SIDE + c + 1, c * GC_SIDE + c - 1,
                (c + 1) * GC_SIDE + c, (c - 1) * GC_SIDE + c]  # fmt: skip
        sim.set_previous_spikes(f"gc{layer}", disc)


def census(sim) -> dict[str, int]:
    """Synapses of the benchmark network: fixed (non-zero weights), plastic, trees."""
    net = sim.network
    w = sim.weights
    fixed = sum(int(np.count_nonzero(w(k, writable=False))) for k, p in net.projections.items()
                if p.plasticity is None)  # fmt: skip
    plastic = sum(sim.n_synapses(k) for k, p in net.projections.items() if p.plasticity)
    trees = sum(int(np.count_nonzero(m.a_index >= 0)) for m in net.multiplies.values())
    return {"fixed": fixed, "plastic": plastic, "trees": trees}
