"""Directions, synthetic views and goodness for one camera pose (Algorithm 1, lines 5-8).

:func:`evaluate_pose` is what the robot computes at each step: the promising directions from
the map points in front of it (sec. 4), one synthetic view per direction at the horizon
(eq 4), the criteria of each view (eqs 5-6) and the goodness f = C w (eq 7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repro.humanoid.camera import HumanoidCamera
from repro.humanoid.criteria import WEIGHTS, best, check_weights, criteria_of, normalise_columns
from repro.humanoid.directions import (
    Directions,
    heading_of,
    promising_directions,
    walking_plane,
)
from repro.humanoid.views import project_views, view_matrices, view_pose

SIDES = ("left", "middle", "right")


@dataclass(frozen=True)
class Evaluation:
    """The outcome of lines 5-8 of Algorithm 1 at one pose; rows in the order (l, m, r).

    Attributes
    ----------
    directions : the promising directions (camera walking-plane angles).
    headings : (3,) world headings of the three directions (NaN where a side is empty).
    view_poses : (3, 3) camera base poses of the synthetic views.
    views : three (n_k, 2) arrays of reprojected points inside each view.
    C : (3, 3) raw criteria (e, d, p) per row; NaN rows for missing directions.
    f : (3,) goodness; ``best`` the index of the largest; ``best_heading`` its heading.
    """

    directions: Directions
    headings: np.ndarray
    view_poses: np.ndarray
    views: list
    C: np.ndarray
    f: np.ndarray
    best: int

    @property
    def best_heading(self) -> float:
        return float(self.headings[self.best])


def evaluate_pose(points, pose, camera: HumanoidCamera, horizon: float = 1.0,
                  weights=WEIGHTS) -> Evaluation:
    """Promising directions and their goodness for a camera at ``pose`` (world frame).

    Parameters
    ----------
    points : (M, 3) world map points; pose : (x, y, heading) of the camera base.
    camera : intrinsics and eye height; horizon : translation of the synthetic views (m).
    weights : (w_e, w_d, w_p) of eq 7.

    Raises
    ------
    ValueError
        if fewer than 2 map points lie in front of the camera, or horizon < 0.
    """
    if not horizon >= 0:
        raise ValueError(f"horizon: must be >= 0 m, got {horizon!r}")
    w = check_weights(weights)
    X, _ = walking_plane(points, pose, camera.eye_height)  # checks points and pose
    dirs = promising_directions(X)
    headings = heading_of(dirs.thetas, float(pose[2]))
    ok = np.isfinite(headings)
    mats = view_matrices(pose, headings[ok], horizon, camera.K, camera.eye_height)
    projected = iter(project_views(points, mats, camera.image_size))
    views, rows, vposes = [], [], []
    for h, good in zip(headings, ok, strict=True):
        if good:
            uv = next(projected)  # finite pixels inside the image: no further checks
            views.append(uv)
            rows.append(criteria_of(uv, camera.image_size))
            vposes.append(view_pose(pose, h, horizon))
        else:
            views.append(np.zeros((0, 2)))
            rows.append(np.full(3, np.nan))
            vposes.append(np.full(3, np.nan))
    C = np.array(rows)
    f = normalise_columns(C) @ w  # eq 7 (criteria.goodness without its checks: C >= 0 here)
    return Evaluation(directions=dirs, headings=headings, view_poses=np.array(vposes),
                      views=views, C=C, f=f, best=best(f))
