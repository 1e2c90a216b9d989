"""The snapped variant of Fig. 1 (Porta et al. 2003, end of sec. IV-B): x_i(u) replaced by
its closest training point, so that eq. (5) is a lookup in a precomputed N x N table; cost
O(U I^2), and with the particles grouped by their training point O(U (I + N^2)).
"""

from __future__ import annotations

import numpy as np
from scipy.special import xlogy

from repro.active.model import EntropyModel, clean_weights, shift_poses

__all__ = ["entropy_snapped_fast"]


def entropy_snapped_fast(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """O(U I^2) variant, exact rearrangement grouped by snapped training point.

    With k_i the training point closest to x_i(u), s_k = sum_{i: k_i = k} pi_i (= p(y_k|u)),
    t_k = sum_{i: k_i = k} pi_i log pi_i and M[y, k] = p(y | x_k) (eq. 5, precomputed):

        sum_i g log g = sum_k (M[y,k] t_k + M[y,k] log M[y,k] s_k),
        sum_i g       = sum_k M[y,k] s_k,

    so H(u) = -sum_{y in Y_u} [ (M t)_y + (M log M s)_y - log s_y (M s)_y ].
    """
    x, w = clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    nu = shifts.shape[0]
    n = model.sensor.n_train
    xs = shift_poses(x, shifts, model.sensor.periodic)
    k = model.snap(xs)  # (U, I)
    flat = (k + n * np.arange(nu)[:, None]).ravel()
    s = np.bincount(flat, weights=np.tile(w, nu), minlength=nu * n).reshape(nu, n)
    t = np.bincount(flat, weights=np.tile(xlogy(w, w), nu), minlength=nu * n).reshape(nu, n)
    m, mlogm = model.table, model.table_xlogx
    q_glogg = t @ m.T + s @ mlogm.T  # (U, N): sum_i g log g for each y
    q_g = s @ m.T  # (U, N): sum_i g for each y
    mask = s > 0
    logs = np.log(np.where(mask, s, 1.0))
    return -np.where(mask, q_glogg - logs * q_g, 0.0).sum(axis=1)
