"""Synthetic views (eq 4) agree with the foundation's projection; the full evaluation with the
per-point version."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.directions import walking_plane
from repro.humanoid.evaluate import evaluate_pose
from repro.humanoid.literal import evaluate_pose_literal
from repro.humanoid.views import project_views, projection_matrix, view_matrices, view_pose
from repro.sensors import camera_extrinsics, project_points


def test_projection_matrix_by_hand():
    K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
    P = projection_matrix(K, np.eye(3), np.array([0.0, 0, 2]))
    x = P @ np.array([1.0, 0.5, 2.0, 1.0])  # camera point (1, 0.5, 4)
    np.testing.assert_allclose(x[:2] / x[2], [320 + 125, 240 + 62.5])


def test_view_pose_moves_along_the_heading():
    np.testing.assert_allclose(view_pose((1.0, 2.0, 0.0), np.pi / 2, 1.5), [1, 3.5, np.pi / 2],
                               atol=1e-12)


def test_views_equal_project_points_without_occlusion():
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(0, 8, 300), rng.uniform(0, 6, 300),
                           rng.uniform(0, 2.5, 300)])
    pose, heading, h = np.array([4.0, 1.0, 1.2]), 1.9, 1.0
    mats = view_matrices(pose, [heading], h, NAO.K, NAO.eye_height)
    uv = project_views(pts, mats, NAO.image_size)[0]
    ref, vis = project_points(None, pts, view_pose(pose, heading, h), NAO.K, NAO.image_size,
                              NAO.eye_height, occlusion=False)
    np.testing.assert_allclose(uv, ref[vis], atol=1e-9)


def test_camera_extrinsics_are_a_rotation():
    R, _ = camera_extrinsics((1.0, 2.0, 0.7), 0.5)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(5, 200))
def test_evaluation_equals_the_per_point_version(seed, n):
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(0, 8, n), rng.uniform(3, 6, n), rng.uniform(0, 2, n)])
    pose = np.array([rng.uniform(2, 6), rng.uniform(0, 2), rng.uniform(1.0, 2.1)])
    assume(len(walking_plane(pts, pose, NAO.eye_height)[0]) >= 2)
    ev = evaluate_pose(pts, pose, NAO, horizon=1.0)
    th, C, f = evaluate_pose_literal(pts, pose, NAO, horizon=1.0)
    np.testing.assert_allclose(ev.directions.thetas, th, atol=1e-8, equal_nan=True)
    # d is a square root of det(U^T U): near a collinear view (e.g. two points) rounding in
    # det ~ 1e-16 * (px^2)^2 becomes ~1e-9 in d, hence the absolute tolerance on d and f
    np.testing.assert_allclose(ev.C, np.array(C, float), rtol=1e-7, atol=1e-7, equal_nan=True)
    np.testing.assert_allclose(ev.f, f, rtol=1e-7, atol=1e-7, equal_nan=True)


def test_evaluation_rejects_bad_input():
    with pytest.raises(ValueError, match="at least 2"):
        evaluate_pose(np.array([[0.0, -5.0, 1.0]]), (0, 0, np.pi / 2), NAO)
    with pytest.raises(ValueError, match="horizon"):
        evaluate_pose(np.ones((5, 3)), (0, 0, 0), NAO, horizon=-1)
    with pytest.raises(ValueError, match="points"):
        evaluate_pose(np.ones((5, 2)), (0, 0, 0), NAO)


def test_camera_figures():
    assert NAO.vfov_deg == pytest.approx(47.6, abs=0.1)  # the NAO v4 vertical FOV
    with pytest.raises(ValueError, match="hfov_deg"):
        HumanoidCamera(hfov_deg=200)


def test_a_missing_side_direction_gets_no_view_and_is_never_chosen():
    # points on one ray from the camera: no point is left of the principal direction
    pose = np.array([0.0, 0.0, np.pi / 2])
    s = np.linspace(2.0, 5.0, 12)
    pts = np.column_stack([0.3 * s, s, np.full(12, 0.5)])
    ev = evaluate_pose(pts, pose, NAO, horizon=0.5)
    assert np.isnan(ev.directions.theta_l) and np.isnan(ev.f[0])
    assert np.all(np.isnan(ev.C[0])) and len(ev.views[0]) == 0
    assert ev.best in (1, 2) and np.isfinite(ev.best_heading)
