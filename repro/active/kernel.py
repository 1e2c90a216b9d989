"""Exact expected entropy H(u) of Porta, Terwijn and Kröse (2003, eq. 4, Fig. 1), compiled.

The same quantity as :func:`repro.active.literal.entropy_fig1_literal` (phi evaluated at the
shifted particles x_i(u), not at their closest training point):

    H(u) = - sum_{y in Y_u} sum_i g_{y,i} log(g_{y,i} / p(y|u)),
    g_{y,i} = pi_i G_{u,y,i},   G_{u,y,i} = sum_j lambda_j(y) phi(x_i(u) | x_j(y))     (eq. 5)

Exact rearrangements (no term of Fig. 1 is dropped or approximated beyond rounding):

* **Identical particles.** Particles with the same state have the same G for every (u, y).
  With W_q = sum of their weights and T_q = sum of pi log pi over them,
  sum_{i in q} g log(g / p) = G (W_q log G + T_q) - log p W_q G: one logarithm per distinct
  state q, and the same H as Fig. 1 (unlike :func:`repro.active.merged.entropy_merged`,
  which changes H by replacing the copies with one particle).
* **Product grid.** phi(x_q(u) | (p, m)) = a_p(x_q + position shift of u)
  b(theta_q + s_u - theta_m), so with V_{y,s,q} = sum_{j in slot s} lambda_j a_{p_j}(x_q)
  (the neighbours of y grouped by their orientation m_s, s < S_y <= J)

      G_{u,y,q} = sum_{s < S_y} b(theta_q + s_u - theta_{m_s}) V_{y,s,q},

  S_y multiply-adds per term; b takes U + O - 1 distinct offsets for pans on a uniform
  orientation grid. Other training sets tabulate phi(x_q(u) | x_n) and sum the J neighbours.

The loops run over blocks of :data:`BLOCK` distinct states, whose factor tables
(exponentials, :func:`repro.active.fastmath.exp_neg`) stay in the second-level cache; every
inner loop runs over contiguous 1-D slices (no gathers: ``tests/active/test_kernel.py`` counts
them in the generated assembly), G is summed four orientation terms per pass and its last
pass is fused with the logarithm (:func:`repro.active.fastmath.log_pos`, vectorised) and the
two sums over the particles. Grouping, shifting and wrapping, snapping to the closest
training point (Fig. 1, line 4), p(y|u), the row lists and the factor tables are all inside
the compiled code. Blocks of :data:`TASK` states are independent tasks spread over the cores
when there is more than one (compiled with ``nogil``, run by a pool of one thread per core,
each taking the next task when it is free); with fewer blocks than cores and enough work
(:data:`SPLIT_WORK`), each block's training images are cut into one piece per core instead
(:func:`_plan`). Every row (u, y) is summed by one task in the same order and the partial sums
are added in task order, so the result does not depend on the number of threads.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit, uint64

from repro.active.fastmath import TINY, exp_neg, log_pos
from repro.active.model import EntropyModel, clean_weights, shift_poses
from repro.geometry import wrap_angle

__all__ = ["BLOCK", "SPLIT_WORK", "TASK", "entropy_exact", "group_identical", "kernel_path"]

BLOCK = 256  # distinct states per block (factor tables of a block: ~130 kB, in L2)
TASK = 512  # distinct states per parallel task (2 blocks)
SPLIT_WORK = 100_000  # rows (u, y) x states above which one block's rows are cut over the cores
_TWO_PI = 2.0 * math.pi


# ------------------------------------------------------------------------------ glue
@njit(cache=True)
def _group(x, w):
    """Distinct rows of x (D columns) in order of their first column (stable), with the
    summed weights W and the sums T of w log w of each group (w > 0)."""
    n, d = x.shape
    order = np.argsort(x[:, 0], kind="mergesort")
    gx = np.empty((n, d))
    ww = np.zeros(n)
    tt = np.zeros(n)
    ng = 0
    i = 0
    while i < n:
        x0 = x[order[i], 0]
        j = i
        while j < n and x[order[j], 0] == x0:
            j += 1
        first = ng  # groups of this run of equal first coordinates start here
        for k in range(i, j):
            p = order[k]
            found = -1
            for gidx in range(first, ng):
                same = True
                for c in range(1, d):
                    if gx[gidx, c] != x[p, c]:
                        same = False
                        break
                if same:
                    found = gidx
                    break
            if found < 0:
                found = ng
                for c in range(d):
                    gx[ng, c] = x[p, c]
                ng += 1
            ww[found] += w[p]
            tt[found] += w[p] * math.log(w[p])
        i = j
    return gx[:ng].copy(), ww[:ng].copy(), tt[:ng].copy()


def group_identical(particles, weights):
    """Distinct states (Q, D), their summed weights W (Q,) and sum of pi log pi T (Q,), after
    the cleaning of every H(u) here (zero weights dropped, weights normalised)."""
    x, w = clean_weights(particles, weights)
    return _group(np.ascontiguousarray(x), w)


@njit(cache=True)
def _wrap(a):
    """repro.geometry.wrap_angle for one number: the same result bit for bit.

    ``y % 2 pi`` is fmod(y, 2 pi) (exact), plus 2 pi when it is negative, and +0.0 for a zero
    remainder. For y in [2 pi, 4 pi] the subtraction y - 2 pi is exact (Sterbenz), so it is
    that remainder; on [0, 2 pi) the remainder is y and on [-2 pi, 0) it is y + 2 pi rounded,
    as % computes it (a zero remainder only changes the sign of a zero, and 0 - pi = -0 - pi).
    Only other y (far outside one turn, NaN, inf) take the slower fmod.
    """
    y = a + math.pi
    if 0.0 <= y < _TWO_PI:
        m = y
    elif _TWO_PI <= y <= 2.0 * _TWO_PI:
        m = y - _TWO_PI
    elif -_TWO_PI <= y < 0.0:
        m = y + _TWO_PI
    else:
        m = y % _TWO_PI
    r = m - math.pi
    return r - _TWO_PI if r >= math.pi else r


@njit(cache=True)
def _round_axis(v, start, step, n):
    i = np.rint((v - start) / step)
    return int(min(max(i, 0.0), n - 1.0))


@njit(cache=True)
def _snap_uniform(x, shifts, g_of_u, pos_shift, axes, lookup, centre, n_ori):
    """k[u, q]: index of the training point closest to x_q(u) on a uniform product grid
    (EntropyModel.snap on shift_poses, the same operations); the position part once per
    distinct position shift, the orientation part per action."""
    nu, nq, ng = shifts.shape[0], x.shape[0], pos_shift.shape[0]
    cell = np.empty((ng, nq), dtype=np.int64)
    for gi in range(ng):
        for q in range(nq):
            ia = _round_axis(x[q, 0] + pos_shift[gi, 0], axes[0, 0], axes[0, 1], axes[0, 2])
            ib = _round_axis(x[q, 1] + pos_shift[gi, 1], axes[1, 0], axes[1, 1], axes[1, 2])
            cell[gi, q] = lookup[ia, ib] * n_ori
    k = np.empty((nu, nq), dtype=np.int64)
    for u in range(nu):
        gi = g_of_u[u]
        for q in range(nq):
            th = _wrap(_wrap(x[q, 2] + shifts[u, 2]) - centre) + centre
            k[u, q] = cell[gi, q] + _round_axis(th, axes[2, 0], axes[2, 1], axes[2, 2])
    return k


@njit(cache=True)
def _rows(k, ww, g_of_u, n_groups, n):
    """p(y|u) (U, N) and the rows (u, y in Y_u) grouped by (position group g, y):
    row_ptr[(g N + y)] .. row_ptr[g N + y + 1] index row_u; ys[g] the y with rows in g."""
    nu, nq = k.shape
    p = np.zeros((nu, n))
    for u in range(nu):
        for q in range(nq):
            p[u, k[u, q]] += ww[q]
    count = np.zeros(n_groups * n + 1, dtype=np.int64)
    for u in range(nu):
        for y in range(n):
            if p[u, y] > 0.0:
                count[g_of_u[u] * n + y + 1] += 1
    row_ptr = np.cumsum(count)
    row_u = np.empty(row_ptr[-1], dtype=np.int64)
    fill = row_ptr[:-1].copy()
    for u in range(nu):
        for y in range(n):
            if p[u, y] > 0.0:
                c = g_of_u[u] * n + y
                row_u[fill[c]] = u
                fill[c] += 1
    return p, row_ptr, row_u


@njit(cache=True)
def _entropy(p, t1, t0):
    """H(u) = - sum_{y: p > 0} (t1 - log p t0), partial sums added in task order."""
    n_tasks, nu, n = t1.shape
    h = np.zeros(nu)
    for u in range(nu):
        acc = 0.0
        for y in range(n):
            if p[u, y] > 0.0:
                s1 = 0.0
                s0 = 0.0
                for t in range(n_tasks):
                    s1 += t1[t, u, y]
                    s0 += t0[t, u, y]
                acc += s1 - math.log(p[u, y]) * s0
        h[u] = -acc
    return h


# ------------------------------------------------------------------------------ inner loops
# Loops index 2-D tables with unsigned row and column numbers: numba then skips the
# negative-index wraparound, so every access is base + row * stride + column (affine) and the
# loops vectorise with plain contiguous loads (no gathers).


@njit(inline="always")
def _assign4(g, b, v, kr, s, c):
    """g[:c] = the orientation terms s .. s + 3 of G (four per pass: one store of g)."""
    k0, k1, k2, k3 = uint64(kr[s]), uint64(kr[s + 1]), uint64(kr[s + 2]), uint64(kr[s + 3])
    s0, s1, s2, s3 = uint64(s), uint64(s + 1), uint64(s + 2), uint64(s + 3)
    for q in range(uint64(c)):
        g[q] = ((b[k0, q] * v[s0, q] + b[k1, q] * v[s1, q])
                + (b[k2, q] * v[s2, q] + b[k3, q] * v[s3, q]))


@njit(inline="always")
def _acc4(g, b, v, kr, s, c):
    """g[:c] += the orientation terms s .. s + 3 of G."""
    k0, k1, k2, k3 = uint64(kr[s]), uint64(kr[s + 1]), uint64(kr[s + 2]), uint64(kr[s + 3])
    s0, s1, s2, s3 = uint64(s), uint64(s + 1), uint64(s + 2), uint64(s + 3)
    for q in range(uint64(c)):
        g[q] += ((b[k0, q] * v[s0, q] + b[k1, q] * v[s1, q])
                 + (b[k2, q] * v[s2, q] + b[k3, q] * v[s3, q]))


@njit(inline="always")
def _term(gg, wq, tq):
    """The two summands of one state: G (W log G + T) and W G, with 0 log 0 = 0 (G below the
    smallest normal double counts as 0: its term is below 1e-300)."""
    ok = gg >= TINY
    lg = log_pos(gg if ok else 1.0)
    gm = gg if ok else 0.0
    return gm * (wq * lg + tq), gm * wq


@njit(inline="always")
def _last(src, b, v, kr, s, r, ww, tt, lo, c):
    """The last r (1-4) orientation terms of G added to src[:c], fused with log G and the two
    sums over the states (vectorised reductions: the caller is compiled with reassoc)."""
    su = uint64(s)
    k0 = uint64(kr[s])
    k1 = uint64(kr[s + 1]) if r > 1 else k0
    k2 = uint64(kr[s + 2]) if r > 2 else k0
    k3 = uint64(kr[s + 3]) if r > 3 else k0
    lu = uint64(lo)
    a1 = 0.0
    a0 = 0.0
    if r == 4:
        for q in range(uint64(c)):
            gg = src[q] + ((b[k0, q] * v[su, q] + b[k1, q] * v[su + 1, q])
                           + (b[k2, q] * v[su + 2, q] + b[k3, q] * v[su + 3, q]))
            x1, x0 = _term(gg, ww[lu + q], tt[lu + q])
            a1 += x1
            a0 += x0
    elif r == 3:
        for q in range(uint64(c)):
            gg = src[q] + ((b[k0, q] * v[su, q] + b[k1, q] * v[su + 1, q])
                           + b[k2, q] * v[su + 2, q])
            x1, x0 = _term(gg, ww[lu + q], tt[lu + q])
            a1 += x1
            a0 += x0
    elif r == 2:
        for q in range(uint64(c)):
            gg = src[q] + (b[k0, q] * v[su, q] + b[k1, q] * v[su + 1, q])
            x1, x0 = _term(gg, ww[lu + q], tt[lu + q])
            a1 += x1
            a0 += x0
    else:
        for q in range(uint64(c)):
            gg = src[q] + b[k0, q] * v[su, q]
            x1, x0 = _term(gg, ww[lu + q], tt[lu + q])
            a1 += x1
            a0 += x0
    return a1, a0


@njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _tables(xt, lo, c, pos_shift, grid_pos, sig, peak, offsets, a, b):
    """Factor tables of the states lo .. lo + c - 1 (columns of xt, (3, Q)): a[g, p, :c] =
    peak x position factor for position shift g and grid position p; b[k, :c] = orientation
    factor for offset k (phi = a b, Gaussian, the wrap of the angle vectorised)."""
    n_groups, n_pos, n_off = pos_shift.shape[0], grid_pos.shape[0], offsets.shape[0]
    lu = uint64(lo)
    for gi in range(n_groups):
        for p in range(n_pos):
            cx = grid_pos[p, 0] - pos_shift[gi, 0]
            cy = grid_pos[p, 1] - pos_shift[gi, 1]
            gu, pu = uint64(gi), uint64(p)
            for q in range(uint64(c)):
                dx = (xt[uint64(0), lu + q] - cx) / sig[0]
                dy = (xt[uint64(1), lu + q] - cy) / sig[1]
                a[gu, pu, q] = peak * exp_neg(-0.5 * (dx * dx + dy * dy))
    for kk in range(n_off):
        off = offsets[kk]
        ku = uint64(kk)
        for q in range(uint64(c)):
            z = xt[uint64(2), lu + q] + off
            z = z - _TWO_PI * np.floor((z + math.pi) / _TWO_PI)  # wrap (vectorised)
            z = z / sig[2]
            b[ku, q] = exp_neg(-0.5 * z * z)


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"}, error_model="numpy")
def _grid_task(t, plan, xt, ww, tt, pos_shift, grid_pos, sig, peak, offsets, k_of_um, g_of_u,
               nbr_p, nbr_slot, lam, ms, cnt, row_ptr, row_u, ys_ptr, ys, t1, t0):
    """Task t = plan[t] (ts, i0, i1): the distinct states [ts TASK, (ts + 1) TASK) (columns of
    xt, (3, Q)) in blocks of BLOCK, and the training images ys[i0:i1]; adds the sums of
    G (W log G + T) and W G of each of their rows (u, y) to t1[t, u, y], t0[t, u, y]."""
    nq = xt.shape[1]
    n_groups, n_pos, n_off = pos_shift.shape[0], grid_pos.shape[0], offsets.shape[0]
    n = cnt.shape[0]
    jn = nbr_p.shape[1]
    smax = ms.shape[1]
    a = np.empty((n_groups, n_pos, BLOCK))
    b = np.empty((n_off, BLOCK))
    v = np.empty((smax + 3, BLOCK))
    g = np.empty(BLOCK)
    zero = np.zeros(BLOCK)
    krow = np.empty(smax + 3, dtype=np.int64)
    ts, i0, i1 = plan[t, 0], plan[t, 1], plan[t, 2]
    hi_t = min(nq, (ts + 1) * TASK)
    for lo in range(ts * TASK, hi_t, BLOCK):
        c = min(hi_t, lo + BLOCK) - lo
        _tables(xt, lo, c, pos_shift, grid_pos, sig, peak, offsets, a, b)
        for gi in range(n_groups):
            for yi in range(max(i0, ys_ptr[gi]), min(i1, ys_ptr[gi + 1])):
                y = ys[yi]
                sy = cnt[y]
                for s in range(sy):  # V[s] = sum of lambda_j a_{p_j} over the slot's neighbours
                    su = uint64(s)
                    for q in range(uint64(c)):
                        v[su, q] = 0.0
                for j in range(jn):
                    su = uint64(nbr_slot[y, j])
                    pu = uint64(nbr_p[y, j])
                    lj = lam[y, j]
                    gu = uint64(gi)
                    for q in range(uint64(c)):
                        v[su, q] += lj * a[gu, pu, q]
                for ri in range(row_ptr[gi * n + y], row_ptr[gi * n + y + 1]):
                    u = row_u[ri]
                    for s in range(sy):
                        krow[s] = k_of_um[u, ms[y, s]]
                    if sy > 4:
                        _assign4(g, b, v, krow, 0, c)
                        s = 4
                        while sy - s > 4:
                            _acc4(g, b, v, krow, s, c)
                            s += 4
                        a1, a0 = _last(g, b, v, krow, s, sy - s, ww, tt, lo, c)
                    else:
                        a1, a0 = _last(zero, b, v, krow, 0, sy, ww, tt, lo, c)
                    t1[t, u, y] += a1
                    t0[t, u, y] += a0


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"}, error_model="numpy")
def _general_task(t, phi, ww, tt, nbrs, lam, row_ptr, row_u, ys_ptr, ys, t1, t0):
    """As :func:`_grid_task` with phi tabulated: phi (U, N, Q) = phi(x_q(u) | x_n)."""
    nq = phi.shape[2]
    jn = nbrs.shape[1]
    g = np.empty(BLOCK)
    hi_t = min(nq, (t + 1) * TASK)
    for lo in range(t * TASK, hi_t, BLOCK):
        c = min(hi_t, lo + BLOCK) - lo
        lu = uint64(lo)
        for yi in range(ys_ptr[0], ys_ptr[1]):
            y = ys[yi]
            for ri in range(row_ptr[y], row_ptr[y + 1]):
                u = uint64(row_u[ri])
                for q in range(uint64(c)):
                    g[q] = 0.0
                for j in range(jn):
                    lj = lam[y, j]
                    nu = uint64(nbrs[y, j])
                    for q in range(uint64(c)):
                        g[q] += lj * phi[u, nu, lu + q]
                a1 = 0.0
                a0 = 0.0
                for q in range(uint64(c)):
                    x1, x0 = _term(g[q], ww[lu + q], tt[lu + q])
                    a1 += x1
                    a0 += x0
                t1[t, u, y] += a1
                t0[t, u, y] += a0


@njit(cache=True)
def _ys(row_ptr, n_groups, n):
    """For each position group, the training images y with at least one row."""
    ys = np.empty(n_groups * n, dtype=np.int64)
    ptr = np.zeros(n_groups + 1, dtype=np.int64)
    m = 0
    for gi in range(n_groups):
        for y in range(n):
            if row_ptr[gi * n + y + 1] > row_ptr[gi * n + y]:
                ys[m] = y
                m += 1
        ptr[gi + 1] = m
    return ptr, ys[:m].copy()


# ------------------------------------------------------------------------------ tables
def _neighbour_slots(model: EntropyModel):
    """Position index and orientation slot (N, J) of each neighbour, the distinct neighbour
    orientations ms[y, :cnt[y]] of each training image y, and the lambdas; cached on the
    model (recomputed if its sensor model's neighbours are replaced)."""
    sen = model.sensor
    cache = model._kernel_tables
    if cache is not None and cache[0] is sen.train_neighbours:
        return cache[1]
    n_ori = len(model.grid_orientations)
    nbrs = sen.train_neighbours
    nbr_m = nbrs % n_ori
    order = np.argsort(nbr_m, axis=1, kind="stable")
    srt = np.take_along_axis(nbr_m, order, axis=1)
    new = np.ones(srt.shape, dtype=bool)
    new[:, 1:] = srt[:, 1:] != srt[:, :-1]
    slot_sorted = np.cumsum(new, axis=1) - 1
    slot = np.empty_like(slot_sorted)
    np.put_along_axis(slot, order, slot_sorted, axis=1)
    cnt = new.sum(axis=1)
    ms = np.zeros(srt.shape, dtype=np.int64)
    ms[np.nonzero(new)[0], slot_sorted[new]] = srt[new]
    out = ((nbrs // n_ori).astype(np.int64), slot.astype(np.int64),
           np.ascontiguousarray(ms[:, :max(1, cnt.max())]), cnt.astype(np.int64),
           np.ascontiguousarray(sen.train_lambdas, dtype=np.float64))
    model._kernel_tables = (sen.train_neighbours, out)
    return out


def shift_keys(model: EntropyModel, shifts: np.ndarray):
    """Distinct position shifts (G, 2) and the group of each action (U,); the distinct
    orientation offsets s_u - theta_m (K,) and the offset of each (u, m) (U, O). Cached on
    the model per set of shifts (a few per experiment: one per current pan)."""
    key = shifts.tobytes()
    plans = model._kernel_plans
    if key in plans:
        return plans[key]
    pos_shift, g_of_u = np.unique(shifts[:, :2], axis=0, return_inverse=True)
    off = wrap_angle(shifts[:, 2, None] - model.grid_orientations[None, :])  # (U, O)
    # offsets equal up to rounding (< 1e-12 sigma apart) share one factor (relative change of
    # phi < 1e-12 |z|, far below the 1e-9 agreement with the literal evaluation)
    q = max(1e-12 * float(model.sensor.pose_sigma[2]), 1e-15)
    _, first, k_of_um = np.unique(np.rint(off / q).astype(np.int64), return_index=True,
                                  return_inverse=True)
    out = (np.ascontiguousarray(pos_shift, dtype=np.float64), g_of_u.ravel().astype(np.int64),
           np.ascontiguousarray(off.ravel()[first]), k_of_um.reshape(off.shape).astype(np.int64))
    if len(plans) >= 64:
        plans.clear()
    plans[key] = out
    return out


def kernel_path(model: EntropyModel, shifts) -> str:
    """``"grid"`` (factorised phi on a product grid) or ``"general"`` (phi tabulated)."""
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    return "grid" if model.is_grid and shifts.shape[1] == 3 else "general"


def _snap(model: EntropyModel, xs: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """k[u, q], the training point closest to x_q(u) (Fig. 1, line 4), as EntropyModel.snap."""
    if model._uniform is not None and shifts.shape[1] == 3:
        axes, lookup, centre = model._uniform
        pos_shift, g_of_u = shift_keys(model, shifts)[:2]
        return _snap_uniform(xs, shifts, g_of_u, pos_shift, np.array(axes, dtype=np.float64),
                             np.ascontiguousarray(lookup, dtype=np.int64), float(centre),
                             len(model.grid_orientations))
    return np.ascontiguousarray(model.snap(shift_poses(xs, shifts, model.sensor.periodic)),
                                dtype=np.int64)


_POOL: tuple[int, ThreadPoolExecutor] | None = None


def _pool() -> ThreadPoolExecutor:
    """One thread per core, made in this process (a forked worker makes its own)."""
    global _POOL
    if _POOL is None or _POOL[0] != os.getpid():
        _POOL = (os.getpid(), ThreadPoolExecutor(max_workers=_cores(),
                                                 thread_name_prefix="entropy-kernel"))
    return _POOL[1]


_CORES = os.cpu_count() or 1


def _cores() -> int:
    """Cores of this machine (read once: os.cpu_count costs microseconds per call)."""
    return _CORES


def _run_tasks(task, n_tasks: int, args: tuple, threads: bool) -> None:
    """Every task, on the cores when there are several (the compiled tasks release the GIL
    and write disjoint slices of the partial sums; idle threads take the next task). With no
    more tasks than cores the calling thread runs the first one itself (one hand-over less)."""
    if not threads or n_tasks < 2 or _cores() < 2:
        for t in range(n_tasks):
            task(t, *args)
        return
    first = 1 if n_tasks <= _cores() else 0
    futures = [_pool().submit(task, t, *args) for t in range(first, n_tasks)]
    if first:
        task(0, *args)
    for f in futures:
        f.result()


def _plan(n_state_tasks: int, parts: int, row_ptr, ys_ptr, ys, n: int) -> np.ndarray:
    """Tasks (T, 3) of (state task ts, i0, i1): each block of TASK states, its training images
    ys[i0:i1] cut into ``parts`` pieces with about the same number of rows (u, y). Every row
    is in exactly one task, so the sums (and H) do not depend on ``parts``."""
    return _plan_tasks(n_state_tasks, max(1, min(parts, len(ys))), row_ptr, ys_ptr, ys, n)


@njit(cache=True)
def _plan_tasks(n_state_tasks, parts, row_ptr, ys_ptr, ys, n):
    m = len(ys)
    cum = np.zeros(m + 1, dtype=np.int64)  # rows of ys[:i]
    for gi in range(len(ys_ptr) - 1):
        for yi in range(ys_ptr[gi], ys_ptr[gi + 1]):
            c = gi * n + ys[yi]
            cum[yi + 1] = cum[yi] + row_ptr[c + 1] - row_ptr[c]
    cuts = np.zeros(parts + 1, dtype=np.int64)
    cuts[parts] = m
    yi = 0
    for k in range(1, parts):  # the first cut with at least k / parts of the rows before it
        while yi < m and cum[yi] * parts < cum[m] * k:
            yi += 1
        cuts[k] = max(yi, cuts[k - 1])
    plan = np.zeros((max(1, n_state_tasks * parts), 3), dtype=np.int64)
    t = 0
    for ts in range(n_state_tasks):
        for k in range(parts):
            if cuts[k + 1] > cuts[k] or parts == 1:
                plan[t, 0], plan[t, 1], plan[t, 2] = ts, cuts[k], cuts[k + 1]
                t += 1
    return plan[:max(t, 1)].copy()


def _padded(xs, ww, tt, multiple: int = 16):
    """States as columns (3, Q') and their W, T, padded with copies of the last state of
    weight 0 to a multiple of 16 (a padded state adds exactly 0 to both sums, and the vector
    loops, two 8-wide vectors per iteration, then have no partial-vector remainder)."""
    nq = len(ww)
    m = -(-nq // multiple) * multiple
    xt = np.empty((xs.shape[1], m))
    xt[:, :nq] = xs.T
    xt[:, nq:] = xs[-1][:, None]
    wp = np.zeros(m)
    tp = np.zeros(m)
    wp[:nq], tp[:nq] = ww, tt
    return xt, wp, tp


def entropy_exact(model: EntropyModel, particles, weights, shifts, *,
                  force_general: bool = False, threads: bool = True) -> np.ndarray:
    """H(u) of Fig. 1 for every action, exact (phi at the shifted particles); compiled.

    Parameters
    ----------
    model : EntropyModel
    particles, weights : (I, D), (I,)
        Weights normalised, zero-weight particles dropped (as every H(u) here).
    shifts : (U, D)
        Noise-free displacement of each action (a pan: (0, 0, delta)).
    force_general : bool
        Tabulate phi even on a product grid (to test both paths).
    threads : bool
        Spread the tasks over the cores when there are several (the result is the same).

    Returns
    -------
    numpy.ndarray, shape (U,)
        H(u), equal to :func:`repro.active.literal.entropy_fig1_literal` to rounding.
    """
    x, w = clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if shifts.ndim != 2 or shifts.shape[1] != x.shape[1]:
        raise ValueError(f"shifts (U, {x.shape[1]}) expected, got {shifts.shape}")
    if not np.all(np.isfinite(shifts)):
        raise ValueError("shifts contain NaN or inf")
    sen = model.sensor
    n = sen.n_train
    xs, ww, tt = _group(np.ascontiguousarray(x), w)
    k = _snap(model, xs, shifts)
    grid = kernel_path(model, shifts) == "grid" and not force_general
    if grid:
        pos_shift, g_of_u, offsets, k_of_um = shift_keys(model, shifts)
    else:
        pos_shift, g_of_u = np.zeros((1, 2)), np.zeros(len(shifts), dtype=np.int64)
    p, row_ptr, row_u = _rows(k, ww, g_of_u, len(pos_shift), n)
    ys_ptr, ys = _ys(row_ptr, len(pos_shift), n)
    if grid:
        nbr_p, slot, ms, cnt, lam = _neighbour_slots(model)
        xt, ww, tt = _padded(xs, ww, tt)
        n_state = -(-xt.shape[1] // TASK)
        # fewer blocks of states than cores: cut the training images instead, when the work
        # (rows x states) is worth a hand-over to another thread
        parts = (_cores() if threads and n_state < _cores()
                 and row_ptr[-1] * xt.shape[1] >= SPLIT_WORK else 1)
        plan = _plan(n_state, parts, row_ptr, ys_ptr, ys, n)
        n_tasks = len(plan)
        t1 = np.zeros((n_tasks, len(shifts), n))
        t0 = np.zeros((n_tasks, len(shifts), n))
        args = (plan, xt, ww, tt, pos_shift,
                np.ascontiguousarray(model.grid_positions, dtype=float),
                np.ascontiguousarray(sen.pose_sigma, dtype=float), float(sen.peak_density),
                offsets, k_of_um, g_of_u, nbr_p, slot, lam, ms, cnt, row_ptr, row_u, ys_ptr,
                ys, t1, t0)
        _run_tasks(_grid_task, n_tasks, args, threads)
    else:
        n_tasks = -(-len(xs) // TASK)
        t1 = np.zeros((n_tasks, len(shifts), n))
        t0 = np.zeros((n_tasks, len(shifts), n))
        phi = np.ascontiguousarray(model.phi_to_training(
            shift_poses(xs, shifts, sen.periodic)))  # (U, N, Q)
        args = (phi, ww, tt, np.ascontiguousarray(sen.train_neighbours, dtype=np.int64),
                np.ascontiguousarray(sen.train_lambdas, dtype=np.float64), row_ptr, row_u,
                ys_ptr, ys, t1, t0)
        _run_tasks(_general_task, n_tasks, args, threads)
    return _entropy(p, t1, t0)
