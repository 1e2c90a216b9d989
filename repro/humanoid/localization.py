"""Monocular localization from the 3-D map: visible points, noisy projections, PnP, "lost".

The paper localizes with PTAM, i.e. by solving the perspective-n-point problem between the
3-D map points and their matches in the image (sec. 2). In simulation the matches are given:
the map points that :func:`repro.sensors.projection.project_points` finds visible (in front,
inside the image, not occluded by a wall) are observed at their projection plus Gaussian
pixel noise, and the camera pose is recovered with OpenCV's ``solvePnPRansac`` followed by a
Levenberg-Marquardt refinement on the inliers.

The robot is **lost** when fewer than ``min_points`` (default :data:`LOST_MIN_POINTS` = 20)
map points are visible, when PnP returns no solution, or when fewer than ``min_points`` of the
observations are RANSAC inliers. 20 is PTAM's minimum number of features for its coarse
tracking stage (``Tracker.CoarseMin``); PTAM's own loss test, a found-to-attempted ratio below
0.13, has no analogue here because every visible point is matched. The rule uses only what
the robot observes, never the true pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from repro.geometry import wrap_angle
from repro.humanoid.camera import HumanoidCamera
from repro.sensors.projection import project_points

LOST_MIN_POINTS = 20
PIXEL_SIGMA = 1.0  # px: FAST corners at full resolution (our choice)
RANSAC_REPROJ_PX = 4.0  # px: least RANSAC inlier threshold; localize uses max(4 px, 4 sigma)


@dataclass(frozen=True)
class PnPSolution:
    """A camera pose from PnP: ``x_cam = R X_w + t``; ``ok`` False when OpenCV found none."""

    ok: bool
    R: np.ndarray
    t: np.ndarray
    inliers: np.ndarray
    rms_px: float


@dataclass(frozen=True)
class Localization:
    """One localization attempt.

    Attributes
    ----------
    lost : True when the lost rule fires (see module doc); ``reason`` says why ("" if not).
    n_visible, n_inliers : visible map points and RANSAC inliers.
    pose : (x, y, heading) estimated camera base pose (NaN when lost before PnP).
    height : estimated eye height (m); rms_px : reprojection RMS on the inliers.
    """

    lost: bool
    reason: str
    n_visible: int
    n_inliers: int
    pose: np.ndarray
    height: float
    rms_px: float


def observe(world, points, pose, camera: HumanoidCamera, rng: np.random.Generator | None,
            sigma_px: float = PIXEL_SIGMA) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the visible map points and their noisy pixel positions.

    ``rng`` may be None only with ``sigma_px == 0``.
    """
    if sigma_px < 0:
        raise ValueError(f"sigma_px: must be >= 0, got {sigma_px!r}")
    if sigma_px > 0 and rng is None:
        raise ValueError("rng: a numpy Generator is needed for pixel noise (sigma_px > 0)")
    uv, vis = project_points(world, points, pose, camera.K, camera.image_size,
                             camera.eye_height)
    idx = np.flatnonzero(vis)
    obs = uv[idx]
    if sigma_px > 0:
        obs = obs + rng.normal(0.0, sigma_px, obs.shape)
    return idx, obs


def solve_pnp(object_points, image_points, K, *, reproj_px: float = RANSAC_REPROJ_PX,
              seed: int = 0) -> PnPSolution:
    """Camera pose from 2-D/3-D correspondences: RANSAC (EPnP samples), then LM on inliers.

    ``seed`` seeds OpenCV's global RNG before RANSAC, so the result is deterministic.
    """
    obj = np.ascontiguousarray(object_points, float).reshape(-1, 3)
    img = np.ascontiguousarray(image_points, float).reshape(-1, 2)
    if len(obj) != len(img):
        raise ValueError(f"image_points: {len(img)} pixels for {len(obj)} object points")
    fail = PnPSolution(False, np.full((3, 3), np.nan), np.full(3, np.nan),
                       np.zeros(0, int), float("nan"))
    if len(obj) < 6:
        return fail
    cv2.setRNGSeed(int(seed))
    K = np.asarray(K, float)
    ok, rvec, tvec, inl = cv2.solvePnPRansac(obj, img, K, None, iterationsCount=200,
                                             reprojectionError=reproj_px, confidence=0.999,
                                             flags=cv2.SOLVEPNP_EPNP)
    if not ok or inl is None or len(inl) < 4:
        return fail
    inl = inl.ravel()
    rvec, tvec = cv2.solvePnPRefineLM(obj[inl], img[inl], K, None, rvec, tvec,
                                      (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100,
                                       1e-12))
    R, _ = cv2.Rodrigues(rvec)
    proj, _ = cv2.projectPoints(obj[inl], rvec, tvec, K, None)
    rms = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img[inl]) ** 2, axis=1))))
    return PnPSolution(True, R, tvec.ravel(), inl, rms)


def camera_pose(R, t) -> tuple[np.ndarray, float]:
    """Camera base pose (x, y, heading) and eye height from world-to-camera ``R, t``."""
    R = np.asarray(R, float)
    c = -R.T @ np.asarray(t, float)
    fwd = R[2]
    return np.array([c[0], c[1], float(np.arctan2(fwd[1], fwd[0]))]), float(c[2])


def pose_error(estimate, truth) -> tuple[float, float]:
    """Position error (m, in the floor plane) and absolute heading error (rad)."""
    e, g = np.asarray(estimate, float), np.asarray(truth, float)
    return float(np.hypot(*(e[:2] - g[:2]))), float(abs(wrap_angle(e[2] - g[2])))


def localize(world, points, pose, camera: HumanoidCamera, rng: np.random.Generator | None, *,
             sigma_px: float = PIXEL_SIGMA, min_points: int = LOST_MIN_POINTS) -> Localization:
    """Observe the map from the true ``pose`` and estimate the pose by PnP (see module doc)."""
    if min_points < 6:
        raise ValueError(f"min_points: PnP needs at least 6 points here, got {min_points!r}")
    idx, obs = observe(world, points, pose, camera, rng, sigma_px)
    nan_pose = np.full(3, np.nan)
    if len(idx) < min_points:
        return Localization(True, f"{len(idx)} visible points < {min_points}", len(idx), 0,
                            nan_pose, float("nan"), float("nan"))
    seed = int(rng.integers(2 ** 31)) if rng is not None else 0
    # the robot knows its feature noise: inliers within 4 sigma (99.97% of true matches)
    sol = solve_pnp(np.asarray(points, float)[idx], obs, camera.K, seed=seed,
                    reproj_px=max(RANSAC_REPROJ_PX, 4.0 * sigma_px))
    if not sol.ok:
        return Localization(True, "PnP found no solution", len(idx), 0, nan_pose,
                            float("nan"), float("nan"))
    est, height = camera_pose(sol.R, sol.t)
    n_in = len(sol.inliers)
    lost = n_in < min_points
    return Localization(lost, f"{n_in} inliers < {min_points}" if lost else "", len(idx), n_in,
                        est, height, sol.rms_px)
