"""Exact pinhole and panoramic column geometry (repro.sensors.camera), computed here from the
intrinsics (f = (W/2) / tan(fov/2), cx = (W-1)/2, column u looks along (u - cx)/f to the right)
independently of ``Camera.column_angles``."""

import math

import numpy as np
import pytest

from repro.sensors.camera import Camera, camera_matrix


@pytest.mark.parametrize("w,h,fov", [(64, 48, 90.0), (65, 31, 60.0), (2, 2, 120.0),
                                     (120, 90, 57.0)])
def test_intrinsics_follow_the_pinhole_model(w, h, fov):
    K = camera_matrix(w, h, fov)
    f = (w / 2) / math.tan(math.radians(fov) / 2)
    np.testing.assert_allclose(K, [[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]],
                               rtol=1e-14)
    np.testing.assert_array_equal(Camera(w, h, fov).K, K)


@pytest.mark.parametrize("w,fov", [(64, 90.0), (65, 60.0), (2, 120.0), (7, 33.0)])
def test_pinhole_column_angles_exact(w, fov):
    cam = Camera(w, 10, fov)
    a = cam.column_angles()
    f = (w / 2) / math.tan(math.radians(fov) / 2)
    cx = (w - 1) / 2
    expected = [math.atan((cx - u) / f) for u in range(w)]  # positive to the left
    np.testing.assert_allclose(a, expected, rtol=0, atol=1e-14)
    # symmetry about the optical axis, decreasing from left to right
    np.testing.assert_allclose(a, -a[::-1], atol=1e-15)
    assert np.all(np.diff(a) < 0)
    if w % 2:
        assert a[w // 2] == 0.0  # the centre column looks along the optical axis
    # the outer pixel edges (u = -1/2 and W - 1/2) lie exactly at +-fov/2
    half = math.radians(fov) / 2
    assert math.atan((cx + 0.5) / f) == pytest.approx(half, abs=1e-14)
    tan_edge = math.tan(a[0]) + 0.5 * (math.tan(a[0]) - math.tan(a[1]))
    assert tan_edge == pytest.approx(math.tan(half), rel=1e-12)
    # edge column centres are half a pixel inside the field of view
    assert a[0] == pytest.approx(math.atan((w - 1) / w * math.tan(half)), abs=1e-14)


@pytest.mark.parametrize("w", [4, 9, 360])
def test_panoramic_column_angles_exact(w):
    a = Camera(w, 10, panoramic=True).column_angles()
    cx = (w - 1) / 2
    np.testing.assert_allclose(a, [(cx - u) * 2 * math.pi / w for u in range(w)], atol=1e-14)
    np.testing.assert_allclose(np.diff(a), -2 * math.pi / w, atol=1e-14)  # even spacing
    np.testing.assert_allclose(a, -a[::-1], atol=1e-14)
    assert a[0] - a[-1] == pytest.approx(2 * math.pi * (w - 1) / w)


def test_vertical_focal_length():
    cam = Camera(64, 48, 90.0)
    assert cam._focal_v() == pytest.approx(32.0)
    pano = Camera(64, 48, panoramic=True, vfov_deg=60.0)
    assert pano._focal_v() == pytest.approx(24 / math.tan(math.radians(30)))
    with pytest.raises(ValueError, match="panoramic"):
        _ = pano.K


@pytest.mark.parametrize("kw,arg", [({"width": 1}, "width"), ({"height": 2.5}, "height"),
                                    ({"fov_deg": 180.0}, "fov_deg"),
                                    ({"panoramic": True, "vfov_deg": 0.0}, "vfov_deg")])
def test_bad_camera_raises(kw, arg):
    # a value of the wrong kind (2.5 pixels) is a TypeError, one out of range a ValueError
    with pytest.raises((TypeError, ValueError), match=arg):
        Camera(**kw)
