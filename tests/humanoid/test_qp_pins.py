"""The WPG's QP pinned (eq 10): the horizon's split into steps (S_c, S), the cost against its
literal sum of squares, every constraint row against a per-sample re-implementation (ZMP in
the rectangle of the foot it stands on, each foot in the previous one's frame with the
lateral side alternating), the unpacking of a solution and the ZMP margin."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid import qp as Q
from repro.humanoid.qp import (
    InfeasibleQP,
    Support,
    WPGParams,
    build_qp,
    plan,
    rot,
    selection,
    solve,
    unpack,
    zmp_margin,
)

P = WPGParams()


def _steps_literal(remaining, step_samples, N):
    return [0 if k < remaining else 1 + (k - remaining) // step_samples for k in range(N)]


# --------------------------------------------------------------------------- parameters

def test_defaults_are_herdt_and_nao_sized():
    assert (P.T, P.N, P.step_samples, P.h, P.alpha, P.beta, P.gamma) == (
        0.1, 16, 8, 0.26, 1e-6, 1.0, 1e-3)
    assert (P.foot_half, P.step_x, P.step_y, P.max_turn) == ((0.04, 0.025), (-0.04, 0.08),
                                                             (0.08, 0.16), 0.3)
    assert P.model.T == 0.1 and P.model.h == 0.26
    assert P.pred["Pzu"].shape == (16, 16) and P.pred is P.pred  # cached
    assert Q.SOLVER == "daqp"


@pytest.mark.parametrize("kw, match", [
    ({"N": 1}, "^N: horizon"), ({"N": 2.5}, "^N: horizon"), ({"N": 0}, "^N: horizon"),
    ({"step_samples": 0}, "^step_samples:"), ({"step_samples": 1.5}, "^step_samples:"),
    ({"alpha": 0.0}, "alpha, gamma must be > 0"), ({"gamma": 0.0}, "alpha, gamma"),
    ({"beta": -1e-9}, "beta >= 0"), ({"foot_half": (0.0, 0.02)}, "^foot_half:"),
    ({"foot_half": (0.04, 0.0)}, "^foot_half:"), ({"foot_half": (0.04, -0.01)}, "^foot_half"),
])
def test_bad_parameters_are_one_error(kw, match, refuses):
    refuses(lambda: WPGParams(**kw), ValueError, match)


def test_edge_parameters_are_accepted():
    WPGParams(N=2, step_samples=1, beta=0.0)


def test_rot():
    np.testing.assert_allclose(rot(math.pi / 2), [[0, -1], [1, 0]], atol=1e-16)
    np.testing.assert_allclose(rot(0.3) @ [1.0, 0.0], [math.cos(0.3), math.sin(0.3)])


# --------------------------------------------------------------------------- selection

@pytest.mark.parametrize("remaining, want_m, first_step_samples", [
    (3, 2, [3, 4, 5, 6, 7, 8, 9, 10]), (8, 1, list(range(8, 16))), (1, 2, list(range(1, 9))),
])
def test_selection_by_hand(remaining, want_m, first_step_samples):
    Sc, S = selection(remaining, 8, 16)
    assert Sc.tolist() == [1.0] * remaining + [0.0] * (16 - remaining)
    assert S.shape == (16, want_m)
    assert np.flatnonzero(S[:, 0]).tolist() == first_step_samples
    np.testing.assert_array_equal(Sc + S.sum(axis=1), 1.0)  # each sample on one foot


def test_selection_of_a_horizon_within_the_current_step():
    Sc, S = selection(5, 8, 4)
    assert Sc.tolist() == [1.0] * 4 and S.shape == (4, 0)


@settings(max_examples=200, deadline=None)
@given(k=st.integers(1, 9), n=st.integers(1, 30), r=st.integers(1, 9))
def test_selection_equals_the_literal_split(k, n, r):
    r = min(r, k)
    Sc, S = selection(r, k, n)
    steps = _steps_literal(r, k, n)
    assert S.shape == (n, max(steps))
    for i, s in enumerate(steps):
        assert Sc[i] == (s == 0)
        assert S[i].tolist() == [1.0 if j == s - 1 else 0.0 for j in range(S.shape[1])]


@pytest.mark.parametrize("remaining", [0, 9, -1])
def test_selection_refuses_a_phase_outside_the_step(remaining, refuses):
    refuses(lambda: selection(remaining, 8, 16), ValueError, r"^remaining: must be in 1\.\.8")


# --------------------------------------------------------------------------- the cost

def _state(remaining=5, theta=0.1, side=1, foot=(0.0, 0.05), centre=None, half=None):
    com = np.array([[0.01, 0.04], [0.05, -0.02], [0.3, 0.1]])
    sup = Support(foot=np.array(foot), theta=theta, side=side, remaining=remaining,
                  centre=np.array(foot if centre is None else centre),
                  half=np.asarray(P.foot_half if half is None else half, float))
    return com, sup


def _cost_literal(params, com, sup, v_ref, z):
    """Eq 10 as a sum over the horizon, with the predictions iterated sample by sample."""
    N = params.N
    steps = _steps_literal(sup.remaining, params.step_samples, N)
    m = max(steps)
    u = np.column_stack([z[:N], z[N:2 * N]])
    feet = np.column_stack([z[2 * N:2 * N + m], z[2 * N + m:2 * N + 2 * m]])
    A, B, c = params.model.A, params.model.B, params.model.c
    x = np.array(com, float)
    cost = 0.0
    for i in range(N):
        x = A @ x + np.outer(B, u[i])
        ref = np.asarray(sup.foot, float) if steps[i] == 0 else feet[steps[i] - 1]
        cost += params.alpha / 2 * float(u[i] @ u[i])
        cost += params.beta / 2 * float(np.sum((x[1] - v_ref) ** 2))
        cost += params.gamma / 2 * float(np.sum((c @ x - ref) ** 2))
    return cost


@pytest.mark.parametrize("remaining", [1, 3, 8])
def test_cost_equals_the_literal_sum_of_eq_10(remaining):
    rng = np.random.default_rng(remaining)
    com, sup = _state(remaining)
    v_ref = np.array([0.08, -0.03])
    qp = build_qp(P, com, sup, v_ref, [0.2, 0.3, 0.4])
    for _ in range(3):
        z = rng.normal(size=len(qp.g))
        lsq = 0.5 * float(np.sum((qp.M @ z - qp.d) ** 2))
        quad = 0.5 * z @ qp.H @ z + qp.g @ z + 0.5 * qp.d @ qp.d
        want = _cost_literal(P, com, sup, v_ref, z)
        assert lsq == pytest.approx(want, rel=1e-10)
        assert quad == pytest.approx(want, rel=1e-8)
    np.testing.assert_allclose(qp.H, qp.M.T @ qp.M)
    np.testing.assert_allclose(qp.g, -qp.M.T @ qp.d)


def test_cost_weights_enter_squared_under_the_root():
    p = WPGParams(alpha=2.0, beta=3.0, gamma=5.0)
    com, sup = _state()
    z = np.random.default_rng(0).normal(size=2 * 16 + 4)
    qp = build_qp(p, com, sup, [0.1, 0.0], [0.0, 0.0, 0.0])
    assert 0.5 * np.sum((qp.M @ z - qp.d) ** 2) == pytest.approx(
        _cost_literal(p, com, sup, np.array([0.1, 0.0]), z), rel=1e-10)


def test_the_least_squares_matrix_is_cached_read_only_per_phase():
    M1, H1 = Q._least_squares_matrix(P, 3)
    M2, _ = Q._least_squares_matrix(P, 3)
    assert M1 is M2 and not M1.flags.writeable and not H1.flags.writeable
    assert Q._least_squares_matrix(P, 4)[0] is not M1


def test_qp_fields():
    com, sup = _state(3)
    qp = build_qp(P, com, sup, [0.1, 0.0], [0.2, 0.3, 0.4, 0.5])
    assert qp.m == 2 and qp.thetas.tolist() == [0.2, 0.3]  # extra angles ignored
    assert qp.sample_step.tolist() == _steps_literal(3, 8, 16)
    assert qp.H.shape == (36, 36) and qp.G.shape[1] == 36 and len(qp.h) == len(qp.G)
    qp1 = build_qp(P, com, _state(8)[1], [0.1, 0.0], 0.25)  # one foot: a scalar angle is fine
    assert qp1.m == 1 and qp1.thetas.tolist() == [0.25]


@pytest.mark.parametrize("com, v_ref, thetas, match", [
    (np.zeros((2, 3)), [0, 0], [0, 0], r"^com: expected a \(3, 2\) CoM state, got shape"),
    (np.zeros((3, 2)), [0, 0, 0], [0, 0], "^v_ref: expected 2 finite velocities"),
    (np.zeros((3, 2)), [np.inf, 0], [0, 0], "^v_ref: expected 2 finite"),
    (np.zeros((3, 2)), [0, np.nan], [0, 0], "^v_ref: expected 2 finite"),
    (np.zeros((3, 2)), [0, 0], [0.1], "^thetas: 2 future feet in the horizon, got 1 angles"),
])
def test_build_qp_refuses_bad_input(com, v_ref, thetas, match, refuses):
    _, sup = _state(3)
    refuses(lambda: build_qp(P, com, sup, v_ref, thetas), ValueError, match)


# --------------------------------------------------------------------------- the constraints

def _slacks_literal(params, com, sup, thetas, z):
    """h - G z, row by row in build_qp's order, from the geometry of the feet."""
    N = params.N
    steps = _steps_literal(sup.remaining, params.step_samples, N)
    m = max(steps)
    u = np.column_stack([z[:N], z[N:2 * N]])
    feet = np.column_stack([z[2 * N:2 * N + m], z[2 * N + m:2 * N + 2 * m]])
    A, B, c = params.model.A, params.model.B, params.model.c
    x = np.array(com, float)
    zmp = []
    for i in range(N):
        x = A @ x + np.outer(B, u[i])
        zmp.append(c @ x)
    rows = {(k, sgn): [] for k in (0, 1) for sgn in (1, -1)}
    for i in range(N):
        s = steps[i]
        if s == 0:
            centre, th, half = np.asarray(sup.centre), sup.theta, np.asarray(sup.half)
        else:
            centre, th, half = feet[s - 1], thetas[s - 1], np.asarray(params.foot_half)
        local = rot(th).T @ (zmp[i] - centre)  # the ZMP in the foot's frame
        for k in (0, 1):
            rows[(k, 1)].append(half[k] - local[k])  # local <= half
            rows[(k, -1)].append(half[k] + local[k])  # -local <= half
    out = rows[(0, 1)] + rows[(0, -1)] + rows[(1, 1)] + rows[(1, -1)]
    prev_foot, prev_th = np.asarray(sup.foot, float), sup.theta
    for s in range(1, m + 1):
        rel = rot(prev_th).T @ (feet[s - 1] - prev_foot)  # new foot in the previous frame
        goes_left = (sup.side == -1) if s % 2 == 1 else (sup.side == 1)
        lo_y, hi_y = params.step_y if goes_left else (-params.step_y[1], -params.step_y[0])
        out += [params.step_x[1] - rel[0], rel[0] - params.step_x[0],
                hi_y - rel[1], rel[1] - lo_y]
        prev_foot, prev_th = feet[s - 1], thetas[s - 1]
    return np.array(out)


@pytest.mark.parametrize("remaining, side, theta", [(5, 1, 0.1), (1, -1, -0.3), (8, 1, 0.0),
                                                    (2, -1, 2.0)])
def test_every_constraint_row_equals_the_foot_geometry(remaining, side, theta):
    rng = np.random.default_rng(remaining)
    com, sup = _state(remaining, theta=theta, side=side, foot=(0.3, -0.2),
                      centre=(0.31, -0.15), half=(0.05, 0.07))
    thetas = [theta + 0.2, theta - 0.1, 9.0]
    qp = build_qp(P, com, sup, [0.1, 0.0], thetas)
    for _ in range(3):
        z = rng.normal(scale=0.2, size=len(qp.g))
        np.testing.assert_allclose(qp.h - qp.G @ z, _slacks_literal(P, com, sup, thetas, z),
                                   atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(rem=st.integers(1, 8), side=st.sampled_from([1, -1]), th=st.floats(-3, 3),
       d1=st.floats(-0.3, 0.3), d2=st.floats(-0.3, 0.3), seed=st.integers(0, 1000))
def test_constraints_equal_the_foot_geometry_for_any_phase_and_turn(rem, side, th, d1, d2,
                                                                    seed):
    com, sup = _state(rem, theta=th, side=side)
    thetas = [th + d1, th + d1 + d2, th]
    qp = build_qp(P, com, sup, [0.05, 0.02], thetas)
    z = np.random.default_rng(seed).normal(scale=0.1, size=len(qp.g))
    np.testing.assert_allclose(qp.h - qp.G @ z, _slacks_literal(P, com, sup, thetas, z),
                               atol=1e-12)


def test_footstep_boxes_by_hand():
    """From the left foot (side +1) at the origin facing +x, the first new foot goes to the
    right: x in [-0.04, 0.08], y in [-0.16, -0.08]; the second back to the left of it."""
    com, sup = _state(8, theta=0.0, side=1, foot=(0.0, 0.0))
    qp = build_qp(P, np.zeros((3, 2)), sup, [0.0, 0.0], [0.0, 0.0])
    N = 16

    def feasible(f1):
        z = np.zeros(len(qp.g))
        z[2 * N], z[2 * N + 1] = f1  # m = 1: X_f then Y_f
        return np.all((qp.h - qp.G @ z)[-4:] >= -1e-12)

    assert qp.m == 1
    for f1, ok in (((0.0, -0.1), True), ((0.08, -0.16), True), ((-0.04, -0.08), True),
                   ((0.081, -0.1), False), ((-0.041, -0.1), False), ((0.0, -0.07), False),
                   ((0.0, -0.17), False), ((0.0, 0.1), False)):
        assert feasible(f1) == ok, f1


# --------------------------------------------------------------------------- solutions

def test_unpack_by_hand():
    com, sup = _state(3)
    qp = build_qp(P, com, sup, [0.1, 0.0], [0.2, 0.3])
    z = np.arange(len(qp.g), dtype=float) / 100
    pl = unpack(P, qp, z, com)
    np.testing.assert_array_equal(pl.u[:, 0], z[:16])
    np.testing.assert_array_equal(pl.u[:, 1], z[16:32])
    np.testing.assert_array_equal(pl.feet, [[z[32], z[34]], [z[33], z[35]]])
    np.testing.assert_array_equal(pl.thetas, [0.2, 0.3])
    x, zmp, pos = np.array(com), [], []
    for i in range(16):
        x = P.model.A @ x + np.outer(P.model.B, pl.u[i])
        zmp.append(P.model.c @ x)
        pos.append(x[0])
    np.testing.assert_allclose(pl.zmp, zmp, atol=1e-12)
    np.testing.assert_allclose(pl.com, pos, atol=1e-12)
    np.testing.assert_array_equal(pl.z, z)


def test_plan_is_build_then_solve_then_unpack():
    com, sup = _state(4)
    pl = plan(P, com, sup, [0.1, 0.02], [0.1, 0.2])
    qp = build_qp(P, com, sup, [0.1, 0.02], [0.1, 0.2])
    np.testing.assert_allclose(pl.z, solve(qp), atol=1e-12)
    assert np.all(qp.G @ pl.z <= qp.h + 1e-9)
    np.testing.assert_allclose(zmp_margin(P, pl, sup), _margin_literal(pl, sup), atol=1e-12)


def test_an_infeasible_qp_is_one_error():
    com, sup = _state(4)
    qp = build_qp(P, com, sup, [0.1, 0.0], [0.1, 0.2])
    bad = Q.QP(H=qp.H, g=qp.g, G=np.vstack([qp.G[:1], -qp.G[:1]]), h=np.array([-1.0, -1.0]),
               M=qp.M, d=qp.d, m=qp.m, sample_step=qp.sample_step, thetas=qp.thetas)
    with pytest.raises(InfeasibleQP, match="^walking QP: daqp found no solution$"):
        solve(bad)
    assert issubclass(InfeasibleQP, RuntimeError)


def test_solve_does_not_write_into_the_cached_hessian():
    com, sup = _state(6)
    qp = build_qp(P, com, sup, [0.1, 0.0], [0.1, 0.2])
    before = qp.H.copy()
    solve(qp)
    np.testing.assert_array_equal(qp.H, before)


def _margin_literal(pl, sup):
    steps = _steps_literal(sup.remaining, P.step_samples, P.N)
    out = []
    for i, s in enumerate(steps):
        if s == 0:
            centre, th, half = np.asarray(sup.centre), sup.theta, np.asarray(sup.half)
        else:
            centre, th, half = pl.feet[s - 1], pl.thetas[s - 1], np.asarray(P.foot_half)
        local = rot(th).T @ (pl.zmp[i] - centre)
        out.append(min(half[0] - abs(local[0]), half[1] - abs(local[1])))
    return out


def test_zmp_margin_by_hand():
    """ZMP at the foot centre: the margin is the smaller half-size; 1 cm off along the foot's
    own x axis (rotated 90 deg in the world): 4 - 1 = 3 cm vs 2.5 cm; off by 3 cm: 1 cm."""
    sup = Support(foot=np.zeros(2), theta=math.pi / 2, side=1, remaining=16 // 2,
                  centre=np.array([1.0, 1.0]), half=np.array([0.04, 0.025]))
    zmp = np.tile([1.0, 1.0], (16, 1))
    zmp[1] = (1.0, 1.01)  # +1 cm along the foot's x (world +y)
    zmp[2] = (1.0, 1.03)
    zmp[3] = (0.97, 1.0)  # 3 cm along the foot's -y: 2.5 - 3 = -0.5 cm (outside)
    feet = np.array([[2.0, 2.0]])
    zmp[8:] = (2.0, 2.0)
    zmp[9] = (2.01, 2.0)
    pl = Q.Plan(u=np.zeros((16, 2)), feet=feet, thetas=np.array([0.0]), zmp=zmp,
                com=np.zeros((16, 2)), z=np.zeros(1))
    got = zmp_margin(P, pl, sup)
    np.testing.assert_allclose(got[[0, 1, 2, 3, 8, 9]], [0.025, 0.025, 0.01, -0.005, 0.025,
                                                         0.025], atol=1e-12)
    np.testing.assert_allclose(got, _margin_literal(pl, sup), atol=1e-12)
