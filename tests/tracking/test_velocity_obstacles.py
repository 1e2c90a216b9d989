"""T-A2: the velocity chosen from RAV = RV \\ CV never collides (brute-force check)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.tracking.velocity_obstacles import (
    VOParams,
    choose_velocity,
    colliding_velocities,
    guide_goal_velocity,
    reachable_velocities,
)

P = VOParams()


def brute_collides(v, x0, pts, vel, radius, horizon, n=2001):
    t = np.linspace(0, horizon, n)
    robot = x0[None, :] + t[:, None] * v[None, :]  # (n,2)
    obs = pts[None, :, :] + t[:, None, None] * vel[None, :, :]  # (n,P,2)
    d = np.linalg.norm(obs - robot[:, None, :], axis=2)
    return bool((d < radius - 1e-6).any())


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_chosen_velocity_never_collides(seed):
    rng = np.random.default_rng(seed)
    k = rng.integers(1, 6)
    centres = rng.uniform(-3, 3, (k, 2))
    pts = np.repeat(centres, 4, axis=0) + rng.normal(0, 0.1, (4 * k, 2))
    vel = np.repeat(rng.uniform(-1, 1, (k, 2)), 4, axis=0)
    x0 = np.zeros(2)
    vc = rng.uniform(-0.5, 0.5, 2)
    vg = rng.uniform(-1, 1, 2)
    v, info = choose_velocity(vc, vg, x0, pts, vel, P)
    if info["rav_empty"]:
        # every reachable velocity collides; check that claim by brute force on a few
        for w in info["rv"][:: max(1, len(info["rv"]) // 10)]:
            assert colliding_velocities(w[None], x0, pts, vel, P.robot_radius, P.horizon)[0]
        return
    assert not brute_collides(v, x0, pts, vel, P.robot_radius, P.horizon)
    # and it is the reachable non-colliding velocity closest to v_g
    rav = info["rv"][~info["cv"]]
    assert np.linalg.norm(v - vg) <= np.linalg.norm(rav - vg, axis=1).min() + 1e-12


def test_cv_agrees_with_brute_force():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 2, (6, 2))
    vel = rng.uniform(-1, 1, (6, 2))
    cand = rng.uniform(-1, 1, (50, 2))
    cv = colliding_velocities(cand, np.zeros(2), pts, vel, 0.45, 2.0)
    for c, flag in zip(cand, cv, strict=True):
        bf = brute_collides(c, np.zeros(2), pts, vel, 0.45, 2.0, n=20001)
        bf_loose = brute_collides(c, np.zeros(2), pts, vel, 0.45 + 1e-3, 2.0, n=20001)
        assert flag == bf or flag == bf_loose  # equal up to grid resolution


def test_reachable_set_limits():
    vc = np.array([0.9, 0.0])
    rv = reachable_velocities(vc, P)
    assert np.all(np.linalg.norm(rv, axis=1) <= P.v_max + 1e-12)
    assert np.all(np.linalg.norm(rv - vc, axis=1) <= P.a_max * P.dt + 1e-9)


def test_free_space_follows_guide_goal():
    vg = guide_goal_velocity([2.0, 0.0], [0.5, 0.0], [0.0, 0.0], [-1.0, 0.0], P)
    # target is 1 m behind the guide at x=1: v_g = 0.5 + 0.8*1
    assert np.allclose(vg, [min(1.3, P.v_max), 0.0])
    v, info = choose_velocity([0.5, 0.0], vg, [0, 0], np.zeros((0, 2)), np.zeros((0, 2)), P)
    assert not info["cv"].any()
    assert np.linalg.norm(v - vg) <= P.a_max * P.dt


def test_blocked_everywhere_brakes():
    ang = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    ring = 0.3 * np.column_stack([np.cos(ang), np.sin(ang)])  # inside the robot radius
    v, info = choose_velocity([0.3, 0.0], [1.0, 0.0], [0, 0], ring, np.zeros_like(ring), P)
    assert info["rav_empty"]
    assert np.linalg.norm(v) <= 0.3


def test_without_velocity_obstacles_the_choice_is_the_reachable_velocity_nearest_v_g():
    """The negative control of T-A2: ``avoid=False`` ignores CV, so it drives into an obstacle
    the velocity-obstacle controller avoids."""
    from dataclasses import replace

    pts = np.array([[1.0, 0.0], [1.0, 0.1], [1.0, -0.1]])  # a person 1 m ahead
    vel = np.zeros_like(pts)
    vc, vg = np.array([0.6, 0.0]), np.array([1.0, 0.0])
    v_vo, info_vo = choose_velocity(vc, vg, np.zeros(2), pts, vel, P)
    v_no, info_no = choose_velocity(vc, vg, np.zeros(2), pts, vel, replace(P, avoid=False))
    rv = info_no["rv"]
    assert not info_no["cv"].any() and not info_no["rav_empty"]
    np.testing.assert_array_equal(v_no, rv[np.argmin(np.linalg.norm(rv - vg, axis=1))])
    assert brute_collides(v_no, np.zeros(2), pts, vel, P.robot_radius, P.horizon)
    assert not brute_collides(v_vo, np.zeros(2), pts, vel, P.robot_radius, P.horizon)
    assert info_vo["cv"].any()
