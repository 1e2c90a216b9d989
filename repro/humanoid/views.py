"""Synthetic future views along the promising directions (sec. 5 of the paper, eq 4).

For each direction the camera is moved ``horizon`` metres along it and turned to face it
("the views the robot would have faced if it had translated 1 m from its initial position,
keeping the three most promising directions", sec. 5.2). The map points are projected with

    P_cam = K [R | t]                                                          (eq 4)

where ``x_cam = R X_w + t`` maps world to camera coordinates (Hartley and Zisserman's
P = K [R | t], t = -R C); the text's "expressed from the camera axis to the world axis"
describes the same matrix. Only points in front of the camera and inside the image count
(sec. 5); no occlusion test is made, as in the paper's synthetic views.
"""

from __future__ import annotations

import numpy as np

from repro.checks import as_array, as_pose, as_real
from repro.humanoid.visibility import extrinsics


def projection_matrix(K, R, t) -> np.ndarray:
    """Eq 4: the 3 x 4 camera projection matrix ``K [R | t]``."""
    return np.asarray(K, float) @ np.column_stack([np.asarray(R, float), np.asarray(t, float)])


def view_pose(pose, heading: float, horizon: float) -> np.ndarray:
    """The camera base pose after translating ``horizon`` m along ``heading`` and facing it."""
    x, y = np.asarray(pose, float)[:2]
    return np.array([x + horizon * np.cos(heading), y + horizon * np.sin(heading), heading])


def view_matrices(pose, headings, horizon: float, K, eye_height: float) -> np.ndarray:
    """(k, 3, 4) projection matrices of the views along ``headings`` (world, rad).

    ``pose``, ``horizon`` and ``eye_height`` are checked once here; the view poses this
    makes are then finite by construction, so their extrinsics are computed without the
    checks of :func:`repro.sensors.projection.camera_extrinsics` (the same arithmetic).
    """
    pose = as_pose("pose", pose)
    horizon = as_real("horizon", horizon)
    eye_height = as_real("eye_height", eye_height)
    K = np.asarray(K, float)
    mats = []
    for h in as_array("headings", np.atleast_1d(np.asarray(headings, float))):
        R, t = extrinsics(view_pose(pose, h, horizon), eye_height)
        mats.append(projection_matrix(K, R, t))
    return np.array(mats).reshape(-1, 3, 4)


def project_views(points, mats, image_size) -> list[np.ndarray]:
    """Pixels of the points inside each view (a list of (n_k, 2) arrays).

    Parameters
    ----------
    points : (M, 3) world points.
    mats : (k, 3, 4) projection matrices (:func:`view_matrices`).
    image_size : (width, height); a pixel counts when it lies in [-0.5, w - 0.5] x
        [-0.5, h - 0.5] (pixel centres at integers, as in OpenCV and
        :func:`repro.sensors.projection.project_points`).
    """
    pts = np.asarray(points, float)
    w, h = image_size
    k = len(mats)
    # one (3k, 3) x (3, n) product for all views, then the perspective division of all views
    # at once; in-place updates avoid fresh large temporaries (page faults dominate otherwise)
    proj = mats[:, :, :3].reshape(3 * k, 3) @ np.ascontiguousarray(pts.T)
    proj += mats[:, :, 3].reshape(3 * k, 1)
    u, v, z = proj[0::3], proj[1::3], proj[2::3]  # (k, n) each
    with np.errstate(divide="ignore", invalid="ignore"):
        np.divide(u, z, out=u)
        np.divide(v, z, out=v)
        inside = z > 1e-6
        inside &= u >= -0.5
        inside &= u <= w - 0.5
        inside &= v >= -0.5
        inside &= v <= h - 0.5
    return [np.column_stack([np.compress(inside[i], u[i]), np.compress(inside[i], v[i])])
            for i in range(k)]
