"""Promising walking directions from the 3-D map (sec. 4 of the paper, eqs 1-3).

Angles ``theta`` are measured in the walking plane of the camera, from its x axis (right)
towards its optical axis z (forward): ``theta = pi/2`` is straight ahead, ``theta > pi/2``
to the left. Section 6 of the paper turns such an angle into the turn ``theta_d = pi/2 -
theta``; :func:`heading_of` gives the corresponding world heading.

Transcription notes (the text as extracted, compared with the linear algebra it describes):

* Eq 1 diagonalises ``X^T X`` of the points themselves, not of the centred points. We keep
  that: the leading eigenvector of the second-moment matrix about the camera points *at* the
  mass of points in front, which is what a walking direction needs (the centred covariance
  of points on a wall would give a direction parallel to the wall).
* ``theta_m = tan^-1(p(2)/p(1))`` loses the quadrant and the eigenvector's sign is arbitrary;
  we orient the eigenvector forward (z > 0) and use ``atan2``, so ``theta`` lies in [0, pi].
* With the eigenvectors as the *columns* of P, rotating the points into the eigenbasis is
  ``X' = P^T X^T`` (the text prints ``P X^T``, which is the inverse rotation unless P is
  symmetric) and the way back is ``X = P X'``. The minor eigenvector is taken as the leading
  one turned by +90 deg, so the sign of the second rotated coordinate means "left of the
  principal direction".
* Eq 3 as extracted reads ``X'_l = (I t) X'^T`` and ``X'_r = (I - t) X'^T`` while the text
  speaks of a logical not: the intended masks are ``diag(t)`` and ``diag(not t)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.sensors.projection import camera_extrinsics

ON_AXIS_RTOL = 1e-12


@dataclass(frozen=True)
class Directions:
    """The three promising directions of eq 1-3 for one set of walking-plane points.

    Attributes
    ----------
    theta_l, theta_m, theta_r : angles (rad) in the camera's walking plane (see module doc);
        ``nan`` for a side whose half of the points is empty.
    P : (2, 2) eigenvectors of X^T X as columns: the leading one (oriented forward), then its
        left normal.
    eigenvalues : (2,) leading, minor.
    left : (n,) bool, the vector t of eq 2 (True: left of the principal direction).
    """

    theta_l: float
    theta_m: float
    theta_r: float
    P: np.ndarray
    eigenvalues: np.ndarray
    left: np.ndarray

    @property
    def thetas(self) -> np.ndarray:
        """(theta_l, theta_m, theta_r), the row order of eq 7."""
        return np.array([self.theta_l, self.theta_m, self.theta_r])


def walking_plane(points, pose, eye_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Map points in camera coordinates projected on the walking (xz) plane (sec. 4).

    Parameters
    ----------
    points : (M, 3) world points; pose : (x, y, theta) of the camera base; eye_height : m.

    Returns
    -------
    X : (n, 2) columns (x, z) of the points in front of the camera (z > 0).
    index : (n,) indices of those points in ``points``.
    """
    pts = _points3(points)
    R, t = camera_extrinsics(pose, eye_height)
    x = pts @ R[0]  # camera x (right); camera y (down) is not needed
    x += t[0]
    z = pts @ R[2]  # camera z (forward)
    z += t[2]
    front = z > 0
    X = np.empty((int(front.sum()), 2), order="F")  # contiguous columns x and z
    X[:, 0], X[:, 1] = x[front], z[front]
    return X, np.flatnonzero(front)


def leading_direction(xx: float, xz: float, zz: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigen-decomposition of ``X^T X = [[xx, xz], [xz, zz]]`` (eq 1; the sums of x^2, x z
    and z^2 over the points): the leading eigenvector oriented forward (z >= 0).

    Returns ``(P, eigenvalues)`` with P's columns the leading eigenvector and its left normal.
    """
    vals, vecs = np.linalg.eigh(np.array([[xx, xz], [xz, zz]], float))
    lead = vecs[:, 1]
    if lead[1] < 0 or (lead[1] == 0 and lead[0] < 0):
        lead = -lead
    normal = np.array([-lead[1], lead[0]])
    return np.column_stack([lead, normal]), vals[::-1]


def _angle(P: np.ndarray) -> float:
    return float(np.arctan2(P[1, 0], P[0, 0]))


def promising_directions(X) -> Directions:
    """theta_m from eq 1, the split of eq 2-3, and theta_l, theta_r of the two halves.

    Parameters
    ----------
    X : (n, 2) walking-plane points (x, z) in camera coordinates, all in front (z > 0).

    Raises
    ------
    ValueError
        if X is not (n, 2), not finite, or has fewer than 2 points.
    """
    X = np.asarray(X, float)
    if X.ndim != 2 or X.shape[1] != 2:
        raise ValueError(f"X: expected an (n, 2) array of (x, z) points, got shape {X.shape}")
    if len(X) < 2:
        raise ValueError(f"X: need at least 2 points in front of the camera, got {len(X)}")
    if not np.all(np.isfinite(X)):
        raise ValueError("X: points contain NaN or infinite coordinates")
    x, z = X[:, 0], X[:, 1]
    xx, xz, zz = x * x, x * z, z * z
    P, vals = leading_direction(xx.sum(), xz.sum(), zz.sum())
    # eq 2 on the second row of X' = P^T X^T; a point on the principal axis up to rounding
    # (|x'_2| <= 1e-12 |x|) counts as x'_2 = 0, i.e. right
    side = x * P[0, 1] + z * P[1, 1]
    t = (side > 0) & (side * side > ON_AXIS_RTOL ** 2 * (xx + zz))
    n_left = int(np.count_nonzero(t))
    sides = []
    # eq 3 with diag(t) and diag(not t): the moments of each half are masked sums (rotating
    # the kept rows back with P returns the original points of that half)
    for mask, count in ((t.astype(float), n_left), ((~t).astype(float), len(x) - n_left)):
        if count:
            sides.append(_angle(leading_direction(xx @ mask, xz @ mask, zz @ mask)[0]))
        else:
            sides.append(float("nan"))
    return Directions(theta_l=sides[0], theta_m=_angle(P), theta_r=sides[1], P=P,
                      eigenvalues=vals, left=t)


def heading_of(theta, camera_heading: float):
    """World heading (rad) of the walking-plane direction ``theta`` of a camera."""
    return camera_heading + np.asarray(theta, float) - np.pi / 2


def _points3(points) -> np.ndarray:
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points: expected an (M, 3) array, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points: map points contain NaN or infinite coordinates")
    return pts
