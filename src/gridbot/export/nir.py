"""``gridbot export RUN --nir FILE``: the connectome as a NIR graph with the learned weights.

NIR (the Neuromorphic Intermediate Representation) describes a network as continuous-time
nodes joined by edges; the inputs of a node are summed. The mapping (docs/formats.md):

- a population -> one neuron node named after it: a memoryless threshold unit or any leaky
  population -> ``LIF`` (``tau`` = tau_m, ``r``, ``v_leak`` = r x bias, ``v_threshold``,
  ``v_reset`` = 0); an exact non-leaky counter -> ``IF`` (``r`` = r / tau_m,
  ``v_threshold``, ``v_reset`` = 0);
- a projection -> ``Linear`` (weight ``(post, pre)`` = +-W.T, negative for inhibition)
  holding the run's last learned weights; a delay of d ticks -> a ``Delay`` node of
  d x dt seconds before it (one per pre population and delay); a current trace with
  tau > 0 -> an ``LI`` node (tau, r = tau / dt) before it;
- a population with an input port -> an ``Input`` node ``input_<population>``; the motor
  cells the robot reads (LMC, AMC) -> ``Output`` nodes.

NIR cannot express the multiplicative dendritic trees (``Multiply``, eq. 4 of the paper),
STDP and its gates (the learned weights are exported frozen), or the constant input of a
non-leaky counter; these are listed in the graph's metadata ``left_out`` (JSON, with
counts), the trees' full description under ``multiply``, and what the kept nodes do
differently from our discrete-time update under ``differences``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import nir
import numpy as np

from gridbot import __version__
from gridbot.export import PAPER
from gridbot.export.cells import cell_type, layer_of

#: populations whose spikes the robot's motor readout reads (``Brain.command``)
OUTPUTS = ("lmc", "amc")

DISCRETISATION = (
    "gridbot steps the network every dt seconds (forward Euler of tau_m dv/dt = -v + r I, "
    "or dv/dt = r I / tau_m without leak), a spike being 1 for one tick; a simulator that "
    "integrates these NIR nodes the same way (Euler, step dt, inputs summed, zero-delay "
    "edges in topological order, Delay nodes as whole ticks) follows the same equations, "
    "except for the differences listed under 'differences' and what is under 'left_out'."
)

DIFFERENCES = {
    "memoryless threshold units": (
        "tau_m = dt with leak: in gridbot v = r I exactly each tick (an Euler step of a "
        "LIF with tau = dt); in continuous time a LIF with tau = 10 ms keeps a decaying "
        "voltage between inputs"
    ),
    "subtractive reset": (
        "gridbot's counters reset by v -= threshold (the charge above threshold is kept); "
        "NIR's IF resets to v_reset (0 here), so a counter loses its remainder at each spike"
    ),
    "threshold": "gridbot fires when v >= threshold, NIR when v > v_threshold",
    "zero-delay edges": (
        "gridbot updates the populations of one tick in a topological order of the "
        "zero-delay edges (a d0 synapse delivers within the tick); NIR has no tick"
    ),
    "traces": (
        "a current trace x <- x exp(-dt/tau) + s is an LI node (tau, r = tau/dt); its Euler "
        "step decays by 1 - dt/tau instead of exp(-dt/tau)"
    ),
}


def _full(n: int, value: float) -> np.ndarray:
    return np.full(n, float(value))


def _neuron(pop, dt: float, conn) -> nir.NIRNode:
    """The NIR node of a population (its description in the node's metadata)."""
    n = pop.size
    if not pop.leak:
        kind = "counter"
    elif abs(pop.tau_m - dt) < 1e-15:
        kind = "threshold unit"
    else:
        kind = "leaky unit"
    meta = {
        "population": pop.name,
        "cell_type": cell_type(pop.name),
        "layer": layer_of(conn).get(pop.name, ""),
        "unit_kind": kind,
        "tau_m_s": float(pop.tau_m),
        "r": float(pop.r),
        "threshold": float(pop.threshold),
        "threshold_rule": "v >= threshold",
        "reset": pop.reset,
        "bias": float(pop.bias),
        "refractory_ticks": int(pop.refractory),
        "noise_std": float(pop.noise_std),
        "input_port": bool(pop.input_port),
    }
    thr, zero = _full(n, pop.threshold), np.zeros(n)
    if pop.leak:
        return nir.LIF(
            tau=_full(n, pop.tau_m), r=_full(n, pop.r), v_leak=_full(n, pop.r * pop.bias),
            v_threshold=thr, v_reset=zero, metadata=meta,
        )  # fmt: skip
    return nir.IF(r=_full(n, pop.r / pop.tau_m), v_threshold=thr, v_reset=zero, metadata=meta)


def _trees(m) -> int:
    """The trees of a Multiply (as ``gridbot census`` counts them: present, weight > 0)."""
    return int(np.count_nonzero((m.a_index >= 0) & (m.a_weight > 0)))


def _stdp(p) -> dict:
    s = p.plasticity
    return {
        "A": s.A, "wmax": s.wmax, "tau_pre_s": s.tau_pre, "decay_per_s": s.decay,
        "start_empty": s.start_empty, "gate": s.gate,
    }  # fmt: skip


class _Graph:
    """Nodes, edges and the left-out list, filled in by the steps of :func:`graph`."""

    def __init__(self, conn: Any, get: Callable[[str], np.ndarray]) -> None:
        self.conn, self.get = conn, get
        self.net, self.dt = conn.network, conn.network.dt
        self.pops = self.net.populations
        self.nodes: dict[str, nir.NIRNode] = {}
        self.edges: list[tuple[str, str]] = []
        self.left: list[dict] = []

    def port(self, kind: str, name: str, pop: str, role: str, **meta) -> None:
        """An Input node into ``pop`` or an Output node out of it."""
        shape = {kind.lower(): np.array([self.pops[pop].size])}
        node = nir.Input(input_type=shape) if kind == "Input" else nir.Output(output_type=shape)
        node.metadata = {"role": role, **meta}
        self.nodes[name] = node
        self.edges.append((name, pop) if kind == "Input" else (pop, name))

    def leave_out(self, kind: str, name: str, why: str, **details) -> None:
        self.left.append({"kind": kind, "name": name, **details, "why": why})

    def populations(self) -> None:
        for pop in self.pops.values():
            self.nodes[pop.name] = _neuron(pop, self.dt, self.conn)
            if pop.input_port:
                self.port("Input", f"input_{pop.name}", pop.name, "input port: current per tick")
            if pop.bias and not pop.leak:
                self.port(
                    "Input", f"bias_{pop.name}", pop.name,
                    "left out: the constant input of a non-leaky unit, to feed every tick",
                    bias=float(pop.bias),
                )  # fmt: skip
                self.leave_out(
                    "bias of a non-leaky unit", pop.name,
                    f"NIR's IF has no constant input (Input node bias_{pop.name})",
                    bias=float(pop.bias), neurons=pop.size,
                )  # fmt: skip
            for what, value in (("refractory", pop.refractory), ("noise", pop.noise_std)):
                if value:
                    self.leave_out(what, pop.name, f"NIR's neurons have no {what}",
                                   value=float(value), neurons=pop.size)  # fmt: skip

    def _after(self, source: str, name: str, node: nir.NIRNode) -> str:
        """A Delay or trace node after ``source``, shared by the projections that use it."""
        if name not in self.nodes:
            self.nodes[name] = node
            self.edges.append((source, name))
        return name

    def projections(self) -> None:
        for p in self.net.projections.values():
            n, source = self.pops[p.pre].size, p.pre
            if p.delay:
                delay = nir.Delay(delay=_full(n, p.delay * self.dt), metadata={"ticks": p.delay})
                source = self._after(source, f"delay_{p.pre}_{p.delay}", delay)
            if p.tau:  # x <- x exp(-dt/tau) + s: a leaky integrator of the spikes
                trace = nir.LI(tau=_full(n, p.tau), r=_full(n, p.tau / self.dt),
                               v_leak=np.zeros(n), metadata={"tau_s": float(p.tau)})  # fmt: skip
                name = f"trace_{p.pre}_{p.delay}_{p.tau:g}".replace(".", "p")
                source = self._after(source, name, trace)
            w = np.asarray(self.get(p.name), dtype=np.float64)
            meta = {
                "pre": p.pre, "post": p.post, "sign": p.sign, "delay_ticks": int(p.delay),
                "tau_s": float(p.tau), "synapses": int(np.count_nonzero(w)),
                "plastic": p.plasticity is not None,
            }  # fmt: skip
            if p.plasticity is not None:
                meta["stdp"] = json.dumps(_stdp(p))
                self.leave_out("STDP", p.name, "NIR has no plasticity: the learned weights are "
                               "exported frozen", **_stdp(p))  # fmt: skip
            sign = -1.0 if p.sign == "inh" else 1.0
            self.nodes[p.name] = nir.Linear(weight=sign * w.T, metadata=meta)
            self.edges += [(source, p.name), (p.name, p.post)]

    def multiplies(self) -> dict[str, dict]:
        """List the trees as left out; Input / Output ports where they would connect."""
        described: dict[str, dict] = {}
        into: dict[str, list[str]] = {}
        out_of: dict[str, list[str]] = {}
        for c in self.net.conjunctions.values():
            self.leave_out("Conjunction", c.name, "NIR has no node that multiplies two "
                           "inputs", post=c.post, a_pre=c.a_pre, b_pre=c.b_pre,
                           pairs=int(np.count_nonzero(c.table >= 0)))  # fmt: skip
        for g in self.net.maps.values():
            self.leave_out("MapMemory", g.name, "NIR has no plasticity and no node that "
                           "reads a map round a position", post=g.post, x_pre=g.x_pre,
                           y_pre=g.y_pre, teach=g.teach, shape=list(g.shape),
                           window=list(g.window))  # fmt: skip
        for m in self.net.multiplies.values():
            self.leave_out("Multiply", m.name, "NIR has no node that multiplies two inputs "
                           "(paper eq. 4)", post=m.post, a_pre=m.a_pre, b_pre=m.b_pre,
                           trees=_trees(m))  # fmt: skip
            described[m.name] = {
                "post": m.post, "a_pre": m.a_pre, "b_pre": m.b_pre, "sign": m.sign,
                "a_index": m.a_index, "a_weight": m.a_weight, "b_index": m.b_index,
                "b_weight": m.b_weight, "a_delay_ticks": int(m.a_delay),
                "b_delay_ticks": int(m.b_delay), "a_tau_s": float(m.a_tau),
                "b_tau_s": float(m.b_tau),
            }  # fmt: skip
            into.setdefault(m.post, []).append(m.name)
            for pre in dict.fromkeys((m.a_pre, m.b_pre)):
                out_of.setdefault(pre, []).append(m.name)
        for pop, names in into.items():
            self.port("Input", f"trees_to_{pop}", pop, "left out: the current of "
                      "multiplicative trees", multiplies=json.dumps(names))  # fmt: skip
        for pop, names in out_of.items():
            self.port("Output", f"trees_from_{pop}", pop, "left out: an input of "
                      "multiplicative trees", multiplies=json.dumps(names))  # fmt: skip
        return described

    def ends(self) -> None:
        """Inputs before the root populations (NIR requires them), Outputs after the motor
        cells and the leaves."""
        sources = {a for a, _ in self.edges}
        targets = {b for _, b in self.edges}
        for pop in self.pops:
            if pop not in targets:
                driven = "v_leak (its bias)" if self.pops[pop].bias else "nothing in this network"
                self.port("Input", f"input_{pop}", pop, f"none: the unit is driven by {driven}")
            if pop in OUTPUTS:
                self.port("Output", f"output_{pop}", pop, "motor readout (Brain.command)")
            elif pop not in sources:
                self.port("Output", f"output_{pop}", pop, "read by the decoders / decisions")

    def counts(self) -> dict[str, int]:
        counts: dict[str, int] = {}
        for item in self.left:
            counts[item["kind"]] = counts.get(item["kind"], 0) + 1
        counts["Multiply trees"] = sum(_trees(m) for m in self.net.multiplies.values())
        counts["STDP gates"] = sum(
            1 for p in self.net.projections.values() if p.plasticity and p.plasticity.gate
        )
        return counts


def graph(
    conn: Any,
    weights: Callable[[str], np.ndarray] | Mapping[str, np.ndarray],
    metadata: Mapping[str, Any] | None = None,
) -> nir.NIRGraph:
    """The NIR graph of a :class:`~gridbot.connectome.Connectome`; ``weights(name)`` (or
    ``weights[name]``) gives each projection's ``(pre, post)`` weights, e.g. a simulator's
    ``sim.weights``."""
    g = _Graph(conn, weights.__getitem__ if isinstance(weights, Mapping) else weights)
    g.populations()
    g.projections()
    described = g.multiplies()
    g.ends()
    meta = {
        "generator": f"gridbot {__version__} (gridbot export --nir)",
        "paper": PAPER,
        "dt_s": float(g.dt),
        "discretisation": DISCRETISATION,
        "left_out": json.dumps(g.left),
        "left_out_counts": json.dumps(g.counts()),
        "differences": json.dumps(DIFFERENCES),
        "multiply": described,
        **(metadata or {}),
    }
    return nir.NIRGraph(nodes=g.nodes, edges=g.edges, metadata=meta)


def write(data: Any, path: Path) -> dict:
    """Write the NIR graph of a finished run (``data``: a RunData) with the weights its
    network had learned by its last tick; returns the node counts by type."""
    brain = data.brain
    g = graph(brain.conn, brain.sim.weights, {
        "run": str(data.out), "seed": int(data.seed), "weights_at_tick": int(data.n_ticks),
        "world": data.maze.name,
    })  # fmt: skip
    nir.write(str(path), g)
    kinds: dict[str, int] = {}
    for node in g.nodes.values():
        kinds[type(node).__name__] = kinds.get(type(node).__name__, 0) + 1
    left = json.loads(g.metadata["left_out_counts"])
    return {"nodes": len(g.nodes), "edges": len(g.edges), "node_types": kinds, "left_out": left}
