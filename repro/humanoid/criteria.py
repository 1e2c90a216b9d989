"""Visibility criteria of a view and the goodness of fit (sec. 5 of the paper, eqs 5-7).

* eccentricity (eq 5): distance from the image centre (u_c, v_c) to the mean of the
  reprojected points;
* dispersion (eq 6): ``d = pi sqrt(det(U^T U)) / (4 u_c v_c)`` with U the (n, 2) visible
  points centred on their mean: the area of the ellipse with semi-axes the square roots of
  the eigenvalues of ``U^T U`` relative to the image area ``4 u_c v_c = W H``. ``U^T U`` is a
  scatter matrix (not divided by n), so d grows with the number of points and can exceed 1:
  the paper's Table 1 has d up to 2.93 and its Fig. 4 ellipses are "bigger than the image";
* population: the number of reprojected points inside the image;
* goodness (eq 7): ``f = C w``, rows of C the (e, d, p) of the directions (l, m, r), each
  column of C scaled to unit length, ``w = (w_e, w_d, w_p) = (0.5, 0.4, 0.1)`` (sec. 5.1);
  the direction with the largest f is chosen. Note that the rule *rewards* eccentricity.

Pixel coordinates follow OpenCV (pixel centres at integers), so the image centre is
``((W - 1) / 2, (H - 1) / 2)`` and the half-sizes in eq 6 are ``u_c = W / 2``, ``v_c = H / 2``.
A view with no point has e = d = p = 0; with one point d = 0.
"""

from __future__ import annotations

import numpy as np

WEIGHTS = (0.5, 0.4, 0.1)  # (w_e, w_d, w_p), sec. 5.1


def _uv(uv) -> np.ndarray:
    uv = np.asarray(uv, float).reshape(-1, 2) if np.size(uv) else np.zeros((0, 2))
    if not np.all(np.isfinite(uv)):
        raise ValueError("uv: pixel coordinates contain NaN or infinite values")
    return uv


def image_centre(image_size) -> np.ndarray:
    """(u_c, v_c) in OpenCV pixel coordinates."""
    w, h = image_size
    return np.array([(w - 1) / 2, (h - 1) / 2])


def eccentricity(uv, image_size) -> float:
    """Eq 5: distance (px) from the image centre to the mean of the points (0 if none)."""
    uv = _uv(uv)
    if len(uv) == 0:
        return 0.0
    return float(np.hypot(*(image_centre(image_size) - uv.mean(axis=0))))


def scatter(uv) -> np.ndarray:
    """``U^T U`` of the points centred on their mean (2 x 2)."""
    uv = _uv(uv)
    U = uv - uv.mean(axis=0) if len(uv) else uv
    return U.T @ U


COLLINEAR_RTOL = 1e-10


def scatter_det(S) -> float:
    """``det(S)`` of a 2 x 2 scatter matrix, set to 0 for points collinear up to rounding.

    ``det = s_uu s_vv - s_uv^2`` cancels for collinear points (always for two): its rounding
    error, ~1e-16 s_uu s_vv, would survive the square root of eq 6 and then be blown up to
    a unit-length column by the normalisation of eq 7. Below ``COLLINEAR_RTOL * s_uu s_vv``
    the determinant is taken as exactly 0.
    """
    suu, svv, suv = float(S[0, 0]), float(S[1, 1]), float(S[0, 1])
    det = suu * svv - suv * suv
    return det if det > COLLINEAR_RTOL * suu * svv else 0.0


def dispersion(uv, image_size) -> float:
    """Eq 6: ``pi sqrt(det(U^T U)) / (4 u_c v_c)`` with ``4 u_c v_c = W H``."""
    uv = _uv(uv)
    if len(uv) < 2:
        return 0.0
    w, h = image_size
    return float(np.pi * np.sqrt(scatter_det(scatter(uv))) / (w * h))


def view_criteria(uv, image_size) -> np.ndarray:
    """(e, d, p) of one view (eqs 5, 6 and the count), in one pass over the points."""
    return criteria_of(_uv(uv), image_size)


def criteria_of(uv: np.ndarray, image_size) -> np.ndarray:
    """:func:`view_criteria` of an (n, 2) float array of finite pixels, unchecked (for the
    control cycle, whose projected views are finite by construction)."""
    n = len(uv)
    if n == 0:
        return np.zeros(3)
    mean = uv.mean(axis=0)
    e = float(np.hypot(*(image_centre(image_size) - mean)))
    if n < 2:
        return np.array([e, 0.0, 1.0])
    U = uv - mean
    w, h = image_size
    d = float(np.pi * np.sqrt(scatter_det(U.T @ U)) / (w * h))
    return np.array([e, d, float(n)])


def normalise_columns(C) -> np.ndarray:
    """Each column of C scaled to unit Euclidean length (an all-zero column stays zero)."""
    C = np.asarray(C, float)
    norms = np.sqrt(np.nansum(C ** 2, axis=0))
    return C / np.where(norms > 0, norms, 1.0)


def goodness(C, weights=WEIGHTS) -> np.ndarray:
    """Eq 7: ``f = C_n w`` with ``C_n`` the column-normalised visibility matrix.

    Parameters
    ----------
    C : (k, 3) rows (e, d, p) per direction; a row of NaN (a direction that does not exist)
        gets f = NaN and takes no part in the normalisation.
    weights : (w_e, w_d, w_p).
    """
    C = np.asarray(C, float)
    if C.ndim != 2 or C.shape[1] != 3:
        raise ValueError(f"C: expected a (k, 3) matrix of (e, d, p) rows, got shape {C.shape}")
    w = check_weights(weights)
    if np.any(C[np.isfinite(C)] < 0):
        raise ValueError("C: criteria must be >= 0")
    return normalise_columns(C) @ w


def check_weights(weights) -> np.ndarray:
    """``weights`` as three finite numbers (w_e, w_d, w_p); ValueError otherwise."""
    w = np.asarray(weights, float)
    if w.shape != (3,) or not np.all(np.isfinite(w)):
        raise ValueError(f"weights: expected three finite numbers, got {weights!r}")
    return w


def best(f) -> int:
    """Index of the largest goodness (NaN rows ignored; ties go to the first)."""
    f = np.asarray(f, float)
    if not np.any(np.isfinite(f)):
        raise ValueError("f: no direction has a finite goodness")
    return int(np.nanargmax(f))


def dispersion_ellipse(uv) -> tuple[np.ndarray, np.ndarray, float]:
    """The ellipse of eq 6: centre (mean), semi-axes sqrt(eigenvalues of U^T U), angle (rad).

    Its area is ``pi sqrt(det(U^T U))``, the numerator of eq 6.
    """
    uv = _uv(uv)
    if len(uv) == 0:
        return np.full(2, np.nan), np.zeros(2), 0.0
    vals, vecs = np.linalg.eigh(scatter(uv))
    axes = np.sqrt(np.clip(vals[::-1], 0.0, None))
    major = vecs[:, 1]
    return uv.mean(axis=0), axes, float(np.arctan2(major[1], major[0]))
