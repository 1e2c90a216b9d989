"""Projection of 3-D map points: against cv2.projectPoints and a hand-written pinhole."""

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors import Camera, camera_matrix, project_points
from repro.sensors.projection import camera_extrinsics
from repro.world import build_world


def _manual(points, pose, eye, K):
    """Slow obvious pinhole: camera axes from the heading, then u = f X/Z + cx."""
    x, y, th = pose
    out = []
    for p in points:
        dx, dy, dz = p[0] - x, p[1] - y, p[2] - eye
        Z = dx * np.cos(th) + dy * np.sin(th)  # forward
        X = dx * np.sin(th) - dy * np.cos(th)  # right
        Y = -dz  # down
        out.append([K[0, 0] * X / Z + K[0, 2], K[1, 1] * Y / Z + K[1, 2]])
    return np.array(out)


@settings(max_examples=30, deadline=None)
@given(th=st.floats(-np.pi, np.pi), seed=st.integers(0, 1000))
def test_projection_matches_opencv_and_manual(th, seed):
    rng = np.random.default_rng(seed)
    K = camera_matrix(64, 48, 70)
    pose = np.array([0.5, -0.3, th])
    fwd = np.array([np.cos(th), np.sin(th)])
    pts = np.column_stack([pose[:2] + (2 + 3 * rng.random(20))[:, None] * fwd
                           + rng.normal(0, 0.5, (20, 2)), rng.uniform(0, 2, 20)])
    uv, _ = project_points(None, pts, pose, K, (64, 48), 0.8, occlusion=False)
    R, t = camera_extrinsics(pose, 0.8)
    ref, _ = cv2.projectPoints(pts, cv2.Rodrigues(R)[0], t, K, None)
    assert np.allclose(uv, ref.reshape(-1, 2), atol=1e-9)
    assert np.allclose(uv, _manual(pts, pose, 0.8, K), atol=1e-7)
    assert np.isclose(np.linalg.det(R), 1.0) and np.allclose(R @ R.T, np.eye(3))


def test_visibility_front_image_and_occlusion():
    w = build_world({"walls": [{"a": [3, -1], "b": [3, 1], "height": 1.0}]})
    K = camera_matrix(64, 48, 90)
    pts = np.array([[5, 0, 0.5],    # behind the low wall, below its top: hidden
                    [5, 0, 2.5],    # behind it but seen over the top
                    [2, 0, 0.5],    # in front of the wall
                    [-2, 0, 0.5],   # behind the camera
                    [2, 5, 0.5],    # outside the field of view
                    [3, 0.2, 0.5]])  # on the wall itself
    uv, vis = project_points(w, pts, (0, 0, 0), K, (64, 48), eye_height=0.5)
    assert vis.tolist() == [False, True, True, False, False, True]
    assert np.all(np.isnan(uv[3]))


def test_projected_point_lands_on_rendered_wall_pixel():
    w = build_world({"walls": [{"a": [4, -1], "b": [4, 1], "color": [250, 0, 0],
                                "height": 1.2}], "ceiling_height": 3})
    cam = Camera(80, 60, fov_deg=80)
    img = cam.render(w, (0, 0, 0), eye_height=0.5)
    uv, vis = project_points(w, [[4, 0.5, 1.15], [4, 0.5, 1.3]], (0, 0, 0), cam.K, (80, 60), 0.5)
    u, v = np.rint(uv[0]).astype(int)
    assert vis[0] and img[v, u, 0] > 150 and img[v, u, 1] < 60  # just below the wall's top
    u, v = np.rint(uv[1]).astype(int)
    assert not (img[v, u, 0] > 150 and img[v, u, 1] < 60)  # above it: no wall there


def test_empty_and_nan_points():
    K = camera_matrix(64, 48, 90)
    uv, vis = project_points(None, np.zeros((0, 3)), (0, 0, 0), K, (64, 48), 0.5)
    assert uv.shape == (0, 2) and vis.shape == (0,)
    with pytest.raises(ValueError, match="NaN"):
        project_points(None, [[np.nan, 0, 0]], (0, 0, 0), K, (64, 48), 0.5)
