"""The crowd's social-force law (repro.world.crowd, after Helbing and Molnar 1995) pinned to
its analytic value for two people, through the public World.step only, so the pin holds for
any implementation of the force loop.

Law: v_i = speed e_goal + sum_{j: r_ij < 2} 1.5 exp(-(r_ij - R_i - 0.25) / 0.5) e_ji
+ sum_{walls: r < 1} 2.0 exp(-(r - R_i) / 0.25) e_wall + jitter, capped at 1.3 speed.
The jitter (N(0, 0.02) per component) is drawn from the world's generator once per step for
all people; it is replayed here from a copy of that generator."""

import copy

import numpy as np
import pytest

from repro.world import build_world, crowd

BOX = [[-20, -20], [20, -20], [20, 20], [-20, 20]]  # walls far from everyone


def _world(people, walls=BOX):
    return build_world({"polylines": [{"points": walls, "closed": True}], "people": people})


def _jitter(w, n):
    return copy.deepcopy(w.rng).normal(0.0, 0.02, (n, 2))


def _step_velocities(w):
    jit = _jitter(w, len(w.people))
    w.step()
    return np.array([p.velocity for p in w.people]), jit


def test_literal_constants():
    assert (crowd.PEOPLE_STRENGTH, crowd.PEOPLE_RANGE) == (1.5, 0.5)
    assert (crowd.WALL_STRENGTH, crowd.WALL_RANGE) == (2.0, 0.25)
    assert crowd.JITTER == 0.02 and crowd.GOAL_TOLERANCE == 0.3


def test_two_people_repel_by_the_exponential_law():
    # 1.0 m apart on the x axis, both walking north at 1 m/s: uncapped
    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.0, 15.0]], "speed": 1.0},
                {"name": "b", "start": [1.0, 0.0], "goals": [[1.0, 15.0]], "speed": 1.0}])
    v, jit = _step_velocities(w)
    f = 1.5 * np.exp(-(1.0 - 0.25 - 0.25) / 0.5)
    expected = np.array([[-f, 1.0], [f, 1.0]]) + jit
    assert np.all(np.linalg.norm(expected, axis=1) < 1.3)  # the cap does not act
    np.testing.assert_allclose(v, expected, rtol=0, atol=1e-9)


def test_repulsion_depends_on_the_own_radius_and_is_capped():
    # a (radius 0.35) and b (radius 0.25) 0.9 m apart, walking away from each other's axis
    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.0, 15.0]], "speed": 1.2,
                 "radius": 0.35},
                {"name": "b", "start": [0.9, 0.0], "goals": [[0.9, -15.0]], "speed": 0.8}])
    v, jit = _step_velocities(w)
    fa = 1.5 * np.exp(-(0.9 - 0.35 - 0.25) / 0.5)
    fb = 1.5 * np.exp(-(0.9 - 0.25 - 0.25) / 0.5)
    raw = np.array([[-fa, 1.2], [fb, -0.8]]) + jit
    cap = np.array([1.3 * 1.2, 1.3 * 0.8])
    s = np.linalg.norm(raw, axis=1)
    expected = np.where((s > cap)[:, None], raw * (cap / s)[:, None], raw)
    assert s[1] > cap[1]  # b is capped, a is not
    assert s[0] < cap[0]
    np.testing.assert_allclose(v, expected, rtol=0, atol=1e-9)


def test_no_repulsion_beyond_two_metres():
    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.0, 15.0]], "speed": 1.0},
                {"name": "b", "start": [2.05, 0.0], "goals": [[2.05, 15.0]], "speed": 1.0}])
    v, jit = _step_velocities(w)
    np.testing.assert_allclose(v, np.array([[0.0, 1.0], [0.0, 1.0]]) + jit, atol=1e-9)


def test_wall_repulsion_by_the_exponential_law():
    # one person 0.6 m from the wall y = 0 of a corridor, walking along it
    walls = [[-20, 0], [20, 0], [20, 10], [-20, 10]]
    w = _world([{"name": "a", "start": [0.0, 0.6], "goals": [[15.0, 0.6]], "speed": 1.0}], walls)
    v, jit = _step_velocities(w)
    f = 2.0 * np.exp(-(0.6 - 0.25) / 0.25)
    np.testing.assert_allclose(v[0], np.array([1.0, f]) + jit[0], atol=1e-9)
    # beyond one metre the wall does not push
    w = _world([{"name": "a", "start": [0.0, 1.05], "goals": [[15.0, 1.05]], "speed": 1.0}],
               walls)
    v, jit = _step_velocities(w)
    np.testing.assert_allclose(v[0], np.array([1.0, 0.0]) + jit[0], atol=1e-9)


def test_goal_switches_within_the_tolerance_and_standing_people_stay():
    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.25, 0.0], [0.0, 10.0]],
                 "speed": 1.0},
                {"name": "s", "start": [5.0, 5.0], "goals": [[9.0, 5.0]], "speed": 1.0,
                 "standing": True}])
    v, jit = _step_velocities(w)
    assert w.person("a").goal_index == 1  # 0.25 m < 0.3 m: next goal at once
    np.testing.assert_allclose(v[0], np.array([0.0, 1.0]) + jit[0], atol=1e-9)
    np.testing.assert_allclose(v[1], 0.0, atol=1e-12)


def test_positions_advance_by_the_velocity():
    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.0, 15.0]], "speed": 1.0}])
    v, _ = _step_velocities(w)
    np.testing.assert_allclose(w.person("a").position, v[0] * w.dt, atol=1e-9)
    assert w.dt == pytest.approx(0.05)


def test_a_disc_the_crowd_avoids_repels_like_a_person_of_its_radius():
    # a kinematic disc of radius 0.35 m registered in World.crowd_avoids, 0.9 m east of a
    import pymunk

    w = _world([{"name": "a", "start": [0.0, 0.0], "goals": [[0.0, 15.0]], "speed": 1.0}])
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position = (0.9, 0.0)
    w.crowd_avoids.append((body, 0.35))
    v, jit = _step_velocities(w)
    f = 1.5 * np.exp(-(0.9 - 0.25 - 0.35) / 0.5)
    np.testing.assert_allclose(v, np.array([[-f, 1.0]]) + jit, rtol=0, atol=1e-9)
