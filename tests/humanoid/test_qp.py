import numpy as np
import pytest
import qpsolvers
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid.qp import Support, WPGParams, build_qp, solve, unpack, zmp_margin
from repro.humanoid.walk import NO_SLIP, Walker

P = WPGParams()


def _state(remaining=5):
    com = np.array([[0.01, 0.04], [0.05, -0.02], [0.0, 0.0]])
    sup = Support(foot=np.array([0.0, 0.05]), theta=0.1, side=1, remaining=remaining,
                  centre=np.array([0.0, 0.05]), half=np.asarray(P.foot_half))
    return com, sup


def test_unconstrained_qp_is_least_squares():
    com, sup = _state()
    qp = build_qp(P, com, sup, [0.08, 0.02], [0.2, 0.3, 0.3])
    z_qp = qpsolvers.solve_qp(qp.H.copy(), qp.g, solver="daqp")
    z_ls = np.linalg.lstsq(qp.M, qp.d, rcond=None)[0]
    np.testing.assert_allclose(z_qp, z_ls, atol=1e-9, rtol=0)


def test_constrained_solution_satisfies_kkt_and_agrees_with_second_backend():
    com, sup = _state()
    qp = build_qp(P, com, sup, [0.1, 0.06], [0.3, 0.6, 0.6])
    prob = qpsolvers.Problem(qp.H.copy(), qp.g, qp.G, qp.h)
    sol = qpsolvers.solve_problem(prob, solver="daqp")
    z, lam = sol.x, sol.z
    assert np.all(qp.G @ z <= qp.h + 1e-9)
    assert np.all(lam >= -1e-9)
    np.testing.assert_allclose(qp.H @ z + qp.g + qp.G.T @ lam, 0, atol=1e-8)
    assert np.max(np.abs(lam * (qp.G @ z - qp.h))) < 1e-9
    z2 = qpsolvers.solve_qp(qp.H.copy(), qp.g, qp.G, qp.h, solver="clarabel")
    obj = lambda x: 0.5 * x @ qp.H @ x + qp.g @ x  # noqa: E731
    assert abs(obj(z) - obj(z2)) < 1e-7
    np.testing.assert_allclose(z[2 * P.N:], z2[2 * P.N:], atol=1e-4)


@settings(max_examples=40, deadline=None)
@given(vx=st.floats(-0.15, 0.2), vy=st.floats(-0.1, 0.1), rem=st.integers(1, 8),
       th=st.floats(-0.3, 0.3))
def test_zmp_inside_support_polygon(vx, vy, rem, th):
    com, sup = _state(rem)
    qp = build_qp(P, com, sup, [vx, vy], [th, th + 0.2, th + 0.4])
    plan = unpack(P, qp, solve(qp), com)
    assert zmp_margin(P, plan, sup).min() >= -1e-6  # DAQP primal feasibility tolerance


def test_walking_keeps_the_zmp_inside():
    w = Walker.start(P, (0, 0, 0), NO_SLIP)
    for k in range(40):
        sup = w.support
        w.step(np.array([0.1, 0.02]), 0.1 if k > 10 else 0.0, None)
        assert zmp_margin(P, w.last_plan, sup).min() >= -1e-6  # DAQP primal feasibility tolerance
    assert w.n_steps == 5
    assert 0.2 < w.com[0, 0] < 0.5  # walked forward at about 0.1 m/s


def test_bad_inputs():
    com, sup = _state()
    with pytest.raises(ValueError, match="v_ref"):
        build_qp(P, com, sup, [np.nan, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="thetas"):
        build_qp(P, com, sup, [0.1, 0], [])
