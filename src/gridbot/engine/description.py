"""Model description: populations, projections, dendritic trees, plasticity, probes.

These are small, validated, immutable, plain-data objects (Nengo's split of description
from builder). A :class:`Network` collects them; :func:`gridbot.engine.build.build` compiles
a network once into flat arrays; a simulator steps those arrays.

Conventions (see ``docs/engine.md``):

- One tick is ``Network.dt`` seconds (10 ms by default).
- LIF (paper eq. 1), Euler: ``v += dt/tau_m * (-v + r*I)`` (leak) or ``v += dt/tau_m * r*I``
  (no leak). Spike when ``v >= threshold``; reset to 0 or by subtraction.
- Trace (eq. 2): ``x <- x*exp(-dt/tau) + s_pre``; ``tau == 0`` makes ``x`` the (delayed) spike
  of this tick. The current a projection delivers is ``x @ W``.
- Weights are shaped ``(pre.size, post.size)``: ``W[j, i]`` connects pre ``j`` to post ``i``.
- STDP (eq. 3): on a post spike, ``w += A*(wmax - w)*x_pre`` for every existing (or, with
  ``start_empty``, every allowed) synapse with ``x_pre > 0``.
- A :class:`Multiply` is a set of multiplicative dendritic trees (eq. 4): post ``i``
  receives ``sum_j (a_weight[j,i]*xa[a_index[j,i]]) * (b_weight[j]*xb[b_index[j]])``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from gridbot.engine.checks import (
    check_choice,
    check_name,
    check_number,
    frozen_array,
    weights_array,
)

# the sparse items (defined apart, re-exported here with the other descriptions)
from gridbot.engine.maps import Conjunction, MapMemory
from gridbot.errors import ConfigTypeError, ValidationError, suggest

Reset = Literal["zero", "subtract"]
Sign = Literal["exc", "inh"]
ProbeKind = Literal["spikes", "voltage", "trace", "weights"]


@dataclass(frozen=True)
class Population:
    """A group of LIF neurons sharing parameters.

    Parameters
    ----------
    name: identifier, unique in the network.
    size: number of neurons (>= 1).
    tau_m: membrane time constant in seconds; ``tau_m == dt`` with ``leak=True`` makes a
        memoryless threshold unit (``v = r*I`` each tick).
    r: membrane resistance.
    threshold: spike when ``v >= threshold``.
    reset: ``"zero"`` (v = 0 after a spike) or ``"subtract"`` (v -= threshold).
    leak: with ``False`` the ``-v`` term is dropped (an integrator).
    refractory: ticks after a spike during which the neuron neither integrates nor fires.
    input_port: whether an external current can be injected each tick.
    bias: constant current added every tick.
    noise_std: standard deviation of Gaussian current noise per tick (seeded).
    """

    name: str
    size: int
    tau_m: float = 0.01
    r: float = 1.0
    threshold: float = 1.0
    reset: Reset = "zero"
    leak: bool = True
    refractory: int = 0
    input_port: bool = False
    bias: float = 0.0
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        check_name("Population", self.name)
        w = f"Population {self.name!r}"
        check_number(f"{w}: size", self.size, low=1, integer=True)
        check_number(f"{w}: tau_m", self.tau_m, low=0, low_open=True)
        check_number(f"{w}: r", self.r)
        check_number(f"{w}: threshold", self.threshold, low=0, low_open=True)
        check_choice(f"{w}: reset", self.reset, ("zero", "subtract"))
        if not isinstance(self.leak, bool):
            raise ConfigTypeError(f"{w}: leak must be True or False (got {self.leak!r})")
        check_number(f"{w}: refractory", self.refractory, low=0, integer=True)
        if not isinstance(self.input_port, bool):
            raise ConfigTypeError(f"{w}: input_port must be True or False")
        check_number(f"{w}: bias", self.bias)
        check_number(f"{w}: noise_std", self.noise_std, low=0)


@dataclass(frozen=True)
class STDP:
    """Pair-based LTP (paper eq. 3) with the soft bound ``A*(wmax - w)``.

    tau_pre: time constant of the pre-synaptic STDP trace, seconds (0: same-tick spike only).
    decay: slow forgetting rate per second (``w *= exp(-decay*dt)`` each tick); 0 = none.
    start_empty: structural plasticity; no synapse exists at the start, a synapse is
        created the first time it is potentiated. The projection's weights then give the
        *allowed* pairs (non-zero entries) and their values are ignored.
    gate: optional third factor: the name of a population of size 1 or of the post size.
        Plasticity applies to a post spike only on a tick when the gate neuron (the single
        one, or the one with the post neuron's index) also spiked. The gate must be updated
        before the post population in the tick (a zero-delay path gate -> post, or give the
        gate an earlier position in the topological order); a build error otherwise.
    """

    A: float
    wmax: float
    tau_pre: float = 0.02
    decay: float = 0.0
    start_empty: bool = False
    gate: str | None = None

    def __post_init__(self) -> None:
        check_number("STDP: A", self.A, low=0, low_open=True)
        if self.A > 1:
            raise ValidationError(f"STDP: A must be <= 1 so w never passes wmax (got {self.A})")
        check_number("STDP: wmax", self.wmax, low=0, low_open=True)
        check_number("STDP: tau_pre", self.tau_pre, low=0)
        check_number("STDP: decay", self.decay, low=0)
        if not isinstance(self.start_empty, bool):
            raise ConfigTypeError("STDP: start_empty must be True or False")
        if self.gate is not None and not isinstance(self.gate, str):
            raise ConfigTypeError(
                f"STDP: gate must be a population name or None (got {self.gate!r})"
            )


@dataclass(frozen=True)
class Projection:
    """Synapses from ``pre`` to ``post`` with fixed (or STDP) weights, a trace and a delay.

    weights: array or scipy sparse matrix shaped ``(pre.size, post.size)``, or a scalar
        for a full projection of equal weights. Weights are magnitudes (>= 0); ``sign``
        says whether the current excites or inhibits.
    tau: trace time constant in seconds (eq. 2); 0 gives "this tick's spike".
    delay: 0 (same tick; pre is updated before post) or >= 1 ticks.
    """

    name: str
    pre: str
    post: str
    weights: np.ndarray | float = 1.0
    tau: float = 0.0
    delay: int = 0
    sign: Sign = "exc"
    plasticity: STDP | None = None

    def __post_init__(self) -> None:
        check_name("Projection", self.name)
        w = f"Projection {self.name!r}"
        for fld in ("pre", "post"):
            if not isinstance(getattr(self, fld), str):
                raise ConfigTypeError(f"{w}: {fld} must be a population name (a str)")
        if np.isscalar(self.weights) and not isinstance(self.weights, str):
            check_number(f"{w}: weights", self.weights, low=0)
            object.__setattr__(self, "weights", float(self.weights))
        else:
            arr = weights_array(self.weights, f"{w}: weights")
            if arr.ndim != 2:
                raise ValidationError(
                    f"{w}: weights must be 2-D (pre.size, post.size) (got shape {arr.shape})"
                )
            if np.any(arr < 0):
                raise ValidationError(f"{w}: weights must be >= 0; use sign='inh' for inhibition")
            object.__setattr__(self, "weights", arr)
        check_number(f"{w}: tau", self.tau, low=0)
        check_number(f"{w}: delay", self.delay, low=0, integer=True)
        check_choice(f"{w}: sign", self.sign, ("exc", "inh"))
        if self.plasticity is not None and not isinstance(self.plasticity, STDP):
            raise ConfigTypeError(f"{w}: plasticity must be an STDP or None")

    def weight_matrix(self, n_pre: int, n_post: int) -> np.ndarray:
        """The dense ``(n_pre, n_post)`` weight matrix, checking the shape."""
        if isinstance(self.weights, float):
            return np.full((n_pre, n_post), self.weights)
        return np.array(self.weights)


@dataclass(frozen=True)
class Multiply:
    """Multiplicative dendritic trees in the matrix form of paper eq. 4.

    There are ``m`` trees per post neuron. Tree ``j`` of post neuron ``i`` multiplies
    synapse A (pre ``a_pre`` neuron ``a_index[j, i]``, weight ``a_weight[j, i]``) with
    synapse B (pre ``b_pre`` neuron ``b_index[j]``, weight ``b_weight[j]``), the B synapse
    being shared by all post neurons. ``a_index == -1`` marks an absent tree.

    a_index: int array ``(m, post.size)``; a_weight: same shape or a scalar.
    b_index: int array ``(m,)``; b_weight: same shape or a scalar.
    """

    name: str
    post: str
    a_pre: str
    a_index: np.ndarray
    b_pre: str
    b_index: np.ndarray
    a_weight: np.ndarray | float = 1.0
    b_weight: np.ndarray | float = 1.0
    a_tau: float = 0.0
    b_tau: float = 0.0
    a_delay: int = 0
    b_delay: int = 0
    sign: Sign = "exc"

    def __post_init__(self) -> None:
        check_name("Multiply", self.name)
        w = f"Multiply {self.name!r}"
        a_index = frozen_array(self.a_index, np.int64, f"{w}: a_index")
        b_index = frozen_array(self.b_index, np.int64, f"{w}: b_index")
        if a_index.ndim != 2:
            raise ValidationError(f"{w}: a_index must be 2-D (m, post.size) (got {a_index.shape})")
        m = a_index.shape[0]
        if b_index.shape != (m,):
            raise ValidationError(
                f"{w}: b_index shape {b_index.shape} must be ({m},), one per tree of a_index"
            )
        object.__setattr__(self, "a_index", a_index)
        object.__setattr__(self, "b_index", b_index)
        for fld, shape in (("a_weight", a_index.shape), ("b_weight", (m,))):
            val = getattr(self, fld)
            if np.isscalar(val):
                check_number(f"{w}: {fld}", val, low=0)
                arr = np.full(shape, float(val))
            else:
                arr = frozen_array(val, np.float64, f"{w}: {fld}")
                if arr.shape != shape:
                    raise ValidationError(f"{w}: {fld} shape {arr.shape} must be {shape}")
                if np.any(arr < 0):
                    raise ValidationError(f"{w}: {fld} must be >= 0; use sign='inh'")
            arr.setflags(write=False)
            object.__setattr__(self, fld, arr)
        for fld in ("a_tau", "b_tau"):
            check_number(f"{w}: {fld}", getattr(self, fld), low=0)
        for fld in ("a_delay", "b_delay"):
            check_number(f"{w}: {fld}", getattr(self, fld), low=0, integer=True)
        check_choice(f"{w}: sign", self.sign, ("exc", "inh"))

    @property
    def n_trees(self) -> int:
        return int(self.a_index.shape[0])


@dataclass(frozen=True)
class Probe:
    """Record ``kind`` of ``target`` (a population, or a projection for weights/trace).

    spikes are stored sparsely (tick, index); voltage/trace/weights are sampled every
    ``every`` ticks.
    """

    target: str
    kind: ProbeKind = "spikes"
    every: int = 1
    name: str = ""

    def __post_init__(self) -> None:
        check_choice(f"Probe on {self.target!r}: kind", self.kind, ProbeKind.__args__)
        check_number(f"Probe on {self.target!r}: every", self.every, low=1, integer=True)
        if not self.name:
            object.__setattr__(self, "name", f"{self.target}.{self.kind}")


@dataclass
class Network:
    """A container of descriptions, validated as they are added.

    >>> net = Network()
    >>> a = net.add(Population("a", 10))
    """

    dt: float = 0.01
    trace_floor: float = 1e-12
    populations: dict[str, Population] = field(default_factory=dict)
    projections: dict[str, Projection] = field(default_factory=dict)
    multiplies: dict[str, Multiply] = field(default_factory=dict)
    conjunctions: dict[str, Conjunction] = field(default_factory=dict)
    maps: dict[str, MapMemory] = field(default_factory=dict)
    probes: dict[str, Probe] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_number("Network: dt", self.dt, low=0, low_open=True)
        check_number("Network: trace_floor", self.trace_floor, low=0)

    # ---- adding -------------------------------------------------------------------------
    def add(self, obj):
        """Add a description (validated against what is already in the network)."""
        if isinstance(obj, Population):
            self._check_unique(obj.name)
            if obj.leak and obj.tau_m < self.dt - 1e-15:
                raise ValidationError(
                    f"Population {obj.name!r}: tau_m {obj.tau_m} < dt {self.dt} is unstable "
                    f"with leak=True; use tau_m >= dt"
                )
            self.populations[obj.name] = obj
        elif isinstance(obj, Projection):
            self._check_unique(obj.name)
            pre, post = self._pop(obj, "pre", obj.pre), self._pop(obj, "post", obj.post)
            if isinstance(obj.weights, np.ndarray) and obj.weights.shape != (pre.size, post.size):
                raise ValidationError(
                    f"Projection {obj.name!r}: weights shape {obj.weights.shape} does not match "
                    f"pre {pre.name!r} ({pre.size}) × post {post.name!r} ({post.size})"
                )
            self.projections[obj.name] = obj
        elif isinstance(obj, Multiply):
            self._check_unique(obj.name)
            post = self._pop(obj, "post", obj.post)
            a_pre = self._pop(obj, "a_pre", obj.a_pre)
            b_pre = self._pop(obj, "b_pre", obj.b_pre)
            if obj.a_index.shape[1] != post.size:
                raise ValidationError(
                    f"Multiply {obj.name!r}: a_index shape {obj.a_index.shape} must have "
                    f"{post.size} columns, one per neuron of post {post.name!r}"
                )
            for fld, arr, pre in (("a_index", obj.a_index, a_pre), ("b_index", obj.b_index, b_pre)):
                bad = (
                    (arr < -1) | (arr >= pre.size)
                    if fld == "a_index"
                    else (arr < 0) | (arr >= pre.size)
                )
                if np.any(bad):
                    raise ValidationError(
                        f"Multiply {obj.name!r}: {fld} value {int(arr[bad][0])} is out of range "
                        f"for {pre.name!r} of size {pre.size}"
                    )
            self.multiplies[obj.name] = obj
        elif isinstance(obj, Conjunction):
            self._check_unique(obj.name)
            post = self._pop(obj, "post", obj.post)
            a_pre, b_pre = self._pop(obj, "a_pre", obj.a_pre), self._pop(obj, "b_pre", obj.b_pre)
            if obj.table.shape != (b_pre.size, a_pre.size):
                raise ValidationError(
                    f"Conjunction {obj.name!r}: table shape {obj.table.shape} must be "
                    f"(b_pre {b_pre.name!r} {b_pre.size}, a_pre {a_pre.name!r} {a_pre.size})"
                )
            bad = (obj.table < -1) | (obj.table >= post.size)
            if np.any(bad):
                raise ValidationError(
                    f"Conjunction {obj.name!r}: table value {int(obj.table[bad][0])} is out "
                    f"of range for post {post.name!r} of size {post.size} (-1: none)"
                )
            self.conjunctions[obj.name] = obj
        elif isinstance(obj, MapMemory):
            self._check_unique(obj.name)
            sizes = [("x_pre", obj.shape[0]), ("y_pre", obj.shape[1]), ("post", obj.size),
                     ("teach", obj.teach_size)]  # fmt: skip
            if obj.gate:
                sizes.append(("gate", 1))
            if obj.clear:
                sizes.append(("clear", obj.teach_size))
            if obj.probe:
                sizes += [("probe", obj.teach_size),
                          ("probe_post", obj.probe_weights.shape[1])]  # fmt: skip
            for fld, want in sizes:
                pop = self._pop(obj, fld, getattr(obj, fld))
                if pop.size != want:
                    raise ValidationError(
                        f"MapMemory {obj.name!r}: {fld} {pop.name!r} has {pop.size} neurons; "
                        f"it needs {want} (shape {obj.shape}, window {obj.window}, "
                        f"teach_window {obj.teach_window})"
                    )
            self.maps[obj.name] = obj
        elif isinstance(obj, Probe):
            if obj.name in self.probes:
                raise ValidationError(f"Probe {obj.name!r}: a probe of that name already exists")
            self._check_probe(obj)
            self.probes[obj.name] = obj
        else:
            raise ConfigTypeError(
                f"Network.add: expected a Population, Projection, Multiply, Conjunction, "
                f"MapMemory or Probe "
                f"(got {type(obj).__name__})"
            )
        return obj

    def _check_unique(self, name: str) -> None:
        for kind, table in (
            ("population", self.populations),
            ("projection", self.projections),
            ("multiply", self.multiplies),
            ("conjunction", self.conjunctions),
            ("map memory", self.maps),
        ):
            if name in table:
                raise ValidationError(f"name {name!r} is already used by a {kind}; pick another")

    def _pop(self, obj, fld: str, name: str) -> Population:
        if name not in self.populations:
            raise ValidationError(
                f"{type(obj).__name__} {obj.name!r}: {fld} {name!r} is not a population in "
                f"the network{suggest(name, self.populations)}; add the population first"
            )
        return self.populations[name]

    def _check_probe(self, probe: Probe) -> None:
        if probe.kind in ("spikes", "voltage"):
            table = self.populations
        elif probe.kind == "weights":
            table = {k: v for k, v in self.projections.items() if v.plasticity is not None}
        else:
            table = self.projections
        if probe.target not in table:
            what = {
                "spikes": "population",
                "voltage": "population",
                "weights": "plastic projection",
                "trace": "projection",
            }[probe.kind]
            raise ValidationError(
                f"Probe {probe.name!r}: target {probe.target!r} is not a {what}"
                f"{suggest(probe.target, table)}"
            )

    # ---- queries ------------------------------------------------------------------------
    @property
    def n_neurons(self) -> int:
        return sum(p.size for p in self.populations.values())
