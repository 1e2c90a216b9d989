"""The walk pinned: SE(2) composition and inverse, the slip model (its draw order, the frame it
acts in, and the order "turn about the landing foot, then shift sideways"), the walker's
start, its future foot orientations, and the bookkeeping of one WPG sample and of a landing.

The WPG's QP is replaced by a scripted plan where only the walker's own bookkeeping is under
test, so every number below is worked by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid import walk as W
from repro.humanoid.qp import Plan, WPGParams
from repro.humanoid.walk import NO_SLIP, Slippage, Walker, compose, inverse

P = WPGParams()
poses = st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4))


def _rot(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


# --------------------------------------------------------------------------- SE(2)

def test_compose_by_hand():
    np.testing.assert_allclose(compose((1.0, 2.0, math.pi / 2), (1.0, 0.0, 0.1)),
                               (1.0, 3.0, math.pi / 2 + 0.1), atol=1e-15)
    np.testing.assert_allclose(compose((0.0, 0.0, 0.0), (1.0, -2.0, 0.5)), (1.0, -2.0, 0.5))
    np.testing.assert_allclose(compose((1.0, 0.0, math.pi), (1.0, 1.0, 0.0)), (0.0, -1.0, -math.pi),
                               atol=1e-15)  # pi wraps to -pi
    np.testing.assert_allclose(compose((0.0, 0.0, 3.0), (0.0, 0.0, 1.0)),
                               (0.0, 0.0, 4.0 - 2 * math.pi), atol=1e-15)  # angle wrapped


def test_compose_is_not_commutative():
    a, b = (1.0, 0.0, math.pi / 2), (1.0, 0.0, 0.0)
    np.testing.assert_allclose(compose(a, b), (1.0, 1.0, math.pi / 2), atol=1e-15)
    np.testing.assert_allclose(compose(b, a), (2.0, 0.0, math.pi / 2), atol=1e-15)


def test_inverse_by_hand():
    np.testing.assert_allclose(inverse((1.0, 0.0, math.pi / 2)), (0.0, 1.0, -math.pi / 2),
                               atol=1e-15)
    np.testing.assert_allclose(inverse((2.0, 3.0, 0.0)), (-2.0, -3.0, 0.0))
    assert inverse((0.0, 0.0, 3.0))[2] == -3.0  # not wrapped


@settings(max_examples=200, deadline=None)
@given(a=poses, b=poses, c=poses)
def test_se2_group_laws(a, b, c):
    ab_c = compose(compose(a, b), c)
    a_bc = compose(a, compose(b, c))
    np.testing.assert_allclose(ab_c[:2], a_bc[:2], atol=1e-9)
    assert _wrap(ab_c[2] - a_bc[2]) == pytest.approx(0.0, abs=1e-9)
    for e in (compose(a, inverse(a)), compose(inverse(a), a)):
        np.testing.assert_allclose(e[:2], 0.0, atol=1e-9)
        assert _wrap(e[2]) == pytest.approx(0.0, abs=1e-9)
    # the literal matrix product of homogeneous transforms
    def T(p):
        return np.array([[math.cos(p[2]), -math.sin(p[2]), p[0]],
                         [math.sin(p[2]), math.cos(p[2]), p[1]], [0, 0, 1]])
    M = T(a) @ T(b)
    got = compose(a, b)
    np.testing.assert_allclose(got[:2], M[:2, 2], atol=1e-9)
    assert _wrap(got[2] - math.atan2(M[1, 0], M[0, 0])) == pytest.approx(0.0, abs=1e-9)
    assert -math.pi <= got[2] < math.pi


# --------------------------------------------------------------------------- slippage

def test_slippage_defaults_and_validation():
    s = Slippage()
    assert (s.mu_theta, s.sigma_theta, s.mu_side, s.sigma_side) == pytest.approx(
        (math.radians(-1.0), math.radians(1.5), -0.003, 0.005))
    assert NO_SLIP == Slippage(0.0, 0.0, 0.0, 0.0)
    Slippage(sigma_theta=0.0, sigma_side=0.0)
    with pytest.raises(ValueError, match="standard deviations must be >= 0"):
        Slippage(sigma_theta=-1e-9)
    with pytest.raises(ValueError, match="standard deviations must be >= 0"):
        Slippage(sigma_side=-1e-9)


def test_slippage_draws_yaw_then_side_from_the_generator():
    s = Slippage(0.1, 0.2, -0.3, 0.4)
    got = s.sample(np.random.default_rng(7))
    rng = np.random.default_rng(7)
    want = (rng.normal(0.1, 0.2), rng.normal(-0.3, 0.4))
    assert got == want and all(type(g) is float for g in got)
    assert Slippage(0.25, 0.0, -0.5, 0.0).sample(np.random.default_rng(0)) == (0.25, -0.5)


# --------------------------------------------------------------------------- start

def test_start_stands_in_double_support_at_the_pose():
    w = Walker.start(P, (1.0, 2.0, math.pi / 2), NO_SLIP)
    np.testing.assert_array_equal(w.slip, (1.0, 2.0, math.pi / 2))
    np.testing.assert_array_equal(w.com, np.zeros((3, 2)))
    assert w.yaw == 0.0 and w.t == 0.0 and w.n_steps == 0 and w.last_plan is None
    s = w.support
    np.testing.assert_array_equal(s.foot, (0.0, 0.05))
    np.testing.assert_array_equal(s.centre, (0.0, 0.0))
    np.testing.assert_allclose(s.half, (0.04, 0.075))  # spans both feet: 0.05 + 0.025
    assert (s.theta, s.side, s.remaining) == (0.0, 1, 8)
    np.testing.assert_array_equal(w.other_foot, (0.0, -0.05, 0.0))
    (lx, ly, lth, lside), (rx, ry, rth, rside) = w.footprints
    assert (lx, ly, lth, lside) == pytest.approx((0.95, 2.0, math.pi / 2, 1))  # left of +y
    assert (rx, ry, rth, rside) == pytest.approx((1.05, 2.0, math.pi / 2, -1))
    assert w.slippage == NO_SLIP and Walker.start(P, (0, 0, 0)).slippage == NO_SLIP
    assert w.log == {"t": [], "com": [], "zmp": [], "camera": []}


def test_start_copies_the_pose():
    pose = np.array([1.0, 2.0, 0.3])
    w = Walker.start(P, pose)
    pose[0] = 9.0
    assert w.slip[0] == 1.0


def test_start_uses_the_parameters():
    p = WPGParams(step_samples=5, foot_half=(0.03, 0.02), N=12)
    w = Walker.start(p, (0, 0, 0))
    assert w.support.remaining == 5
    np.testing.assert_allclose(w.support.half, (0.03, 0.07))


def test_world_odometry_and_camera_poses():
    w = Walker.start(P, (1.0, 2.0, math.pi / 2), NO_SLIP)
    w.com = np.array([[0.3, -0.1], [9.0, 9.0], [9.0, 9.0]])
    w.yaw = 0.25
    np.testing.assert_allclose(w.world((0.3, -0.1)), (1.1, 2.3, math.pi / 2), atol=1e-15)
    np.testing.assert_allclose(w.world((0.3, -0.1), 0.25), (1.1, 2.3, math.pi / 2 + 0.25),
                               atol=1e-15)
    np.testing.assert_allclose(w.odometry_pose, (0.3, -0.1, 0.25))
    np.testing.assert_allclose(w.camera_pose, (1.1, 2.3, math.pi / 2 + 0.25), atol=1e-15)


# --------------------------------------------------------------------------- future feet

def _thetas_literal(p, yaw, support_theta, remaining, rate):
    n = 1 + (p.N - 1) // p.step_samples + 1
    out, prev = [], support_theta
    for s in range(n):
        target = yaw + rate * (remaining + s * p.step_samples) * p.T
        d = _wrap(target - prev)
        d = max(-p.max_turn, min(p.max_turn, d))
        prev = prev + d
        out.append(prev)
    return out


def _walker_at(yaw=0.0, support_theta=0.0, remaining=8, p=P):
    w = Walker.start(p, (0, 0, 0))
    w.yaw = yaw
    s = w.support
    w.support = W.Support(s.foot, support_theta, s.side, remaining, s.centre, s.half)
    return w


def test_future_thetas_by_hand():
    np.testing.assert_allclose(_walker_at().future_thetas(0.1), (0.08, 0.16, 0.24))
    np.testing.assert_allclose(_walker_at().future_thetas(1.0), (0.3, 0.6, 0.9))  # max turn
    np.testing.assert_allclose(_walker_at().future_thetas(-1.0), (-0.3, -0.6, -0.9))
    np.testing.assert_allclose(_walker_at(remaining=2).future_thetas(0.5), (0.1, 0.4, 0.7))
    np.testing.assert_allclose(_walker_at(yaw=0.2, support_theta=0.1).future_thetas(0.0),
                               (0.2, 0.2, 0.2))
    # the target wraps: from 3.0 to a yaw of -3.0 is a +0.28 rad turn, not -6
    np.testing.assert_allclose(_walker_at(yaw=-3.0, support_theta=3.0).future_thetas(0.0),
                               (3.0 + (2 * math.pi - 6.0),) * 3)
    p = WPGParams(N=16, step_samples=4)  # 1 + 15 // 4 + 1 = 5 feet
    assert len(_walker_at(remaining=4, p=p).future_thetas(0.0)) == 5


@settings(max_examples=150, deadline=None)
@given(yaw=st.floats(-4, 4), th=st.floats(-4, 4), rem=st.integers(1, 8),
       rate=st.floats(-1.5, 1.5), n=st.integers(2, 20), k=st.integers(1, 8))
def test_future_thetas_equal_the_literal_extrapolation(yaw, th, rem, rate, n, k):
    p = WPGParams(N=n, step_samples=k)
    rem = min(rem, k)
    got = _walker_at(yaw, th, rem, p).future_thetas(rate)
    np.testing.assert_allclose(got, _thetas_literal(p, yaw, th, rem, rate), atol=1e-9)
    steps = np.diff(np.concatenate([[th], got]))
    assert np.all(np.abs(steps) <= p.max_turn + 1e-12)


# --------------------------------------------------------------------------- one sample

def _scripted_plan(monkeypatch, u0=(1.0, -2.0), foot=(0.12, -0.07), theta=0.2):
    seen = []

    def fake(params, com, support, v_ref, thetas):
        seen.append(dict(com=np.array(com), support=support, v_ref=np.array(v_ref),
                         thetas=np.array(thetas)))
        u = np.zeros((params.N, 2))
        u[0] = u0
        return Plan(u=u, feet=np.array([foot, (9.0, 9.0)]), thetas=np.array([theta, 9.0]),
                    zmp=np.zeros((params.N, 2)), com=np.zeros((params.N, 2)), z=np.zeros(1))

    monkeypatch.setattr(W, "plan", fake)
    return seen


def test_a_sample_integrates_the_first_jerk_and_the_yaw(monkeypatch):
    seen = _scripted_plan(monkeypatch)
    w = Walker.start(P, (1.0, 2.0, math.pi / 2))
    w.com = np.array([[0.1, 0.2], [0.3, -0.1], [0.5, 0.0]])
    com0 = w.com.copy()
    landed = w.step(np.array([0.1, 0.0]), 0.4, None)
    assert landed is False
    T = 0.1
    A = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T ** 3 / 6, T * T / 2, T])
    np.testing.assert_allclose(w.com, A @ com0 + np.outer(B, [1.0, -2.0]), atol=1e-15)
    assert w.yaw == pytest.approx(0.04) and w.t == pytest.approx(0.1)
    assert w.support.remaining == 7 and w.n_steps == 0
    np.testing.assert_array_equal(w.support.foot, (0.0, 0.05))
    assert w.support.side == 1 and w.support.theta == 0.0
    np.testing.assert_allclose(w.support.half, (0.04, 0.075))
    call = seen[0]
    np.testing.assert_array_equal(call["com"], com0)
    np.testing.assert_array_equal(call["v_ref"], (0.1, 0.0))
    np.testing.assert_allclose(call["thetas"], _walker_at().future_thetas(0.4))
    assert call["support"].remaining == 8
    # the logs are in the world frame: odometry (x, y) -> (1 - y, 2 + x) for a slip of pi/2
    c = w.com
    zmp = c[0] - 0.26 / 9.81 * c[2]
    assert w.log["t"] == [pytest.approx(0.1)]
    np.testing.assert_allclose(w.log["com"][0], (1 - c[0, 1], 2 + c[0, 0]), atol=1e-15)
    np.testing.assert_allclose(w.log["zmp"][0], (1 - zmp[1], 2 + zmp[0]), atol=1e-15)
    np.testing.assert_allclose(w.log["camera"][0], (1 - c[0, 1], 2 + c[0, 0],
                                                    math.pi / 2 + 0.04), atol=1e-15)
    assert len(w.footprints) == 2 and w.last_plan is not None


def test_a_landing_puts_the_planned_foot_down_and_swaps_the_support(monkeypatch):
    _scripted_plan(monkeypatch, foot=(0.12, -0.07), theta=0.2)
    w = Walker.start(P, (0.0, 0.0, 0.0), Slippage(0.05, 0.0, 0.01, 0.0))
    results = [w.step(np.zeros(2), 0.0, None) for _ in range(8)]  # no rng: no slip
    assert results == [False] * 7 + [True]
    s = w.support
    np.testing.assert_array_equal(s.foot, (0.12, -0.07))
    np.testing.assert_array_equal(s.centre, (0.12, -0.07))
    np.testing.assert_allclose(s.half, P.foot_half)
    assert (s.theta, s.side, s.remaining) == (0.2, -1, 8)
    np.testing.assert_array_equal(w.other_foot, (0.0, 0.05, 0.0))  # the previous support
    assert w.n_steps == 1
    np.testing.assert_array_equal(w.slip, (0.0, 0.0, 0.0))
    assert w.footprints[-1] == pytest.approx((0.12, -0.07, 0.2, -1))
    assert len(w.footprints) == 3
    s.foot[0] = 5.0  # the support keeps its own copies of the plan's foot
    s.centre[1] = 7.0
    assert w.last_plan.feet[0, 0] == 0.12 and w.last_plan.feet[0, 1] == -0.07
    for _ in range(8):
        w.step(np.zeros(2), 0.0, None)
    assert w.support.side == 1 and w.n_steps == 2
    np.testing.assert_array_equal(w.other_foot, (5.0, -0.07, 0.2))


def test_a_landing_slips_by_turning_about_the_foot_then_shifting_sideways(monkeypatch):
    """slip 0, foot lands at (0.12, -0.07) with theta 0.2; d_theta = 0.05, d_side = 0.01:
    the robot turns 0.05 rad about the foot, then moves 0.01 m to the left of the foot's
    heading 0.25 rad (-sin, cos)."""
    _scripted_plan(monkeypatch, foot=(0.12, -0.07), theta=0.2)
    w = Walker.start(P, (0.0, 0.0, 0.0), Slippage(0.05, 0.0, 0.01, 0.0))
    for _ in range(7):
        w.step(np.zeros(2), 0.0, np.random.default_rng(0))
    np.testing.assert_array_equal(w.slip, (0.0, 0.0, 0.0))  # no slip before a landing
    w.step(np.zeros(2), 0.0, np.random.default_rng(0))
    cam_before = np.array([*w.com[0], w.yaw])  # where the camera was before the slip
    f = np.array([0.12, -0.07])
    pivot = f + _rot(0.05) @ (-f)
    shift = 0.01 * np.array([-math.sin(0.25), math.cos(0.25)])
    np.testing.assert_allclose(w.slip, (*(pivot + shift), 0.05), atol=1e-15)
    # the landing foot moved by the sideways shift only (it was the pivot)
    np.testing.assert_allclose(w.world(f)[:2], f + shift, atol=1e-15)
    # the camera turned by 0.05 rad about the foot, then shifted
    cam = w.camera_pose
    np.testing.assert_allclose(cam[:2], f + _rot(0.05) @ (cam_before[:2] - f) + shift,
                               atol=1e-15)
    assert cam[2] == pytest.approx(cam_before[2] + 0.05)
    assert w.footprints[-1] == pytest.approx((*(f + shift), 0.25, -1))


def test_slip_composes_with_an_earlier_slip_in_the_world_frame(monkeypatch):
    """With a slip of (1, 2, pi/2) already, the foot at odometry (0.12, -0.07) is at world
    (1.07, 2.12); the turn is about that point and the shift along the world heading
    pi/2 + 0.2 + 0.05 of the landed foot."""
    _scripted_plan(monkeypatch, foot=(0.12, -0.07), theta=0.2)
    w = Walker.start(P, (1.0, 2.0, math.pi / 2), Slippage(0.05, 0.0, 0.01, 0.0))
    for _ in range(8):
        w.step(np.zeros(2), 0.0, np.random.default_rng(0))
    wf = np.array([1.07, 2.12])
    h = math.pi / 2 + 0.25
    shift = 0.01 * np.array([-math.sin(h), math.cos(h)])
    s0 = np.array([1.0, 2.0])
    want_xy = wf + _rot(0.05) @ (s0 - wf) + shift
    np.testing.assert_allclose(w.slip, (*want_xy, math.pi / 2 + 0.05), atol=1e-14)
    np.testing.assert_allclose(w.world((0.12, -0.07))[:2], wf + shift, atol=1e-14)


def test_no_slip_without_a_generator_or_with_the_zero_model(monkeypatch):
    _scripted_plan(monkeypatch)
    for slippage, rng in ((Slippage(0.05, 0.0, 0.01, 0.0), None),
                          (NO_SLIP, np.random.default_rng(0)),
                          (Slippage(0.0, 0.0, 0.0, 0.0), np.random.default_rng(0))):
        w = Walker.start(P, (1.0, 2.0, 0.3), slippage)
        draws = np.random.default_rng(0).normal(size=1) if rng is not None else None
        for _ in range(8):
            w.step(np.zeros(2), 0.0, rng)
        np.testing.assert_array_equal(w.slip, (1.0, 2.0, 0.3))
        if rng is not None:  # the generator was not drawn from
            assert rng.normal() == draws[0]


def test_slip_draws_from_the_generator_once_per_landing(monkeypatch):
    _scripted_plan(monkeypatch)
    s = Slippage()
    w = Walker.start(P, (0.0, 0.0, 0.0), s)
    rng = np.random.default_rng(3)
    for _ in range(16):
        w.step(np.zeros(2), 0.0, rng)
    ref = np.random.default_rng(3)
    d1, d2 = s.sample(ref), s.sample(ref)
    assert w.n_steps == 2 and rng.normal() == ref.normal()
    assert w.slip[2] == pytest.approx(d1[0] + d2[0])


@settings(max_examples=40, deadline=None)
@given(pose=poses, alpha=st.floats(-3, 3), seed=st.integers(0, 1000))
def test_rotating_the_start_rotates_the_whole_walk(pose, alpha, seed):
    """The walk in the world is the odometry plan composed with the slip: starting from a
    pose rotated by alpha about the origin gives every logged pose rotated by alpha."""
    import repro.humanoid.walk as walk_mod

    orig = walk_mod.plan

    def fake(params, com, support, v_ref, thetas):
        u = np.zeros((params.N, 2))
        u[0] = (0.3, -0.2)
        return Plan(u=u, feet=np.array([(0.1, -0.06), (0.2, 0.06)]),
                    thetas=np.array([0.1, 0.2]), zmp=np.zeros((params.N, 2)),
                    com=np.zeros((params.N, 2)), z=np.zeros(1))

    walk_mod.plan = fake
    try:
        R = _rot(alpha)
        rp = (*(R @ pose[:2]), pose[2] + alpha)
        a, b = Walker.start(P, pose, Slippage()), Walker.start(P, rp, Slippage())
        for _ in range(9):
            a.step(np.zeros(2), 0.1, np.random.default_rng(seed))
            b.step(np.zeros(2), 0.1, np.random.default_rng(seed))
    finally:
        walk_mod.plan = orig
    for pa, pb in zip(a.log["camera"], b.log["camera"], strict=True):
        np.testing.assert_allclose(pb[:2], R @ pa[:2], atol=1e-9)
        assert _wrap(pb[2] - pa[2] - alpha) == pytest.approx(0.0, abs=1e-9)
    for fa, fb in zip(a.footprints, b.footprints, strict=True):
        np.testing.assert_allclose(fb[:2], R @ np.array(fa[:2]), atol=1e-9)
        assert fa[3] == fb[3]
