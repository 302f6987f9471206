"""Random networks and inputs for the engine's backend-equivalence tests.

A module of its own, with a name unique among the test directories (not ``conftest``:
``pytest tests/engine tests/connectome`` imports both conftest files under the one name
``conftest``, so ``from conftest import ...`` found the connectome's).
"""

from __future__ import annotations

import numpy as np

from gridbot.engine import STDP, Multiply, Network, Population, Probe, Projection


def random_network(seed: int, n_pops: int = 5, single_tree: bool = False) -> Network:
    """A random network with delays, traces, multiplies, STDP (some start empty), noise,
    refractoriness, both resets and both leaks. Forward edges may have delay 0, backward
    edges and self-projections always have delay >= 1, so there is no zero-delay cycle."""
    rng = np.random.default_rng(seed)
    net = Network()
    names = [f"p{i}" for i in range(n_pops)]
    for i, name in enumerate(names):
        net.add(
            Population(
                name,
                int(rng.integers(1, 30)),
                tau_m=float(rng.choice([0.01, 0.03, 0.1])),
                threshold=float(rng.uniform(0.5, 1.5)),
                reset=str(rng.choice(["zero", "subtract"])),
                leak=bool(rng.random() < 0.7),
                refractory=int(rng.integers(0, 3)),
                input_port=i < 2,
                bias=float(rng.choice([0.0, 0.1])),
                noise_std=float(rng.choice([0.0, 0.0, 0.3])),
            )
        )
    sizes = {k: p.size for k, p in net.populations.items()}
    k = 0
    for a in names:
        for b in names:
            if rng.random() > 0.5:
                continue
            fwd = names.index(a) < names.index(b)
            delay = int(rng.integers(0, 3)) if fwd else int(rng.integers(1, 3))
            w = rng.random((sizes[a], sizes[b])) * (rng.random((sizes[a], sizes[b])) < 0.4)
            plastic = None
            if rng.random() < 0.4:
                plastic = STDP(
                    A=float(rng.uniform(0.05, 0.5)),
                    wmax=float(rng.uniform(0.5, 2.0)),
                    tau_pre=float(rng.choice([0.0, 0.02])),
                    decay=float(rng.choice([0.0, 0.5])),
                    start_empty=bool(rng.random() < 0.5),
                )
            net.add(
                Projection(
                    f"j{k}",
                    a,
                    b,
                    weights=w * 0.8,
                    tau=float(rng.choice([0.0, 0.02, 0.05])),
                    delay=delay,
                    sign=str(rng.choice(["exc", "exc", "inh"])),
                    plasticity=plastic,
                )  # fmt: skip
            )
            k += 1
    for j in range(2):
        post, a, b = names[-1 - j], names[0], names[1]
        m = 1 if single_tree else int(rng.integers(1, 8))
        a_index = rng.integers(-1, sizes[a], size=(m, sizes[post]))
        net.add(
            Multiply(
                f"m{j}",
                post,
                a,
                a_index,
                b,
                rng.integers(0, sizes[b], size=m),
                a_weight=rng.random((m, sizes[post])) * 2,
                b_weight=rng.random(m) * 2,
                a_tau=0.02,
                b_tau=float(rng.choice([0.0, 0.03])),
                a_delay=int(rng.integers(0, 2)) if names.index(a) < names.index(post) else 1,
                b_delay=int(rng.integers(0, 2)) if names.index(b) < names.index(post) else 1,
                sign=str(rng.choice(["exc", "inh"])),
            )  # fmt: skip
        )
    for name in names:
        net.add(Probe(name))
    return net


def random_inputs(seed: int, net: Network, n_ticks: int) -> list[dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed + 1000)
    ports = [p for p in net.populations.values() if p.input_port]
    return [
        {p.name: rng.random(p.size) * 2.5 * (rng.random(p.size) < 0.5) for p in ports}
        for _ in range(n_ticks)
    ]
