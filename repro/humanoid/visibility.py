"""Which map points the camera sees: in front, inside the image, not hidden by a wall.

The same test as :func:`repro.sensors.projection.project_points` with its occlusion test
(:func:`repro.sensors.projection.occluded` on :func:`repro.sensors.raycast.intersect_all`),
written for the humanoid's control cycle, where it runs once per step on a static map:

* the arguments are checked once, when a :class:`MapView` is made (the map points, the camera),
  not on every call;
* the world's wall segments are static between door or object changes: their per-segment
  constants (edge vectors, lengths, end slack, vertical extent) are computed once and reused
  while ``world.segments()`` returns the same (cached) object, and recomputed when it does
  not (a door opened, an object moved);
* the occlusion test of the points inside the image against every segment is one compiled
  loop (numba) with the same floating-point operations, in the same order, as the numpy
  version, so the visible sets are the same (``tests/humanoid/test_visibility.py`` checks
  this against :func:`~repro.sensors.projection.project_points` on random poses and at the
  corner and on-wall cases).

Worlds with round objects or people (``world.circles()`` not empty) fall back to
:func:`~repro.sensors.projection.occluded` for the occlusion test.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from repro.checks import as_points, as_pose
from repro.humanoid.camera import HumanoidCamera
from repro.sensors.first_hit import on_segment, segment_constants
from repro.sensors.projection import OCCLUSION_MARGIN, occluded
from repro.sensors.raycast import EPS

__all__ = ["MapView", "extrinsics"]


def extrinsics(pose, eye_height: float) -> tuple[np.ndarray, np.ndarray]:
    """World-to-camera ``R, t`` of :func:`repro.sensors.projection.camera_extrinsics` (pan 0)
    without its argument checks: for poses that the control cycle itself produced."""
    x, y, theta = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[s, -c, 0.0], [0.0, 0.0, -1.0], [c, s, 0.0]])
    t = -R @ np.array([x, y, eye_height])
    return R, t


@njit(cache=True, error_model="numpy")
def _occluded_segments(o, pts, eye, a, e, length, slack, bottom, height, on):
    """The occlusion test of :func:`repro.sensors.projection.occluded` against segments only.

    o (2,) eye position; pts (R, 3) points; a, e (N, 2) segment starts and edge vectors;
    length, slack (N,); bottom, height (N,) vertical extent; on (N,) eye within EPS of the
    segment.  Per point: the ray from the eye towards it, its distance t to every segment
    (``_ray_segments``), the end hits joined where no other surface lies at that distance
    (``_join_ends``), and the blocking test of ``occluded``.
    """
    n_pts, n_seg = pts.shape[0], a.shape[0]
    out = np.zeros(n_pts, dtype=np.bool_)
    t_hit = np.empty(n_seg)
    t_end = np.empty(n_seg)
    use = np.zeros(n_seg, dtype=np.bool_)
    for r in range(n_pts):
        dx = pts[r, 0] - o[0]
        dy = pts[r, 1] - o[1]
        dist = np.sqrt(dx * dx + dy * dy)
        if not dist > 1e-9:
            continue  # a point at the eye is never occluded
        ux = dx / dist
        uy = dy / dist
        nrm = np.sqrt(ux * ux + uy * uy)  # intersect_all normalises the direction again
        d0 = ux / nrm
        d1 = uy / nrm
        any_end = False
        for n in range(n_seg):
            e0 = e[n, 0]
            e1 = e[n, 1]
            denom = d0 * e1 - d1 * e0
            ao0 = a[n, 0] - o[0]
            ao1 = a[n, 1] - o[1]
            t = (ao0 * e1 - ao1 * e0) / denom
            u = (ao0 * d1 - ao1 * d0) / denom
            ahead = abs(denom) > EPS and t > 0
            ok = ahead and u >= 0 and u <= 1
            t_hit[n] = t if ok else np.inf
            end = ahead and not ok and u >= -slack[n] and u <= 1 + slack[n]
            if on[n]:
                t_hit[n] = 0.0
                end = False
            t_end[n] = t if end else np.inf
            any_end = any_end or end
        if any_end:  # _join_ends: an end hit counts where no surface (before the join)
            for n in range(n_seg):  # lies at that distance
                use[n] = False
                if t_end[n] < np.inf:
                    use[n] = True
                    for m in range(n_seg):
                        if abs(t_hit[m] - t_end[n]) <= EPS:
                            use[n] = False
                            break
            for n in range(n_seg):
                if use[n]:
                    t_hit[n] = t_end[n]
        limit = dist - OCCLUSION_MARGIN
        for n in range(n_seg):
            t = t_hit[n]
            if t < limit:
                z_at = eye + (pts[r, 2] - eye) * t / dist
                if z_at >= bottom[n] and z_at <= height[n]:
                    out[r] = True
                    break
    return out


@njit(cache=True, error_model="numpy")
def _on_segments(o, a, e, length):
    """Eye within EPS of each segment (``repro.sensors.raycast._on_segments``, one origin)."""
    on = np.zeros(a.shape[0], dtype=np.bool_)
    for n in range(a.shape[0]):
        on[n] = on_segment(o[0], o[1], a, e, length, n, EPS)
    return on


class MapView:
    """The map points as the camera sees them from a pose: checked once, then fast calls.

    Parameters
    ----------
    world : the world (its segments occlude; its circles, if any, too).
    points : (M, 3) finite world map points (checked here, once).
    camera : :class:`~repro.humanoid.camera.HumanoidCamera`.
    """

    def __init__(self, world, points, camera: HumanoidCamera):
        if not isinstance(camera, HumanoidCamera):
            raise TypeError(f"camera: expected a HumanoidCamera, got {type(camera).__name__}")
        if not (callable(getattr(world, "segments", None))
                and callable(getattr(world, "circles", None))):
            raise TypeError(f"world must be a repro.world.World, got {type(world).__name__}")
        if not camera.eye_height < world.ceiling_height:
            raise ValueError(f"camera.eye_height must be below the ceiling "
                             f"({world.ceiling_height} m), got {camera.eye_height!r}")
        self.world = world
        self.points = np.ascontiguousarray(as_points("points", points, 3))
        self.camera = camera
        self.K = camera.K
        self._seg_key = None
        self._seg = None

    def _segments(self):
        """Per-segment constants of the world's walls, recomputed when they change."""
        seg = self.world.segments()
        if seg is not self._seg_key:
            e, length, slack = segment_constants(seg.a, seg.b, EPS)
            self._seg = (np.ascontiguousarray(seg.a, float), e,
                         length, slack, np.ascontiguousarray(seg.bottom, float),
                         np.ascontiguousarray(seg.height, float))
            self._seg_key = seg
        return self._seg

    def visible(self, pose, R=None, t=None) -> tuple[np.ndarray, np.ndarray]:
        """Indices of the visible map points and their (noise-free) pixels from ``pose``.

        ``R, t`` (world to camera) may be passed when the caller has them (computed once per
        cycle); otherwise they are computed from ``pose``.
        """
        pose = as_pose("pose", pose)
        eye = self.camera.eye_height
        if R is None:
            R, t = extrinsics(pose, eye)
        pts = self.points
        cam = pts @ R.T
        cam += t
        z = cam[:, 2]
        K = self.K
        w, h = self.camera.image_size
        with np.errstate(divide="ignore", invalid="ignore"):
            u = K[0, 0] * (cam[:, 0] / z) + K[0, 2]
            v = K[1, 1] * (cam[:, 1] / z) + K[1, 2]
            inside = (z > 1e-6) & (u >= -0.5) & (u <= w - 0.5) & (v >= -0.5) & (v <= h - 0.5)
        idx = np.flatnonzero(inside)
        if len(idx):
            hidden = self._occluded(pts[idx], pose, eye)
            idx = idx[~hidden]
        return idx, np.column_stack([u[idx], v[idx]])

    def _occluded(self, pts, pose, eye) -> np.ndarray:
        if len(self.world.circles()):
            return occluded(self.world, pts, pose, eye)
        a, e, length, slack, bottom, height = self._segments()
        o = np.array([pose[0], pose[1]])
        on = _on_segments(o, a, e, length)
        return _occluded_segments(o, pts, float(eye), a, e, length, slack, bottom, height, on)
