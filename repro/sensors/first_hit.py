"""The first hit along each ray, compiled: the loop behind :func:`repro.sensors.raycast.cast_rays`.

:func:`first_hits` does, ray by ray, what :func:`repro.sensors.raycast.cast_rays_numpy` does
with (R, N + K) arrays: the distance to every segment (``_ray_segments``: the hit, the hit
within ``EPS`` beyond a segment's end, and 0 for an origin on the segment) and to every circle
(``_ray_circles``: the entry point, the exit point from inside, 0 on the circle), the ignored
surfaces removed, the end hits joined where no other surface lies at that distance
(``_join_ends``), and the nearest surface (``argmin``: the first of equal distances). Each
number is formed by the same floating-point operations, in the same order, as there (compiled
without fast-math, so without fused multiply-adds), so the distances and the surfaces hit are
the same bits (``tests/sensors/test_first_hit.py`` compares the two on random scenes, at
corners, on walls and inside circles). What it saves is numpy's per-call cost: one infrared
beam is a few dozen small array operations there, about 250 us, and about 10 us here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["first_hits", "on_segment", "segment_constants"]


def segment_constants(a: np.ndarray, b: np.ndarray, eps: float):
    """Edge vectors e = b - a (N, 2), lengths (N,) and end slack ``eps / length`` (N,; 0 for a
    zero-length segment), as ``_ray_segments`` forms them."""
    e = np.ascontiguousarray(b - a, dtype=float)
    length = np.linalg.norm(e, axis=1)
    slack = eps / np.where(length > 0, length, np.inf)
    return e, length, slack


@njit(cache=True, error_model="numpy")
def on_segment(ox, oy, a, e, length, n, eps):
    """Origin within ``eps`` of segment n (``repro.sensors.raycast._on_segments``)."""
    ao0 = ox - a[n, 0]
    ao1 = oy - a[n, 1]
    u = (ao0 * e[n, 0] + ao1 * e[n, 1]) / (length[n] * length[n])
    if not np.isfinite(u):
        u = 0.0
    u = min(max(u, 0.0), 1.0)
    g0 = ao0 - u * e[n, 0]
    g1 = ao1 - u * e[n, 1]
    return np.hypot(g0, g1) <= eps


@njit(cache=True, error_model="numpy")
def first_hits(o_rows, d, a, e, length, slack, seg_off, c, rad, cir_off, eps):
    """Distance to the first surface along each ray and its index (-1 for none).

    Parameters
    ----------
    o_rows : (1, 2) one origin for every ray, or (R, 2) one per ray.
    d : (R, 2) unit directions (normalised as ``raycast._rays`` does).
    a, e : (N, 2) segment starts and edge vectors; length, slack (N,) from
        :func:`segment_constants`.
    seg_off, cir_off : (N,), (K,) surfaces the rays pass through (ignored kinds, or not
        spanning the sensor's height).
    c, rad : (K, 2), (K,) circle centres and radii.
    eps : ``raycast.EPS``.

    Returns
    -------
    t : (R,) distance to the nearest surface (``inf`` if none), hit : (R,) its index
    (segments first, then circles; 0 where ``t`` is ``inf``, as ``argmin`` gives).
    """
    n_rays, n_seg, n_cir = d.shape[0], a.shape[0], c.shape[0]
    one = o_rows.shape[0] == 1
    t_out = np.empty(n_rays)
    hit = np.zeros(n_rays, dtype=np.int64)
    t = np.empty(n_seg + n_cir)
    t_end = np.empty(n_seg)
    use = np.zeros(n_seg, dtype=np.bool_)
    on = np.zeros(n_seg, dtype=np.bool_)
    oc0 = np.empty(n_cir)
    oc1 = np.empty(n_cir)
    cq = np.empty(n_cir)
    on_c = np.zeros(n_cir, dtype=np.bool_)
    for r in range(n_rays):
        row = 0 if one else r
        ox = o_rows[row, 0]
        oy = o_rows[row, 1]
        if r == 0 or not one:  # the terms that depend on the origin only
            for n in range(n_seg):
                on[n] = on_segment(ox, oy, a, e, length, n, eps)
            for k in range(n_cir):
                oc0[k] = ox - c[k, 0]
                oc1[k] = oy - c[k, 1]
                cq[k] = oc0[k] * oc0[k] + oc1[k] * oc1[k] - rad[k] * rad[k]
                on_c[k] = abs(np.hypot(oc0[k], oc1[k]) - rad[k]) <= eps
        d0 = d[r, 0]
        d1 = d[r, 1]
        any_end = False
        for n in range(n_seg):
            if seg_off[n]:  # an ignored wall has no hit and no ends
                t[n] = np.inf
                t_end[n] = np.inf
                continue
            e0 = e[n, 0]
            e1 = e[n, 1]
            denom = d0 * e1 - d1 * e0
            ao0 = a[n, 0] - ox
            ao1 = a[n, 1] - oy
            tt = (ao0 * e1 - ao1 * e0) / denom
            u = (ao0 * d1 - ao1 * d0) / denom
            ahead = abs(denom) > eps and tt > 0
            ok = ahead and u >= 0 and u <= 1
            end = ahead and not ok and u >= -slack[n] and u <= 1 + slack[n]
            if on[n]:
                t[n] = 0.0
                end = False
            else:
                t[n] = tt if ok else np.inf
            t_end[n] = tt if end else np.inf
            any_end = any_end or end
        for k in range(n_cir):
            if cir_off[k]:
                t[n_seg + k] = np.inf
                continue
            bq = d0 * oc0[k] + d1 * oc1[k]
            disc = bq * bq - cq[k]
            sq = np.sqrt(disc) if disc >= 0 else np.nan
            t0 = -bq - sq
            t1 = -bq + sq
            tk = t0 if t0 > 0 else (t1 if t1 > 0 else np.inf)
            if not np.isfinite(tk):
                tk = np.inf
            if on_c[k]:
                tk = 0.0
            t[n_seg + k] = tk
        if any_end:  # _join_ends: against every surface's distance before the join
            for n in range(n_seg):
                use[n] = False
                if t_end[n] < np.inf:
                    use[n] = True
                    for m in range(n_seg + n_cir):
                        if abs(t[m] - t_end[n]) <= eps:
                            use[n] = False
                            break
            for n in range(n_seg):
                if use[n]:
                    t[n] = t_end[n]
        best = np.inf
        idx = 0
        for m in range(n_seg + n_cir):
            if t[m] < best:
                best = t[m]
                idx = m
        t_out[r] = best
        hit[r] = idx
    return t_out, hit
