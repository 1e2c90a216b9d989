"""Pinhole projection of 3-D map points with visibility (OpenCV conventions).

The camera sits at ``(x, y, eye_height)`` looking along ``theta + pan`` (horizontal optical
axis). Camera frame: x right, y down, z forward, as in OpenCV; ``cv2.projectPoints`` does the
projection. A point is visible when it is in front of the camera, inside the image, and no
surface crosses the line of sight before it.
"""

from __future__ import annotations

import cv2
import numpy as np

from repro.sensors.raycast import intersect_all

OCCLUSION_MARGIN = 1e-3  # m: a point lying on a wall is not hidden by that wall


def camera_extrinsics(pose, eye_height: float, pan: float = 0.0):
    """World-to-camera rotation R (3x3) and translation t (3,) for the OpenCV camera frame."""
    x, y, theta = np.asarray(pose, float)
    phi = theta + pan
    fwd = np.array([np.cos(phi), np.sin(phi), 0.0])
    right = np.array([np.sin(phi), -np.cos(phi), 0.0])
    down = np.array([0.0, 0.0, -1.0])
    R = np.vstack([right, down, fwd])
    t = -R @ np.array([x, y, eye_height])
    return R, t


def project_points(world, points, pose, K, image_size, eye_height: float, pan: float = 0.0,
                   *, occlusion: bool = True):
    """Project world points (M, 3) into the image.

    Parameters
    ----------
    world : world used for occlusion tests (may be None with ``occlusion=False``).
    points : (M, 3) world points (x, y, z).
    pose : (x, y, theta) of the camera base.
    K : 3x3 OpenCV intrinsics; image_size : (width, height).
    eye_height, pan : camera height (m) and pan (rad).

    Returns
    -------
    uv : (M, 2) pixel coordinates (NaN for points behind the camera).
    visible : (M,) bool: in front, inside the image, and not occluded.
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    if len(pts) == 0:
        return np.zeros((0, 2)), np.zeros(0, bool)
    if not np.all(np.isfinite(pts)):
        raise ValueError("map points contain NaN or infinite coordinates")
    R, t = camera_extrinsics(pose, eye_height, pan)
    cam = pts @ R.T + t
    in_front = cam[:, 2] > 1e-6
    rvec, _ = cv2.Rodrigues(R)
    uv, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), rvec, t.astype(float), np.asarray(K, float),
                              None)
    uv = uv.reshape(-1, 2)
    uv[~in_front] = np.nan
    w, h = image_size
    with np.errstate(invalid="ignore"):
        inside = in_front & (uv[:, 0] >= -0.5) & (uv[:, 0] <= w - 0.5) & (uv[:, 1] >= -0.5) & (
            uv[:, 1] <= h - 0.5)
    visible = inside.copy()
    if occlusion and visible.any():
        visible[visible] = ~occluded(world, pts[visible], pose, eye_height)
    return uv, visible


def occluded(world, points, pose, eye_height: float) -> np.ndarray:
    """True where a surface crosses the line of sight from the eye to each point."""
    o = np.asarray(pose, float)[:2]
    d = points[:, :2] - o
    dist = np.linalg.norm(d, axis=1)
    safe = np.where(dist > 1e-9, dist, 1.0)
    hits = intersect_all(world, o, d / safe[:, None])
    t = hits.t
    z_at = eye_height + (points[:, 2:3] - eye_height) * t / safe[:, None]  # line-of-sight height
    blocks = (t < dist[:, None] - OCCLUSION_MARGIN) & (z_at >= hits.bottom[None]) & (
        z_at <= hits.height[None])
    return blocks.any(axis=1) & (dist > 1e-9)
