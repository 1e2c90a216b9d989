"""ZMP preview control (Kajita et al. 2003, sec. III-B and IV; the paper's sec. 6.1).

Kajita's servo with preview adds the integral of the ZMP error to the cart-table state
(Katayama et al. 1985): with ``dx(k) = x(k) - x(k-1)`` and ``e(k) = p(k) - p_ref(k)``,

    [e(k+1); dx(k+1)] = [[1, c A], [0, A]] [e(k); dx(k)] + [c B; B] du(k) - [1; 0] dp_ref(k+1)

and the cost ``sum Q_e e^2 + dx^T Q_x dx + R du^2``. The discrete algebraic Riccati equation
of this augmented system (``scipy.linalg.solve_discrete_are``) gives the state gains and the
preview gains of the input

    u(k) = -G_i sum_{i<=k} e(i) - G_x x(k) - sum_{j=1}^{N_L} G_p(j) p_ref(k+j).

Kajita's values: T = 5 ms, Q_e = 1, Q_x = 0, R = 1e-6, preview 1.6 s; we keep Q_e, Q_x, R
and the 1.6 s preview at the period and CoM height of the caller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_are

from repro.humanoid.cart_table import CartTable


@dataclass(frozen=True)
class PreviewGains:
    """Gains of the preview servo; ``P`` is the Riccati solution of the augmented system."""

    Gi: float
    Gx: np.ndarray
    Gp: np.ndarray
    P: np.ndarray


def augmented(model: CartTable, Qe: float = 1.0, Qx=None):
    """The augmented system (A~, B~) and its state weight Q~ (see the module doc)."""
    A, B, c = model.A, model.B, model.c
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = c @ A
    At[1:, 1:] = A
    Bt = np.concatenate([[c @ B], B]).reshape(4, 1)
    Qt = np.zeros((4, 4))
    Qt[0, 0] = Qe
    if Qx is not None:
        Qt[1:, 1:] = np.asarray(Qx, float)
    return At, Bt, Qt


def preview_gains(model: CartTable, n_preview: int, Qe: float = 1.0, R: float = 1e-6,
                  Qx=None) -> PreviewGains:
    """Integral, state and preview gains from the discrete Riccati equation (Kajita 2003).

    Raises
    ------
    ValueError
        if ``n_preview`` < 1 or the weights are not positive.
    """
    if int(n_preview) != n_preview or n_preview < 1:
        raise ValueError(f"n_preview: must be a whole number >= 1, got {n_preview!r}")
    if not (Qe > 0 and R > 0):
        raise ValueError(f"Qe and R: must be > 0, got Qe={Qe!r}, R={R!r}")
    At, Bt, Qt = augmented(model, Qe, Qx)
    P = solve_discrete_are(At, Bt, Qt, np.array([[R]]))
    s = float(R + (Bt.T @ P @ Bt).item())
    K = (Bt.T @ P @ At).ravel() / s
    Ac = At - Bt @ K.reshape(1, 4)
    I1 = np.array([1.0, 0.0, 0.0, 0.0])
    X = -Ac.T @ P @ I1
    Gp = np.empty(int(n_preview))
    Gp[0] = -K[0]
    for j in range(1, int(n_preview)):
        Gp[j] = float(Bt.ravel() @ X) / s
        X = Ac.T @ X
    return PreviewGains(Gi=float(K[0]), Gx=K[1:].copy(), Gp=Gp, P=P)


def riccati_iteration(model: CartTable, Qe: float = 1.0, R: float = 1e-6, Qx=None,
                      tol: float = 1e-13, max_iter: int = 200_000) -> np.ndarray:
    """The Riccati solution by iterating the recursion to a fixed point (slow reference)."""
    At, Bt, Qt = augmented(model, Qe, Qx)
    P = Qt.copy()
    for _ in range(max_iter):
        s = float(R + (Bt.T @ P @ Bt).item())
        Pn = At.T @ P @ At - (At.T @ P @ Bt) @ (Bt.T @ P @ At) / s + Qt
        if np.max(np.abs(Pn - P)) <= tol * max(1.0, np.max(np.abs(Pn))):
            return Pn
        P = Pn
    raise RuntimeError("riccati_iteration: no convergence")


def track(model: CartTable, gains: PreviewGains, p_ref, x0=None) -> dict[str, np.ndarray]:
    """Run the preview servo on a ZMP reference ``p_ref`` (n,) (one axis).

    The reference is held at its last value beyond its end for the preview. Returns the CoM
    states (n, 3), the ZMP (n,) and the jerks (n,).
    """
    p_ref = np.asarray(p_ref, float)
    if p_ref.ndim != 1 or len(p_ref) < 1:
        raise ValueError(f"p_ref: expected a 1-D reference, got shape {p_ref.shape}")
    n, NL = len(p_ref), len(gains.Gp)
    padded = np.concatenate([p_ref, np.full(NL, p_ref[-1])])
    x = np.zeros(3) if x0 is None else np.asarray(x0, float).copy()
    A, B, c = model.A, model.B, model.c
    states, zmp, jerk = np.empty((n, 3)), np.empty(n), np.empty(n)
    integral = 0.0
    for k in range(n):
        p = float(c @ x)
        integral += p - p_ref[k]
        u = -gains.Gi * integral - gains.Gx @ x - gains.Gp @ padded[k + 1:k + 1 + NL]
        states[k], zmp[k], jerk[k] = x, p, u
        x = A @ x + B * u
    return {"x": states, "zmp": zmp, "u": jerk}


def footstep_zmp_reference(footsteps, step_samples: int, n_final: int = 0) -> np.ndarray:
    """Piecewise-constant ZMP reference (n, 2): the ZMP at each foot for ``step_samples``."""
    f = np.asarray(footsteps, float).reshape(-1, 2)
    ref = np.repeat(f, int(step_samples), axis=0)
    if n_final:
        ref = np.vstack([ref, np.repeat(f[-1:], int(n_final), axis=0)])
    return ref
