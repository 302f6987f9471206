"""Cross-check against Brian2: the same discrete-time network gives the same spikes and
final weights.

The network: 20 input neurons replaying one seeded spike train, 60 LIF neurons, an
excitatory plastic projection (trace tau 20 ms, pair STDP with soft bound, the STDP
pre-trace is the same trace) and a fixed inhibitory projection (trace tau 50 ms), dt = 10 ms.

Brian2's schedule per step is groups -> thresholds -> synapses -> resets. Written with the
same discrete equations (``run_regularly`` code, numpy target) it matches our engine with
projection delay 1:

* ``groups`` (order -1): summed currents ``I = sum_j x_j w_ji`` from the traces as they
  were at the end of the previous step = our delayed channel at tick t;
  (order 1) ``v = v + k*(r*(I_exc - I_inh) - v)``; ``thresholds``: ``v >= 1``;
* ``synapses``: (order -1) STDP on post spikes ``w = w + A*(wmax - w)*x_pre`` with the
  trace before this step's input spikes (our delay-1 STDP channel); (order 0) trace
  decay ``x = x*decay``; (order 1) ``x += 1`` for this step's input spikes;
* ``resets``: ``v = 0``.

Tolerance: spike trains must be identical; final weights agree to ``rtol=1e-12``. They are
not always bitwise equal because Brian2 sums a neuron's synaptic currents in its own order
(numpy ``bincount`` over synapses) where we sum pre neurons in ascending order, and it
may reorder the terms of an expression through sympy; both change only the last bits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gridbot.engine import STDP, Network, Population, Probe, Projection, Simulator

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")  # Brian2's pyparsing use

N_IN, N_OUT, N_TICKS, DT = 20, 60, 300, 0.01
TAU_EXC, TAU_INH, TAU_M = 0.02, 0.05, 0.03
A, WMAX = 0.05, 0.4


def _setup(seed: int = 7):
    rng = np.random.default_rng(seed)
    spikes = rng.random((N_TICKS, N_IN)) < 0.15
    w_exc = rng.uniform(0.0, 0.25, (N_IN, N_OUT))
    w_inh = rng.uniform(0.0, 0.2, (N_IN, N_OUT)) * (rng.random((N_IN, N_OUT)) < 0.3)
    return spikes, w_exc, w_inh


def run_gridbot(backend: str, spikes, w_exc, w_inh):
    net = Network(dt=DT, trace_floor=0.0)  # Brian2 does not flush tiny traces
    net.add(Population("inp", N_IN, input_port=True, threshold=1.0))
    net.add(Population("lif", N_OUT, tau_m=TAU_M, threshold=1.0, reset="zero"))
    stdp = STDP(A=A, wmax=WMAX, tau_pre=TAU_EXC)
    net.add(Projection("exc", "inp", "lif", weights=w_exc, tau=TAU_EXC, delay=1,
                       plasticity=stdp))  # fmt: skip
    net.add(Projection("inh", "inp", "lif", weights=w_inh, tau=TAU_INH, delay=1, sign="inh"))
    net.add(Probe("lif"))
    net.add(Probe("inp"))
    sim = Simulator(net, backend=backend)
    for t in range(N_TICKS):
        sim.step({"inp": 2.0 * spikes[t]})
    rec = sim.data["lif.spikes"]
    assert np.array_equal(sim.data["inp.spikes"].dense(N_TICKS), spikes)
    return rec.ticks, rec.indices, sim.weights("exc").copy()


def run_brian2(spikes, w_exc, w_inh):
    b2 = pytest.importorskip("brian2")
    b2.prefs.codegen.target = "numpy"
    b2.start_scope()
    dt = DT * b2.second
    b2.defaultclock.dt = dt
    ticks, idx = np.nonzero(spikes)
    gen = b2.SpikeGeneratorGroup(N_IN, idx, ticks * dt, dt=dt)
    ns = {"k": DT / TAU_M, "r": 1.0, "A": A, "wmax": WMAX,
          "d_exc": math.exp(-DT / TAU_EXC), "d_inh": math.exp(-DT / TAU_INH)}  # fmt: skip
    lif = b2.NeuronGroup(N_OUT, "v : 1\nI_exc : 1\nI_inh : 1", threshold="v >= 1",
                         reset="v = 0", method="exact", namespace=ns)  # fmt: skip
    lif.run_regularly("v = v + k*(r*(I_exc - I_inh) - v)", when="groups", order=1)
    traces = []
    for name, decay in (("exc", "d_exc"), ("inh", "d_inh")):
        tr = b2.NeuronGroup(N_IN, "x : 1", namespace=ns, name=f"trace_{name}")
        tr.run_regularly(f"x = x*{decay}", when="synapses", order=0)
        feed = b2.Synapses(gen, tr, on_pre="x_post += 1", name=f"feed_{name}")
        feed.pre.order = 1  # after the decay
        feed.connect(j="i")
        traces += [tr, feed]
    exc = b2.Synapses(traces[0], lif, "w : 1\nI_exc_post = x_pre*w : 1 (summed)",
                      on_post="w = w + A*(wmax - w)*x_pre", namespace=ns)  # fmt: skip
    exc.post.order = -1  # before the trace decay and this step's input spikes
    exc.connect()
    exc.w = w_exc[exc.i[:], exc.j[:]]
    ii, jj = np.nonzero(w_inh)
    inh = b2.Synapses(traces[2], lif, "w : 1\nI_inh_post = x_pre*w : 1 (summed)")
    inh.connect(i=ii, j=jj)
    inh.w = w_inh[inh.i[:], inh.j[:]]
    mon = b2.SpikeMonitor(lif)
    net = b2.Network(gen, lif, exc, inh, mon, *traces)
    net.run(N_TICKS * dt, namespace=ns)
    t_b = np.round(np.asarray(mon.t / dt)).astype(np.int64)
    order = np.lexsort((np.asarray(mon.i), t_b))
    w = np.zeros((N_IN, N_OUT))
    w[exc.i[:], exc.j[:]] = exc.w[:]
    return t_b[order], np.asarray(mon.i)[order], w


@pytest.fixture(scope="module")
def brian_result():
    spikes, w_exc, w_inh = _setup()
    return (spikes, w_exc, w_inh), run_brian2(spikes, w_exc, w_inh)


def test_brian2_same_spikes_and_weights(backend, brian_result):
    (spikes, w_exc, w_inh), (bt, bi, bw) = brian_result
    gt, gi, gw = run_gridbot(backend, spikes, w_exc, w_inh)
    assert 200 < len(bt) < 0.6 * N_OUT * N_TICKS, "the check needs moderate activity"
    assert np.any(np.abs(bw - w_exc) > 0.05), "the check needs real learning"
    first = next((k for k in range(min(len(gt), len(bt))) if (gt[k], gi[k]) != (bt[k], bi[k])),
                 None)  # fmt: skip
    assert len(gt) == len(bt) and first is None, (
        f"spike trains differ: gridbot {len(gt)} spikes, brian2 {len(bt)}; first difference "
        f"at spike #{first}: gridbot {(gt[first], gi[first]) if first is not None else '-'} "
        f"vs brian2 {(bt[first], bi[first]) if first is not None else '-'}"
    )
    np.testing.assert_allclose(gw, bw, rtol=1e-12, atol=0)
