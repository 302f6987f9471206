"""The compiled kernels of ``gridbot analyse compass`` (``gridbot.analysis.compass``):
imported when a replay runs, so that building the CLI's parser loads no numba."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gridbot.connectome.anchoring import chord_votes, vote


@njit(cache=True, nogil=True)
def line_hist(rng, ang, r_max, hist):  # pragma: no cover
    """``hist`` (360) <- one vote per straight run of 8 rays (>= 0.2 m, rms <= 5 mm)."""
    hist[:] = 0.0
    w = 8
    xs, ys = np.empty(w), np.empty(w)
    cnt = 0
    for i in range(rng.size - w + 1):
        ok = True
        for j in range(w):
            r = rng[i + j]
            if not (0.0 < r <= r_max):
                ok = False
                break
            xs[j], ys[j] = r * math.cos(ang[i + j]), r * math.sin(ang[i + j])
        if not ok:
            continue
        mx, my = xs.mean(), ys.mean()
        sxx = ((xs - mx) ** 2).sum()
        syy = ((ys - my) ** 2).sum()
        sxy = ((xs - mx) * (ys - my)).sum()
        th = 0.5 * math.atan2(2 * sxy, sxx - syy)
        ux, uy = math.cos(th), math.sin(th)
        res = math.sqrt((((xs - mx) * -uy + (ys - my) * ux) ** 2).mean())
        if abs((xs[w - 1] - xs[0]) * ux + (ys[w - 1] - ys[0]) * uy) < 0.2 or res > 0.005:
            continue
        vote(hist, -uy, ux, mx, my)
        cnt += 1
    return cnt


@njit(cache=True, nogil=True)
def _replay(omega, frame_tick, ranges, ang, h0, bias, dt, front, p, err, err_dr, stats, m):
    # pragma: no cover
    """Dead reckoning and the compass over every tick; ``p`` = (span, flat, chord_max,
    r_max, k, gain, eta, m_max, confidence)."""
    span, flat, chord_max, r_max = int(p[0]), p[1], p[2], p[3]
    k, gain, eta, m_max, conf = int(p[4]), p[5], p[6], p[7], p[8]
    seen = np.zeros(360)
    c = np.zeros(2 * k + 1)
    h = hdr = h0
    fi = 0
    for t in range(omega.size):
        if fi < frame_tick.size and frame_tick[fi] == t:
            if front == 0:
                n = chord_votes(ranges[fi], ang, span, flat, chord_max, r_max, seen)
            else:
                n = line_hist(ranges[fi], ang, r_max, seen)
            fi += 1
            stats[0] += 1
            if n > 0:
                stats[1] += 1
                hi = int(math.floor(h + 0.5))
                aligned = True
                if m.sum() > 0:
                    for s in range(-k, k + 1):
                        acc = 0.0
                        for q in range(360):
                            if seen[q] > 0:
                                acc += seen[q] * m[(q + hi + s) % 360]
                        c[s + k] = acc
                    j = int(np.argmax(c))
                    aligned = j == k
                    if c[j] > conf * max(np.median(c), 1e-9) and 0 < j < 2 * k:
                        den = c[j - 1] - 2 * c[j] + c[j + 1]
                        off = 0.5 * (c[j - 1] - c[j + 1]) / den if den != 0 else 0.0
                        h += gain * ((j - k) + off - (h - hi))
                        stats[2] += 1
                if aligned:  # learn only while aligned: the memory does not follow drift
                    hi = int(math.floor(h + 0.5))
                    for q in range(360):
                        if seen[q] > 0:
                            b = (q + hi) % 360
                            m[b] += eta * seen[q] * (1.0 - m[b] / m_max)
        err[t] = h
        err_dr[t] = hdr
        step = (math.degrees(omega[t]) + bias) * dt
        h = (h + step) % 360.0
        hdr = (hdr + step) % 360.0
