"""Plots of the connectome (each takes ``ax=None`` and returns the axes; no rcParams).

``wiring_diagram`` draws every population as a box and every projection / dendritic
tree set between two populations as an arrow, read from the network description itself.
"""

from __future__ import annotations

import numpy as np

# (x, y) of each population in the diagram: sensors left, motor right
POSITIONS: dict[str, tuple[float, float]] = {
    "speed": (0, 7), "rot": (0, 9), "hdc": (2, 9), "gc_vx": (2, 6.6), "gc_vy": (2, 5.4),
    "gc0": (4, 7.6), "gc1": (4, 6.6), "gc2": (4, 5.6), "sbc": (0, 3), "abc": (2, 3),
    "bcv": (4, 3), "bc": (8, 3), "relay0": (5, 1.5), "relay1": (5, 0.2), "relay": (6, 0.9),
    "token": (7, 0.2), "tonic": (5.4, 8.6), "pc": (6.5, 6.6), "gdc": (0, 1), "goal_vis": (2, 1),
    "goalc": (8, 1.5), "sdc": (10, 3), "hd8": (10, 9), "hd36": (10, 7.5), "lmc": (12, 8),
    "amc": (12, 5), "sdc_race": (10, 1.2), "sdc_clock": (12, 2.3),
}  # fmt: skip

STYLE = {
    "exc": ("tab:blue", "-"),
    "inh": ("tab:red", "-"),
    "stdp": ("tab:green", "--"),
    "multiply": ("tab:purple", "-"),
}
BEND = {"exc": 0.05, "inh": -0.12, "stdp": 0.1, "multiply": 0.2}


def edges(network) -> list[tuple[str, str, str, str]]:
    """``(pre, post, kind, label)`` for every description between two populations."""
    out = []
    for p in network.projections.values():
        kind = "stdp" if p.plasticity is not None else p.sign
        out.append((p.pre, p.post, kind, p.name))
    for m in network.multiplies.values():
        kind = "multiply" if m.sign == "exc" else "inh"
        out.append((m.a_pre, m.post, kind, m.name))
        out.append((m.b_pre, m.post, kind, m.name))
    for c in network.conjunctions.values():
        out += [(c.a_pre, c.post, "multiply", c.name), (c.b_pre, c.post, "multiply", c.name)]
    for g in network.maps.values():  # the map: taught by teach, read at the position
        out += [(g.x_pre, g.post, "multiply", g.name), (g.y_pre, g.post, "multiply", g.name),
                (g.teach, g.post, "stdp", g.name)]  # fmt: skip
    return out


def wiring_diagram(connectome, ax=None):
    """The connectome's wiring, drawn from its network description."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(14, 8))
    net = connectome.network
    pos = {k: POSITIONS.get(k, (13, i * 0.6)) for i, k in enumerate(net.populations)}
    seen = set()
    for pre, post, kind, _ in edges(net):
        if pre == post or (pre, post, kind) in seen:
            continue
        seen.add((pre, post, kind))
        colour, ls = STYLE[kind]
        a, b = np.array(pos[pre]), np.array(pos[post])
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=10, color=colour,
                                     linestyle=ls, lw=1.0, alpha=0.7, shrinkA=16, shrinkB=16,
                                     connectionstyle=f"arc3,rad={BEND[kind]}"))  # fmt: skip
    for name, p in net.populations.items():
        x, y = pos[name]
        self_loop = any(a == b == name for a, b, _, _ in edges(net))
        ax.text(x, y, f"{name}\n{p.size}" + (" ↻" if self_loop else ""), ha="center",
                va="center", fontsize=8,
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.3"})  # fmt: skip
    for kind, (colour, ls) in STYLE.items():
        ax.plot([], [], color=colour, linestyle=ls, label={
            "exc": "excitatory", "inh": "inhibitory", "stdp": "plastic (STDP)",
            "multiply": "multiplicative trees (eq. 4)"}[kind])  # fmt: skip
    ax.legend(loc="lower right", fontsize=8)
    ax.set_xlim(-1, 13.5)
    ax.set_ylim(-0.8, 10)
    ax.set_axis_off()
    ax.set_title(f"Gridbot connectome: {net.n_neurons} neurons (↻ = self/recurrent)")
    return ax


def place_fields(connectome, sim, xs: np.ndarray, ys: np.ndarray, ax=None):
    """Every recruited PC's field on the grid ``xs x ys`` (PC0 red, PC1 blue), computed
    from the learned GC -> PC weights (paper Fig. 3B)."""
    import matplotlib.pyplot as plt

    from gridbot.connectome import decode

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    types = decode.pc_types(connectome, sim)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for kind, colour, label in ((0, "tab:red", "PC0"), (1, "tab:blue", "PC1")):
        pcs = np.flatnonzero(types == kind)
        if pcs.size == 0:
            continue
        fire = decode.pc_firing(connectome, sim, pts, pcs).any(axis=1)
        ax.scatter(pts[fire, 0], pts[fire, 1], s=1, c=colour, label=f"{label} ({pcs.size})")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right", fontsize=8, markerscale=6)
    return ax


def border_map(positions: np.ndarray, fired: np.ndarray, direction: int, deg: float,
               ax=None, colour: str = "tab:red", label: str = ""):  # fmt: skip
    """Positions where border cell ``direction`` fired (``fired``: (T, n_bc) bool)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    on = fired[:, direction]
    ax.scatter(positions[on, 0], positions[on, 1], s=2, c=colour,
               label=label or f"BC {deg:.0f}°")  # fmt: skip
    ax.set_aspect("equal")
    return ax
