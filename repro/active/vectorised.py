"""H(u) of Fig. 1 (exact phi at x_i(u)), vectorised with numpy: the evaluation the
experiments used before the compiled kernel (:mod:`repro.active.kernel`), kept as a second,
independent fast implementation and as the benchmark's numpy baseline.

On a product grid phi factorises (position x orientation) and the pan offsets repeat, so the
U N columns phi(x_i(u) | x_n) reduce to (P x (U + O - 1)) distinct ones; the terms linear in
g come from small matrix products, and only sum g log g needs one log per (y, i), either after
a sparse J-neighbour product (few views, path ``"sparse"``) or a batched BLAS product over
all (u, y) (many spread particles, path ``"dense"``). Other training sets: path
``"general"``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.special import xlogy

from repro.active.model import EntropyModel, clean_weights, shift_poses
from repro.geometry import wrap_angle

__all__ = ["entropy_vectorised", "fast_path"]


@dataclass(frozen=True)
class _GridPlan:
    """Particle-independent part of the exact H(u) on a product grid, for one set of shifts.

    phi(x_i(u) | x_n) = peak a(x_i + s_u | position of n) b(theta_i + s_u - theta_n), and the
    pairs (u, n) share far fewer distinct factors than there are pairs: the position factor
    depends only on (position shift of u, position of n) and the orientation factor only on
    the offset s_u - theta_n (mod 2 pi), which takes U + O - 1 values for pans on a uniform
    orientation grid instead of U O.  Column c of the compressed table Phi_c[c, i] is one
    distinct (position key, orientation key) pair; ``colmap[u, n]`` is the column of (u, n).
    """

    pos_shift: np.ndarray  # (G, 2) distinct position shifts
    ori_offset: np.ndarray  # (K,) distinct orientation offsets s_u - theta_m, wrapped
    col_pos: np.ndarray  # (C,) row of the position factor: g * P + p
    col_ori: np.ndarray  # (C,) row of the orientation factor
    colmap: np.ndarray  # (U, N) column of the pair (u, n)
    k_of_um: np.ndarray  # (U, O) orientation factor of (action u, grid orientation m)
    row_cols: np.ndarray  # (U N, J) columns of the J neighbours of y, row (u, y) = u N + y


def _grid_plan(model: EntropyModel, shifts: np.ndarray) -> _GridPlan:
    """The :class:`_GridPlan` for ``shifts`` (cached on the model; a few per experiment)."""
    key = shifts.tobytes()
    plan = model._plans.get(key)
    if plan is not None:
        return plan
    n_ori = len(model.grid_orientations)
    n_pos = len(model.grid_positions)
    pos_shift, g_of_u = np.unique(shifts[:, :2], axis=0, return_inverse=True)
    off = wrap_angle(shifts[:, 2, None] - model.grid_orientations[None, :])  # (U, O)
    # Offsets equal up to rounding (|difference| < 1e-12 sigma) share one factor: this
    # changes phi by a relative 1e-12 |z| at most, far below the 1e-9 tolerance.  (A key
    # boundary between two such offsets only costs a duplicate column, never accuracy.)
    q = max(1e-12 * float(model.sensor.pose_sigma[2]), 1e-15)
    _, first, k_of_um = np.unique(np.rint(off / q).astype(np.int64), return_index=True,
                                  return_inverse=True)
    k_of_um = k_of_um.reshape(off.shape)
    n_idx = np.arange(n_pos * n_ori)
    pk = g_of_u.ravel()[:, None] * n_pos + (n_idx // n_ori)[None, :]  # (U, N)
    ok = k_of_um[:, n_idx % n_ori]  # (U, N)
    combo, colmap = np.unique((pk * len(first) + ok).ravel(), return_inverse=True)
    colmap = colmap.reshape(pk.shape).astype(np.int32)
    row_cols = colmap[:, model.sensor.train_neighbours].reshape(-1, model.sensor.n_neighbours)
    plan = _GridPlan(pos_shift=pos_shift, ori_offset=off.ravel()[first],
                     col_pos=combo // len(first), col_ori=combo % len(first),
                     colmap=colmap, k_of_um=k_of_um, row_cols=row_cols)
    if len(model._plans) >= 64:
        model._plans.clear()
    model._plans[key] = plan
    return plan


def _grid_factors(model: EntropyModel, plan: _GridPlan,
                  x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Separable factors of phi on a grid: a[g P + p, i] (times the peak density), b[k, i].

    phi(x_i(u) | x_n) = a[col_pos[c], i] b[col_ori[c], i] for c = colmap[u, n].
    """
    sen = model.sensor
    sig = sen.pose_sigma
    pos = model.grid_positions
    xy = x[None, :, :2] + plan.pos_shift[:, None, :]  # (G, I, 2): x_i(u), position part
    dx = (xy[:, None, :, 0] - pos[None, :, None, 0]) / sig[0]  # (G, P, I)
    dy = (xy[:, None, :, 1] - pos[None, :, None, 1]) / sig[1]
    a = np.exp(-0.5 * (dx * dx + dy * dy)).reshape(-1, x.shape[0])
    a *= sen.peak_density
    do = wrap_angle(x[None, :, 2] + plan.ori_offset[:, None]) / sig[2]  # (K, I)
    return a, np.exp(-0.5 * do * do)


def _grid_phi(plan: _GridPlan, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Phi[c, i] = a[col_pos[c], i] b[col_ori[c], i]: (C, I)."""
    if len(plan.col_pos) == a.shape[0] * b.shape[0]:  # every pair is a column (pans): outer
        return (a[:, None, :] * b[None, :, :]).reshape(-1, a.shape[1])
    return np.multiply(a[plan.col_pos], b[plan.col_ori])


def _xlogx_rows(g: np.ndarray, w: np.ndarray) -> np.ndarray:
    """sum_i w_i g[r, i] log g[r, i] for a block g (R, c), with 0 log 0 = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lg = np.log(g)
        lg *= g
        t = lg @ w
    bad = ~np.isfinite(t)
    if bad.any():  # some G == 0 (underflow): 0 log 0 = 0
        t[bad] = xlogy(g[bad], g[bad]) @ w
    return t


def _rows_matrix(data: np.ndarray, cols: np.ndarray, n_cols: int) -> sparse.csr_matrix:
    """CSR matrix with J entries ``data[r]`` at columns ``cols[r]`` in every row r."""
    n_rows, jn = cols.shape
    return sparse.csr_matrix((data.ravel(), cols.ravel(), np.arange(0, n_rows * jn + 1, jn)),
                             shape=(n_rows, n_cols))


def _glogg_sparse(data: np.ndarray, cols: np.ndarray, phi: np.ndarray, w: np.ndarray,
                  block: int, lin_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sum_i w_i G log G for G = S @ Phi, S[r] = J weights ``data[r]`` at columns ``cols[r]``.

    By blocks of rows, so that each block of G stays in cache (a fresh large array also costs
    page faults); the sparse product runs over all particles at once.  Also returns
    S @ lin_c.
    """
    n_rows = cols.shape[0]
    out = np.empty(n_rows)
    lin = np.empty((n_rows, lin_c.shape[1]))
    for r0 in range(0, n_rows, block):
        r1 = min(n_rows, r0 + block)
        s_blk = _rows_matrix(data[r0:r1], cols[r0:r1], phi.shape[0])
        out[r0:r1] = _xlogx_rows(s_blk @ phi, w)
        lin[r0:r1] = s_blk @ lin_c
    return out, lin


def _glogg_dense(model: EntropyModel, plan: _GridPlan, a: np.ndarray, b: np.ndarray,
                 w: np.ndarray, chunk: int, safe: bool = False) -> np.ndarray:
    """sum_i pi_i G log G for every (u, y) (all U N pairs) with BLAS; one position shift.

    G[u, y, i] = sum_m B_i[u, m] V_i[m, y] with B_i[u, m] = b(theta_i + s_u - theta_m) and
    V_i[m, y] = sum_p lambda(y at (p, m)) a[p, i]: V for a block of particles is one matrix
    product with the (P, O N) lambda table and G one batched product (U x O x N per
    particle), about twice the multiply-adds of the sparse product but at BLAS speed.
    Buffers are reused (fresh large arrays cost page faults).  If some G underflows to 0 the
    blocks are redone with ``safe`` (xlogy, 0 log 0 = 0).
    """
    sen = model.sensor
    n_pos, n_ori, n = len(model.grid_positions), len(model.grid_orientations), sen.n_train
    if model._dense_lambdas is None:  # W3[p, m N + y] = lambda of training point (p, m) for y
        model._dense_lambdas = np.ascontiguousarray(
            model.weight_matrix.reshape(n, n_pos, n_ori).transpose(1, 2, 0)
        ).reshape(n_pos, n_ori * n)
    w3 = model._dense_lambdas
    nu, ni = plan.k_of_um.shape[0], len(w)
    at = np.ascontiguousarray(a.T)  # (I, P)
    bt = np.ascontiguousarray(b.T)  # (I, K)
    outer = min(ni, max(chunk, _V_BLOCK // (n_ori * n)))  # particles per V product
    vbuf = np.empty((outer, n_ori * n))
    gbuf = np.empty((chunk, nu, n))
    lbuf = np.empty((chunk, nu * n))
    out = np.zeros(nu * n)
    for lo in range(0, ni, outer):
        hi = min(ni, lo + outer)
        v = np.matmul(at[lo:hi], w3, out=vbuf[:hi - lo]).reshape(hi - lo, n_ori, n)
        bu = bt[lo:hi][:, plan.k_of_um]  # (c, U, O): B_i[u, m]
        for lo2 in range(lo, hi, chunk):
            hi2 = min(hi, lo2 + chunk)
            c = hi2 - lo2
            g = np.matmul(bu[lo2 - lo:hi2 - lo], v[lo2 - lo:hi2 - lo], out=gbuf[:c])
            g = g.reshape(c, nu * n)
            with np.errstate(divide="ignore", invalid="ignore"):
                lg = np.log(g, out=lbuf[:c])
                if safe:
                    lg = xlogy(g, g, out=lg)
                else:
                    lg *= g  # NaN where G == 0 (underflow): redone below with 0 log 0 = 0
                out += w[lo2:hi2] @ lg
    if not safe and not np.all(np.isfinite(out)):
        return _glogg_dense(model, plan, a, b, w, chunk, safe=True)
    return out


# Choose the BLAS path of :func:`entropy_vectorised` when R J > ratio U N O (multiply-adds of the
# sparse product against those of the batched one); measured crossover on the paper's sizes.
_DENSE_RATIO = 0.22
# Values of G per block (fresh large arrays cost page faults; small ones stay in cache): rows
# x particles for the sparse path, particles x U N for the BLAS one (and its V products).
_BLOCK = 1 << 17
_DENSE_BLOCK = 1 << 16
_V_BLOCK = 1 << 19


def _use_dense(model: EntropyModel, plan: _GridPlan, n_rows: int, nu: int) -> bool:
    """The BLAS path of :func:`entropy_vectorised` (one position shift, many rows (u, y))."""
    return bool(len(plan.pos_shift) == 1 and n_rows * model.sensor.n_neighbours
                > _DENSE_RATIO * nu * model.sensor.n_train * len(model.grid_orientations))


def fast_path(model: EntropyModel, particles, weights, shifts) -> str:
    """The code path :func:`entropy_vectorised` takes for these inputs: ``"dense"`` (batched BLAS
    products over all (u, y), :func:`_glogg_dense`), ``"sparse"`` (the J-neighbour product
    over the rows (u, y in Y_u)) on a product grid, or ``"general"`` (phi tabulated per
    (u, n), any training set).  For checks that must reach every path."""
    x, w = clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if not (model.is_grid and shifts.shape[1] == 3):
        return "general"
    nu, n = shifts.shape[0], model.sensor.n_train
    k = model.snap(shift_poses(x, shifts, model.sensor.periodic))
    n_rows = len(np.unique((k + n * np.arange(nu)[:, None]).ravel()))
    return "dense" if _use_dense(model, _grid_plan(model, shifts), n_rows, nu) else "sparse"


def entropy_vectorised(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """H(u) of Fig. 1 (exact phi at x_i(u)), vectorised; equal to the literal version.

    (:func:`repro.active.kernel.entropy_exact` is the same computation compiled; the
    experiments use that one, through :func:`repro.active.choice.entropy_fast`.)

    All (action, observation) pairs (u, y), y in Y_u, become the rows r of one sparse matrix
    S[r, c] = lambda of training point n among the neighbours of y, with c the column of
    (u, n), so that G[r, i] = p(y | x_i(u)) = (S @ Phi)[r, i], Phi[c, i] = phi(x_i(u) | x_n).
    On a product grid the columns are the distinct separable factor pairs of
    :class:`_GridPlan` (688 instead of U N = 7744 for the paper's 22 pans), otherwise one
    column per (u, n).  With g = pi_i G,

        sum_i g log(g / p) = sum_i pi_i G log G + sum_i pi_i log(pi_i) G - log p sum_i pi_i G,

    the last two are linear in G and come from S @ (Phi @ [pi, pi log pi]) (on a grid a
    (G P) x K matrix product of the factors), without any R x I array; only the first needs G
    elementwise: one log per (r, i), by particle blocks that stay in cache.  When Y_u holds
    most training images (many spread particles) a BLAS formulation over all (u, y) is faster
    (:func:`_glogg_dense`).  Work O(U I |Y_u| J), as in the paper.
    """
    x, w = clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    nu, ni, n = shifts.shape[0], x.shape[0], model.sensor.n_train
    sen = model.sensor
    xs = shift_poses(x, shifts, sen.periodic)  # (U, I, D)
    k = model.snap(xs)  # (U, I)
    flat = (k + n * np.arange(nu)[:, None]).ravel()
    p_uy = np.bincount(flat, weights=np.tile(w, nu), minlength=nu * n)  # p(y|u), (U*N,)
    rows = np.flatnonzero(p_uy)  # the pairs (u, y in Y_u), sorted by u
    ru, ry = np.divmod(rows, n)
    wl = np.column_stack([w, w * np.log(w)])  # (I, 2)
    dense = False
    if model.is_grid and shifts.shape[1] == 3:
        plan = _grid_plan(model, shifts)
        a, b = _grid_factors(model, plan, x)  # (G P, I), (K, I)
        cols = plan.row_cols[rows]  # (R, J)
        lin_c = np.stack([((a * wl[:, q]) @ b.T)[plan.col_pos, plan.col_ori] for q in (0, 1)],
                         axis=1)  # (C, 2): sum_i [pi, pi log pi]_i Phi[c, i]

        dense = _use_dense(model, plan, len(rows), nu)
        if not dense:
            phi = _grid_phi(plan, a, b)  # (C, I)
    else:
        phi = model.phi_to_training(xs).reshape(nu * n, ni)  # (U*N, I)
        cols = ru[:, None] * n + sen.train_neighbours[ry]
        lin_c = phi @ wl

    lam = sen.train_lambdas[ry]  # (R, J)
    # lin[r] = (sum_i pi_i G[r, i], sum_i pi_i log(pi_i) G[r, i])
    if dense:
        glogg = _glogg_dense(model, plan, a, b, w, max(4, _DENSE_BLOCK // (nu * n)))[rows]
        lin = _rows_matrix(lam, cols, len(lin_c)) @ lin_c
    else:
        glogg, lin = _glogg_sparse(lam, cols, phi, w, max(16, _BLOCK // ni), lin_c)
    terms = glogg + lin[:, 1] - np.log(p_uy[rows]) * lin[:, 0]
    return -np.bincount(ru, weights=terms, minlength=nu)
