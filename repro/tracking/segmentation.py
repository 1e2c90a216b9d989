"""Object extraction from a laser scan (Kluge 2002, section 2, reconstructed).

The surviving text of the paper states that objects are extracted from each scan and that
each object is a set of scan points with a centre of gravity (section 5 compares with a
tracker "based on a greedy nearest neighbor search among the objects' centers of gravity";
section 6 speaks of "composed objects" that extraction "fails to properly split").  The
extraction rule itself is in the missing section 2.  We use the standard rule for a scanning
range finder: walk along the beams in angular order and start a new object wherever two
consecutive valid points are further apart than ``split_dist`` (a range discontinuity) or a
beam returns no echo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ScanObjects", "segment_scan", "scan_points"]


@dataclass(frozen=True)
class ScanObjects:
    """The objects extracted from one scan.

    Attributes
    ----------
    points : (n, 2) float array
        All valid scan points (world frame), in beam order.
    labels : (n,) int array
        Object index of every point in ``points``; objects are numbered in beam order.
    cog : (m, 2) float array
        Centre of gravity of every object, ``cog_k = mean of its points``.
    extent : (m,) float array
        Distance between the first and the last point of every object (its visible width).
    n_points : (m,) int array
        Number of points of every object.
    first_beam, last_beam : (m,) int arrays
        Beam indices delimiting each object in the original scan.
    """

    points: np.ndarray
    labels: np.ndarray
    cog: np.ndarray
    extent: np.ndarray
    n_points: np.ndarray
    first_beam: np.ndarray
    last_beam: np.ndarray

    def __len__(self) -> int:
        return int(self.cog.shape[0])

    def object_points(self, k: int) -> np.ndarray:
        """Points of object ``k``."""
        return self.points[self.labels == k]

    @staticmethod
    def empty() -> ScanObjects:
        """No objects (empty scan, or every beam at maximum range)."""
        z2 = np.zeros((0, 2))
        zi = np.zeros(0, dtype=int)
        return ScanObjects(z2, zi, z2.copy(), np.zeros(0), zi.copy(), zi.copy(), zi.copy())


def scan_points(ranges, angles, pose, max_range: float) -> tuple[np.ndarray, np.ndarray]:
    """World-frame points of the beams that returned an echo.

    Returns
    -------
    points : (n, 2) array and beam : (n,) int array (index of each point's beam).
    A beam is invalid when its range is not finite, not positive, or ``>= max_range``.
    """
    ranges = np.asarray(ranges, dtype=float).ravel()
    angles = np.asarray(angles, dtype=float).ravel()
    if ranges.shape != angles.shape:
        raise ValueError(f"ranges {ranges.shape} and angles {angles.shape} differ in shape")
    x, y, th = (float(v) for v in pose)
    valid = np.isfinite(ranges) & (ranges > 0.0) & (ranges < max_range)
    beam = np.flatnonzero(valid)
    r = ranges[beam]
    a = angles[beam] + th
    pts = np.column_stack([x + r * np.cos(a), y + r * np.sin(a)])
    return pts, beam


def segment_scan(
    ranges,
    angles,
    pose=(0.0, 0.0, 0.0),
    *,
    max_range: float,
    split_dist: float = 0.3,
    min_points: int = 2,
) -> ScanObjects:
    """Split a scan into objects at range discontinuities.

    Two consecutive valid points ``p_i, p_{i+1}`` belong to the same object iff their beams are
    adjacent (no beam without echo between them) and ``||p_{i+1} - p_i|| <= split_dist``.
    Objects with fewer than ``min_points`` points are dropped (single-beam mixed pixels).

    Parameters
    ----------
    ranges, angles : (B,) arrays
        Laser ranges (m) and beam angles relative to the heading (rad).
    pose : (x, y, theta)
        Sensor pose; points and centres of gravity are returned in the world frame.
    max_range : float
        Beams at or beyond it are "no echo" and break objects.
    split_dist : float
        Discontinuity threshold (m).
    min_points : int
        Minimum points per object.

    Returns
    -------
    ScanObjects
        Empty (``len == 0``) for an empty scan or one without echoes.
    """
    if split_dist <= 0:
        raise ValueError(f"split_dist must be > 0, got {split_dist}")
    pts, beam = scan_points(ranges, angles, pose, max_range)
    if pts.shape[0] == 0:
        return ScanObjects.empty()
    gap = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    brk = (gap > split_dist) | (np.diff(beam) > 1)
    seg = np.concatenate([[0], np.cumsum(brk)])
    counts = np.bincount(seg)
    keep = counts >= max(int(min_points), 1)
    pmask = keep[seg]
    if not pmask.any():
        return ScanObjects.empty()
    pts = pts[pmask]
    beam = beam[pmask]
    seg = seg[pmask]
    # renumber kept segments 0..m-1 in beam order
    new_id = np.cumsum(keep) - 1
    labels = new_id[seg]
    n_points = counts[keep]
    starts = np.concatenate([[0], np.cumsum(n_points)[:-1]])
    ends = starts + n_points - 1
    sums = np.add.reduceat(pts, starts, axis=0)
    cog = sums / n_points[:, None]
    extent = np.linalg.norm(pts[ends] - pts[starts], axis=1)
    return ScanObjects(
        points=pts,
        labels=labels,
        cog=cog,
        extent=extent,
        n_points=n_points.astype(int),
        first_beam=beam[starts],
        last_beam=beam[ends],
    )
