"""The :class:`Simulator`: steps a built network with one backend, records probes, and
saves/restores its whole state (bit-identical continuation)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from gridbot.engine.build import build
from gridbot.engine.description import Network
from gridbot.engine.layout import Built
from gridbot.engine.spikes import SpikeBuffer, SpikeRecord
from gridbot.errors import SimulationError, ValidationError, suggest
from gridbot.seeding import derive

BACKENDS = ("numba", "numpy")


@dataclass
class SimState:
    """A copy of everything that determines the future of a simulation."""

    v: np.ndarray
    refr: np.ndarray
    x: np.ndarray
    W: np.ndarray
    exists: np.ndarray
    hist: np.ndarray
    spiked: np.ndarray
    tick: int
    rng_state: dict


_ARRAYS = ("v", "refr", "x", "W", "exists", "hist", "spiked")


class Simulator:
    """Simulate ``network`` tick by tick.

    >>> from gridbot.engine import Network, Population
    >>> net = Network(); _ = net.add(Population("a", 3, input_port=True))
    >>> sim = Simulator(net, backend="numpy")
    >>> sim.step({"a": np.array([2.0, 0.0, 1.0])}); sim.spikes("a").tolist()
    [True, False, True]
    """

    def __init__(self, network: Network, backend: str = "numba", seed: int = 0) -> None:
        if backend not in BACKENDS:
            raise ValidationError(
                f"Simulator: backend must be one of {list(BACKENDS)} (got {backend!r})"
                f"{suggest(str(backend), BACKENDS)}"
            )
        self.network = network
        self.backend_name = backend
        self.seed = seed
        self.built: Built = build(network)
        if backend == "numba":
            from gridbot.engine.numba_backend import NumbaBackend

            self._backend = NumbaBackend(self.built)
        else:
            from gridbot.engine.numpy_backend import NumpyBackend

            self._backend = NumpyBackend(self.built)
        self.rng = derive(seed, "engine", "noise")
        self.tick = 0
        b, pops = self.built, network.populations
        self._noisy = [(b.pop_slices[k], pops[k].noise_std) for k in b.order
                       if pops[k].noise_std > 0]  # fmt: skip
        self._ports = {k: b.pop_slices[k] for k in b.order if pops[k].input_port}
        self._port_shapes = {k: (pops[k].size,) for k in self._ports}
        self._spike_bufs: dict[str, tuple[slice, SpikeBuffer]] = {}
        self._samples: dict[str, tuple[list[int], list[np.ndarray]]] = {}
        self._has_probes = bool(network.probes)
        self._ext = self.built.ext
        self._backend_step = self._backend.step
        self._stale = False  # a live view of v or W was handed out: rebuild the bounds
        for name, probe in network.probes.items():
            if probe.kind == "spikes":
                sl = b.pop_slices[probe.target]
                self._spike_bufs[name] = (sl, SpikeBuffer(sl.stop - sl.start))
            else:
                self._samples[name] = ([], [])

    # ---- stepping ------------------------------------------------------------------------
    def _apply_inputs(self, inputs: dict[str, np.ndarray] | None) -> bool:
        """Write this tick's external currents; True if any were given."""
        if not inputs:
            return False
        ext, ports, shapes = self._ext, self._ports, self._port_shapes
        for name, value in inputs.items():
            sl = ports.get(name)
            if sl is None:
                ext.fill(0.0)
                self._bad_input(name)
            if type(value) is not np.ndarray:
                value = np.asarray(value, dtype=np.float64)
            if value.shape != shapes[name] and value.ndim:
                ext.fill(0.0)
                raise ValidationError(
                    f"Simulator.step: input {name!r} has shape {value.shape}; population "
                    f"{name!r} needs {shapes[name]} (or a scalar)"
                )
            ext[sl] = value
        return True  # NaN / inf are refused by the backend (before it changes anything)

    def _bad_input(self, name: str) -> None:
        pops = self.network.populations
        why = ("has input_port=False; set input_port=True" if name in pops
               else f"is not a population{suggest(name, pops)}")  # fmt: skip
        raise ValidationError(f"Simulator.step: input {name!r} {why}")

    def _clear(self, used: list[slice]) -> None:
        if used:
            self.built.ext.fill(0.0)

    def step(self, inputs: dict[str, np.ndarray] | None = None) -> None:
        """Advance one tick; ``inputs`` maps input-port populations to their current."""
        used = self._apply_inputs(inputs) if inputs else False
        self.sync()
        if self._noisy:
            noise = self.built.noise
            for sl, std in self._noisy:
                noise[sl] = std * self.rng.standard_normal(sl.stop - sl.start)
        bad = self._backend_step(self.tick)
        if used:
            self._ext.fill(0.0)
        if bad >= 0:
            pop = next(k for k, sl in self.built.pop_slices.items() if sl.start <= bad < sl.stop)
            raise ValidationError(
                f"Simulator.step: input {pop!r} neuron {bad - self.built.pop_slices[pop].start} "
                f"is NaN or infinite; give finite currents (the tick was not run)"
            )
        if self._has_probes:
            self._record()
        self.tick += 1

    def sync(self) -> None:
        """Take in voltages or weights written through :meth:`voltage` / :meth:`weights`
        (the kernel's bounds of what can change, docs/engine.md): nothing to do unless
        such a writable view was handed out since. :meth:`step`, :meth:`run_inputs` and
        the closed loop call it."""
        if self._stale:
            self.built.refresh_bounds()
            self._stale = False

    def run(self, n_ticks: int, inputs: dict[str, np.ndarray] | None = None) -> None:
        """``n_ticks`` steps with the same ``inputs`` every tick."""
        for _ in range(int(n_ticks)):
            self.step(inputs)

    def run_inputs(self, inputs: dict[str, np.ndarray], n_ticks: int | None = None) -> SpikeRecord:
        """Run one tick per row of ``inputs`` (each ``(ticks, size)``, or ``(ticks,)`` for one
        current per tick, dense or scipy sparse) in one call; ``n_ticks`` is needed only
        when ``inputs`` is empty. The same as calling :meth:`step` with each row (spikes,
        state, probes, noise draws), but on the numba backend the ticks run in one
        compiled loop (:mod:`gridbot.engine.open_loop`; a network with sampled probes is
        stepped from Python). Currents written into ``built.ext`` by hand are cleared
        first. Returns every spike of the run: ticks and neuron indices in ``Built``
        order (``built.pop_slices``)."""
        from gridbot.engine.open_loop import run_inputs

        return run_inputs(self, inputs, n_ticks)

    def _record(self) -> None:
        t = self.tick
        spiked = self.built.spiked
        for sl, buf in self._spike_bufs.values():
            idx = np.flatnonzero(spiked[sl])
            if idx.size:
                buf.append(t, idx)
        for name, (ticks, values) in self._samples.items():
            probe = self.network.probes[name]
            if t % probe.every:
                continue
            if probe.kind == "voltage":
                val = self.voltage(probe.target)
            elif probe.kind == "trace":
                val = self.trace(probe.target)
            else:
                val = self.weights(probe.target)
            ticks.append(t)
            values.append(val.copy())

    # ---- reading -------------------------------------------------------------------------
    def _slice(self, pop: str) -> slice:
        try:
            return self.built.pop_slices[pop]
        except KeyError:
            raise ValidationError(
                f"population {pop!r} is not in the network{suggest(pop, self.built.pop_slices)}"
            ) from None

    def _proj(self, name: str):
        try:
            return self.built.projections[name]
        except KeyError:
            raise ValidationError(
                f"projection {name!r} is not in the network{suggest(name, self.built.projections)}"
            ) from None

    def spikes(self, pop: str) -> np.ndarray:
        """Which neurons of ``pop`` fired this (the last computed) tick (a copy)."""
        return self.built.spiked[self._slice(pop)].copy()

    def voltage(self, pop: str, writable: bool = True) -> np.ndarray:
        """Membrane voltages of ``pop`` (a live view; writing it sets the voltages;
        ``writable=False``: a read-only view)."""
        sl = self._slice(pop)
        if not writable:
            return _read_only(self.built.v[sl])
        self._stale = True
        return self.built.v[sl]

    def trace(self, projection: str) -> np.ndarray:
        """The trace a projection's current is computed from (a live, read-only view; the
        backends keep caches derived from it)."""
        ch = self.built.channels[self._proj(projection).channel]
        return _read_only(self.built.x[ch.start : ch.start + ch.size])

    def weights(self, projection: str, writable: bool = True) -> np.ndarray:
        """The live ``(pre, post)`` weight block (a view; writing it changes the run;
        ``writable=False``: a read-only view)."""
        self._proj(projection)
        if not writable:
            return _read_only(self.built.weight_block(projection))
        self._stale = True
        return self.built.weight_block(projection)

    def synapses(self, projection: str) -> np.ndarray:
        """Bool ``(pre, post)`` mask of existing synapses."""
        p = self._proj(projection)
        if p.plastic >= 0:
            return self.built.mask_block(projection, "exists").copy()
        return self.built.weight_block(projection) != 0

    def n_synapses(self, projection: str) -> int:
        return int(np.count_nonzero(self.synapses(projection)))

    @property
    def data(self) -> dict[str, SpikeRecord | tuple[np.ndarray, np.ndarray]]:
        """Probe recordings by probe name."""
        out: dict[str, SpikeRecord | tuple[np.ndarray, np.ndarray]] = {}
        for name, (_, buf) in self._spike_bufs.items():
            out[name] = buf.record()
        for name, (ticks, values) in self._samples.items():
            out[name] = (np.array(ticks, np.int64), np.array(values))
        return out

    def set_previous_spikes(self, pop: str, indices) -> None:
        """Make neurons ``indices`` of ``pop`` count as having spiked on the previous tick
        (e.g. an initial attractor bump): delayed projections deliver them this tick."""
        sl = self._slice(pop)
        idx = np.asarray(indices, dtype=np.int64)
        size = sl.stop - sl.start
        if idx.size and (idx.min() < 0 or idx.max() >= size):
            raise ValidationError(
                f"Simulator.set_previous_spikes: index out of range for {pop!r} of size {size}"
            )
        b = self.built
        row = b.hist[(self.tick - 1) % b.history_rows]
        row[sl] = False
        row[sl.start + idx] = True
        b.refresh_derived()
        self._backend.refresh()

    # ---- state ---------------------------------------------------------------------------
    def get_state(self) -> SimState:
        b = self.built
        arrays = {k: getattr(b, k).copy() for k in _ARRAYS}
        return SimState(**arrays, tick=self.tick, rng_state=_copy_state(self.rng))

    def set_state(self, state: SimState) -> None:
        b = self.built
        for k in _ARRAYS:
            live, new = getattr(b, k), np.asarray(getattr(state, k))
            if new.shape != live.shape:
                raise SimulationError(
                    f"Simulator.set_state: {k} has shape {new.shape} but this network needs "
                    f"{live.shape}; the state comes from a different network"
                )
            live[...] = new
        b.refresh_derived()
        self._backend.refresh()
        self.tick = int(state.tick)
        self.rng.bit_generator.state = _copy_state_dict(state.rng_state)

    def save(self, path: str | PathLike) -> Path:
        """Write the state to an ``.npz`` file; returns the path written."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(path.suffix + ".npz")
        s = self.get_state()
        arrays = {k: getattr(s, k) for k in _ARRAYS}
        np.savez(path, **arrays, tick=np.int64(s.tick), rng_state=np.array(json.dumps(s.rng_state)))
        return path

    def restore(self, path: str | PathLike) -> None:
        """Load a state written by :meth:`save` into this simulator."""
        with np.load(Path(path), allow_pickle=False) as z:
            missing = [k for k in (*_ARRAYS, "tick", "rng_state") if k not in z.files]
            if missing:
                raise SimulationError(f"{path}: not a Gridbot simulator state (no {missing})")
            state = SimState(**{k: z[k] for k in _ARRAYS}, tick=int(z["tick"]),
                             rng_state=json.loads(str(z["rng_state"])))  # fmt: skip
        self.set_state(state)

    @classmethod
    def load(cls, path: str | PathLike, network: Network, backend: str = "numba",
             seed: int = 0) -> Simulator:  # fmt: skip
        """A new simulator of ``network`` continuing from the state saved at ``path``."""
        sim = cls(network, backend=backend, seed=seed)
        sim.restore(path)
        return sim


def _read_only(view: np.ndarray) -> np.ndarray:
    view.flags.writeable = False
    return view


def _copy_state(rng: np.random.Generator) -> dict:
    return _copy_state_dict(rng.bit_generator.state)


def _copy_state_dict(state: dict) -> dict:
    return json.loads(json.dumps(state))


__all__ = ["BACKENDS", "SimState", "Simulator", "SpikeRecord"]
