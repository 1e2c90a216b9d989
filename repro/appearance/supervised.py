"""Supervised linear projection: features that minimise the expected localization error.

Kröse, Vlassis and Bunschoten (2002), abstract and sec. 5: PCA is optimal for reconstructing
the images, not necessarily for localization; a linear projection can instead be chosen to
minimise the risk of sec. 5.1.  The section that describes it is missing from our copy; this
module is our reconstruction, stated in the notebook:

* **Risk.** The leave-one-out expected squared localization error of the Parzen model
  (:func:`repro.appearance.risk.loo_risk`), for the features Y = Z W of the mean-centred
  images Z and a fixed kernel width h.
* **Constraint.** W has q orthonormal columns (W^T W = I). The kernel width is shared with
  the positions (eq 8), so the scale of the features must be fixed; the risk then depends on
  W only through the subspace it spans.
* **Parametrisation.** W = V_K A: A (K x q) inside the span of the first K principal
  components V_K (a few dozen), which keeps the problem small and well posed.  A is the
  orthonormal polar factor of an unconstrained K x q matrix B, A = B (B^T B)^(-1/2), so the
  optimiser (scipy.optimize, L-BFGS-B) works without constraints; the start B = [I; 0] is PCA.
* **Gradient.** Analytic (below), checked with :func:`scipy.optimize.check_grad` in the tests.

Gradient.  With s_nm = |W^T (z_n - z_m)|^2, w_nm = softmax_m(-s_nm / 2h^2) (m != n),
r_n = sum_m w_nm D_nm (D_nm = |x_n - x_m|^2) and R = mean_n r_n + 2h^2:

    dR/ds_nm = -w_nm (D_nm - r_n) / (2 h^2 N) =: c_nm,
    dR/dW    = 2 Z^T L Z W,   L = diag(rowsum(C) + colsum(C)) - C - C^T,

and through the polar factor, with B = U S V^T and M^-1 = V S^-1 V^T,
dR/dB = (I - A A^T) (dR/dA) M^-1.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from repro.appearance.parzen import _check_h, sq_dists

__all__ = [
    "loo_risk_and_grad", "loo_risk_and_grad_literal", "polar", "SupervisedProjection",
    "fit_supervised", "subspace_risk_and_grad", "random_projection",
]


def _inputs(z, x, w):
    z = np.asarray(z, float)
    x = np.asarray(x, float)
    w = np.asarray(w, float)
    if z.ndim != 2 or x.ndim != 2 or x.shape != (z.shape[0], 2):
        raise ValueError(f"need centred data z (N, D) and positions x (N, 2); got {z.shape} and "
                         f"{x.shape}")
    if w.ndim != 2 or w.shape[0] != z.shape[1]:
        raise ValueError(f"projection must have shape (D, q) with D = {z.shape[1]}, got "
                         f"{w.shape}")
    if z.shape[0] < 2:
        raise ValueError("leave-one-out needs at least 2 samples")
    return z, x, w


def _loo_softmax(u: np.ndarray, h: float) -> np.ndarray:
    """Row-wise softmax of -|u_n - u_m|^2 / 2h^2 over m != n (zero diagonal).

    Built in one (N, N) buffer from the Gram matrix: -|u_n - u_m|^2 / 2h^2 =
    (g_nm - g_nn / 2 - g_mm / 2) / h^2 with g = U U^T.
    """
    a = u @ u.T
    half = 0.5 * np.diag(a).copy()
    a -= half[:, None]
    a -= half[None, :]
    a *= 1.0 / (h * h)
    np.fill_diagonal(a, -np.inf)
    a -= a.max(axis=1, keepdims=True)
    np.exp(a, out=a)
    a /= a.sum(axis=1, keepdims=True)
    return a


def loo_risk_and_grad(z, x, w, h: float, d2x: np.ndarray | None = None
                      ) -> tuple[float, np.ndarray]:
    """Leave-one-out risk R(W) (m^2) of features Y = Z W and its gradient dR/dW (D, q).

    Parameters
    ----------
    z : array_like, shape (N, D)
        Mean-centred images (or any input features).
    x : array_like, shape (N, 2)
        Positions.
    w : array_like, shape (D, q)
        The projection (any matrix; orthonormality is not assumed here).
    h : float
        Kernel width of eqs 6-8.
    d2x : numpy.ndarray, shape (N, N), optional
        Precomputed squared position distances D_nm.
    """
    z, x, w = _inputs(z, x, w)
    h = _check_h(h)
    n = z.shape[0]
    u = z @ w
    wts = _loo_softmax(u, h)
    dx = sq_dists(x, x) if d2x is None else d2x
    r = np.einsum("ij,ij->i", wts, dx)
    risk = float(r.mean() + 2.0 * h * h)
    # c_nm = -w_nm (D_nm - r_n) / (2 h^2 N), built in place in one (N, N) buffer
    c = np.subtract(dx, r[:, None])
    c *= wts
    c *= -1.0 / (2.0 * h * h * n)
    # L U = diag(rowsum + colsum) U - C U - C^T U, without forming L
    lu = (c.sum(axis=1) + c.sum(axis=0))[:, None] * u - c @ u - c.T @ u
    grad = 2.0 * (z.T @ lu)
    return risk, grad


def loo_risk_and_grad_literal(z, x, w, h: float) -> tuple[float, np.ndarray]:
    """The same risk and gradient as a literal double loop over sample pairs (reference).

    For each n: project every difference z_n - z_m (m != n), take its kernel weight, the
    weighted mean r_n of |x_n - x_m|^2, and accumulate
    dR/dW += c_nm * 2 (z_n - z_m)(z_n - z_m)^T W pair by pair.
    """
    z, x, w = _inputs(z, x, w)
    n = z.shape[0]
    grad = np.zeros_like(w)
    total = 0.0
    for i in range(n):
        expo, dist, diffs = [], [], []
        for m in range(n):
            if m == i:
                continue
            delta = z[i] - z[m]
            p = delta @ w
            expo.append(-float(p @ p) / (2.0 * h * h))
            dist.append(float(np.sum((x[i] - x[m]) ** 2)))
            diffs.append((delta, p))
        top = max(expo)
        ks = [np.exp(e - top) for e in expo]
        den = sum(ks)
        wts = [k / den for k in ks]
        r = sum(wt * dd for wt, dd in zip(wts, dist, strict=True))
        total += r + 2.0 * h * h
        for wt, dd, (delta, p) in zip(wts, dist, diffs, strict=True):
            c = -wt * (dd - r) / (2.0 * h * h * n)
            grad += c * 2.0 * np.outer(delta, p)
    return total / n, grad


def polar(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal polar factor A = B (B^T B)^(-1/2) of ``b`` (K, q), and M^-1 = (B^T B)^(-1/2).

    Raises
    ------
    ValueError
        if ``b`` is rank deficient (the subspace it spans has fewer than q dimensions).
    """
    u, s, vt = np.linalg.svd(b, full_matrices=False)
    if s.min() <= 1e-12 * max(s.max(), 1e-300):
        raise ValueError(f"projection parameter is rank deficient (singular values {s})")
    return u @ vt, (vt.T / s) @ vt


def subspace_risk_and_grad(b_flat: np.ndarray, yk: np.ndarray, x: np.ndarray, q: int,
                           h: float, d2x: np.ndarray) -> tuple[float, np.ndarray]:
    """Risk of the features Y = Y_K A, A = polar(B), and dR/dB (flattened), for scipy.

    ``yk`` (N, K) are the PCA features of the first K components; ``b_flat`` is vec(B).
    """
    k = yk.shape[1]
    b = b_flat.reshape(k, q)
    a, minv = polar(b)
    risk, ga = loo_risk_and_grad(yk, x, a, h, d2x=d2x)
    gb = (ga - a @ (a.T @ ga)) @ minv
    return risk, gb.ravel()


@dataclass(frozen=True)
class SupervisedProjection:
    """A fitted supervised projection W = V_K A (orthonormal columns).

    Attributes
    ----------
    components : numpy.ndarray, shape (D, q)
        W, orthonormal columns inside the span of the first K principal components.
    coefficients : numpy.ndarray, shape (K, q)
        A, with W = V_K A.
    mean : numpy.ndarray, shape (D,)
        Mean image (the PCA's): features are (z - mean) W.
    h : float
        Kernel width it was fitted for.
    risk_start, risk : float
        Leave-one-out training risk of the PCA start and of the result (m^2).
    n_iter, n_eval : int
        Optimiser iterations and risk evaluations; ``converged`` its success flag.
    seconds : float
        Wall-clock fitting time.
    monitored : tuple of float
        With a ``monitor`` (:func:`fit_supervised`): its value at the start and after every
        iteration (e.g. the risk on held-out samples, for early stopping).
    """

    components: np.ndarray
    coefficients: np.ndarray
    mean: np.ndarray
    h: float
    risk_start: float
    risk: float
    n_iter: int
    n_eval: int
    converged: bool
    message: str
    seconds: float
    monitored: tuple = ()

    @property
    def n_features(self) -> int:
        return int(self.components.shape[1])

    def transform(self, images) -> np.ndarray:
        """Features (z - mean) W of flattened images (M, D) or one image (D,)."""
        z = np.asarray(images, float)
        single = z.ndim == 1
        z = z.reshape(1, -1) if single else z.reshape(z.shape[0], -1)
        if z.shape[1] != self.mean.shape[0]:
            raise ValueError(f"images have {z.shape[1]} pixels, the projection "
                             f"{self.mean.shape[0]}")
        y = (z - self.mean) @ self.components
        return y[0] if single else y


def fit_supervised(pca, images, positions, q: int, h: float, n_components: int = 30,
                   maxiter: int = 500, gtol: float = 1e-9, monitor=None,
                   start: np.ndarray | None = None) -> SupervisedProjection:
    """Minimise the leave-one-out risk over W = V_K A, A^T A = I, starting from PCA.

    Parameters
    ----------
    pca : repro.appearance.pca.PCA
        Fitted with at least ``n_components`` components (gives V_K and the mean image).
    images : array_like, shape (N, D)
        The training images the PCA was fitted on (flattened, same preprocessing).
    positions : array_like, shape (N, 2)
        Their positions.
    q : int
        Number of features, 1 <= q <= n_components.
    h : float
        Kernel width (fixed during the fit).
    n_components : int
        K, the dimension of the PCA subspace the projection lives in.
    maxiter, gtol : L-BFGS-B options. ``maxiter = 0`` returns the PCA start.
    monitor : callable, optional
        ``monitor(a) -> float`` for the coefficients A (K, q) (W = V_K A) at the start and
        after every iteration; the values are kept in ``monitored`` (the fit itself is the
        same with or without it).

    Returns
    -------
    SupervisedProjection
        Never worse than the start: if the optimiser ends above the PCA risk (it should not;
        L-BFGS-B only accepts descent steps) the PCA start is returned.
    """
    q, k = int(q), int(n_components)
    if int(maxiter) != maxiter or maxiter < 0:
        raise ValueError(f"maxiter must be a whole number >= 0, got {maxiter!r}")
    if not 1 <= q <= k:
        raise ValueError(f"q must be in [1, n_components = {k}], got {q}")
    if pca.n_features < k:
        raise ValueError(f"the PCA has {pca.n_features} components, n_components = {k} needs "
                         "at least that many")
    h = _check_h(h)
    vk = pca.components[:, :k]
    yk = pca.transform(images)[:, :k]
    x = np.asarray(positions, float)
    if x.shape != (yk.shape[0], 2):
        raise ValueError(f"positions must have shape ({yk.shape[0]}, 2), got {x.shape}")
    d2x = sq_dists(x, x)
    b0 = np.eye(k)[:, :q]
    if start is not None:
        b0 = np.asarray(start, float)
        if b0.shape != (k, q):
            raise ValueError(f"start must have shape ({k}, {q}), got {b0.shape}")
        b0 = polar(b0)[0]
    t0 = time.perf_counter()
    r0, _ = subspace_risk_and_grad(b0.ravel(), yk, x, q, h, d2x)
    seen = [] if monitor is None else [float(monitor(b0))]
    if maxiter == 0:
        return SupervisedProjection(components=vk @ b0, coefficients=b0, mean=pca.mean.copy(),
                                    h=h, risk_start=float(r0), risk=float(r0), n_iter=0,
                                    n_eval=1, converged=False, message="maxiter = 0: the start",
                                    seconds=time.perf_counter() - t0, monitored=tuple(seen))
    callback = None if monitor is None else (
        lambda v: seen.append(float(monitor(polar(v.reshape(k, q))[0]))))
    res = minimize(subspace_risk_and_grad, b0.ravel(), args=(yk, x, q, h, d2x), jac=True,
                   method="L-BFGS-B", callback=callback,
                   options={"maxiter": int(maxiter), "gtol": gtol, "ftol": 1e-12})
    secs = time.perf_counter() - t0
    a, _ = polar(res.x.reshape(k, q))
    risk = float(res.fun)
    if not risk <= r0:
        a, risk = b0, r0
    return SupervisedProjection(components=vk @ a, coefficients=a, mean=pca.mean.copy(), h=h,
                                risk_start=float(r0), risk=risk, n_iter=int(res.nit),
                                n_eval=int(res.nfev), converged=bool(res.success),
                                message=str(res.message), seconds=secs, monitored=tuple(seen))


def random_projection(pca, q: int, n_components: int, rng: np.random.Generator
                      ) -> SupervisedProjection:
    """A random orthonormal projection W = V_K A of q features inside the span of the first
    K = ``n_components`` principal components: A is the orthonormal Q factor of a K x q
    matrix of independent standard normal draws (uniform over the orthonormal K x q frames).

    The negative control of the supervised projection: the same parametrisation and the same
    q, no optimisation. The risk fields are NaN (nothing was fitted)."""
    q, k = int(q), int(n_components)
    if not 1 <= q <= k:
        raise ValueError(f"q must be in [1, n_components = {k}], got {q}")
    if pca.n_features < k:
        raise ValueError(f"the PCA has {pca.n_features} components, n_components = {k} needs "
                         "at least that many")
    qm, r = np.linalg.qr(rng.normal(size=(k, q)))
    a = qm * np.where(np.diag(r) < 0, -1.0, 1.0)  # the sign convention that makes it uniform
    return SupervisedProjection(components=pca.components[:, :k] @ a, coefficients=a,
                                mean=pca.mean.copy(), h=float("nan"), risk_start=float("nan"),
                                risk=float("nan"), n_iter=0, n_eval=0, converged=True,
                                message="random orthonormal projection (not fitted)",
                                seconds=0.0)
