"""The object-extraction rule pinned to its definition: consecutive valid points belong to
one object iff their beams are adjacent and their Euclidean distance is <= split_dist (not the
range difference); objects with fewer than min_points points are dropped; cog is the mean of
the points; extent the first-to-last distance."""

import math

import numpy as np
import pytest

from repro.tracking.segmentation import scan_points, segment_scan


def _scan(ranges, step_deg):
    r = np.asarray(ranges, float)
    a = np.deg2rad(step_deg * np.arange(r.size))
    return r, a


def test_equal_ranges_split_when_the_chord_exceeds_split_dist():
    # range 2 m, beams 10 deg apart: chord 2 * 2 * sin(5 deg) = 0.3486 m
    r, a = _scan([2.0] * 4, 10.0)
    chord = 4 * math.sin(math.radians(5))
    assert len(segment_scan(r, a, max_range=8.0, split_dist=chord - 1e-6, min_points=1)) == 4
    assert len(segment_scan(r, a, max_range=8.0, split_dist=chord + 1e-6, min_points=1)) == 1


def test_split_threshold_is_inclusive_and_uses_point_distance():
    # two beams along the same direction family: beam 0 at 0 deg, beam 1 at 0 deg + eps
    a = np.array([0.0, 1e-9, 2e-9, 3e-9])
    r = np.array([1.0, 1.25, 1.5, 2.0])  # gaps 0.25, 0.25, 0.5
    obj = segment_scan(r, a, max_range=8.0, split_dist=0.25 + 1e-7, min_points=1)
    assert obj.n_points.tolist() == [3, 1]
    obj = segment_scan(r, a, max_range=8.0, split_dist=0.5 + 1e-7, min_points=1)
    assert obj.n_points.tolist() == [4]
    obj = segment_scan(r, a, max_range=8.0, split_dist=0.25 - 1e-7, min_points=1)
    assert obj.n_points.tolist() == [1, 1, 1, 1]


def test_default_split_dist_is_0_3_m():
    a = np.array([0.0, 1e-9, 2e-9])
    assert segment_scan([1.0, 1.29, 1.58], a, max_range=8.0).n_points.tolist() == [3]
    assert len(segment_scan([1.0, 1.31, 1.62], a, max_range=8.0, min_points=1)) == 3


def test_no_echo_beam_breaks_an_object_and_min_points_drops_small_ones():
    r, a = _scan([2.0, 2.0, 9.0, 2.0, 2.0, 2.0, 2.0], 0.5)
    obj = segment_scan(r, a, max_range=8.0, split_dist=0.3, min_points=2)
    assert obj.n_points.tolist() == [2, 4]
    assert obj.first_beam.tolist() == [0, 3] and obj.last_beam.tolist() == [1, 6]
    obj = segment_scan(r, a, max_range=8.0, split_dist=0.3, min_points=3)
    assert obj.n_points.tolist() == [4]
    assert obj.labels.tolist() == [0, 0, 0, 0]
    # a range equal to max_range is no echo
    obj = segment_scan([2.0, 8.0, 2.0], np.deg2rad([0, 0.5, 1.0]), max_range=8.0, min_points=1)
    assert len(obj) == 2


def test_cog_and_extent_in_the_world_frame():
    r, a = _scan([2.0, 2.0, 2.0], 1.0)
    pose = (1.0, -1.0, math.pi / 2)
    obj = segment_scan(r, a, pose, max_range=8.0, split_dist=0.3)
    pts, beam = scan_points(r, a, pose, 8.0)
    expected = np.column_stack([1.0 + 2.0 * np.cos(a + math.pi / 2),
                                -1.0 + 2.0 * np.sin(a + math.pi / 2)])
    np.testing.assert_allclose(pts, expected, atol=1e-12)
    assert beam.tolist() == [0, 1, 2]
    np.testing.assert_allclose(obj.cog[0], expected.mean(0), atol=1e-12)
    assert obj.extent[0] == pytest.approx(4 * math.sin(math.radians(1)), rel=1e-12)
    np.testing.assert_allclose(obj.object_points(0), expected, atol=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="split_dist"):
        segment_scan([1.0], [0.0], max_range=8.0, split_dist=0.0)
    with pytest.raises(ValueError, match="shape"):
        segment_scan([1.0, 2.0], [0.0], max_range=8.0)
