"""Pinhole projection of 3-D map points with visibility (OpenCV conventions).

The camera sits at ``(x, y, eye_height)`` looking along ``theta + pan`` (horizontal optical
axis). Camera frame: x right, y down, z forward, as in OpenCV; ``cv2.projectPoints`` does the
projection. A point is visible when it is in front of the camera, inside the image, and no
surface crosses the line of sight before it.
"""

from __future__ import annotations

import cv2
import numpy as np

from repro.checks import MAX_COORD, as_array, as_bool, as_int, as_points, as_pose, as_real, show
from repro.sensors.camera import MAX_SIDE
from repro.sensors.raycast import _check_world, intersect_all

OCCLUSION_MARGIN = 1e-3  # m: a point lying on a wall is not hidden by that wall


def camera_extrinsics(pose, eye_height: float, pan: float = 0.0):
    """World-to-camera rotation R (3x3) and translation t (3,) for the OpenCV camera frame.

    ``pose`` (x, y, theta), ``eye_height`` and ``pan`` must be finite.
    """
    x, y, theta = as_pose("pose", pose)
    eye_height = as_real("eye_height", eye_height)
    pan = as_real("pan", pan)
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
    points : (M, 3) finite world points (x, y, z) within 1e9 m of the origin; an empty list
        gives empty results.
    pose : (x, y, theta) of the camera base.
    K : 3x3 OpenCV intrinsics ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``, fx, fy > 0.
    image_size : (width, height), whole pixel counts >= 1.
    eye_height, pan : camera height (m, above the floor; below the ceiling when a world is
        given) and pan (rad).

    Returns
    -------
    uv : (M, 2) pixel coordinates (NaN for points behind the camera).
    visible : (M,) bool: in front, inside the image, and not occluded.
    """
    occlusion = as_bool("occlusion", occlusion)
    if world is not None:
        _check_world(world)
    pts = _check_points(points)
    pose = as_pose("pose", pose)
    K = _check_K(K)
    w, h = _check_image_size(image_size)
    hi = MAX_COORD if world is None else world.ceiling_height
    eye_height = as_real("eye_height", eye_height, lo=0, hi=hi, lo_open=True, hi_open=True)
    pan = as_real("pan", pan)
    if len(pts) == 0:
        return np.zeros((0, 2)), np.zeros(0, bool)
    if occlusion and world is None:
        raise ValueError("project_points: occlusion=True needs a world (or pass "
                         "occlusion=False)")
    R, t = camera_extrinsics(pose, eye_height, pan)
    cam = pts @ R.T + t
    in_front = cam[:, 2] > 1e-6
    rvec, _ = cv2.Rodrigues(R)
    uv, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), rvec, t.astype(float), np.asarray(K, float),
                              None)
    uv = uv.reshape(-1, 2)
    uv[~in_front] = np.nan
    with np.errstate(invalid="ignore"):
        inside = in_front & (uv[:, 0] >= -0.5) & (uv[:, 0] <= w - 0.5) & (uv[:, 1] >= -0.5) & (
            uv[:, 1] <= h - 0.5)
    visible = inside.copy()
    if occlusion and visible.any():
        visible[visible] = ~occluded(world, pts[visible], pose, eye_height)
    return uv, visible


def _check_points(points) -> np.ndarray:
    if isinstance(points, (list, tuple)) and len(points) == 0:
        return np.zeros((0, 3))
    return as_points("points", points, 3)


def _check_K(K) -> np.ndarray:
    K = as_array("K", K, shape=(3, 3))
    if not (K[0, 0] > 0 and K[1, 1] > 0 and K[0, 1] == 0 and K[1, 0] == 0
            and np.array_equal(K[2], [0.0, 0.0, 1.0])):
        raise ValueError("K must be an OpenCV intrinsic matrix [[fx, 0, cx], [0, fy, cy], "
                         f"[0, 0, 1]] with fx, fy > 0, got {K.tolist()}")
    return K


def _check_image_size(image_size) -> tuple[int, int]:
    if isinstance(image_size, (str, bytes)) or np.ndim(image_size) != 1 or len(
            image_size) != 2:
        raise ValueError(f"image_size must be (width, height), got {show(image_size)}")
    return (as_int("image_size width", image_size[0], lo=1, hi=MAX_SIDE),
            as_int("image_size height", image_size[1], lo=1, hi=MAX_SIDE))


def occluded(world, points, pose, eye_height: float) -> np.ndarray:
    """True where a surface crosses the line of sight from the eye to each point.

    ``points`` (M, 3), ``pose`` (x, y, theta) and ``eye_height`` must be finite.
    """
    _check_world(world)
    points = _check_points(points)
    eye_height = as_real("eye_height", eye_height)
    o = as_pose("pose", pose)[:2]
    d = points[:, :2] - o
    dist = np.linalg.norm(d, axis=1)  # points and eye within 1e9 m: no overflow
    safe = np.where(dist > 1e-9, dist, 1.0)
    unit = np.where((dist > 1e-9)[:, None], d / safe[:, None], [1.0, 0.0])  # at the eye: any
    hits = intersect_all(world, o, unit)
    t = hits.t
    with np.errstate(invalid="ignore"):  # 0 * inf for a point at eye height and a miss
        z_at = eye_height + (points[:, 2:3] - eye_height) * t / safe[:, None]  # sight height
    blocks = (t < dist[:, None] - OCCLUSION_MARGIN) & (z_at >= hits.bottom[None]) & (
        z_at <= hits.height[None])
    return blocks.any(axis=1) & (dist > 1e-9)
