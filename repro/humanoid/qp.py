"""Velocity-reference walking pattern generator with automatic footsteps (Herdt et al. 2010;
eq 10 of the paper).

Over a horizon of ``N`` samples of period ``T`` the CoM jerks ``u`` of both axes and the
positions ``X_f`` of the next footsteps are chosen together by the QP

    min  alpha/2 ||u||^2 + beta/2 ||xdot(k+1) - xdot_r||^2 + gamma/2 ||p(k+1) - p_r(k+1)||^2
                                                                                      (eq 10)
    p_r(k+1) = S_c(k+1) x_c(k) + S(k+1) X_f(k)

with the stacked cart-table predictions (``xdot = Pvs x + Pvu u``, ``p = Pzs x + Pzu u``,
:meth:`repro.humanoid.cart_table.CartTable.prediction`), ``x_c`` the current support foot,
``S_c`` the (N,) column selecting the samples still on it and ``S`` the (N, m) selection of
the samples on each of the ``m`` future feet. Constraints (linear because the orientation of
every foot is fixed inside one QP, as the paper explains after eq 10):

* ZMP in the support polygon: at each sample the ZMP, in the frame of the foot it stands on,
  lies in the rectangle ``|x| <= a, |y| <= b`` (4 inequalities per sample);
* footstep placement: each new foot, in the frame of the previous one, lies in a box
  (forward range, and a lateral range whose sign alternates left/right).

The orientations of the future feet are inputs: the controller sets them from the chosen
walking direction between QPs (:mod:`repro.humanoid.walk`). The QP is solved with
``qpsolvers`` and the dense dual active-set solver DAQP (:data:`SOLVER`).

Parameters not in the paper (all ours, **Reconstruction** in the notebook): the NAO-sized
timing and geometry of :class:`WPGParams`; T = 0.1 s and N = 16 are Herdt et al.'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import qpsolvers

from repro.humanoid.cart_table import CartTable
from repro.humanoid.qp_constraints import constraint_rows

SOLVER = "daqp"


@dataclass(frozen=True)
class WPGParams:
    """Walking pattern generator parameters.

    Attributes
    ----------
    T, N : sampling period (s) and horizon length (Herdt et al. 2010: 0.1 s, 16).
    step_samples : samples per step (0.8 s single support; no double support, as Herdt).
    h : CoM height (m; NAO walks with its CoM at about 0.26 m).
    alpha, beta, gamma : weights of jerk, CoM velocity error and ZMP error (eq 10).
    foot_half : (a, b) half-length and half-width (m) of the ZMP rectangle under a foot
        (NAO sole about 0.16 x 0.09 m, shrunk by a safety margin).
    step_x : (min, max) forward position of a new foot in the previous foot's frame (m).
    step_y : (min, max) lateral distance of a new foot from the previous one (m).
    max_turn : largest change of foot orientation between consecutive steps (rad).
    """

    T: float = 0.1
    N: int = 16
    step_samples: int = 8
    h: float = 0.26
    alpha: float = 1e-6
    beta: float = 1.0
    gamma: float = 1e-3
    foot_half: tuple = (0.04, 0.025)
    step_x: tuple = (-0.04, 0.08)
    step_y: tuple = (0.08, 0.16)
    max_turn: float = 0.3

    def __post_init__(self):
        if int(self.N) != self.N or self.N < 2:
            raise ValueError(f"N: horizon must be a whole number >= 2, got {self.N!r}")
        if int(self.step_samples) != self.step_samples or self.step_samples < 1:
            raise ValueError(f"step_samples: must be a whole number >= 1, got "
                             f"{self.step_samples!r}")
        if not (self.alpha > 0 and self.beta >= 0 and self.gamma > 0):
            raise ValueError(f"alpha, gamma must be > 0 and beta >= 0, got {self.alpha!r}, "
                             f"{self.beta!r}, {self.gamma!r}")
        if not (self.foot_half[0] > 0 and self.foot_half[1] > 0):
            raise ValueError(f"foot_half: must be positive, got {self.foot_half!r}")

    @cached_property
    def model(self) -> CartTable:
        return CartTable(self.T, self.h)

    @cached_property
    def pred(self) -> dict[str, np.ndarray]:
        return self.model.prediction(self.N)


@dataclass(frozen=True)
class Support:
    """The support the ZMP stands on now and the foot the next step is placed from.

    Attributes
    ----------
    foot : (2,) position of the current support foot; theta : its orientation (rad).
    side : +1 if it is the left foot (the next foot goes to its right), -1 if the right.
    remaining : samples left on it (1 .. step_samples).
    centre, half : centre (2,) and half-sizes (2,) of the current ZMP rectangle, in the foot's
        orientation; the foot's own rectangle except in the initial double support, where
        the rectangle spans both feet.
    """

    foot: np.ndarray
    theta: float
    side: int
    remaining: int
    centre: np.ndarray
    half: np.ndarray


def rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class QP:
    """One instance of eq 10: ``min 1/2 z^T H z + g^T z  s.t.  G z <= h``.

    ``z = [u_x (N), u_y (N), X_f (m), Y_f (m)]``. ``M, d`` give the cost as
    ``1/2 ||M z - d||^2`` (plus a constant), the least-squares form of the unconstrained QP.
    """

    H: np.ndarray
    g: np.ndarray
    G: np.ndarray
    h: np.ndarray
    M: np.ndarray
    d: np.ndarray
    m: int
    sample_step: np.ndarray
    thetas: np.ndarray


def selection(remaining: int, step_samples: int, N: int) -> tuple[np.ndarray, np.ndarray]:
    """S_c (N,) and S (N, m): which step each of the samples k+1 .. k+N stands on (read-only
    arrays, kept per phase: a walk asks for the same few phases at every sample)."""
    Sc, S, _ = _checked_phase(remaining, step_samples, N)
    return Sc, S


def _checked_phase(remaining, step_samples, N):
    """:func:`_phase` after the check of ``remaining`` that :func:`selection` documents."""
    if not 1 <= remaining <= step_samples:
        raise ValueError(f"remaining: must be in 1..{step_samples}, got {remaining!r}")
    return _phase(remaining, step_samples, N)


@lru_cache(maxsize=256)
def _phase(remaining, step_samples, N) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`selection`'s S_c and S, and the step (0: the current support, s: the s-th
    future foot) of each sample; all read-only."""
    idx = np.arange(N)
    step = np.where(idx < remaining, 0, 1 + (idx - remaining) // step_samples)
    m = int(step.max())
    Sc = (step == 0).astype(float)
    S = np.zeros((N, m))
    if m:
        S[idx[step > 0], step[step > 0] - 1] = 1.0
    sample_step = np.argmax(np.column_stack([Sc, S]), axis=1)
    for a in (Sc, S, sample_step):
        a.setflags(write=False)
    return Sc, S, sample_step


@lru_cache(maxsize=64)
def _least_squares_matrix(params: WPGParams, remaining: int) -> tuple[np.ndarray, np.ndarray]:
    """``M`` of the cost ``1/2 ||M z - d||^2`` and the Hessian ``M^T M``: they depend on the
    phase of the step only (rows: jerk, velocity and ZMP residuals of x, then of y)."""
    N, p = params.N, params.pred
    _, S = selection(remaining, params.step_samples, N)
    m = S.shape[1]
    a, b, c = np.sqrt(params.alpha), np.sqrt(params.beta), np.sqrt(params.gamma)
    n = 2 * N + 2 * m
    rows = []
    for ax in range(2):
        ucol = slice(ax * N, (ax + 1) * N)
        fcol = slice(2 * N + ax * m, 2 * N + (ax + 1) * m)
        J = np.zeros((N, n))
        J[:, ucol] = a * np.eye(N)
        V = np.zeros((N, n))
        V[:, ucol] = b * p["Pvu"]
        Z = np.zeros((N, n))
        Z[:, ucol] = c * p["Pzu"]
        Z[:, fcol] = -c * S
        rows += [J, V, Z]
    M = np.vstack(rows)
    M.setflags(write=False)
    H = M.T @ M
    H.setflags(write=False)
    return M, H


def build_qp(params: WPGParams, com, support: Support, v_ref, thetas) -> QP:
    """Assemble eq 10 and its constraints for the current CoM state.

    Parameters
    ----------
    com : (3, 2) CoM state, rows (position, velocity, acceleration), columns (x, y).
    support : the current support (:class:`Support`).
    v_ref : (2,) reference CoM velocity (m/s), constant over the horizon.
    thetas : orientations (rad) of the future feet; at least as many as the steps in the
        horizon (extra entries are ignored).
    """
    com = np.asarray(com, float)
    if com.shape != (3, 2):
        raise ValueError(f"com: expected a (3, 2) CoM state, got shape {com.shape}")
    v_ref = np.asarray(v_ref, float)
    if v_ref.shape != (2,) or not np.all(np.isfinite(v_ref)):
        raise ValueError(f"v_ref: expected 2 finite velocities, got {v_ref!r}")
    N, p = params.N, params.pred
    Sc, S, sample_step = _checked_phase(support.remaining, params.step_samples, N)
    m = S.shape[1]
    thetas = np.atleast_1d(np.asarray(thetas, float))
    if len(thetas) < m:
        raise ValueError(f"thetas: {m} future feet in the horizon, got {len(thetas)} angles")
    thetas = thetas[:m]
    M, H = _least_squares_matrix(params, support.remaining)
    b, c = np.sqrt(params.beta), np.sqrt(params.gamma)
    zero = np.zeros(N)
    d = np.concatenate([
        part for ax in range(2) for part in (
            zero, b * (v_ref[ax] - p["Pvs"] @ com[:, ax]),
            c * (Sc * support.foot[ax] - p["Pzs"] @ com[:, ax]))])
    g = -M.T @ d
    G, h = _constraints(params, com, support, thetas, m, sample_step)
    return QP(H=H, g=g, G=G, h=h, M=M, d=d, m=m, sample_step=sample_step, thetas=thetas)


def _constraints(params, com, support, thetas, m, step):
    """``G, h`` of the ZMP and footstep constraints (:mod:`repro.humanoid.qp_constraints`,
    compiled; the same bits as :func:`constraints_numpy`). ``m``: the future feet in the
    horizon; ``step``: the foot each sample stands on (0: the current support)."""
    p = params.pred
    zx0, zy0 = p["Pzs"] @ com[:, 0], p["Pzs"] @ com[:, 1]
    all_th = np.concatenate([[support.theta], thetas])
    th = all_th[step]
    halves = np.where((step == 0)[:, None], np.asarray(support.half, float)[None],
                      np.asarray(params.foot_half, float)[None])
    # the footstep rows' trigonometry and first dot product as constraints_numpy takes them
    foot_th = [all_th[s - 1] for s in range(1, m + 1)]
    foot = np.asarray(support.foot, float)
    prev0 = (np.array([np.array([np.cos(foot_th[0]), np.sin(foot_th[0])]) @ foot,
                       np.array([-np.sin(foot_th[0]), np.cos(foot_th[0])]) @ foot])
             if m else np.zeros(2))
    lo_y, hi_y = np.empty(m), np.empty(m)
    for s in range(1, m + 1):
        lat = -support.side if s % 2 == 1 else support.side  # +1: the new foot goes left
        lo_y[s - 1], hi_y[s - 1] = (params.step_y if lat > 0
                                    else (-params.step_y[1], -params.step_y[0]))
    return constraint_rows(
        np.ascontiguousarray(p["Pzu"]), zx0, zy0, np.cos(th), np.sin(th),
        np.ascontiguousarray(step, dtype=np.int64), halves,
        np.asarray(support.centre, float), m,
        np.array([np.cos(t) for t in foot_th]), np.array([np.sin(t) for t in foot_th]),
        prev0, np.asarray(params.step_x, float), lo_y, hi_y)


def constraints_numpy(params, com, support, thetas, Sc, S):
    """:func:`_constraints` as whole-array numpy operations: the form the compiled rows must
    equal, bit for bit."""
    N, p = params.N, params.pred
    m = S.shape[1]
    n = 2 * N + 2 * m
    zx0, zy0 = p["Pzs"] @ com[:, 0], p["Pzs"] @ com[:, 1]
    Pzu = p["Pzu"]
    # rows in the order: ZMP along the foot's x (upper, lower), along its y (upper, lower),
    # then per future foot its placement along x (upper, lower) and y (upper, lower)
    G = np.zeros((4 * N + 4 * m, n))
    h = np.empty(4 * N + 4 * m)
    half_f = np.asarray(params.foot_half, float)
    # ZMP in the rectangle of the foot each sample stands on: for unit vectors (ex, ey) of
    # the foot frame, -half <= e . (z - centre) <= half (all samples at once)
    all_th = np.concatenate([[support.theta], thetas])
    step = np.where(Sc > 0, 0, np.argmax(S, axis=1) + 1) if m else np.zeros(N, int)
    th = all_th[step]
    halves = np.where((step == 0)[:, None], np.asarray(support.half, float)[None],
                      half_f[None])
    on_current = step == 0
    fut = np.flatnonzero(~on_current)
    for k, (ex, ey) in enumerate(((np.cos(th), np.sin(th)), (-np.sin(th), np.cos(th)))):
        rows = G[2 * k * N:(2 * k + 1) * N]
        rows[:, :N] = ex[:, None] * Pzu
        rows[:, N:2 * N] = ey[:, None] * Pzu
        const = ex * zx0 + ey * zy0
        centre = np.where(on_current, ex * support.centre[0] + ey * support.centre[1], 0.0)
        rows[fut, 2 * N + step[fut] - 1] -= ex[fut]
        rows[fut, 2 * N + m + step[fut] - 1] -= ey[fut]
        G[(2 * k + 1) * N:(2 * k + 2) * N] = -rows
        h[2 * k * N:(2 * k + 1) * N] = halves[:, k] - const + centre
        h[(2 * k + 1) * N:(2 * k + 2) * N] = halves[:, k] + const - centre
    # footstep placement: foot s in the frame of foot s-1
    side = support.side
    r = 4 * N
    for s in range(1, m + 1):
        th = all_th[s - 1]
        lat = -side if s % 2 == 1 else side  # +1: the new foot goes to the left
        lo_y, hi_y = (params.step_y if lat > 0 else (-params.step_y[1], -params.step_y[0]))
        for e, lo, hi in ((np.array([np.cos(th), np.sin(th)]), *params.step_x),
                          (np.array([-np.sin(th), np.cos(th)]), lo_y, hi_y)):
            row = G[r]
            row[2 * N + s - 1] = e[0]
            row[2 * N + m + s - 1] = e[1]
            if s == 1:
                prev = e @ np.asarray(support.foot, float)
            else:
                row[2 * N + s - 2] -= e[0]
                row[2 * N + m + s - 2] -= e[1]
                prev = 0.0
            G[r + 1] = -row
            h[r], h[r + 1] = hi + prev, -lo - prev
            r += 2
    return G, h


@dataclass(frozen=True)
class Plan:
    """A QP solution: jerks (N, 2), future feet (m, 2) and orientations, predicted ZMP and CoM."""

    u: np.ndarray
    feet: np.ndarray
    thetas: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    z: np.ndarray


def unpack(params: WPGParams, qp: QP, z, com) -> Plan:
    N, m, p = params.N, qp.m, params.pred
    u = np.column_stack([z[:N], z[N:2 * N]])
    feet = np.column_stack([z[2 * N:2 * N + m], z[2 * N + m:]])
    com = np.asarray(com, float)
    zmp = p["Pzs"] @ com + p["Pzu"] @ u
    pos = p["Pps"] @ com + p["Ppu"] @ u
    return Plan(u=u, feet=feet, thetas=qp.thetas, zmp=zmp, com=pos, z=np.asarray(z))


class InfeasibleQP(RuntimeError):
    """The walking QP has no solution (the solver reported none)."""


def solve(qp: QP, solver: str = SOLVER) -> np.ndarray:
    """Solve ``qp`` with ``qpsolvers`` (default DAQP); raises :class:`InfeasibleQP`."""
    # the Hessian is cached read-only per step phase and DAQP wants a writable buffer
    z = qpsolvers.solve_qp(qp.H.copy(), qp.g, qp.G, qp.h, solver=solver)
    if z is None:
        raise InfeasibleQP(f"walking QP: {solver} found no solution")
    return z


def plan(params: WPGParams, com, support: Support, v_ref, thetas, solver: str = SOLVER) -> Plan:
    """Build and solve eq 10 (:func:`build_qp`, :func:`solve`)."""
    qp = build_qp(params, com, support, v_ref, thetas)
    return unpack(params, qp, solve(qp, solver), com)


def zmp_margin(params: WPGParams, plan_: Plan, support: Support) -> np.ndarray:
    """Per sample, the smallest slack of the ZMP to its rectangle (m; >= 0 means inside)."""
    Sc, S = selection(support.remaining, params.step_samples, params.N)
    out = np.empty(params.N)
    for i in range(params.N):
        s = 0 if Sc[i] else int(np.argmax(S[i])) + 1
        if s == 0:
            centre, th, half = np.asarray(support.centre), support.theta, np.asarray(support.half)
        else:
            centre, th, half = plan_.feet[s - 1], plan_.thetas[s - 1], np.asarray(params.foot_half)
        local = rot(th).T @ (plan_.zmp[i] - centre)
        out[i] = float(np.min(half - np.abs(local)))
    return out
