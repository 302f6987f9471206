"""The order populations update in within a tick: every zero-delay edge goes forwards.

Feed-forward projections deliver within the same tick (a post population updates after
its pre), recurrent ones take a tick; a zero-delay cycle is a :class:`BuildError`
naming the cycle.
"""

from __future__ import annotations

from gridbot.engine.description import Network
from gridbot.errors import BuildError, suggest


def _zero_delay_edges(net: Network) -> list[tuple[str, str, str]]:
    edges = []
    for p in net.projections.values():
        if p.delay == 0:
            edges.append((p.pre, p.post, f"projection {p.name!r}"))
    for m in net.multiplies.values():
        if m.a_delay == 0:
            edges.append((m.a_pre, m.post, f"multiply {m.name!r} (a)"))
        if m.b_delay == 0:
            edges.append((m.b_pre, m.post, f"multiply {m.name!r} (b)"))
    for c in net.conjunctions.values():
        edges += [(c.a_pre, c.post, f"conjunction {c.name!r} (a)"),
                  (c.b_pre, c.post, f"conjunction {c.name!r} (b)")]  # fmt: skip
    for g in net.maps.values():
        edges += [(g.x_pre, g.post, f"map memory {g.name!r} (x)"),
                  (g.y_pre, g.post, f"map memory {g.name!r} (y)")]  # fmt: skip
        if g.gate is not None:
            edges.append((g.gate, g.post, f"map memory {g.name!r} (gate)"))
        if g.probe is not None:
            edges += [(g.x_pre, g.probe_post, f"map memory {g.name!r} (probe x)"),
                      (g.y_pre, g.probe_post, f"map memory {g.name!r} (probe y)"),
                      (g.probe, g.probe_post, f"map memory {g.name!r} (probe)")]  # fmt: skip
    for p in net.projections.values():  # an STDP gate is read in the same tick as the post
        if p.plasticity is not None and p.plasticity.gate is not None:
            edges.append((p.plasticity.gate, p.post, f"STDP gate of {p.name!r}"))
    return edges


def topological_order(net: Network) -> list[str]:
    """Populations ordered so that every zero-delay edge goes forwards (stable)."""
    names = list(net.populations)
    _check_gates(net)
    succ: dict[str, list[str]] = {n: [] for n in names}
    indeg = dict.fromkeys(names, 0)
    for a, b, _ in _zero_delay_edges(net):
        succ[a].append(b)
        indeg[b] += 1
    order: list[str] = []
    ready = [n for n in names if indeg[n] == 0]
    while ready:
        n = ready.pop(0)
        order.append(n)
        for s in succ[n]:
            indeg[s] -= 1
            if indeg[s] == 0:
                ready.append(s)
        ready.sort(key=names.index)
    if len(order) < len(names):
        raise BuildError(
            f"zero-delay cycle: {_find_cycle(succ, set(names) - set(order), names)}; "
            f"give one projection delay >= 1"
        )
    return order


def _check_gates(net: Network) -> None:
    for p in net.projections.values():
        gate = p.plasticity.gate if p.plasticity is not None else None
        if gate is None:
            continue
        where = f"Projection {p.name!r}: plasticity.gate"
        if gate not in net.populations:
            raise BuildError(
                f"{where} {gate!r} is not a population{suggest(gate, net.populations)}"
            )
        size, post = net.populations[gate].size, net.populations[p.post].size
        if size not in (1, post):
            raise BuildError(
                f"{where} {gate!r} has size {size}; it must be 1 or the post size {post}"
            )


def _find_cycle(succ: dict[str, list[str]], left: set[str], names: list[str]) -> str:
    start = min(left, key=names.index)
    path, seen = [start], {start: 0}
    node = start
    while True:  # every node left over has a successor that is also left over
        node = next(s for s in succ[node] if s in left)
        if node in seen:
            cyc = path[seen[node] :] + [node]
            return " -> ".join(cyc)
        seen[node] = len(path)
        path.append(node)
