"""The inequality rows ``G z <= h`` of the walking QP (eq 10 of the paper, Herdt et al. 2010),
compiled: the loop behind :func:`repro.humanoid.qp.build_qp`.

:func:`constraint_rows` fills the same rows as the array form
:func:`repro.humanoid.qp.constraints_numpy` with the same floating-point operations in the same
order, so ``G`` and ``h`` are the same bits (zeros negated into -0.0 where the array form
negates them, ``0.0 - x`` where it subtracts from a zero entry). The trigonometric functions
and the dot product of the first footstep stay in numpy and come in as arguments: numpy's
vectorised sine and cosine, and the BLAS dot, may round differently from the compiled ones.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def constraint_rows(pzu, zx0, zy0, cos_th, sin_th, step, halves, centre, m, foot_cos,
                    foot_sin, prev0, step_x, lo_y, hi_y):  # pragma: no cover - compiled
    """``G`` (4N + 4m, 2N + 2m) and ``h`` of the ZMP and footstep constraints.

    Parameters
    ----------
    pzu : (N, N) ZMP prediction of the jerks; ``zx0, zy0`` (N,) its free response per axis.
    cos_th, sin_th : (N,) orientation of the foot each sample stands on.
    step : (N,) that foot: 0 the current support, s >= 1 the s-th future foot.
    halves : (N, 2) half-sizes of the ZMP rectangle of each sample; ``centre`` (2,) of the
        current support's rectangle.
    m : future feet; ``foot_cos, foot_sin`` (m,) the orientation of the foot each new foot is
        placed from (the current support, then the future feet in turn).
    prev0 : (2,) the current foot's position along that foot's x and y axes.
    step_x : (2,) forward range (lo, hi); ``lo_y, hi_y`` (m,) the lateral range of each foot.
    """
    n_s = zx0.shape[0]
    n = 2 * n_s + 2 * m
    g = np.zeros((4 * n_s + 4 * m, n))
    h = np.empty(4 * n_s + 4 * m)
    for k in range(2):
        top = 2 * k * n_s
        low = (2 * k + 1) * n_s
        for i in range(n_s):
            if k == 0:
                ex, ey = cos_th[i], sin_th[i]
            else:
                ex, ey = -sin_th[i], cos_th[i]
            r = top + i
            for j in range(n_s):
                g[r, j] = ex * pzu[i, j]
                g[r, n_s + j] = ey * pzu[i, j]
            const = ex * zx0[i] + ey * zy0[i]
            s = step[i]
            if s == 0:
                c = ex * centre[0] + ey * centre[1]
            else:
                c = 0.0
                g[r, 2 * n_s + s - 1] = 0.0 - ex
                g[r, 2 * n_s + m + s - 1] = 0.0 - ey
            for j in range(n):
                g[low + i, j] = -g[r, j]
            h[r] = halves[i, k] - const + c
            h[low + i] = halves[i, k] + const - c
    r = 4 * n_s
    for s in range(1, m + 1):
        for axis in range(2):
            if axis == 0:
                e0, e1 = foot_cos[s - 1], foot_sin[s - 1]
                lo, hi = step_x[0], step_x[1]
            else:
                e0, e1 = -foot_sin[s - 1], foot_cos[s - 1]
                lo, hi = lo_y[s - 1], hi_y[s - 1]
            g[r, 2 * n_s + s - 1] = e0
            g[r, 2 * n_s + m + s - 1] = e1
            if s == 1:
                prev = prev0[axis]
            else:
                g[r, 2 * n_s + s - 2] = 0.0 - e0
                g[r, 2 * n_s + m + s - 2] = 0.0 - e1
                prev = 0.0
            for j in range(n):
                g[r + 1, j] = -g[r, j]
            h[r] = hi + prev
            h[r + 1] = -lo - prev
            r += 2
    return g, h
