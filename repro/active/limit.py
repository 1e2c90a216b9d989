"""The arithmetic of one exact H(u) evaluation and the time below which it cannot run here.

:func:`operation_counts` counts, exactly, the operations the compiled kernel
(:func:`repro.active.kernel.entropy_exact`) must do on a product grid: one logarithm per
term (u, y in Y_u, distinct state q) of Fig. 1 with the two sums over the states it enters,
the multiply-adds of G (S_y per term) and of V (J per view and state), and the exponentials
of the factor tables. :func:`throughput` measures this machine's seconds per
operation for each, in the same process, with compiled microkernels that do nothing else:
the kernel's own logarithm with the two sums of a term, and its exponential
(:mod:`repro.active.fastmath`), over arrays in the first-level cache, and the multiply-adds
of G summed in registers (eight orientation terms per stored G, each with its two loads, as
the kernel's passes do them).
Their product (:func:`arithmetic_limit`) is the time of the arithmetic alone at the best
vector throughput the same instructions reach here: what the kernel needs beyond it is loop
and table overhead (zeroing and building V, finding rows, snapping, the last partial
vectors). The ratio kernel / limit is its distance to the limit.

The microkernels use the CPU time of the calling thread (``time.thread_time``): other load on
a shared machine does not count, but a core shared with another virtual machine (or a busy
sibling hyperthread) still slows them; the counts are deterministic.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from repro.active.fastmath import TINY, exp_neg, log_pos
from repro.active.kernel import _group, _neighbour_slots, _snap, shift_keys
from repro.active.model import EntropyModel, clean_weights

__all__ = ["operation_counts", "throughput", "arithmetic_limit"]


def operation_counts(model: EntropyModel, particles, weights, shifts) -> dict[str, int]:
    """Arithmetic of one :func:`repro.active.kernel.entropy_exact` on a product grid.

    With Q distinct states, R = sum_u |Y_u| rows (u, y), S_y distinct neighbour
    orientations of y, J neighbours, G distinct position shifts, P positions and K distinct
    orientation offsets:

    * ``states`` = Q (``particles``: I before grouping), ``rows`` = R;
    * ``logs`` = R Q: one log G per term, each with the two sums over the states;
    * ``fma`` = sum_rows S_y Q (G) + sum over (shift group, y used by an action of that group)
      of J Q (building V): multiply-adds with their loads;
    * ``exps`` = (G P + K) Q: the position and orientation factors of phi.
    """
    x, w = clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if not (model.is_grid and shifts.shape[1] == 3):
        raise ValueError("operation_counts needs a product-grid model and (U, 3) shifts")
    sen = model.sensor
    nu, n = shifts.shape[0], sen.n_train
    xs, _, _ = _group(np.ascontiguousarray(x), w)
    nq = len(xs)
    k = _snap(model, xs, shifts)
    present = np.zeros((nu, n), dtype=bool)
    present[np.repeat(np.arange(nu), nq), k.ravel()] = True
    pos_shift, g_of_u, offsets, _ = shift_keys(model, shifts)
    cnt = _neighbour_slots(model)[3]
    group_y = np.zeros((len(pos_shift), n), dtype=bool)  # y needed by some action of group g
    np.logical_or.at(group_y, g_of_u, present)
    rows = int(present.sum())
    fma = (int((present * cnt[None, :]).sum()) + int(group_y.sum()) * sen.n_neighbours) * nq
    return {"particles": len(x), "states": nq, "rows": rows, "logs": rows * nq, "fma": fma,
            "exps": (len(pos_shift) * len(model.grid_positions) + len(offsets)) * nq}


# ------------------------------------------------------------------------------ microkernels
@njit(cache=True, fastmath={"reassoc", "contract"})
def _log_loop(x, w, t, repeats):
    """repeats x the kernel's per-term work after G: log G and the two sums
    (sum G (W log G + T), sum W G) over an array, as in the kernel's last pass."""
    acc = 0.0
    for _ in range(repeats):
        a1 = 0.0
        a0 = 0.0
        for i in range(x.shape[0]):
            gg = x[i]
            ok = gg >= TINY
            lg = log_pos(gg if ok else 1.0)
            gm = gg if ok else 0.0
            a1 += gm * (w[i] * lg + t[i])
            a0 += gm * w[i]
        acc += a1 + a0
    return acc


@njit(cache=True, fastmath={"reassoc", "contract"})
def _exp_loop(x, repeats):
    acc = 0.0
    for _ in range(repeats):
        for i in range(x.shape[0]):
            acc += exp_neg(x[i])
    return acc


@njit(cache=True, fastmath={"contract"})
def _fma_loop(b, v, out, repeats):
    """repeats x G[q] = sum_s b[s, q] v[s, q] over eight orientation terms (8 multiply-adds
    with 16 loads, one store per element), as the kernel's passes over G."""
    for _ in range(repeats):
        b0, b1, b2, b3, b4, b5, b6, b7 = b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]
        v0, v1, v2, v3, v4, v5, v6, v7 = v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]
        for q in range(b.shape[1]):
            out[q] = (((b0[q] * v0[q] + b1[q] * v1[q]) + (b2[q] * v2[q] + b3[q] * v3[q]))
                      + ((b4[q] * v4[q] + b5[q] * v5[q]) + (b6[q] * v6[q] + b7[q] * v7[q])))
    return out[0]


@njit(cache=True, fastmath={"reassoc", "contract"})
def _fma_peak_loop(x, repeats):
    """repeats x eight independent multiply-add reductions over one array (one load per eight
    multiply-adds): the multiply-add throughput with the operands in registers."""
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for _ in range(repeats):
        for q in range(x.shape[0]):
            xq = x[q]
            s0 += 1.0001 * xq
            s1 += 0.9999 * xq
            s2 += 1.0002 * xq
            s3 += 0.9998 * xq
            s4 += 1.0003 * xq
            s5 += 0.9997 * xq
            s6 += 1.0004 * xq
            s7 += 0.9996 * xq
    return s0 + s1 + s2 + s3 + s4 + s5 + s6 + s7


def throughput(n: int = 256, repeats: int = 4000, rounds: int = 5, clock=None) -> dict:
    """Seconds per operation of the kernel's operations on this machine, in the first-level
    cache: ``log`` (a term's :func:`~repro.active.fastmath.log_pos` with its two sums),
    ``exp`` (:func:`~repro.active.fastmath.exp_neg`), ``fma`` (a multiply-add of G with its
    two loads, eight per stored G), ``fma_peak`` (a multiply-add with its operands in
    registers, one load per eight). The fastest of ``rounds`` rounds, interleaved; ``clock``
    defaults to ``time.thread_time``."""
    clock = time.thread_time if clock is None else clock
    rng = np.random.default_rng(0)
    g, w, t = rng.random(n) + 0.5, rng.random(n), rng.random(n)
    z = -rng.random(n) * 20.0
    b, v, out = rng.random((8, n)), rng.random((8, n)), np.empty(n)
    jobs = {"log": (lambda: _log_loop(g, w, t, repeats), n * repeats),
            "exp": (lambda: _exp_loop(z, repeats), n * repeats),
            "fma": (lambda: _fma_loop(b, v, out, repeats), 8 * n * repeats),
            "fma_peak": (lambda: _fma_peak_loop(g, repeats), 8 * n * repeats)}
    best = {k: np.inf for k in jobs}
    for fn, _ in jobs.values():
        fn()  # compile or load
    for _ in range(rounds):
        for k, (fn, ops) in jobs.items():
            t0 = clock()
            fn()
            best[k] = min(best[k], (clock() - t0) / ops)
    return best


def arithmetic_limit(ops: dict, per_op: dict, fma: str = "fma_peak") -> float:
    """Seconds below which :func:`repro.active.kernel.entropy_exact` cannot go on this machine
    without doing less arithmetic: the counts of :func:`operation_counts` times the seconds per
    operation of :func:`throughput`. ``fma="fma_peak"`` (default) counts every multiply-add
    at the register rate (a lower bound for any arrangement of the same arithmetic);
    ``fma="fma"`` at the rate with the two loads each of the kernel's passes over G."""
    return ops["logs"] * per_op["log"] + ops["fma"] * per_op[fma] + ops["exps"] * per_op["exp"]
