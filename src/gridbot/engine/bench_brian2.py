"""``gridbot bench engine --vs brian2``: our engine side by side with Brian2 on the
benchmark network (:mod:`gridbot.engine.bench_network`), same inputs, same spikes.

Two ways of running, each timed for both simulators:

* **open loop**, the whole run in one call: ours :meth:`Simulator.run_inputs` (numba),
  Brian2 ``cpp_standalone`` (inputs as ``TimedArray``), built and run in a subprocess
  in a temporary directory (its build directory and device state do not leak), its
  build time reported apart from its run time;
* **stepped**, a closed loop fed tick by tick from Python: ours :meth:`Simulator.step`,
  Brian2's runtime target with a ``network_operation`` writing each tick's input.

Times are CPU times of the simulating process (``time.process_time`` for ours; Brian2
standalone measures its run loop with ``std::clock``), so a machine shared with other
jobs slows neither side by stealing its core; wall times are reported too. Brian2 is
compiled without ``-ffast-math`` (its default) so that it does the same IEEE arithmetic
as our engine, and with loop-invariant optimisations off (they reassociate products
with constants, e.g. ``A*((wmax - w)*x)``); nothing else of its defaults is changed.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

# Brian2 compiles with -ffast-math by default; without it, the same IEEE operations as ours
EXACT_FLAGS = ["-w", "-O3", "-fno-fast-math", "-ffp-contract=off", "-march=native",
               "-std=c++11"]  # fmt: skip


def _brian2_prefs(b2, fast_math: bool) -> list[str]:
    flags = list(b2.prefs.codegen.cpp.extra_compile_args_gcc) if fast_math else EXACT_FLAGS
    b2.prefs.codegen.cpp.extra_compile_args_gcc = flags
    b2.prefs.codegen.loop_invariant_optimisations = False
    b2.prefs.logging.file_log = False  # no debug log files in the temporary directory
    # `make -j` without a limit starts one compiler per file at once; this machine is shared
    b2.prefs.devices.cpp_standalone.extra_make_args_unix = [f"-j{min(2, os.cpu_count() or 1)}"]
    warnings.filterwarnings("ignore", category=DeprecationWarning)  # Brian2's pyparsing use
    return flags


def _setup(n_ticks: int, seed: int):
    from gridbot.engine.bench_network import BenchDriver, bench_network, seed_bumps
    from gridbot.engine.simulator import Simulator

    drv = BenchDriver(n_ticks, seed)
    sim = Simulator(bench_network(), backend="numba", seed=seed)
    seed_bumps(sim)
    return drv, sim


# ---- Brian2 open loop (cpp_standalone), in a subprocess ------------------------------------
def _open_loop_worker(out: Path, n_ticks: int, seed: int, repeats: int, fast_math: bool,
                      target: str, profile: bool = False) -> None:  # fmt: skip
    """Build and run the Brian2 network, inputs as TimedArrays, the whole run in one
    ``Network.run``; write the spikes, final plastic weights and times to ``out``.

    ``cpp_standalone``: built in ``out``/build, then the binary is run ``repeats`` times
    (its run loop's CPU time is Brian2's own measurement). A runtime target (``numpy``,
    for the tests: no compilation) runs one tick first (code generation) and then the
    rest, timed with ``process_time``. ``profile``: Brian2's per-code-object times (its
    clock calls around every object perturb the run times)."""
    import brian2 as b2

    from gridbot.engine.brian2_net import to_brian2

    build = str(out / "build")
    if target == "cpp_standalone":
        b2.set_device("cpp_standalone", build_on_run=False, directory=build)
    else:
        b2.prefs.codegen.target = target
    flags = _brian2_prefs(b2, fast_math)
    drv, sim = _setup(n_ticks, seed)
    bn = to_brian2(sim, drv.arrays())
    dt = b2.defaultclock.dt
    loop_s, wall_s = [], []
    t0 = time.perf_counter()
    if target == "cpp_standalone":
        bn.net.run(n_ticks * dt, namespace={}, profile=profile)
        b2.device.build(directory=build, compile=True, run=False, with_output=False)
        build_s = time.perf_counter() - t0
        for _ in range(repeats):
            t1 = time.perf_counter()
            b2.device.run(directory=build, with_output=False)
            wall_s.append(time.perf_counter() - t1)
            loop_s.append(float(b2.device._last_run_time))
    else:
        bn.net.run(dt, namespace={})
        build_s = time.perf_counter() - t0
        c1, t1 = time.process_time(), time.perf_counter()
        bn.net.run((n_ticks - 1) * dt, namespace={})
        loop_s.append(time.process_time() - c1)
        wall_s.append(time.perf_counter() - t1)
    t, i = bn.spikes()
    w = {k: bn.weights(k, sim.weights(k, writable=False).shape) for k in bn.plastic}
    np.savez(out / "result.npz", t=t, i=i, **{f"w_{k}": v for k, v in w.items()})
    prof = _profile_by_kind(bn.net.profiling_info) if profile else None
    info = {"profile": prof, "build_s": build_s, "loop_cpu_s": loop_s, "binary_wall_s": wall_s,
            "ticks_timed": n_ticks if target == "cpp_standalone" else n_ticks - 1,
            "synapses": bn.synapses, "flags": flags}  # fmt: skip
    (out / "result.json").write_text(json.dumps(info))


def _profile_by_kind(info) -> dict[str, float]:
    """Brian2's per-code-object times summed by what the objects do (seconds)."""
    kinds = {"tree terms (term = (a_w*xa)*(b_w*xb))": "_term_", "summed variables":
             "_summed_variable_", "on_pre / on_post pathways": ("_pre_", "_post_"),
             "LIF steps": "_lif_", "thresholds": "_thresholder_", "resets": "_resetter_",
             "traces": ("_traces_", "_delayed_"), "accumulators": "_start_",
             "spike monitors": "m_"}  # fmt: skip
    out = dict.fromkeys(kinds, 0.0)
    out["other"] = 0.0
    for name, t in info:
        key = next((k for k, pat in kinds.items()
                    if any(p in name or name.startswith(p) for p in np.atleast_1d(pat))),
                   "other")  # fmt: skip
        out[key] += float(t)
    return {k: round(v, 4) for k, v in out.items()}


def brian2_open_loop(n_ticks: int, seed: int, repeats: int = 3, fast_math: bool = False,
                     target: str = "cpp_standalone", profile: bool = False):  # fmt: skip
    """Run :func:`_open_loop_worker` in a fresh Python process in a temporary directory."""
    with tempfile.TemporaryDirectory(prefix="gridbot-brian2-") as tmp:
        cmd = [sys.executable, "-m", "gridbot.engine.bench_brian2", "--worker", tmp,
               str(n_ticks), str(seed), str(repeats), str(int(fast_math)), target,
               str(int(profile))]  # fmt: skip
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ))
        total = time.perf_counter() - t0
        if proc.returncode:
            from gridbot.errors import SimulationError

            raise SimulationError(f"Brian2 {target} worker failed (exit {proc.returncode}):"
                                  f"\n{proc.stderr[-3000:]}")  # fmt: skip
        info = json.loads((Path(tmp) / "result.json").read_text())
        with np.load(Path(tmp) / "result.npz") as z:
            res = {k: z[k] for k in z.files}
    info["subprocess_s"] = total
    return info, res


# ---- Brian2 runtime, stepped with a network_operation ---------------------------------------
def brian2_stepped(n_ticks: int, seed: int, target: str):
    """Brian2's runtime target fed tick by tick by a ``network_operation``; the first tick
    (code generation, and compilation for cython) is timed apart."""
    import brian2 as b2

    from gridbot.engine.brian2_net import to_brian2

    b2.set_device("runtime")
    b2.prefs.codegen.target = target
    _brian2_prefs(b2, fast_math=False)
    b2.start_scope()
    drv, sim = _setup(n_ticks, seed)
    bn = to_brian2(sim, None)
    ports, dirty = bn.ports, set()
    tick = [0]

    @b2.network_operation(when="start", name="feed")
    def feed():  # what a closed loop does: this tick's input, given to the ports
        row = drv.inputs(tick[0])
        for name in dirty - row.keys():
            ports[name].ext_ = 0.0
        for name, value in row.items():
            ports[name].ext_ = value
        dirty.clear()
        dirty.update(row)
        tick[0] += 1

    bn.net.add(feed)
    dt = b2.defaultclock.dt
    t0 = time.perf_counter()
    bn.net.run(dt, namespace={})
    first = time.perf_counter() - t0
    c1, t1 = time.process_time(), time.perf_counter()
    bn.net.run((n_ticks - 1) * dt, namespace={})
    cpu, wall = time.process_time() - c1, time.perf_counter() - t1
    t, i = bn.spikes()
    w = {k: bn.weights(k, sim.weights(k, writable=False).shape) for k in bn.plastic}
    return {"first_tick_s": first, "cpu_s": cpu, "wall_s": wall, "t": t, "i": i, "w": w}


# ---- ours ----------------------------------------------------------------------------------
def ours_open_loop(n_ticks: int, seed: int, repeats: int = 3):
    drv, warm = _setup(20, seed)
    t0 = time.perf_counter()
    warm.run_inputs(drv.arrays())  # compiles or loads the numba cache
    compile_s = time.perf_counter() - t0
    drv = _setup(n_ticks, seed)[0]
    arrays = drv.arrays()
    cpu, wall = [], []
    for _ in range(repeats):
        sim = _setup(1, seed)[1]
        c0, t0 = time.process_time(), time.perf_counter()
        rec = sim.run_inputs(arrays)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    return {"compile_s": compile_s, "cpu_s": cpu, "wall_s": wall, "t": rec.ticks,
            "i": rec.indices, "w": _plastic_weights(sim), "sim": sim}  # fmt: skip


def ours_stepped(n_ticks: int, seed: int):
    drv, sim = _setup(n_ticks, seed)
    ticks, idx = [], []
    sim.step(drv.inputs(0))
    ticks.append(np.zeros(int(sim.built.spiked.sum()), np.int64))
    idx.append(np.flatnonzero(sim.built.spiked))
    c0, t0 = time.process_time(), time.perf_counter()
    for t in range(1, n_ticks):  # the closed loop: input in, spikes out, every tick
        sim.step(drv.inputs(t))
        s = np.flatnonzero(sim.built.spiked)
        ticks.append(np.full(s.size, t))
        idx.append(s)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return {"cpu_s": cpu, "wall_s": wall, "t": np.concatenate(ticks),
            "i": np.concatenate(idx), "w": _plastic_weights(sim)}  # fmt: skip


def _plastic_weights(sim) -> dict[str, np.ndarray]:
    return {k: sim.weights(k, writable=False).copy() for k, p in sim.network.projections.items()
            if p.plasticity is not None}  # fmt: skip


# ---- comparison ------------------------------------------------------------------------------
def agreement(ours_t, ours_i, b2_t, b2_i, ours_w, b2_w) -> dict:
    """Spike trains (sorted by tick, neuron) and final plastic weights compared."""
    n = min(len(ours_t), len(b2_t))
    diff = np.flatnonzero((ours_t[:n] != b2_t[:n]) | (ours_i[:n] != b2_i[:n]))
    same = len(ours_t) == len(b2_t) and diff.size == 0
    first = None if same else int(diff[0] if diff.size else n)
    a = set(zip(ours_t.tolist(), ours_i.tolist(), strict=True))
    b = set(zip(b2_t.tolist(), b2_i.tolist(), strict=True))
    w_diff = max((float(np.abs(ours_w[k] - b2_w[k]).max()) for k in ours_w), default=0.0)
    return {
        "spikes_identical": bool(same),
        "spikes_ours": int(len(ours_t)),
        "spikes_brian2": int(len(b2_t)),
        "spikes_in_both": len(a & b),
        "first_difference": None if same else {
            "spike": first, "tick": int(ours_t[first]) if first < len(ours_t) else None},
        "weights_identical": all(ours_w[k].tobytes() == b2_w[k].tobytes() for k in ours_w),
        "weights_max_abs_diff": w_diff,
    }  # fmt: skip


def _rate(n_ticks: int, seconds: float) -> float:
    return round(n_ticks / seconds, 1)


def _census(sim) -> dict:
    from gridbot.engine.bench_network import census

    net = sim.network
    allowed = sum(int(sim.built.mask_block(k, "allowed").sum())
                  for k, p in net.projections.items() if p.plasticity)  # fmt: skip
    return {**census(sim), "plastic_allowed": allowed}


def run(n_ticks: int = 20_000, stepped_ticks: int = 1000, seed: int = 0, repeats: int = 3,
        runtime: str = "cython", fast_math: bool = False,
        open_target: str = "cpp_standalone", profile: bool = False) -> dict:  # fmt: skip
    """Both ways of running, both simulators; returns the JSON-ready result.
    ``open_target`` other than cpp_standalone (a runtime target) is for the tests."""
    import brian2
    import numba

    from gridbot.engine.brian2_net import LEFT_OUT

    ours = ours_open_loop(n_ticks, seed, repeats)
    sim = ours.pop("sim")
    info, b2res = brian2_open_loop(n_ticks, seed, repeats, fast_math, open_target, profile)
    b2w = {k[2:]: v for k, v in b2res.items() if k.startswith("w_")}
    open_agree = agreement(ours["t"], ours["i"], b2res["t"], b2res["i"], ours["w"], b2w)
    ours_rate = n_ticks / float(np.median(ours["cpu_s"]))
    b2_rate = info["ticks_timed"] / float(np.median(info["loop_cpu_s"]))
    st_ours = ours_stepped(stepped_ticks, seed)
    st_b2 = brian2_stepped(stepped_ticks, seed, runtime)
    st_agree = agreement(st_ours["t"], st_ours["i"], st_b2["t"], st_b2["i"], st_ours["w"],
                         st_b2["w"])  # fmt: skip
    timed = stepped_ticks - 1
    open_loop = {
        "ticks": n_ticks,
        "ours": "Simulator.run_inputs (numba: one compiled loop over the tick kernel)",
        "brian2_target": open_target,
        "ours_ticks_per_s": round(ours_rate, 1),
        "brian2_ticks_per_s": round(b2_rate, 1),
        "ratio": round(ours_rate / b2_rate, 2),
        "ours_cpu_s": [round(x, 4) for x in ours["cpu_s"]],
        "ours_wall_s": [round(x, 4) for x in ours["wall_s"]],
        "ours_compile_s": round(ours["compile_s"], 3),
        "brian2_loop_cpu_s": [round(x, 4) for x in info["loop_cpu_s"]],
        "brian2_binary_wall_s": [round(x, 4) for x in info["binary_wall_s"]],
        "brian2_build_s": round(info["build_s"], 2),  # code generation + compilation
        "brian2_subprocess_s": round(info["subprocess_s"], 2),
        "brian2_compile_flags": " ".join(info["flags"]),
        **({"brian2_profile_s": info["profile"]} if profile else {}),
        **open_agree,
    }
    stepped = {
        "ticks": stepped_ticks,
        "ticks_timed": timed,
        "ours": "Simulator.step per tick from Python (numba)",
        "brian2_target": f"runtime ({runtime})",
        "ours_ticks_per_s": _rate(timed, st_ours["cpu_s"]),
        "brian2_ticks_per_s": _rate(timed, st_b2["cpu_s"]),
        "ratio_stepped": round(st_b2["cpu_s"] / st_ours["cpu_s"], 2),
        "ours_wall_s": round(st_ours["wall_s"], 4),
        "brian2_wall_s": round(st_b2["wall_s"], 4),
        "brian2_first_tick_s": round(st_b2["first_tick_s"], 2),
        **st_agree,
    }
    return {
        "network": "gridbot.engine.bench_network (the paper's layer sizes)",
        "seed": seed,
        "ticks": n_ticks,
        "n_neurons": sim.network.n_neurons,
        "n_synapses": {
            "ours_start": _census(_setup(1, seed)[1]),
            "ours_end": _census(sim),
            "brian2": info["synapses"],
        },  # fmt: skip
        "left_out": LEFT_OUT,
        "ours_ticks_per_s": open_loop["ours_ticks_per_s"],
        "brian2_ticks_per_s": open_loop["brian2_ticks_per_s"],
        "ratio": open_loop["ratio"],
        "ratio_stepped": stepped["ratio_stepped"],
        "spikes_identical": open_agree["spikes_identical"] and st_agree["spikes_identical"],
        "open_loop": open_loop,
        "stepped": stepped,
        "timing": "ticks per CPU second of the simulating process (ours: process_time "
        "around the run; brian2 standalone: its run loop's std::clock; runtime: "
        "process_time around Network.run); medians over repeats",
        "machine": {
            "python": platform.python_version(),
            "brian2": brian2.__version__,
            "numba": numba.__version__,
            "numpy": np.__version__,
            "cpu_count": os.cpu_count(),
            "load_avg_1min": round(os.getloadavg()[0], 2),
        },
    }


if __name__ == "__main__":  # the open-loop worker (a fresh process per build)
    if len(sys.argv) == 9 and sys.argv[1] == "--worker":
        _open_loop_worker(Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]),
                          int(sys.argv[5]), bool(int(sys.argv[6])), sys.argv[7],
                          bool(int(sys.argv[8])))  # fmt: skip
    else:
        sys.exit("usage: python -m gridbot.engine.bench_brian2 --worker DIR TICKS SEED "
                 "REPEATS FAST_MATH TARGET PROFILE")  # fmt: skip
