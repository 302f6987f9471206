"""Ground truth for metrics only: ray distances to the walls, true borders per direction.

Nothing here is ever shown to the network or the decision module. The ray caster works on
the world's wall boxes (:func:`gridbot.world.geometry.rects`) with the slab method,
vectorised over points, rays and walls (chunked over points to bound memory). The points
are cut into square tiles and each tile is cast only against the walls whose bounding box
comes within ``max_range`` of it: exact (a farther wall can only give a distance beyond
``max_range``, which reads ``inf`` anyway), and what keeps a SLAM map of hundreds of boxes
cheap to score.
"""

from __future__ import annotations

import numpy as np

from gridbot.world import geometry


def ray_distances(
    maze, points: np.ndarray, angles: np.ndarray, max_range: float = 4.0
) -> np.ndarray:
    """``(N, K)`` distance from each point along each world angle (rad) to the first wall.

    ``angles`` is ``(K,)`` (same for every point) or ``(N, K)``; ``inf`` beyond ``max_range``.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    ang = np.asarray(angles, dtype=float)
    ang = np.broadcast_to(ang, (len(p), ang.shape[-1]))
    r = geometry.rects(maze)
    out = np.full(ang.shape, np.inf)
    if not len(p):
        return out
    corners = geometry.wall_corners(maze)
    lo, hi = corners.min(axis=1), corners.max(axis=1)  # the walls' bounding boxes
    reach = float(max_range)
    side = min(max(reach, 0.5), 2.0)  # tiles of 0.5-2 m
    key = np.floor((p - p.min(axis=0)) / side).astype(np.int64)
    tile = np.unique(key, axis=0, return_inverse=True)[1].reshape(-1)
    order = np.argsort(tile, kind="stable")
    bounds = np.flatnonzero(np.diff(tile[order])) + 1
    for idx in np.split(order, bounds):
        q = p[idx]
        near = np.all((lo <= q.max(axis=0) + reach) & (hi >= q.min(axis=0) - reach), axis=1)
        if not near.any():
            continue
        sub = geometry.Rects(r.centre[near], r.direction[near], r.half_length[near],
                             r.half_thickness[near])  # fmt: skip
        chunk = max(1, 2_000_000 // max(1, ang.shape[1] * int(near.sum())))
        for i in range(0, len(idx), chunk):
            out[idx[i : i + chunk]] = _cast(sub, q[i : i + chunk], ang[idx[i : i + chunk]])
    out[out > max_range] = np.inf
    return out


def _cast(r, p: np.ndarray, ang: np.ndarray) -> np.ndarray:
    dx, dy = np.cos(ang)[..., None], np.sin(ang)[..., None]  # (n, k, 1)
    rel = p[:, None, :] - r.centre[None, :, :]  # (n, w, 2)
    ox = np.einsum("nwk,wk->nw", rel, r.direction)
    oy = np.einsum("nwk,wk->nw", rel, r.normal)
    ux, uy = r.direction[:, 0], r.direction[:, 1]
    nx, ny = r.normal[:, 0], r.normal[:, 1]
    da = dx * ux + dy * uy  # (n, k, w): ray direction along each wall
    dn = dx * nx + dy * ny
    with np.errstate(divide="ignore", invalid="ignore"):
        t1a = (-r.half_length - ox[:, None, :]) / da
        t2a = (r.half_length - ox[:, None, :]) / da
        t1n = (-r.half_thickness - oy[:, None, :]) / dn
        t2n = (r.half_thickness - oy[:, None, :]) / dn
    # a ray parallel to a slab is inside it for every t, or for none
    lo_a, hi_a = np.minimum(t1a, t2a), np.maximum(t1a, t2a)
    lo_n, hi_n = np.minimum(t1n, t2n), np.maximum(t1n, t2n)
    in_a = np.broadcast_to((np.abs(ox) <= r.half_length)[:, None, :], da.shape)
    in_n = np.broadcast_to((np.abs(oy) <= r.half_thickness)[:, None, :], dn.shape)
    lo_a = np.where(da == 0, np.where(in_a, -np.inf, np.inf), lo_a)
    hi_a = np.where(da == 0, np.where(in_a, np.inf, -np.inf), hi_a)
    lo_n = np.where(dn == 0, np.where(in_n, -np.inf, np.inf), lo_n)
    hi_n = np.where(dn == 0, np.where(in_n, np.inf, -np.inf), hi_n)
    t_in = np.maximum(lo_a, lo_n)
    t_out = np.minimum(hi_a, hi_n)
    hit = (t_in <= t_out) & (t_out >= 0)
    t = np.where(hit, np.maximum(t_in, 0.0), np.inf)
    return t.min(axis=2)


def true_border_directions(
    maze, points: np.ndarray, n_directions: int, near: float, rays_per_direction: int = 10
) -> np.ndarray:
    """``(N, n_directions)`` bool: a wall lies within ``near`` in that allocentric bin.

    Bin ``d`` covers ``[d - 1/2, d + 1/2) * 360 / n_directions`` degrees: it is centred on
    border cell ``d``'s direction (``Connectome.bc_deg``), as the network pools its 1°
    allocentric cells into the BCs (``sensory.sector_members``). Report v14 and before
    used ``[d, d + 1)``, half a bin off the cells it scored (docs/experiment.md, v15).
    """
    width = 2 * np.pi / n_directions
    sub = (np.arange(n_directions * rays_per_direction) + 0.5) * (
        width / rays_per_direction
    ) - width / 2
    dist = ray_distances(maze, points, sub, max_range=near)
    near_ray = dist < near
    return near_ray.reshape(len(near_ray), n_directions, rays_per_direction).any(axis=2)
