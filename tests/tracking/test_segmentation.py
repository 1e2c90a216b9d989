"""Object extraction on synthetic scans with known objects."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.tracking.segmentation import segment_scan


def synthetic_scan(circles, n=361, max_range=8.0, wall=None):
    """Exact ranges of a 180 deg scan from the origin (heading +x) against circles."""
    ang = np.deg2rad(np.linspace(-90, 90, n))
    r = np.full(n, max_range)
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    for cx, cy, rad in circles:
        b = d @ np.array([cx, cy])
        disc = b * b - (cx * cx + cy * cy - rad * rad)
        t = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        t[t <= 0] = np.inf
        r = np.minimum(r, t)
    if wall is not None:  # wall x = wall
        with np.errstate(divide="ignore"):
            t = np.where(d[:, 0] > 1e-9, wall / d[:, 0], np.inf)
        r = np.minimum(r, t)
    r[r >= max_range] = max_range
    return r, ang


def test_known_objects_found_with_centres():
    circles = [(2.0, -1.0, 0.25), (3.0, 0.5, 0.25), (4.0, 2.0, 0.3)]
    r, a = synthetic_scan(circles)
    obj = segment_scan(r, a, max_range=8.0)
    assert len(obj) == 3
    # cog lies between the visible surface and the centre, within one radius of the centre
    for (cx, cy, rad), g in zip(sorted(circles, key=lambda c: np.arctan2(c[1], c[0])),
                                obj.cog, strict=True):
        assert np.hypot(g[0] - cx, g[1] - cy) < rad
    assert np.all(obj.extent < 0.7)
    assert obj.n_points.sum() == obj.points.shape[0]
    assert np.all(np.diff(obj.first_beam) > 0)


def test_person_in_front_of_wall_split_by_range_jump():
    r, a = synthetic_scan([(2.0, 0.0, 0.25)], wall=5.0)
    obj = segment_scan(r, a, max_range=8.0)
    # wall left part, person, wall right part
    assert len(obj) == 3
    mid = obj.cog[1]
    assert np.hypot(mid[0] - 2.0, mid[1]) < 0.25


def test_pose_transform():
    r, a = synthetic_scan([(2.0, 0.0, 0.25)])
    obj0 = segment_scan(r, a, (0, 0, 0), max_range=8.0)
    obj1 = segment_scan(r, a, (1.0, 2.0, np.pi / 2), max_range=8.0)
    assert obj1.cog[0] == pytest.approx([1.0 - obj0.cog[0, 1], 2.0 + obj0.cog[0, 0]])


def test_empty_and_no_echo():
    assert len(segment_scan([], [], max_range=8.0)) == 0
    a = np.linspace(-1, 1, 11)
    assert len(segment_scan(np.full(11, 8.0), a, max_range=8.0)) == 0
    assert len(segment_scan(np.full(11, np.nan), a, max_range=8.0)) == 0
    # a single-beam echo is below min_points
    r = np.full(11, 8.0)
    r[4] = 2.0
    assert len(segment_scan(r, a, max_range=8.0)) == 0
    assert len(segment_scan(r, a, max_range=8.0, min_points=1)) == 1


def test_single_object_and_errors():
    r, a = synthetic_scan([(1.5, 0.0, 0.25)])
    obj = segment_scan(r, a, max_range=8.0)
    assert len(obj) == 1
    assert obj.object_points(0).shape[0] == obj.n_points[0]
    with pytest.raises(ValueError):
        segment_scan(r, a[:-1], max_range=8.0)
    with pytest.raises(ValueError):
        segment_scan(r, a, max_range=8.0, split_dist=0.0)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 9.0), min_size=0, max_size=60), st.floats(0.05, 1.0))
def test_segmentation_invariants(r, split):
    r = np.asarray(r, dtype=float)
    a = np.linspace(-np.pi / 2, np.pi / 2, max(len(r), 1))[: len(r)]
    obj = segment_scan(r, a, max_range=8.0, split_dist=split, min_points=1)
    assert obj.n_points.sum() == obj.points.shape[0] == obj.labels.size
    if len(obj):
        assert np.all(np.diff(obj.labels) >= 0)  # objects numbered in beam order
        for k in range(len(obj)):
            p = obj.object_points(k)
            assert np.allclose(obj.cog[k], p.mean(axis=0))
            # consecutive points of one object are never farther apart than split_dist
            assert np.all(np.linalg.norm(np.diff(p, axis=0), axis=1) <= split + 1e-12)
