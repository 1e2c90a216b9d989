"""Exact expected entropy H(u) of Porta, Terwijn and Kröse (2003, sec. IV-B, Fig. 1), compiled.

The same quantity as :func:`repro.active.entropy.entropy_fig1_literal` (phi evaluated at the
shifted particles x_i(u), not at their closest training point):

    H(u) = - sum_{y in Y_u} sum_i g_{y,i} log(g_{y,i} / p(y|u)),
    g_{y,i} = pi_i G_{y,i},   G_{y,i} = sum_j lambda_j(y) phi(x_i(u) | x_j(y))       (eq. 5)

computed as  sum_i g log(g / p) = sum_i pi_i G (log G + log pi_i) - log p sum_i pi_i G, so
each (u, y, i) costs the J-term sum for G and one logarithm.

On a product grid of training poses (positions x orientations, :attr:`EntropyModel.is_grid`)
phi factorises, phi(x_i(u) | (p, m)) = a_p(x_i(u)) b(theta_i + s_u - theta_m), so with
V_{y,m,i} = sum_{j: orientation of x_j(y) = m} lambda_j(y) a_{p_j}(x_i(u)) (independent of
the pan of u)

    G_{u,y,i} = sum_{m in M_y} b(theta_i + s_u - theta_m) V_{y,m,i},

|M_y| <= J distinct orientations among the neighbours of y: one multiply-add per term, the
exponentials only for the (position, orientation offset) factors.  Otherwise phi is tabulated
for every (u, n, i) and summed over the J neighbours.

The kernels are compiled with numba (``cache=True``: compiled once per machine, then loaded)
and loop over blocks of particles that stay in the first-level cache, one (u, y) row at a
time; the logarithm is a branch-free fdlibm ``log`` (relative error < 1e-15) that the
compiler vectorises, which the library ``log`` is not.

Speed and the arithmetic limit (issue 15; notebook 03, section P-C2): the kernel meets neither
target (1 ms at 150 particles, 50 ms at 5000, 22 pans).  :func:`operation_counts` counts the
work of one evaluation and :func:`throughput` this machine's seconds per operation; their
product (:func:`arithmetic_limit`) is above both targets, so no restructuring of the same
arithmetic meets them.  Tried: a table-driven logarithm without the division (slower: the
table reads are gathers); sharing logarithms between actions, views or particles is
impossible, since G differs for every (u, y, i) (except for identical particles, which the
filter does produce, but the benchmark's uniform particles do not).

Not wired into :func:`repro.active.entropy.entropy_fast` (the experiments' policy): on the
filter's beliefs (a few dozen distinct states) it saves a fraction of a millisecond per
decision (printed in notebook 03), no target is met either way, and its different summation
order could flip near-tied choices and move every result of notebook 03 without any change of
the method.  It is benchmarked (``python -m repro bench entropy_kernel``) and tested against
the literal Fig. 1.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from repro.active.entropy import EntropyModel, _clean_weights, shift_poses
from repro.geometry import wrap_angle

__all__ = ["evaluate", "fast_log", "operation_counts", "throughput", "arithmetic_limit"]

BLOCK = 256  # particles per block

# fdlibm e_log.c: log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)), s = f / (2 + f)
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_LG1 = 6.666666666666735130e-01
_LG2 = 3.999999999940941908e-01
_LG3 = 2.857142874366239149e-01
_LG4 = 2.222219843214978396e-01
_LG5 = 1.818357216161805012e-01
_LG6 = 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT_HALF_BITS = 0x3FE6A09E667F3BCD  # bits of sqrt(1/2)
_TINY = 2.2250738585072014e-308  # smallest normal double


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _log_block(g, out, ebuf, mbits, c):
    """out[:c] = log(g[:c]) for normal positive g; finite (and multiplied by g = 0 later)
    for g = 0.  Two branch-free passes: g = 2^e m with m in [sqrt(1/2), sqrt(2)) from the
    bits, then the fdlibm polynomial for log(m)."""
    gi = g.view(np.int64)
    for i in range(c):
        bits = gi[i]
        t = (bits - _SQRT_HALF_BITS) >> 52  # exponent e
        ebuf[i] = np.float64(t)
        mbits[i] = bits - (t << 52)  # m = g / 2^e
    mf = mbits.view(np.float64)
    for i in range(c):
        f = mf[i] - 1.0
        e = ebuf[i]
        s = f / (2.0 + f)
        z = s * s
        w = z * z
        r = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7))) + w * (_LG2 + w * (_LG4 + w * _LG6))
        hfsq = 0.5 * f * f
        out[i] = e * _LN2_HI - ((hfsq - (s * (hfsq + r) + e * _LN2_LO)) - f)


def fast_log(x: np.ndarray) -> np.ndarray:
    """The kernel's logarithm of positive normal numbers (for testing it against numpy)."""
    x = np.ascontiguousarray(x, dtype=np.float64).ravel()
    if np.any(~(x >= _TINY)) or np.any(~np.isfinite(x)):
        raise ValueError("fast_log needs finite numbers >= the smallest normal double")
    out = np.empty_like(x)
    _log_block(x, out, np.empty_like(x), np.empty(len(x), np.int64), len(x))
    return out


@njit(cache=True, fastmath={"reassoc", "contract"}, error_model="numpy")
def _row_terms(g, lg, w, logw, lo, c):
    """(sum_i pi_i G (log G + log pi_i), sum_i pi_i G) over one block; G below the smallest
    normal double counts as 0 (its term is below 1e-300)."""
    s1 = 0.0
    s0 = 0.0
    for i in range(c):
        gg = g[i] if g[i] >= _TINY else 0.0
        wg = w[lo + i] * gg
        s0 += wg
        s1 += wg * (lg[i] + logw[lo + i])
    return s1, s0


@njit(cache=True)
def _buffers(nu, n, block):
    """Sums (U, N) x 2 and the per-block work arrays of the kernels."""
    return (np.zeros((nu, n)), np.zeros((nu, n)), np.empty(block), np.empty(block),
            np.empty(block), np.empty(block, np.int64))


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _grid_kernel(a, b, w, logw, p_uy, k_of_um, g_of_u, nbr_p, nbr_slot, lam, ms, cnt, block):
    """sum_i pi_i G (log G + log pi_i) and sum_i pi_i G for every (u, y) with p(y|u) > 0.

    a (G, P, I): peak x position factor per position shift; b (K, I): orientation factor per
    distinct offset; k_of_um (U, O): offset of (u, orientation m); nbr_p, nbr_slot, lam
    (N, J): position, orientation slot and lambda of each neighbour; ms (N, S), cnt (N,):
    the distinct neighbour orientations of each y.
    """
    nu, n = p_uy.shape
    ni = w.shape[0]
    jn = nbr_p.shape[1]
    t1, t0, g, lg, ebuf, mbits = _buffers(nu, n, block)
    v = np.empty((ms.shape[1], block))
    for lo in range(0, ni, block):
        c = min(ni, lo + block) - lo
        for gg in range(a.shape[0]):
            for y in range(n):
                todo = False
                for u in range(nu):
                    if g_of_u[u] == gg and p_uy[u, y] > 0.0:
                        todo = True
                        break
                if not todo:
                    continue
                for s in range(cnt[y]):
                    for i in range(c):
                        v[s, i] = 0.0
                for j in range(jn):
                    s = nbr_slot[y, j]
                    p = nbr_p[y, j]
                    lj = lam[y, j]
                    for i in range(c):
                        v[s, i] += lj * a[gg, p, lo + i]
                for u in range(nu):
                    if g_of_u[u] != gg or p_uy[u, y] <= 0.0:
                        continue
                    for i in range(c):
                        g[i] = 0.0
                    s = 0
                    while s + 4 <= cnt[y]:  # four terms per pass: fewer loads and stores of g
                        k0 = k_of_um[u, ms[y, s]]
                        k1 = k_of_um[u, ms[y, s + 1]]
                        k2 = k_of_um[u, ms[y, s + 2]]
                        k3 = k_of_um[u, ms[y, s + 3]]
                        for i in range(c):
                            g[i] += ((b[k0, lo + i] * v[s, i] + b[k1, lo + i] * v[s + 1, i])
                                     + (b[k2, lo + i] * v[s + 2, i]
                                        + b[k3, lo + i] * v[s + 3, i]))
                        s += 4
                    while s < cnt[y]:
                        kk = k_of_um[u, ms[y, s]]
                        for i in range(c):
                            g[i] += b[kk, lo + i] * v[s, i]
                        s += 1
                    _log_block(g, lg, ebuf, mbits, c)
                    s1, s0 = _row_terms(g, lg, w, logw, lo, c)
                    t1[u, y] += s1
                    t0[u, y] += s0
    return t1, t0


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _general_kernel(phi, w, logw, p_uy, nbrs, lam, block):
    """As :func:`_grid_kernel` with phi tabulated: phi (U, N, I) = phi(x_i(u) | x_n)."""
    nu, n = p_uy.shape
    ni = w.shape[0]
    jn = nbrs.shape[1]
    t1, t0, g, lg, ebuf, mbits = _buffers(nu, n, block)
    for lo in range(0, ni, block):
        c = min(ni, lo + block) - lo
        for u in range(nu):
            for y in range(n):
                if p_uy[u, y] <= 0.0:
                    continue
                for i in range(c):
                    g[i] = 0.0
                for j in range(jn):
                    lj = lam[y, j]
                    col = nbrs[y, j]
                    for i in range(c):
                        g[i] += lj * phi[u, col, lo + i]
                _log_block(g, lg, ebuf, mbits, c)
                s1, s0 = _row_terms(g, lg, w, logw, lo, c)
                t1[u, y] += s1
                t0[u, y] += s0
    return t1, t0


def _neighbour_orientations(model: EntropyModel):
    """Position index, orientation slot (N, J) of each neighbour, and the distinct neighbour
    orientations ms[y, :cnt[y]] of each training image y; cached on the model."""
    sen = model.sensor
    cache = getattr(model, "_kernel_cache", None)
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
    model._kernel_cache = (sen.train_neighbours, out, {})
    return out


def _shift_keys(model: EntropyModel, shifts: np.ndarray):
    """Distinct position shifts (G, 2) with the group of each action, and the distinct
    orientation offsets s_u - theta_m (K,) with the key of each (u, m); cached per shifts."""
    _neighbour_orientations(model)
    plans = model._kernel_cache[2]
    key = shifts.tobytes()
    if key in plans:
        return plans[key]
    pos_shift, g_of_u = np.unique(shifts[:, :2], axis=0, return_inverse=True)
    off = wrap_angle(shifts[:, 2, None] - model.grid_orientations[None, :])  # (U, O)
    # offsets equal up to rounding (< 1e-12 sigma apart) share one factor (relative change of
    # phi < 1e-12 |z|, far below the 1e-9 agreement with the literal evaluation)
    q = max(1e-12 * float(model.sensor.pose_sigma[2]), 1e-15)
    _, first, k_of_um = np.unique(np.rint(off / q).astype(np.int64), return_index=True,
                                  return_inverse=True)
    out = (pos_shift, g_of_u.ravel().astype(np.int64), off.ravel()[first],
           k_of_um.reshape(off.shape).astype(np.int64))
    if len(plans) >= 64:
        plans.clear()
    plans[key] = out
    return out


def _grid_tables(model: EntropyModel, x: np.ndarray, shifts: np.ndarray):
    """The factor tables and neighbour structure of :func:`_grid_kernel`."""
    sen = model.sensor
    sig = sen.pose_sigma
    pos = model.grid_positions
    pos_shift, g_of_u, offsets, k_of_um = _shift_keys(model, shifts)
    xy = x[None, :, :2] + pos_shift[:, None, :]  # (G, I, 2)
    dx = (xy[:, None, :, 0] - pos[None, :, None, 0]) / sig[0]  # (G, P, I)
    dy = (xy[:, None, :, 1] - pos[None, :, None, 1]) / sig[1]
    a = sen.peak_density * np.exp(-0.5 * (dx * dx + dy * dy))
    do = wrap_angle(x[None, :, 2] + offsets[:, None]) / sig[2]  # (K, I)
    b = np.exp(-0.5 * do * do)
    nbr_p, slot, ms, cnt, lam = _neighbour_orientations(model)
    return a, b, k_of_um, g_of_u, nbr_p, slot, ms, cnt, lam


def evaluate(model: EntropyModel, particles, weights, shifts, *,
             force_general: bool = False) -> np.ndarray:
    """H(u) of Fig. 1 for every action, exact (phi at the shifted particles); compiled kernel.

    Parameters
    ----------
    model, particles, weights, shifts
        As :func:`repro.active.entropy.entropy_fig1_literal` (weights normalised, zero-weight
        particles dropped; shifts (U, D) noise-free action displacements).
    force_general : bool
        Use the tabulated-phi kernel even on a product grid (for testing both paths).

    Returns
    -------
    numpy.ndarray, shape (U,)
        H(u), equal to :func:`repro.active.entropy.entropy_fig1_literal` to rounding.
    """
    x, w = _clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    sen = model.sensor
    if shifts.ndim != 2 or shifts.shape[1] != x.shape[1]:
        raise ValueError(f"shifts (U, {x.shape[1]}) expected, got {shifts.shape}")
    nu, n = shifts.shape[0], sen.n_train
    xs = shift_poses(x, shifts, sen.periodic)  # (U, I, D)
    k = model.snap(xs)  # (U, I): closest training point of x_i(u)
    flat = (k + n * np.arange(nu)[:, None]).ravel()
    p_uy = np.bincount(flat, weights=np.tile(w, nu), minlength=nu * n).reshape(nu, n)
    logw = np.log(w)
    block = min(BLOCK, len(w))
    if model.is_grid and shifts.shape[1] == 3 and not force_general:
        a, b, k_of_um, g_of_u, nbr_p, slot, ms, cnt, lam = _grid_tables(model, x, shifts)
        t1, t0 = _grid_kernel(a, b, w, logw, p_uy, k_of_um, g_of_u, nbr_p, slot, lam, ms, cnt,
                              block)
    else:
        phi = np.ascontiguousarray(model.phi_to_training(xs))  # (U, N, I)
        lam = np.ascontiguousarray(sen.train_lambdas, dtype=np.float64)
        t1, t0 = _general_kernel(phi, w, logw, p_uy,
                                 sen.train_neighbours.astype(np.int64), lam, block)
    mask = p_uy > 0
    logp = np.log(np.where(mask, p_uy, 1.0))
    return -np.where(mask, t1 - logp * t0, 0.0).sum(axis=1)


def operation_counts(model: EntropyModel, particles, weights, shifts) -> dict[str, int]:
    """Arithmetic of one :func:`evaluate` on a product grid (all actions), counted exactly.

    With I particles, R = sum_u |Y_u| rows (u, y), |M_y| distinct neighbour orientations of
    y, J neighbours, G distinct position shifts, P positions and K distinct orientation
    offsets:

    * ``logs`` = R I: one log G per row and particle (the kernel's inner logarithm);
    * ``logs_other`` = I + U N: log pi_i once per particle and log p(y|u) once per pair;
    * ``exps`` = (G P + K) I: the position and orientation factors of phi;
    * ``fma`` = sum_rows |M_y| I (G = sum_m b V) + sum over (shift group, y used by an
      action of that group) of J I (building V) + 2 R I (the two sums over i per row);
    * ``rows`` = R.

    Only ``logs`` and ``fma`` grow with U I |Y_u|; the other counts are O((U + G P + K) I).
    """
    x, w = _clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if not (model.is_grid and shifts.shape[1] == 3):
        raise ValueError("operation_counts needs a product-grid model and (U, 3) shifts")
    sen = model.sensor
    nu, n, ni = shifts.shape[0], sen.n_train, len(w)
    k = model.snap(shift_poses(x, shifts, sen.periodic))
    present = np.zeros((nu, n), dtype=bool)
    present[np.repeat(np.arange(nu), ni), k.ravel()] = True
    pos_shift, g_of_u, offsets, _ = _shift_keys(model, shifts)
    cnt = _neighbour_orientations(model)[3]
    group_y = np.zeros((len(pos_shift), n), dtype=bool)  # y needed by some action of group g
    np.logical_or.at(group_y, g_of_u, present)
    rows = int(present.sum())
    fma = (int((present * cnt[None, :]).sum()) + int(group_y.sum()) * sen.n_neighbours
           + 2 * rows) * ni
    return {"rows": rows, "logs": rows * ni, "logs_other": ni + nu * n,
            "exps": (len(pos_shift) * len(model.grid_positions) + len(offsets)) * ni,
            "fma": fma}


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _fma_block(g, b, v, repeats):
    """repeats x (g += b * v) over one block: the multiply-add of the kernel's inner loop."""
    for _ in range(repeats):
        for i in range(g.shape[0]):
            g[i] += b[i] * v[i]


def throughput(repeats: int = 4000, clock=None) -> dict[str, float]:
    """Seconds per operation of this machine for the kernel's operations, in cache:
    ``log`` (the kernel's vectorised logarithm), ``fma`` (its multiply-add loop),
    ``numpy_log`` (numpy's logarithm: log pi and log p) and ``exp`` (numpy's exponential, the
    factor tables of phi).  Best of 5; ``clock`` defaults to ``time.perf_counter`` (wall
    time)."""
    import time

    clock = time.perf_counter if clock is None else clock
    rng = np.random.default_rng(0)
    g = rng.random(BLOCK) + 0.5
    out, e, mb = np.empty(BLOCK), np.empty(BLOCK), np.empty(BLOCK, np.int64)
    b, v = rng.random(BLOCK), rng.random(BLOCK) * 1e-9
    res = {}

    def best(fn):
        fn()
        times = []
        for _ in range(5):
            t0 = clock()
            fn()
            times.append(clock() - t0)
        return min(times) / (repeats * BLOCK)

    def logs():
        for _ in range(repeats):
            _log_block(g, out, e, mb, BLOCK)

    def np_logs():
        for _ in range(repeats // 10):
            np.log(g, out=out)

    res["log"] = best(logs)
    res["fma"] = best(lambda: _fma_block(out, b, v, repeats))
    def np_exps():
        for _ in range(repeats // 10):
            np.exp(g, out=out)

    res["numpy_log"] = best(np_logs) * 10
    res["exp"] = best(np_exps) * 10
    return res


def arithmetic_limit(ops: dict[str, int], per_op: dict[str, float]) -> float:
    """Seconds below which :func:`evaluate` cannot go without doing less arithmetic: the
    operation counts of :func:`operation_counts` times the measured seconds per operation of
    :func:`throughput` (each operation at its in-cache, vectorised speed)."""
    return (ops["logs"] * per_op["log"] + ops["logs_other"] * per_op["numpy_log"]
            + ops["exps"] * per_op["exp"] + ops["fma"] * per_op["fma"])
