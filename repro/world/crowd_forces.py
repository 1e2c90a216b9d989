"""The repulsion terms of the crowd step, compiled: the loops behind
:func:`repro.world.crowd.crowd_velocities`.

:func:`repulsion_terms` finds, for the moving people, every person within ``PEOPLE_CUTOFF``
(in the reference's order: by receiver, then source), every wall within ``WALL_CUTOFF`` and
every other disc within ``PEOPLE_CUTOFF``, and returns each term's offset vector, distance
and exponent; numpy takes the exponentials (so that they are numpy's own ``exp`` bits, as in
the array form); :func:`add_repulsion` adds the forces to the desired velocities, summed per
person in the order of the terms (as ``numpy.bincount`` sums them), then the jitter. Every
number is formed with the same floating-point operations, in the same order, as the array
form (compiled without fast-math: no fused multiply-adds), including how ``numpy.clip`` and
``numpy.maximum`` treat NaN and signed zeros (pinned in ``tests/world/test_crowd_forces.py``);
the norms that numpy computes with a dot product (:func:`repro.world.crowd._norm_rows`) stay
in numpy. So the velocities are the same bits as the reference loop's
(``tests/world/test_crowd.py`` runs both side by side).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["add_repulsion", "repulsion_terms"]


@njit(inline="always")
def _maximum(x, lo):
    """``numpy.maximum(x, lo)`` for a constant ``lo``: NaN propagates."""
    return x if (x >= lo or x != x) else lo


@njit(inline="always")
def _clip01(x):
    """``numpy.clip(x, 0, 1)``: NaN stays, and so does -0.0 (a bound replaces x only where x
    lies strictly beyond it)."""
    if x != x:
        return x
    m = 0.0 if x < 0.0 else x
    return 1.0 if m > 1.0 else m


@njit(inline="always")
def _put(out_d, out_r, out_arg, out_k, m, d0, d1, r, gap, decay, k):
    out_d[m, 0] = d0
    out_d[m, 1] = d1
    out_r[m] = r
    out_arg[m] = -gap / decay
    out_k[m] = k


@njit(cache=True, error_model="numpy")
def repulsion_terms(pos, act, slot, radius, recv, src, all_pairs, wa, wb, dc, dr,
                    people_cutoff, people_range, wall_cutoff, wall_range):
    """Offset d (M, 2), distance r (M,), exponent -gap / range (M,) and receiving row (M,) of
    every repulsion term, and the number of person, wall and disc terms.

    ``pos`` (n, 2) every person's position; ``act`` the moving people (rows of ``radius``);
    ``slot`` person -> row in ``act`` (-1 if not moving); ``recv``, ``src`` candidate person
    pairs in the reference's order (``all_pairs``: every ordered pair instead); ``wa``, ``wb``
    (W, 2) wall ends; ``dc``, ``dr`` (D, 2), (D,) other discs.
    """
    n, n_act, n_wall, n_disc = pos.shape[0], act.shape[0], wa.shape[0], dc.shape[0]
    n_cand = n * (n - 1) if all_pairs else recv.shape[0]
    size = n_cand + n_act * (n_wall + n_disc)
    out_d = np.empty((size, 2))
    out_r = np.empty(size)
    out_arg = np.empty(size)
    out_k = np.empty(size, dtype=np.intp)
    m = 0
    # people: d = pos[recv] - pos[src], |d| = sqrt(d . d) as np.linalg.norm(axis=1) sums it
    for c in range(n_cand):
        if all_pairs:
            i = c // (n - 1)
            j = c % (n - 1)
            j = j + 1 if j >= i else j
        else:
            i = recv[c]
            j = src[c]
        k = slot[i]
        if k < 0:
            continue
        d0 = pos[i, 0] - pos[j, 0]
        d1 = pos[i, 1] - pos[j, 1]
        r = np.sqrt(d0 * d0 + d1 * d1)
        if r < people_cutoff:
            _put(out_d, out_r, out_arg, out_k, m, d0, d1, r, r - radius[k] - 0.25,
                 people_range, k)
            m += 1
    n_people = m
    # walls: the closest point of each wall (crowd._closest_on_segments), person by person
    for k in range(n_act):
        p0 = pos[act[k], 0]
        p1 = pos[act[k], 1]
        for w in range(n_wall):
            a0 = wa[w, 0]
            a1 = wa[w, 1]
            ab0 = wb[w, 0] - a0
            ab1 = wb[w, 1] - a1
            t = _clip01(((p0 - a0) * ab0 + (p1 - a1) * ab1)
                        / _maximum(ab0 * ab0 + ab1 * ab1, 1e-12))
            d0 = p0 - (a0 + t * ab0)
            d1 = p1 - (a1 + t * ab1)
            r = np.sqrt(d0 * d0 + d1 * d1)
            if r < wall_cutoff:
                _put(out_d, out_r, out_arg, out_k, m, d0, d1, r, r - radius[k], wall_range, k)
                m += 1
    n_walls = m - n_people
    for k in range(n_act):
        p0 = pos[act[k], 0]
        p1 = pos[act[k], 1]
        for q in range(n_disc):
            d0 = p0 - dc[q, 0]
            d1 = p1 - dc[q, 1]
            r = np.sqrt(d0 * d0 + d1 * d1)
            if r < people_cutoff:
                _put(out_d, out_r, out_arg, out_k, m, d0, d1, r, r - radius[k] - dr[q],
                     people_range, k)
                m += 1
    return out_d[:m], out_r[:m], out_arg[:m], out_k[:m], n_people, n_walls


@njit(cache=True, error_model="numpy")
def add_repulsion(v, d, r, e, rows, n_people, n_walls, people_strength, wall_strength,
                  jitter):
    """v (n_act, 2) += the forces strength * e * d / max(r, 1e-9) of each block (people,
    walls, discs), each block summed per person from 0.0 in term order and added only to the
    people it reaches (``crowd._add_rows``); then v += jitter (n_act, 2)."""
    n_act = v.shape[0]
    sx = np.empty(n_act)
    sy = np.empty(n_act)
    got = np.empty(n_act, dtype=np.bool_)
    bounds = (0, n_people, n_people + n_walls, d.shape[0])
    for b in range(3):
        lo, hi = bounds[b], bounds[b + 1]
        if lo == hi:
            continue
        strength = wall_strength if b == 1 else people_strength
        sx[:] = 0.0
        sy[:] = 0.0
        got[:] = False
        for m in range(lo, hi):
            k = rows[m]
            s = strength * e[m]
            den = _maximum(r[m], 1e-9)
            sx[k] += s * d[m, 0] / den
            sy[k] += s * d[m, 1] / den
            got[k] = True
        for k in range(n_act):
            if got[k]:
                v[k, 0] += sx[k]
                v[k, 1] += sy[k]
    for k in range(n_act):
        v[k, 0] += jitter[k, 0]
        v[k, 1] += jitter[k, 1]
