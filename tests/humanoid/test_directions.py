"""Promising directions (eqs 1-3): known axes, rotation equivariance, the literal version."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from repro.humanoid.directions import heading_of, promising_directions, walking_plane
from repro.humanoid.literal import directions_literal


def _rot(X, a):
    c, s = np.cos(a), np.sin(a)
    return X @ np.array([[c, s], [-s, c]])  # rows rotated counter-clockwise by a


def test_mirror_symmetric_cloud_has_its_axis_as_theta_m_and_mirrored_sides():
    rng = np.random.default_rng(0)
    phi = np.radians(70.0)
    # points on one side of the line at angle phi, plus their mirror images about it
    base = np.column_stack([rng.uniform(2, 6, 30), rng.uniform(0.2, 1.5, 30)])  # (along, off)
    axis, normal = np.array([np.cos(phi), np.sin(phi)]), np.array([-np.sin(phi), np.cos(phi)])
    X = np.vstack([base[:, :1] * axis + base[:, 1:] * normal,
                   base[:, :1] * axis - base[:, 1:] * normal])
    d = promising_directions(X)
    assert d.theta_m == pytest.approx(phi, abs=1e-12)
    assert d.left.sum() == 30 and d.left[:30].all()  # +normal side is the left one
    assert d.theta_l - phi == pytest.approx(phi - d.theta_r, abs=1e-12)
    assert d.theta_l > phi > d.theta_r


def test_two_clusters_left_and_right_of_ahead():
    X = np.array([[-2.0, 4.0], [-1.8, 4.2], [-2.2, 3.9], [2.0, 4.0], [1.9, 4.1], [2.1, 3.8]])
    d = promising_directions(X)
    assert abs(d.theta_m - np.pi / 2) < 0.05
    assert d.theta_l == pytest.approx(np.arctan2(4.0, -2.0), abs=0.05)
    assert d.theta_r == pytest.approx(np.arctan2(4.0, 2.0), abs=0.05)
    assert d.left.tolist() == [True, True, True, False, False, False]


@settings(max_examples=60, deadline=None)
@given(n=st.integers(6, 40), seed=st.integers(0, 10_000), alpha=st.floats(-0.4, 0.4))
def test_rotating_the_cloud_rotates_every_direction_by_the_same_angle(n, seed, alpha):
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(1.0, 6.0, n)])
    d0 = promising_directions(X)
    d1 = promising_directions(_rot(X, alpha))
    th0 = d0.thetas
    assume(np.all(np.isfinite(th0)))
    assume(np.all((th0 + alpha > 0.05) & (th0 + alpha < np.pi - 0.05)) and np.all(th0 > 0.05))
    # well-separated eigenvalues (whole cloud and both halves): directions are stable
    for Y in (X, X[d0.left], X[~d0.left]):
        v = np.linalg.eigvalsh(Y.T @ Y)
        assume(len(Y) >= 2 and v[1] > 1.05 * v[0])
    assert (d1.left == d0.left).all()
    np.testing.assert_allclose(d1.thetas, th0 + alpha, atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(3, 60))
def test_vectorised_directions_equal_the_per_point_version(seed, n):
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(0, 8, n), rng.uniform(0, 6, n), rng.uniform(0, 2, n)])
    pose = (rng.uniform(2, 6), rng.uniform(0, 2), rng.uniform(0.5, 2.6))
    X, _ = walking_plane(pts, pose, 0.5)
    assume(len(X) >= 2)
    fast = promising_directions(X).thetas
    slow = np.array(directions_literal(pts, pose, 0.5))
    np.testing.assert_allclose(fast, slow, atol=1e-8, equal_nan=True)


def test_walking_plane_keeps_only_points_in_front_in_camera_coordinates():
    pts = np.array([[0.0, 3.0, 1.0], [0.0, -3.0, 1.0], [1.0, 2.0, 0.2]])
    X, idx = walking_plane(pts, (0.0, 0.0, np.pi / 2), 0.5)  # facing +y; camera x = world +x
    assert idx.tolist() == [0, 2]
    np.testing.assert_allclose(X, [[0.0, 3.0], [1.0, 2.0]], atol=1e-12)


def test_heading_of_ahead_is_the_camera_heading():
    assert heading_of(np.pi / 2, 0.3) == pytest.approx(0.3)
    assert heading_of(np.pi, 0.0) == pytest.approx(np.pi / 2)  # left = counter-clockwise


def test_one_sided_cloud_leaves_a_side_empty():
    X = np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]])  # all on one ray: no point off the axis
    d = promising_directions(X)
    assert np.isnan(d.theta_l) and np.isfinite(d.theta_r)


@pytest.mark.parametrize("X, msg", [(np.zeros((1, 2)), "at least 2"),
                                    (np.zeros((3, 3)), r"\(n, 2\)"),
                                    (np.array([[0.0, 1.0], [np.nan, 2.0]]), "NaN")])
def test_bad_input_is_one_clear_error(X, msg):
    with pytest.raises(ValueError, match=msg):
        promising_directions(X)


# the regimes random clouds do not reach, each through the fast and the literal version:
# every point on the optical axis (left half empty), a mirror-symmetric cloud, a symmetric
# cloud with points on its axis (they count right), points behind the camera (dropped), and a
# line across the view (leading eigenvector along x: the orientation rule's tie branch)
_POSE = (2.0, 0.0, np.pi / 2)  # camera at (2, 0) looking along +y
_REGIMES = {
    "all on the axis": [(2.0, 1.0 + k, 0.3 * k) for k in range(5)],
    "mirror symmetric": [(2.0 + s, 2.0 + k, 0.5) for s in (-1.0, 1.0) for k in range(4)],
    "symmetric + on the axis": ([(2.0 + s, 2.0 + k, 0.5) for s in (-1.0, 1.0) for k in range(3)]
                                + [(2.0, 3.0 + k, 1.0) for k in range(3)]),
    "some behind": [(1.0, -2.0, 0.5), (3.0, -1.0, 0.5), (1.5, 2.0, 0.5), (3.0, 4.0, 1.5),
                    (2.5, 1.0, 0.2)],
    "line across the view": [(2.0 + k, 3.0, 0.5) for k in (-3.0, -1.0, 1.0, 3.0)],
}


@pytest.mark.parametrize("name", list(_REGIMES))
def test_vectorised_equals_literal_in_every_regime(name):
    pts = np.array(_REGIMES[name])
    X, _ = walking_plane(pts, _POSE, 0.5)
    fast = promising_directions(X).thetas
    slow = np.array(directions_literal(pts, _POSE, 0.5))
    np.testing.assert_allclose(fast, slow, atol=1e-8, equal_nan=True)
    if name == "all on the axis":
        assert np.isnan(fast[0]) and np.isfinite(fast[2])
    if name == "some behind":
        assert len(X) == 3
