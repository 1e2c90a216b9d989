"""Velocity obstacles (Fiorini and Shiller, as used for the guide follower) pinned to their
definitions: RV, CV by the closest approach within the horizon, the guide goal velocity."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.tracking.velocity_obstacles import (
    VOParams,
    choose_velocity,
    colliding_velocities,
    guide_goal_velocity,
    reachable_velocities,
)


def test_reachable_velocities_are_the_grid_disc_plus_current_and_brake():
    p = VOParams(v_max=1.0, a_max=1.5, dt=0.2, n_grid=5)
    vc = np.array([0.5, 0.0])
    rv = reachable_velocities(vc, p)
    rad = 0.3
    s = np.linspace(-rad, rad, 5)
    grid = [(a, b) for a in s for b in s if a * a + b * b <= rad * rad + 1e-12]
    expected = {(round(a + 0.5, 12), round(b, 12)) for a, b in grid}
    expected |= {(0.5, 0.0), (0.2, 0.0)}  # current and the brake (speed 0.5 - 0.3)
    # speeds above v_max are scaled back onto the v_max circle
    fixed = set()
    for a, b in expected:
        n = math.hypot(a, b)
        fixed.add((round(a / n, 12), round(b / n, 12)) if n > 1.0 else (a, b))
    got = {(round(x, 12), round(y, 12)) for x, y in rv}
    assert got == fixed
    assert np.all(np.linalg.norm(rv, axis=1) <= 1.0 + 1e-12)
    # from rest the brake is zero; a slow robot can stop at once
    assert (0.0, 0.0) in {tuple(v) for v in reachable_velocities([0.0, 0.0], p)}
    slow = reachable_velocities([0.1, 0.0], p)
    assert np.min(np.linalg.norm(slow, axis=1)) == 0.0


def test_colliding_velocities_by_closest_approach_within_the_horizon():
    cand = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.0], [-1.0, 0.0]])
    pts, vel = np.array([[2.0, 0.0]]), np.zeros((1, 2))
    cv = colliding_velocities(cand, [0.0, 0.0], pts, vel, radius=0.5, horizon=2.0)
    # straight at the point (1 m/s reaches it at t = 2; 0.5 m/s gets to 1 m, 1.0 m away);
    # sideways passes 2 m from it; backwards never approaches
    assert cv.tolist() == [True, False, False, False]
    assert colliding_velocities(cand, [0.0, 0.0], pts, vel, 0.5, horizon=1.0).tolist() == [
        False, False, False, False]  # at t = 1 the robot is still 1 m away
    assert colliding_velocities(cand, [0.0, 0.0], pts, vel, 1.01, horizon=2.0).tolist() == [
        True, False, True, False]
    # a moving obstacle: relative velocity counts
    moving = colliding_velocities(cand, [0.0, 0.0], pts, [[-1.0, 0.0]], 0.5, horizon=1.2)
    assert moving.tolist() == [True, False, True, False]
    # exactly at the radius is not a collision (strict)
    edge = colliding_velocities([[0.0, 0.0]], [0.0, 0.0], [[0.5, 0.0]], [[0.0, 0.0]], 0.5, 1.0)
    assert edge.tolist() == [False]
    assert colliding_velocities(cand, [0, 0], np.zeros((0, 2)), np.zeros((0, 2)), 1, 1).tolist() \
        == [False] * 4


def test_guide_goal_velocity_formula():
    p = VOParams(v_max=10.0, gain=0.8)
    gv = np.array([0.0, 1.0])  # walking north: the guide's frame is rotated by 90 deg
    vg = guide_goal_velocity([5.0, 5.0], gv, [0.0, 0.0], (-0.6, -1.0), p)
    target = np.array([5.0, 5.0]) + np.array([1.0, -0.6])  # R(90) (-0.6, -1.0) = (1.0, -0.6)
    np.testing.assert_allclose(vg, gv + 0.8 * (target - [0.0, 0.0]), atol=1e-12)
    # a standing guide (speed <= 0.1) uses the world x axis
    vs = guide_goal_velocity([5.0, 5.0], [0.05, 0.05], [4.0, 4.0], (0.5, 0.2), p)
    np.testing.assert_allclose(vs, np.array([0.05, 0.05]) + 0.8 * np.array([1.5, 1.2]),
                               atol=1e-12)
    capped = guide_goal_velocity([50.0, 0.0], [1.0, 0.0], [0.0, 0.0], (0.0, 0.0),
                                 VOParams(v_max=1.0))
    assert np.linalg.norm(capped) == pytest.approx(1.0)
    np.testing.assert_allclose(capped / np.linalg.norm(capped), [1.0, 0.0])


def test_choose_velocity_nearest_admissible_and_brake_fallback():
    p = VOParams(v_max=1.0, a_max=3.0, dt=1 / 3, n_grid=11, robot_radius=0.45, horizon=2.0)
    v, info = choose_velocity([0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [[1.5, 0.0]], [[0.0, 0.0]], p)
    assert not info["rav_empty"]
    ok = info["rv"][~info["cv"]]
    assert np.linalg.norm(v - [1.0, 0.0]) == pytest.approx(
        np.min(np.linalg.norm(ok - [1.0, 0.0], axis=1)))
    assert info["cv"][np.argmin(np.linalg.norm(info["rv"] - [1.0, 0.0], axis=1))]
    # surrounded at contact distance: every velocity collides, the slowest is chosen
    ring = [[0.3 * math.cos(a), 0.3 * math.sin(a)] for a in np.linspace(0, 2 * np.pi, 24)]
    v, info = choose_velocity([0.2, 0.0], [1.0, 0.0], [0.0, 0.0], ring, np.zeros((24, 2)), p)
    assert info["rav_empty"]
    assert np.linalg.norm(v) == pytest.approx(np.min(np.linalg.norm(info["rv"], axis=1)))
    assert set(info) == {"rv", "cv", "rav_empty"}


def _cv_unpruned(cand, robot_pos, pts, vel, radius, horizon):
    """colliding_velocities before the far points were left out (every point, every pair)."""
    d = pts - robot_pos
    w = cand[:, None, :] - vel[None, :, :]
    ww = np.einsum("kpi,kpi->kp", w, w)
    dw = np.einsum("kpi,pi->kp", w, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        tstar = np.where(ww > 0, dw / ww, 0.0)
    tstar = np.clip(tstar, 0.0, horizon)
    closest = d[None, :, :] - w * tstar[..., None]
    return (np.einsum("kpi,kpi->kp", closest, closest) < radius * radius).any(axis=1)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_pts=st.integers(0, 60), spread=st.floats(0.5, 20.0),
       horizon=st.floats(0.1, 5.0), radius=st.floats(0.1, 1.0))
def test_leaving_out_far_points_changes_no_answer(seed, n_pts, spread, horizon, radius):
    rng = np.random.default_rng(seed)
    cand = rng.uniform(-1.5, 1.5, (50, 2))
    pts = rng.uniform(-spread, spread, (n_pts, 2))
    vel = rng.normal(0.0, 0.8, (n_pts, 2))
    pos = rng.uniform(-1, 1, 2)
    got = colliding_velocities(cand, pos, pts, vel, radius, horizon)
    assert got.tolist() == _cv_unpruned(cand, pos, pts, vel, radius, horizon).tolist()


def test_a_point_just_within_reach_is_kept():
    # the candidate (1, 0) reaches x = radius + 1 * horizon from the origin: a point there collides
    cand = np.array([[1.0, 0.0], [0.0, 0.0]])
    pts = np.array([[0.5 + 2.0 - 1e-9, 0.0]])
    got = colliding_velocities(cand, np.zeros(2), pts, np.zeros((1, 2)), 0.5, 2.0)
    assert got.tolist() == [True, False]
