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

PnP is refused (the attempt counts as lost, "PnP: ...") for a degenerate configuration, where
OpenCV would return a pose that the points do not determine: fewer than :data:`MIN_DISTINCT`
(6) distinct object points, object points on one line, or image points on one line (up to
rounding, relative tolerance :data:`DEGENERATE_RTOL`).

Along a walk (:class:`Tracker`, used by :func:`repro.humanoid.controller.run`) the pose is
tracked from the previous one: ``cv2.solvePnP`` ITERATIVE (Levenberg-Marquardt on the
reprojection error) started at the previous estimate, the inliers are the points within the
inlier threshold of that solution (refined on them if any point is outside), and RANSAC runs
only at the start, after a loss, or when the residual says the guess failed (fewer than
:data:`TRACK_MIN_INLIER_FRACTION` of the points within the threshold). The map and the camera
are checked once, when the tracker is made, not in every cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from repro.checks import as_rng
from repro.geometry import wrap_angle
from repro.humanoid.camera import HumanoidCamera
from repro.humanoid.visibility import MapView, extrinsics
from repro.sensors.projection import project_points

LOST_MIN_POINTS = 20
PIXEL_SIGMA = 1.0  # px: FAST corners at full resolution (our choice)
RANSAC_REPROJ_PX = 4.0  # px: least RANSAC inlier threshold; localize uses max(4 px, 4 sigma)
MIN_DISTINCT = 6  # distinct correspondences PnP needs here (EPnP's RANSAC samples: 4 + checks)
DEGENERATE_RTOL = 1e-6  # points on one line: second singular value <= 1e-6 x the first
# (the eigenvalues of the 3 x 3 scatter resolve this ratio to ~1e-8: rounding of points that
# lie on a line exactly gives ~1e-8, a real configuration of map points ~1e-1)
# tracking: below this share of points within the inlier threshold of the pose found from
# the previous one, the guess is taken to have failed and RANSAC starts over (the simulation
# has no wrong matches: 4 sigma leaves out 0.03% of true ones)
TRACK_MIN_INLIER_FRACTION = 0.9
_LM_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-12)


@dataclass(frozen=True)
class PnPSolution:
    """A camera pose from PnP: ``x_cam = R X_w + t``; ``ok`` False when OpenCV found none."""

    ok: bool
    R: np.ndarray
    t: np.ndarray
    inliers: np.ndarray
    rms_px: float
    reason: str = ""
    rvec: np.ndarray | None = None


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


def degeneracy(object_points, image_points, n_distinct: int | None = None) -> str:
    """Why PnP is not determined by these correspondences ("" when it is).

    Refused: fewer than :data:`MIN_DISTINCT` distinct object points (``n_distinct`` if the
    caller knows it, else counted), all object points on one line, or all image points on
    one line (a plane through the camera centre), each up to rounding: the second singular
    value of the centred points at most :data:`DEGENERATE_RTOL` times the first.
    """
    obj = np.asarray(object_points, float)
    img = np.asarray(image_points, float)
    n = len(np.unique(obj, axis=0)) if n_distinct is None else int(n_distinct)
    if n < MIN_DISTINCT:
        return f"{n} distinct points < {MIN_DISTINCT}"
    for name, a in (("object", obj), ("image", img)):
        c = a - a.mean(axis=0)
        ev = np.linalg.eigvalsh(c.T @ c)  # squared singular values, ascending
        if not ev[-2] > DEGENERATE_RTOL ** 2 * ev[-1]:
            return f"{name} points on one line"
    return ""


def _fail(reason: str) -> PnPSolution:
    return PnPSolution(False, np.full((3, 3), np.nan), np.full(3, np.nan), np.zeros(0, int),
                       float("nan"), reason)


def _solution(obj, img, K, rvec, tvec, inl, r2=None) -> PnPSolution:
    """The pose ``rvec, tvec`` with its inliers and their reprojection RMS (``r2``: the
    squared residuals of all points, if the caller has them)."""
    R, _ = cv2.Rodrigues(rvec)
    if r2 is None:
        r2 = _residuals2(obj[inl], img[inl], K, R, tvec)
    else:
        r2 = r2[inl]
    return PnPSolution(True, R, tvec.ravel(), inl, float(np.sqrt(np.mean(r2))), "", rvec)


def _residuals2(obj, img, K, R, tvec) -> np.ndarray:
    """Squared reprojection residuals (px^2) of the pinhole camera ``K [R | t]`` (no
    distortion: the projection of ``cv2.projectPoints`` to rounding)."""
    cam = obj @ R.T
    cam += np.asarray(tvec, float).ravel()
    du = K[0, 0] * (cam[:, 0] / cam[:, 2]) + K[0, 2] - img[:, 0]
    dv = K[1, 1] * (cam[:, 1] / cam[:, 2]) + K[1, 2] - img[:, 1]
    return du * du + dv * dv


def _check_pairs(object_points, image_points) -> tuple[np.ndarray, np.ndarray]:
    obj = np.ascontiguousarray(object_points, float).reshape(-1, 3)
    img = np.ascontiguousarray(image_points, float).reshape(-1, 2)
    if len(obj) != len(img):
        raise ValueError(f"image_points: {len(img)} pixels for {len(obj)} object points")
    return obj, img


def solve_pnp(object_points, image_points, K, *, reproj_px: float = RANSAC_REPROJ_PX,
              seed: int = 0, n_distinct: int | None = None) -> PnPSolution:
    """Camera pose from 2-D/3-D correspondences: RANSAC (EPnP samples), then LM on inliers.

    ``seed`` seeds OpenCV's global RNG before RANSAC, so the result is deterministic. A
    degenerate configuration (:func:`degeneracy`), of all points or of the RANSAC inliers,
    gives ``ok`` False with the reason. ``n_distinct``: the number of distinct object points,
    when the caller knows it (else counted).
    """
    obj, img = _check_pairs(object_points, image_points)
    if len(obj) < MIN_DISTINCT:
        return _fail(f"{len(obj)} points < {MIN_DISTINCT}")
    why = degeneracy(obj, img, n_distinct)
    if why:
        return _fail(why)
    cv2.setRNGSeed(int(seed))
    K = np.asarray(K, float)
    ok, rvec, tvec, inl = cv2.solvePnPRansac(obj, img, K, None, iterationsCount=200,
                                             reprojectionError=reproj_px, confidence=0.999,
                                             flags=cv2.SOLVEPNP_EPNP)
    if not ok or inl is None or len(inl) < 4:
        return _fail("RANSAC found no solution")
    inl = inl.ravel()
    if len(inl) < len(obj):
        why = degeneracy(obj[inl], img[inl])
        if why:
            return _fail(f"{why} (RANSAC inliers)")
    rvec, tvec = cv2.solvePnPRefineLM(obj[inl], img[inl], K, None, rvec, tvec, _LM_CRITERIA)
    return _solution(obj, img, K, rvec, tvec, inl)


def track_pnp(object_points, image_points, K, rvec, tvec, *,
              reproj_px: float = RANSAC_REPROJ_PX) -> PnPSolution | None:
    """Pose from a guess ``rvec, tvec`` (the previous estimate): Levenberg-Marquardt on the
    reprojection error (``cv2.solvePnP`` ITERATIVE with ``useExtrinsicGuess``), inliers
    within ``reproj_px`` of the result; if any point is outside, refined once on the inliers
    (when they are at least half of the points) and the inliers taken again from that pose.

    Returns None when the residual says the guess failed (in the end fewer than
    :data:`TRACK_MIN_INLIER_FRACTION` of the points are inliers): the caller runs RANSAC.
    The caller checks :func:`degeneracy` first.
    """
    obj, img = _check_pairs(object_points, image_points)
    K = np.asarray(K, float)
    ok, rv, tv = cv2.solvePnP(obj, img, K, None, rvec.copy(), tvec.copy(),
                              useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        return None
    inl, r2 = _inliers(obj, img, K, rv, tv, reproj_px)
    if len(inl) < len(obj):  # one refinement on the inliers, then the inliers of that pose
        # (a gross outlier pulls the first solution: up to half the points may fall outside)
        if 2 * len(inl) < len(obj) or degeneracy(obj[inl], img[inl]):
            return None
        ok, rv, tv = cv2.solvePnP(obj[inl], img[inl], K, None, rv, tv,
                                  useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            return None
        inl, r2 = _inliers(obj, img, K, rv, tv, reproj_px)
        if len(inl) < TRACK_MIN_INLIER_FRACTION * len(obj) or len(inl) < MIN_DISTINCT:
            return None
    return _solution(obj, img, K, rv, tv.reshape(3, 1), inl, r2)


def _inliers(obj, img, K, rvec, tvec, reproj_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the points whose reprojection is within ``reproj_px`` of their pixel, and
    the squared residuals of all points."""
    R, _ = cv2.Rodrigues(rvec)
    r2 = _residuals2(obj, img, K, R, tvec)
    return np.flatnonzero(r2 <= reproj_px * reproj_px), r2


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
    """Observe the map from the true ``pose`` and estimate the pose by PnP (see module doc).

    One attempt from scratch (RANSAC); along a walk, :class:`Tracker` starts from the
    previous estimate instead.
    """
    if min_points < 6:
        raise ValueError(f"min_points: PnP needs at least 6 points here, got {min_points!r}")
    idx, obs = observe(world, points, pose, camera, rng, sigma_px)
    if len(idx) < min_points:
        return _lost_before_pnp(len(idx), min_points)
    seed = int(rng.integers(2 ** 31)) if rng is not None else 0
    # the robot knows its feature noise: inliers within 4 sigma (99.97% of true matches)
    sol = solve_pnp(np.asarray(points, float)[idx], obs, camera.K, seed=seed,
                    reproj_px=max(RANSAC_REPROJ_PX, 4.0 * sigma_px))
    return _result(sol, len(idx), min_points)


def _lost_before_pnp(n_visible: int, min_points: int) -> Localization:
    return Localization(True, f"{n_visible} visible points < {min_points}", n_visible, 0,
                        np.full(3, np.nan), float("nan"), float("nan"))


def _result(sol: PnPSolution, n_visible: int, min_points: int) -> Localization:
    if not sol.ok:
        why = f" ({sol.reason})" if sol.reason else ""
        return Localization(True, f"PnP found no solution{why}", n_visible, 0,
                            np.full(3, np.nan), float("nan"), float("nan"))
    est, height = camera_pose(sol.R, sol.t)
    n_in = len(sol.inliers)
    lost = n_in < min_points
    return Localization(lost, f"{n_in} inliers < {min_points}" if lost else "", n_visible, n_in,
                        est, height, sol.rms_px)


class Tracker:
    """Localization at every step of a walk: the map checked once, PnP from the last pose.

    ``tracker(pose)`` observes the map from the true ``pose`` (as :func:`localize`) and
    estimates the pose with :func:`track_pnp` from the previous estimate; RANSAC
    (:func:`solve_pnp`) at the first call, after a loss, or when :func:`track_pnp` says the
    guess failed. The random stream is used as by :func:`localize` (pixel noise, then one
    draw for RANSAC's seed, drawn whether RANSAC runs or not), so a walk's other draws do not
    depend on which solver ran.

    Attributes
    ----------
    n_ransac, n_tracked : how many calls ran RANSAC and how many were solved from the last
        pose.
    """

    def __init__(self, world, points, camera: HumanoidCamera,
                 rng: np.random.Generator | None, *, sigma_px: float = PIXEL_SIGMA,
                 min_points: int = LOST_MIN_POINTS):
        if min_points < 6:
            raise ValueError(f"min_points: PnP needs at least 6 points here, got {min_points!r}")
        if sigma_px < 0:
            raise ValueError(f"sigma_px: must be >= 0, got {sigma_px!r}")
        self.rng = as_rng("rng", rng, optional=sigma_px == 0)
        self.view = MapView(world, points, camera)
        self.sigma_px, self.min_points = float(sigma_px), int(min_points)
        self.reproj_px = max(RANSAC_REPROJ_PX, 4.0 * self.sigma_px)
        pts = self.view.points
        _, first = np.unique(pts, axis=0, return_inverse=True)
        self._first = None if len(np.unique(first)) == len(pts) else first.ravel()
        self._guess = None
        self.n_ransac = self.n_tracked = 0

    def reset(self) -> None:
        """Forget the last pose: the next call starts with RANSAC."""
        self._guess = None

    def __call__(self, pose) -> Localization:
        view = self.view
        R, t = extrinsics(pose, view.camera.eye_height)
        idx, obs = view.visible(pose, R, t)
        if self.sigma_px > 0:
            obs = obs + self.rng.normal(0.0, self.sigma_px, obs.shape)
        if len(idx) < self.min_points:
            self._guess = None
            return _lost_before_pnp(len(idx), self.min_points)
        seed = int(self.rng.integers(2 ** 31)) if self.rng is not None else 0
        obj = view.points[idx]
        n_distinct = len(idx) if self._first is None else len(np.unique(self._first[idx]))
        why = degeneracy(obj, obs, n_distinct)
        sol = _fail(why) if why else None
        if sol is None and self._guess is not None:
            sol = track_pnp(obj, obs, view.K, *self._guess, reproj_px=self.reproj_px)
            self.n_tracked += sol is not None
        if sol is None:
            self.n_ransac += 1
            sol = solve_pnp(obj, obs, view.K, seed=seed, reproj_px=self.reproj_px,
                            n_distinct=n_distinct)
        loc = _result(sol, len(idx), self.min_points)
        self._guess = None if loc.lost else (sol.rvec, sol.t.reshape(3, 1))
        return loc
