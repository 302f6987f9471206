"""The blind walk's choice of direction (:class:`~gridbot.experiment.decision.blind.Blind`):
the clearance from recalled borders and from a wall the stall reflex felt, the pick of a
new direction, and the SDC layer's block as the strategy reads it."""

from __future__ import annotations

import numpy as np
from numba import njit

from gridbot.experiment.decision.base import S_FELT, S_FELT_LEFT, _clearance


@njit(cache=True, nogil=True)
def _pick(rng, clear, avoid, exclude, near, away, scratch, bc, block_deg):  # pragma: no cover
    """A random direction at least ``avoid`` degrees from every recalled border (not
    ``exclude``; with ``near``, one of those the fewest steps from ``near``, or with
    ``away`` > 0 the clearest of those at most ``away`` steps from it); if there is none,
    the clearest one the SDC layer does not block (no firing BC within ``block_deg``),
    else the clearest one (``exclude`` / ``near`` of -1: none)."""
    n = clear.size
    ok = scratch[0]
    n_ok = 0
    for k in range(n):
        if k != exclude and clear[k] >= avoid:
            ok[n_ok] = k
            n_ok += 1
    if n_ok and near >= 0:
        steps = scratch[1]
        lo = n
        for u in range(n_ok):
            k = ok[u]
            steps[u] = min((k - near) % n, (near - k) % n)
            lo = min(lo, steps[u])
        within = scratch[2]
        n_w = 0
        best = -np.inf
        for u in range(n_ok):
            if steps[u] <= away:
                within[n_w] = ok[u]
                n_w += 1
                best = max(best, clear[ok[u]])
        m = 0
        if n_w:
            for u in range(n_w):
                if clear[within[u]] == best:
                    ok[m] = within[u]
                    m += 1
        else:
            for u in range(n_ok):
                if steps[u] == lo:
                    ok[m] = ok[u]
                    m += 1
        n_ok = m
    if n_ok:
        return ok[rng.integers(0, n_ok)]
    # none clear by ``avoid``: the clearest open one. The clearest of all may be one the
    # SDC layer blocks, whose SDC then never fires: driven, it held the robot still for
    # hours between obstacles while another direction was open (docs/results.md)
    best, pick = -1.0, -1
    nb = bc.size
    for k in range(n):
        if clear[k] > best and not _blocked(bc, nb, k * 360.0 / n, block_deg):
            best, pick = clear[k], k
    return pick if pick >= 0 else int(np.argmax(clear))


@njit(cache=True, nogil=True)
def _blocked(bc, nb, deg, block_deg):  # pragma: no cover
    """Whether a firing BC lies within ``block_deg`` of ``deg`` (the SDC layer's block:
    ``connectome.motor``, BC i at ``i x 360 / nb`` degrees)."""
    for i in range(nb):
        if bc[i] and abs((i * 360.0 / nb - deg + 180.0) % 360.0 - 180.0) <= block_deg:
            return True
    return False


@njit(cache=True, nogil=True)
def _felt_clearance(p, st, bc, n, clear):  # pragma: no cover
    """Per direction, degrees to the nearest firing BC or, for ``felt_ticks`` forward
    ticks after a stall reflex, to the step direction of the wall it felt."""
    _clearance(bc, n, clear)
    if st[S_FELT_LEFT] > 0:
        f = st[S_FELT] * 360.0 / n
        for k in range(n):
            clear[k] = min(clear[k], abs((k * 360.0 / n - f + 180.0) % 360.0 - 180.0))
