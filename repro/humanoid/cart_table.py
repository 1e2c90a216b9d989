"""The cart-table model of the zero-moment point (Kajita et al. 2003; eq 8 of the paper).

The centre of mass (CoM) moves at constant height ``h`` like a cart on a massless table; with
the jerk as input, one horizontal axis sampled every ``T`` seconds is

    x(k+1) = A x(k) + B u(k),    p(k) = c x(k),                                  (eq 8)

with ``x = [x, xdot, xddot]^T`` (CoM position, velocity, acceleration), ``u = xdddot`` (jerk)
and ``p`` the ZMP. The lateral axis is identical.

Transcription check: the paper prints

    A = [[1, T, T^2/2], [0, 1, T], [0, 0, T]],   B = [T^3/6, T^2/2, T]^T,   c = [1, 0, -h/g].

The last entry of A is a misprint: integrating a piecewise-constant jerk exactly over one
period keeps the acceleration (``xddot(k+1) = xddot(k) + T u(k)``), so it is 1, as in Kajita
et al. (2003), eq 11. B and c are printed correctly. :func:`cart_table` returns the correct
matrices; :data:`PRINTED_A33` records the printed value for the notebook's comparison.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G = 9.81  # m/s^2
PRINTED_A33 = "T"  # the paper's A[2, 2]; Kajita et al. (2003) and the exact discretisation: 1


@dataclass(frozen=True)
class CartTable:
    """Discrete cart-table model of one axis (eq 8).

    Attributes
    ----------
    T : sampling period (s); h : CoM height (m); g : gravity (m/s^2).
    A (3, 3), B (3,), c (3,) : the matrices of eq 8 (the correct A, see the module doc).
    """

    T: float
    h: float
    g: float = G

    def __post_init__(self):
        if not self.T > 0:
            raise ValueError(f"T: sampling period must be > 0 s, got {self.T!r}")
        if not self.h > 0:
            raise ValueError(f"h: CoM height must be > 0 m, got {self.h!r}")
        if not self.g > 0:
            raise ValueError(f"g: gravity must be > 0, got {self.g!r}")

    @property
    def A(self) -> np.ndarray:
        T = self.T
        return np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])

    @property
    def B(self) -> np.ndarray:
        T = self.T
        return np.array([T ** 3 / 6, T * T / 2, T])

    @property
    def c(self) -> np.ndarray:
        return np.array([1.0, 0.0, -self.h / self.g])

    def step(self, x, u):
        """One period: ``A x + B u``; ``x`` (3,) or (3, k) for k axes, ``u`` scalar or (k,)."""
        x = np.asarray(x, float)
        return self.A @ x + np.multiply.outer(self.B, np.asarray(u, float))

    def zmp(self, x):
        """ZMP ``c x`` of a state (3,) or states (3, k) / (n, 3) given as rows with ``axis``."""
        return self.c @ np.asarray(x, float)

    def simulate(self, x0, u) -> np.ndarray:
        """States x(1..n) (n, 3) from ``x0`` (3,) under the jerks ``u`` (n,)."""
        x = np.asarray(x0, float).copy()
        if x.shape != (3,):
            raise ValueError(f"x0: expected a state of shape (3,), got {x.shape}")
        out = np.empty((len(u), 3))
        A, B = self.A, self.B
        for k, uk in enumerate(np.asarray(u, float)):
            x = A @ x + B * uk
            out[k] = x
        return out

    def prediction(self, N: int) -> dict[str, np.ndarray]:
        """Stacked predictions over ``N`` periods (Herdt et al. 2010, sec. 3; Wieber 2006).

        For ``X = [x(k+1) .. x(k+N)]`` of positions, velocities and ZMPs:
        ``pos = Pps x(k) + Ppu u``, ``vel = Pvs x(k) + Pvu u``, ``zmp = Pzs x(k) + Pzu u``,
        with ``u = [u(k) .. u(k+N-1)]``. Built by iterating eq 8, so they hold for any A, B, c.
        """
        if int(N) != N or N < 1:
            raise ValueError(f"N: horizon must be a whole number >= 1, got {N!r}")
        N = int(N)
        A, B, c = self.A, self.B, self.c
        S = np.empty((N, 3, 3))  # A^i, i = 1..N
        U = np.zeros((N, 3, N))  # state i's dependence on u_j
        Ai = np.eye(3)
        for i in range(N):
            Ai = A @ Ai
            S[i] = Ai
            if i:
                U[i] = A @ U[i - 1]
            U[i, :, i] = B
        return {"Pps": S[:, 0, :], "Ppu": U[:, 0, :], "Pvs": S[:, 1, :], "Pvu": U[:, 1, :],
                "Pzs": np.einsum("j,ijk->ik", c, S), "Pzu": np.einsum("j,ijk->ik", c, U)}
