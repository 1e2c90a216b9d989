"""The cart-table model (eq 8) and Kajita's preview control pinned: the prediction matrices
against their closed forms (Wieber 2006), the model's stepping and validation, the augmented
system of the preview servo written out, and the servo loop against a literal one."""

from __future__ import annotations

import numpy as np
import pytest

from repro.humanoid import cart_table as CT
from repro.humanoid.cart_table import CartTable
from repro.humanoid.preview import (
    augmented,
    footstep_zmp_reference,
    preview_gains,
    riccati_iteration,
    track,
)


def test_matrices_by_hand():
    m = CartTable(0.2, 0.5, g=10.0)
    np.testing.assert_allclose(m.A, [[1, 0.2, 0.02], [0, 1, 0.2], [0, 0, 1]])
    np.testing.assert_allclose(m.B, [0.008 / 6, 0.02, 0.2])
    np.testing.assert_allclose(m.c, [1.0, 0.0, -0.05])
    assert CartTable(0.1, 0.26).g == CT.G == 9.81 and CT.PRINTED_A33 == "T"


@pytest.mark.parametrize("kw, match", [({"T": 0.0, "h": 0.3}, "^T: sampling period"),
                                       ({"T": -0.1, "h": 0.3}, "^T:"),
                                       ({"T": 0.1, "h": 0.0}, "^h: CoM height"),
                                       ({"T": 0.1, "h": 0.3, "g": 0.0}, "^g: gravity"),
                                       ({"T": float("nan"), "h": 0.3}, "^T:")])
def test_bad_parameters(kw, match, refuses):
    refuses(lambda: CartTable(**kw), ValueError, match)


def test_step_and_zmp_for_one_and_several_axes():
    m = CartTable(0.1, 0.26)
    x = np.array([[0.1, 0.2], [0.3, -0.4], [0.5, 0.6]])  # (3, 2): two axes
    u = np.array([1.0, -1.0])
    np.testing.assert_allclose(m.step(x, u), m.A @ x + np.outer(m.B, u))
    np.testing.assert_allclose(m.step(x[:, 0], 1.0), m.A @ x[:, 0] + m.B)
    np.testing.assert_allclose(m.zmp(x), x[0] - 0.26 / 9.81 * x[2])
    assert m.zmp([1.0, 5.0, 0.0]) == pytest.approx(1.0)


def test_simulate_is_the_iterated_step():
    m = CartTable(0.1, 0.26)
    x0, u = np.array([0.1, -0.2, 0.3]), np.array([0.5, -1.0, 2.0, 0.0])
    out = m.simulate(x0, u)
    x = x0.copy()
    for k, uk in enumerate(u):
        x = m.A @ x + m.B * uk
        np.testing.assert_allclose(out[k], x, atol=1e-15)
    assert out.shape == (4, 3)
    np.testing.assert_array_equal(x0, [0.1, -0.2, 0.3])  # not modified
    assert m.simulate(x0, []).shape == (0, 3)
    with pytest.raises(ValueError, match=r"^x0: expected a state of shape \(3,\), got \(2,\)"):
        m.simulate([0.0, 1.0], u)


@pytest.mark.parametrize("N", [1, 2, 5, 16])
def test_prediction_matrices_equal_their_closed_forms(N):
    """Wieber (2006): row i (sample k+i+1), column j <= i."""
    T, h, g = 0.1, 0.26, 9.81
    p = CartTable(T, h).prediction(N)
    Pps, Pvs, Pzs = (np.zeros((N, 3)) for _ in range(3))
    Ppu, Pvu, Pzu = (np.zeros((N, N)) for _ in range(3))
    for i in range(N):
        t = (i + 1) * T
        Pps[i] = [1, t, t * t / 2]
        Pvs[i] = [0, 1, t]
        Pzs[i] = [1, t, t * t / 2 - h / g]
        for j in range(i + 1):
            n = i - j
            Ppu[i, j] = (1 + 3 * n + 3 * n * n) * T ** 3 / 6
            Pvu[i, j] = (1 + 2 * n) * T * T / 2
            Pzu[i, j] = (1 + 3 * n + 3 * n * n) * T ** 3 / 6 - T * h / g
    for name, want in (("Pps", Pps), ("Pvs", Pvs), ("Pzs", Pzs), ("Ppu", Ppu), ("Pvu", Pvu),
                       ("Pzu", Pzu)):
        np.testing.assert_allclose(p[name], want, atol=1e-14, err_msg=name)
    assert set(p) == {"Pps", "Ppu", "Pvs", "Pvu", "Pzs", "Pzu"}


@pytest.mark.parametrize("N", [0, -1, 2.5])
def test_prediction_refuses_a_bad_horizon(N, refuses):
    refuses(lambda: CartTable(0.1, 0.26).prediction(N), ValueError, "^N: horizon")


def test_prediction_accepts_a_whole_float():
    assert CartTable(0.1, 0.26).prediction(3.0)["Pzu"].shape == (3, 3)


# --------------------------------------------------------------------------- preview

def test_augmented_system_written_out():
    m = CartTable(0.05, 0.3)
    At, Bt, Qt = augmented(m, Qe=2.0, Qx=np.diag([1.0, 2.0, 3.0]))
    A, B, c = m.A, m.B, m.c
    want_A = np.zeros((4, 4))
    want_A[0, 0] = 1
    want_A[0, 1:] = c @ A
    want_A[1:, 1:] = A
    np.testing.assert_allclose(At, want_A)
    np.testing.assert_allclose(Bt.ravel(), [c @ B, *B])
    assert Bt.shape == (4, 1)
    np.testing.assert_allclose(Qt, np.diag([2.0, 1.0, 2.0, 3.0]))
    _, _, Q0 = augmented(m)
    np.testing.assert_allclose(Q0, np.diag([1.0, 0, 0, 0]))


@pytest.mark.parametrize("kw, match", [({"n_preview": 0}, "^n_preview:"),
                                       ({"n_preview": 1.5}, "^n_preview:"),
                                       ({"n_preview": 5, "Qe": 0.0}, "^Qe and R: must be > 0"),
                                       ({"n_preview": 5, "R": 0.0}, "^Qe and R"),
                                       ({"n_preview": 5, "R": -1.0}, "^Qe and R")])
def test_preview_gains_refuse_bad_arguments(kw, match, refuses):
    refuses(lambda: preview_gains(CartTable(0.01, 0.26), **kw), ValueError, match)


def test_preview_gains_written_out_from_the_riccati_solution():
    m = CartTable(0.02, 0.26)
    g = preview_gains(m, 6, Qe=1.0, R=1e-4)
    At, Bt, Qt = augmented(m, 1.0)
    P = g.P
    s = 1e-4 + float((Bt.T @ P @ Bt).item())
    K = (Bt.T @ P @ At).ravel() / s
    assert g.Gi == pytest.approx(K[0]) and np.allclose(g.Gx, K[1:])
    Ac = At - Bt @ K[None]
    X = -Ac.T @ P @ np.array([1.0, 0, 0, 0])
    want = [-K[0]]
    for _ in range(1, 6):
        want.append(float(Bt.ravel() @ X) / s)
        X = Ac.T @ X
    np.testing.assert_allclose(g.Gp, want, rtol=1e-12)
    # P solves the discrete algebraic Riccati equation
    res = At.T @ P @ At - (At.T @ P @ Bt) @ (Bt.T @ P @ At) / s + Qt - P
    assert np.max(np.abs(res)) < 1e-8 * np.max(np.abs(P))
    assert len(preview_gains(m, 1).Gp) == 1


def test_riccati_iteration_converges_to_the_solver_and_reports_failure():
    m = CartTable(0.02, 0.26)
    np.testing.assert_allclose(riccati_iteration(m, R=1e-4), preview_gains(m, 3, R=1e-4).P,
                               rtol=1e-6)
    with pytest.raises(RuntimeError, match="no convergence"):
        riccati_iteration(m, max_iter=2)


def _track_literal(m, gains, p_ref, x0):
    NL = len(gains.Gp)
    x = np.array(x0, float)
    integral, zmp, xs, us = 0.0, [], [], []
    for k in range(len(p_ref)):
        p = m.c @ x
        integral += p - p_ref[k]
        future = [p_ref[min(k + j, len(p_ref) - 1)] for j in range(1, NL + 1)]
        u = -gains.Gi * integral - gains.Gx @ x - sum(gp * r for gp, r in zip(gains.Gp, future,
                                                                           strict=True))
        xs.append(x.copy())
        zmp.append(p)
        us.append(u)
        x = m.A @ x + m.B * u
    return np.array(xs), np.array(zmp), np.array(us)


def test_track_equals_the_literal_servo_loop():
    m = CartTable(0.02, 0.26)
    g = preview_gains(m, 40, R=1e-5)
    ref = np.concatenate([np.zeros(20), np.full(30, 0.05), np.full(10, -0.02)])
    x0 = np.array([0.01, 0.0, 0.1])
    out = track(m, g, ref, x0)
    xs, zmp, us = _track_literal(m, g, ref, x0)
    np.testing.assert_allclose(out["x"], xs, atol=1e-12)
    np.testing.assert_allclose(out["zmp"], zmp, atol=1e-12)
    np.testing.assert_allclose(out["u"], us, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(x0, [0.01, 0.0, 0.1])
    d = track(m, g, ref)  # from rest at the origin
    np.testing.assert_allclose(d["x"], _track_literal(m, g, ref, np.zeros(3))[0], atol=1e-12)


def test_track_refuses_a_bad_reference(refuses):
    m = CartTable(0.02, 0.26)
    g = preview_gains(m, 5)
    refuses(lambda: track(m, g, []), ValueError, "^p_ref: expected a 1-D reference")
    refuses(lambda: track(m, g, np.zeros((3, 2))), ValueError, "^p_ref:")
    assert track(m, g, [0.1])["zmp"].shape == (1,)


def test_footstep_zmp_reference():
    ref = footstep_zmp_reference([(0, 0.05), (0.1, -0.05)], 3)
    np.testing.assert_array_equal(ref, [[0, 0.05]] * 3 + [[0.1, -0.05]] * 3)
    ref = footstep_zmp_reference([(0, 0.05), (0.1, -0.05)], 2, n_final=2)
    np.testing.assert_array_equal(ref, [[0, 0.05]] * 2 + [[0.1, -0.05]] * 4)
    assert footstep_zmp_reference([0.0, 1.0], 1).shape == (1, 2)
