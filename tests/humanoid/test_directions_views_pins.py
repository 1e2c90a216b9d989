"""Directions, synthetic views, the evaluation of a pose and the camera pinned (sec. 4-5,
eqs 1-4): the walking plane in camera coordinates, the orientation rule of the leading
eigenvector, the on-axis threshold of eq 2 at its boundary, the view poses and projection
matrices, the image's inclusive borders and the depth cut, and the property that rotating the
world rotates every heading of the evaluation by the same angle and changes nothing else."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from repro.humanoid import directions as D
from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.directions import (
    heading_of,
    leading_direction,
    promising_directions,
    walking_plane,
)
from repro.humanoid.evaluate import SIDES, evaluate_pose
from repro.humanoid.views import project_views, projection_matrix, view_matrices, view_pose
from repro.sensors import camera_extrinsics


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


# --------------------------------------------------------------------------- walking plane

def test_walking_plane_by_hand():
    # camera at (1, 1) facing +x: camera x (right) is world -y, z (forward) world +x
    pts = np.array([[3.0, 2.0, 0.1], [3.0, 0.0, 5.0], [1.0, 5.0, 0.5], [0.0, 1.0, 0.5],
                    [1.0 + 1e-9, 1.0, 0.5]])
    X, idx = walking_plane(pts, (1.0, 1.0, 0.0), 0.5)
    np.testing.assert_allclose(X, [[-1.0, 2.0], [1.0, 2.0], [0.0, 1e-9]], atol=1e-15)
    assert idx.tolist() == [0, 1, 4]  # z = 0 (beside) and z < 0 (behind) are dropped
    assert X.flags.f_contiguous


def test_walking_plane_refuses_bad_points(refuses):
    refuses(lambda: walking_plane(np.zeros((3, 2)), (0, 0, 0), 0.5), ValueError,
            r"^points: expected an \(M, 3\) array")
    refuses(lambda: walking_plane(np.zeros(3), (0, 0, 0), 0.5), ValueError, "^points:")
    refuses(lambda: walking_plane(np.array([[0, 0, np.inf]]), (0, 0, 0), 0.5), ValueError,
            "^points: map points contain NaN")


@pytest.mark.parametrize("xx, xz, zz, lead, vals", [
    (4.0, 0.0, 1.0, (1.0, 0.0), (4.0, 1.0)),  # along +x (the tie rule: z = 0, x > 0)
    (1.0, 0.0, 4.0, (0.0, 1.0), (4.0, 1.0)),
    (1.0, 1.0, 1.0, (1 / math.sqrt(2), 1 / math.sqrt(2)), (2.0, 0.0)),
    (1.0, -1.0, 1.0, (-1 / math.sqrt(2), 1 / math.sqrt(2)), (2.0, 0.0)),  # oriented z > 0
    (9.0, -3.0, 1.0, (-3 / math.sqrt(10), 1 / math.sqrt(10)), (10.0, 0.0)),
])
def test_leading_direction_by_hand(xx, xz, zz, lead, vals):
    P, ev = leading_direction(xx, xz, zz)
    np.testing.assert_allclose(P[:, 0], lead, atol=1e-12)
    np.testing.assert_allclose(P[:, 1], (-lead[1], lead[0]), atol=1e-12)  # its left normal
    np.testing.assert_allclose(ev, vals, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(xx=st.floats(0, 100), zz=st.floats(0, 100), r=st.floats(-1, 1))
def test_leading_direction_is_a_forward_unit_eigenvector(xx, zz, r):
    xz = r * math.sqrt(xx * zz)
    M = np.array([[xx, xz], [xz, zz]])
    P, ev = leading_direction(xx, xz, zz)
    lead = P[:, 0]
    assert np.linalg.norm(lead) == pytest.approx(1.0)
    assert lead[1] > 0 or (lead[1] == 0 and lead[0] >= 0)
    np.testing.assert_allclose(M @ lead, ev[0] * lead, atol=1e-9 * (1 + ev[0]))
    assert ev[0] >= ev[1] - 1e-12
    assert np.linalg.det(P) == pytest.approx(1.0)  # the normal is the left one


def test_points_on_the_axis_count_right_up_to_the_relative_threshold():
    """theta_m along +z; a point off the axis by 1e-13 of its distance counts as on it
    (right), by 1e-11 as left; the threshold is D.ON_AXIS_RTOL = 1e-12."""
    assert D.ON_AXIS_RTOL == 1e-12
    base = np.array([[0.5, 4.0], [-0.5, 4.0], [0.0, 3.0]])  # symmetric about +z

    def left_of(dx):
        X = np.vstack([base, [[-dx * 5.0, 5.0]]])  # a point left of the axis by |dx| * 5
        return promising_directions(X).left.tolist()

    assert promising_directions(base).theta_m == pytest.approx(math.pi / 2)
    assert left_of(0.0) == [False, True, False, False]
    assert left_of(1e-13) == [False, True, False, False]
    assert left_of(1e-11) == [False, True, False, True]


def test_halves_are_judged_on_their_own_moments():
    # left half along 120 deg, right half along 60 deg, the whole cloud straight ahead
    a, b = math.radians(120), math.radians(60)
    X = np.array([[math.cos(a), math.sin(a)], [2 * math.cos(a), 2 * math.sin(a)],
                  [math.cos(b), math.sin(b)], [2 * math.cos(b), 2 * math.sin(b)]])
    d = promising_directions(X)
    assert d.theta_m == pytest.approx(math.pi / 2)
    assert d.theta_l == pytest.approx(a) and d.theta_r == pytest.approx(b)
    np.testing.assert_allclose(d.thetas, [a, math.pi / 2, b])
    assert d.left.tolist() == [True, True, False, False]
    np.testing.assert_allclose(d.eigenvalues, np.linalg.eigvalsh(X.T @ X)[::-1])


def test_heading_of():
    assert heading_of(math.pi / 2, 0.3) == pytest.approx(0.3)
    np.testing.assert_allclose(heading_of([0.0, math.pi, math.pi / 2], 1.0),
                               [1.0 - math.pi / 2, 1.0 + math.pi / 2, 1.0])
    assert np.isnan(heading_of(np.nan, 0.0))


# --------------------------------------------------------------------------- views

def test_view_pose_by_hand():
    np.testing.assert_allclose(view_pose((1.0, 2.0, 0.7), 0.0, 2.0), (3.0, 2.0, 0.0))
    np.testing.assert_allclose(view_pose((1.0, 2.0, 0.7), math.pi, 0.5), (0.5, 2.0, math.pi),
                               atol=1e-15)
    np.testing.assert_allclose(view_pose((1.0, 2.0, 0.7), -1.0, 0.0), (1.0, 2.0, -1.0))


def test_view_matrices_are_k_r_t_of_the_view_poses():
    K = NAO.K
    mats = view_matrices((1.0, 2.0, 0.3), [0.1, -2.0], 1.5, K, 0.5)
    assert mats.shape == (2, 3, 4)
    for m, h in zip(mats, (0.1, -2.0), strict=True):
        R, t = camera_extrinsics(view_pose((1.0, 2.0, 0.3), h, 1.5), 0.5)
        np.testing.assert_allclose(m, K @ np.column_stack([R, t]))
    assert view_matrices((0, 0, 0), [], 1.0, K, 0.5).shape == (0, 3, 4)
    assert view_matrices((0, 0, 0), 0.3, 1.0, K, 0.5).shape == (1, 3, 4)


def test_projection_matrix_is_k_times_r_t():
    K = np.array([[2.0, 0, 1], [0, 3, 4], [0, 0, 1]])
    R = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])
    t = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(projection_matrix(K, R, t), K @ np.hstack([R, t[:, None]]))


IDENT = np.array([[[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]])  # u = X / Z, v = Y / Z


@pytest.mark.parametrize("u, v, inside", [
    (-0.5, 0.0, True), (-0.5000001, 0.0, False), (9.5, 0.0, True), (9.5000001, 0.0, False),
    (0.0, -0.5, True), (0.0, -0.5000001, False), (0.0, 4.5, True), (0.0, 4.5000001, False),
    (4.0, 2.0, True),
])
def test_image_borders_are_inclusive_half_pixels(u, v, inside):
    z = 2.0
    got = project_views(np.array([[u * z, v * z, z]]), IDENT, (10, 5))[0]
    assert (len(got) == 1) == inside
    if inside:
        np.testing.assert_allclose(got[0], (u, v))


def test_points_at_or_behind_the_depth_cut_are_dropped():
    pts = np.array([[0.0, 0.0, 1e-6], [0.0, 0.0, 2e-6], [0.0, 0.0, -1.0], [1e-7, 0.0, 1e-6]])
    got = project_views(pts, IDENT, (10, 5))[0]
    np.testing.assert_allclose(got, [[0.0, 0.0]])  # only z = 2e-6 > 1e-6


def test_several_views_keep_their_own_points_in_order():
    shift = IDENT.copy()
    shift[0, 0, 3] = 6.0  # the second view sees u + 6 / Z
    mats = np.concatenate([IDENT, shift])
    pts = np.array([[2.0, 0.0, 1.0], [8.0, 1.0, 2.0], [1.0, 1.0, 1.0]])
    a, b = project_views(pts, mats, (10, 5))
    np.testing.assert_allclose(a, [[2.0, 0.0], [4.0, 0.5], [1.0, 1.0]])
    np.testing.assert_allclose(b, [[8.0, 0.0], [7.0, 0.5], [7.0, 1.0]])
    assert project_views(np.zeros((0, 3)), mats, (10, 5))[0].shape == (0, 2)
    assert project_views(pts, mats[:0], (10, 5)) == []


# --------------------------------------------------------------------------- evaluation

def _cloud(seed, n=80):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, 8, n), rng.uniform(3, 6, n), rng.uniform(0, 2, n)])


def test_evaluation_fields():
    pts, pose = _cloud(1), np.array([4.0, 1.0, 1.5])
    ev = evaluate_pose(pts, pose, NAO, horizon=0.8)
    X, _ = walking_plane(pts, pose, NAO.eye_height)
    d = promising_directions(X)
    np.testing.assert_array_equal(ev.directions.thetas, d.thetas)
    np.testing.assert_allclose(ev.headings, heading_of(d.thetas, 1.5))
    for k in range(3):
        np.testing.assert_allclose(ev.view_poses[k], view_pose(pose, ev.headings[k], 0.8))
        mats = view_matrices(pose, [ev.headings[k]], 0.8, NAO.K, NAO.eye_height)
        np.testing.assert_allclose(ev.views[k], project_views(pts, mats, NAO.image_size)[0])
    assert ev.C.shape == (3, 3) and ev.f.shape == (3,)
    assert ev.best == int(np.nanargmax(ev.f)) and ev.best_heading == ev.headings[ev.best]
    assert SIDES == ("left", "middle", "right")
    w = (0.2, 0.2, 0.6)
    np.testing.assert_allclose(evaluate_pose(pts, pose, NAO, 0.8, weights=w).f,
                               (ev.C / np.linalg.norm(ev.C, axis=0)) @ w)


def test_evaluation_horizon_zero_is_allowed_and_nan_is_not(refuses):
    pts = _cloud(2)
    ev = evaluate_pose(pts, (4.0, 1.0, 1.5), NAO, horizon=0.0)
    np.testing.assert_allclose(ev.view_poses[:, :2], [[4.0, 1.0]] * 3)
    for h in (float("nan"), -1e-9):
        refuses(lambda h=h: evaluate_pose(pts, (4.0, 1.0, 1.5), NAO, horizon=h), ValueError,
                "^horizon: must be >= 0 m")


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), alpha=st.floats(-math.pi, math.pi),
       ox=st.floats(-3, 3), oy=st.floats(-3, 3))
def test_rotating_the_world_rotates_every_heading_by_the_same_angle(seed, alpha, ox, oy):
    """Rotate the map and the robot about any vertical axis: the camera sees the same image,
    so the directions (camera angles), the criteria, the goodness and the choice are
    unchanged, and every world heading and view pose turns by alpha."""
    pts, pose = _cloud(seed, 60), np.array([4.0, 1.0, 1.4])
    ev = evaluate_pose(pts, pose, NAO, 1.0)
    assume(np.all(np.isfinite(ev.f)))
    srt = np.sort(ev.f)
    assume(srt[-1] - srt[-2] > 1e-6)  # a clear winner
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, -s], [s, c]])
    o = np.array([ox, oy])
    pr = pts.copy()
    pr[:, :2] = (pts[:, :2] - o) @ R.T + o
    poser = np.array([*(R @ (pose[:2] - o) + o), pose[2] + alpha])
    er = evaluate_pose(pr, poser, NAO, 1.0)
    np.testing.assert_allclose(er.directions.thetas, ev.directions.thetas, atol=1e-9)
    np.testing.assert_allclose(_wrap(er.headings - ev.headings - alpha), 0.0, atol=1e-9)
    np.testing.assert_allclose(er.C, ev.C, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(er.f, ev.f, rtol=1e-7, atol=1e-7)
    assert er.best == ev.best
    np.testing.assert_allclose(er.view_poses[:, :2], (ev.view_poses[:, :2] - o) @ R.T + o,
                               atol=1e-9)


# --------------------------------------------------------------------------- camera

def test_nao_camera_by_hand():
    f = 320 / math.tan(math.radians(60.9) / 2)
    np.testing.assert_allclose(NAO.K, [[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]])
    assert NAO.image_size == (640, 480) and NAO.eye_height == 0.5
    assert NAO.vfov_deg == pytest.approx(math.degrees(2 * math.atan(240 / f)))
    cam = HumanoidCamera(width=100, height=100, hfov_deg=90.0, eye_height=1.0)
    assert cam.vfov_deg == pytest.approx(90.0)


@pytest.mark.parametrize("kw, match", [({"width": 0}, "image size"), ({"height": -1}, "image"),
                                       ({"hfov_deg": 0.0}, "hfov_deg"),
                                       ({"hfov_deg": 180.0}, "hfov_deg"),
                                       ({"eye_height": 0.0}, "eye_height"),
                                       ({"eye_height": float("nan")}, "eye_height")])
def test_camera_refuses_bad_figures(kw, match, refuses):
    refuses(lambda: HumanoidCamera(**kw), ValueError, match)


def test_camera_edge_figures_are_accepted():
    HumanoidCamera(width=1, height=1, hfov_deg=179.0, eye_height=1e-3)
