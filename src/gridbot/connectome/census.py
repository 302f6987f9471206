"""``gridbot census --json [--state FILE]``: neurons, synapses and activity per layer.

- neurons per population and per paper layer, ``total_neurons``;
- synapses at the start: fixed projections (non-zero weights), plastic ones (existing;
  the GC -> PC, PC -> BC, PC -> GoalC and tonic -> PC ones start empty), and the
  multiplicative dendritic trees (each tree holds two synapses);
- with ``--state`` (a file written by ``Brain.save`` / ``Simulator.save``): the learned
  synapses of each plastic projection;
- the mean fraction of neurons active per tick over a short synthetic drive (the
  benchmark's lawn-mower episode), overall and per layer.

Abbreviations (HDC, GC, SBC, ABC, BC, PC0/PC1, GDC, GoalC, SDC, LMC, AMC, d0/d1):
``docs/glossary.md``.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON (default: text)")
    parser.add_argument("--state", default=None, help="a saved brain state (.npz)")
    parser.add_argument("--ticks", type=int, default=3000, help="ticks of synthetic drive")
    parser.add_argument("--backend", default="numba", choices=("numba", "numpy"),
                        help="the engine backend that builds and steps the network")  # fmt: skip


def synapse_counts(conn, sim) -> dict:
    net = conn.network
    fixed, plastic = {}, {}
    for name, p in net.projections.items():
        (plastic if p.plasticity is not None else fixed)[name] = sim.n_synapses(name)
    trees = {name: int(np.count_nonzero((m.a_index >= 0) & (m.a_weight > 0)))
             for name, m in net.multiplies.items()}  # fmt: skip
    # conjunctions: the (A, B) pairs with a post; map memories: the map's cells
    trees |= {name: int(np.count_nonzero(c.table >= 0)) for name, c in net.conjunctions.items()}
    maps = {name: int(g.shape[0] * g.shape[1]) for name, g in net.maps.items()}
    return {
        "map_cells": maps,
        "fixed": fixed,
        "plastic": plastic,
        "trees": trees,
        "total_fixed": int(sum(fixed.values())),
        "total_plastic": int(sum(plastic.values())),
        "total_trees": int(sum(trees.values())),
        "total_tree_synapses": 2 * int(sum(trees.values())),
    }


def activity(conn, backend: str = "numba", ticks: int = 3000, seed: int = 0) -> dict:
    from gridbot.connectome import Brain
    from gridbot.connectome.bench import synthetic_episode
    from gridbot.connectome.synthetic import Box, lawnmower

    brain = Brain(conn, backend=backend, seed=seed)
    start, _ = lawnmower(Box(), spacing=0.3, margin=0.25)
    brain.reset(heading_deg=start[2], position=start[:2])
    sl = brain.sim.built.pop_slices
    spiked = brain.sim.built.spiked
    counts = dict.fromkeys(sl, 0)
    for obs in synthetic_episode(brain, ticks):
        brain.step(*obs)
        for k, s in sl.items():
            counts[k] += int(spiked[s].sum())
    n = conn.n_neurons
    per_pop = {k: counts[k] / ticks / (s.stop - s.start) for k, s in sl.items()}
    return {
        "ticks": ticks,
        "mean_active_fraction": sum(counts.values()) / ticks / n,
        "mean_active_neurons": sum(counts.values()) / ticks,
        "per_population": per_pop,
        "recruited_pc0": brain.recruitment.n_pc0,
        "recruited_pc1": brain.recruitment.n_pc1,
    }


def census(conn=None, state: str | None = None, backend: str = "numba", ticks: int = 3000):
    from gridbot.connectome import Connectome
    from gridbot.engine import Simulator

    conn = conn or Connectome()
    sim = Simulator(conn.network, backend="numpy")
    sizes = conn.layer_sizes()
    out = {
        "paper_total_neurons": 1321,
        "total_neurons": conn.n_neurons,
        "neurons": sizes,
        "layers": {k: sum(sizes[p] for p in lay.populations) for k, lay in conn.layers.items()},
        "synapses_start": synapse_counts(conn, sim),
    }
    if state is not None:
        sim.restore(state)
        out["synapses_learned"] = synapse_counts(conn, sim)["plastic"]
        out["state"] = str(state)
    if ticks > 0:
        out["activity"] = activity(conn, backend, ticks)
    return out


def main(args: argparse.Namespace) -> int:
    out = census(state=args.state, backend=args.backend, ticks=args.ticks)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"total neurons: {out['total_neurons']} (paper: 1321)")
    for k, v in out["layers"].items():
        print(f"  {k:>10}: {v}")
    s = out["synapses_start"]
    print(f"synapses at start: fixed {s['total_fixed']}, plastic {s['total_plastic']}, "
          f"trees {s['total_trees']} ({s['total_tree_synapses']} synapses)")  # fmt: skip
    if "synapses_learned" in out:
        print(f"learned synapses: {out['synapses_learned']}")
    if "activity" in out:
        a = out["activity"]
        print(f"mean active fraction per tick: {a['mean_active_fraction']:.4f}")
    return 0
