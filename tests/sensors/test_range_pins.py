"""Laser and infrared (repro.sensors.range) pinned: beam angles, which beams get noise, the
random stream each sensor draws, clipping, and the end points of the returns."""

import math

import numpy as np
import pytest

from repro.sensors import Infrared, Laser
from repro.world import build_world

BOX = {"polylines": [{"points": [[0, 0], [10, 0], [10, 6], [0, 6]], "closed": True}],
       "ceiling_height": 2.5}


@pytest.fixture(scope="module")
def box():
    return build_world(BOX)


def test_beam_angles_exact():
    np.testing.assert_array_equal(Laser(fov_deg=90, n_beams=3).angles,
                                  [-math.pi / 4, 0.0, math.pi / 4])
    np.testing.assert_array_equal(Laser(fov_deg=90, n_beams=1).angles, [0.0])
    np.testing.assert_array_equal(Laser(fov_deg=360, n_beams=1).angles, [0.0])
    np.testing.assert_allclose(Laser(fov_deg=360, n_beams=4).angles,
                               [-math.pi, -math.pi / 2, 0.0, math.pi / 2], atol=1e-15)
    a = Laser(fov_deg=359.5, n_beams=5).angles  # not a full circle: both ends kept
    assert a[0] == -math.radians(359.5) / 2 and a[-1] == math.radians(359.5) / 2
    d = Laser().angles  # SICK LMS: 361 beams over 180 deg, 0.5 deg apart
    np.testing.assert_allclose(np.diff(d), math.radians(0.5), rtol=1e-12)


def test_laser_beams_point_along_heading_plus_angle(box):
    laser = Laser(fov_deg=180, n_beams=3, sigma=0.0, max_range=20.0)
    r, ang = laser.scan(box, (4.0, 2.0, math.pi / 2))
    # heading north: right beam east (6 m to x = 10), centre north (4 m), left west (4 m)
    np.testing.assert_allclose(r, [6.0, 4.0, 4.0], rtol=1e-12)
    np.testing.assert_array_equal(ang, laser.angles)
    pts = laser.points(r, ang, (4.0, 2.0, math.pi / 2))
    np.testing.assert_allclose(pts, [[10.0, 2.0], [4.0, 6.0], [0.0, 2.0]], atol=1e-12)


def test_laser_noise_only_on_returns_one_draw_per_beam_and_clipped(box):
    laser = Laser(fov_deg=180, n_beams=5, sigma=0.3, max_range=3.0)
    pose = (9.0, 3.0, 0.0)  # beams at -90, -45, 0, 45, 90 deg: the +-90 beams miss (3 m)
    clean, _ = laser.scan(box, pose)
    rng = np.random.default_rng(5)
    noisy, _ = laser.scan(box, pose, rng)
    e = np.random.default_rng(5).normal(0.0, 0.3, 5)
    expect = np.where(clean < 3.0, np.clip(clean + e, 0.0, 3.0), clean)
    np.testing.assert_array_equal(noisy, expect)
    assert noisy[0] == 3.0 and noisy[4] == 3.0
    # the stream advanced by exactly one normal per beam
    assert rng.normal() == np.random.default_rng(5).normal(size=6)[5]
    # a zero sigma still draws (the stream does not depend on the noise level)
    rng0 = np.random.default_rng(5)
    r0, _ = Laser(fov_deg=180, n_beams=5, sigma=0.0, max_range=3.0).scan(box, pose, rng0)
    np.testing.assert_array_equal(r0, clean)
    assert rng0.normal() == np.random.default_rng(5).normal(size=6)[5]


def test_laser_noise_is_clipped_at_zero(box):
    laser = Laser(fov_deg=1, n_beams=1, sigma=5.0, max_range=8.0)
    r = [laser.scan(box, (9.99, 3.0, 0.0), np.random.default_rng(s))[0][0] for s in range(40)]
    assert min(r) == 0.0 and max(r) <= 8.0


def test_laser_points_keep_only_returns_below_max_range():
    laser = Laser(max_range=5.0)
    pts = laser.points([5.0, 4.999, 0.0], [0.0, 0.0, 1.0], (1.0, 2.0, 0.0))
    np.testing.assert_allclose(pts, [[5.999, 2.0], [1.0, 2.0]], atol=1e-12)
    with pytest.raises(ValueError, match=r"^ranges must be <= max_range \(5.0\), got 5.5$"):
        laser.points([5.5], [0.0], (0, 0, 0))
    with pytest.raises(ValueError, match=r"^ranges and angles must have the same length, "
                                         r"got 2 and 1$"):
        laser.points([1.0, 2.0], [0.0], (0, 0, 0))


def test_laser_height_decides_what_it_sees():
    w = build_world({"walls": [{"a": [3, -1], "b": [3, 1], "height": 0.4}],
                     "ceiling_height": 2.5})
    assert Laser(fov_deg=1, n_beams=1, height=0.4, sigma=0).scan(w, (0, 0, 0))[0][0] == \
        pytest.approx(3.0)
    assert Laser(fov_deg=1, n_beams=1, height=0.41, sigma=0).scan(w, (0, 0, 0))[0][0] == 8.0


def test_infrared_directions_noise_and_stream(box):
    ir = Infrared(angles_deg=(-90.0, 0.0, 90.0), max_range=0.8, sigma=0.0)
    np.testing.assert_allclose(ir.read(box, (9.5, 0.5, 0.0)), [0.5, 0.5, 0.8], rtol=1e-12)
    np.testing.assert_allclose(ir.read(box, (9.5, 5.7, math.pi)), [0.3, 0.8, 0.8], atol=1e-12)
    rng = np.random.default_rng(2)
    ir.read(box, (9.5, 0.5, 0.0), rng)  # sigma 0: no draw at all
    assert rng.normal() == np.random.default_rng(2).normal()
    noisy = Infrared(angles_deg=(-90.0, 0.0, 90.0), max_range=0.8, sigma=0.2)
    got = noisy.read(box, (9.5, 0.5, 0.0), np.random.default_rng(2))
    e = np.random.default_rng(2).normal(0.0, 0.2, 3)
    np.testing.assert_array_equal(got, np.clip(np.array([0.5, 0.5, 0.8]) + e, 0.0, 0.8))
    np.testing.assert_allclose(noisy.read(box, (9.5, 0.5, 0.0)), [0.5, 0.5, 0.8], rtol=1e-12)
    low = build_world({"walls": [{"a": [1, -1], "b": [1, 1], "height": 0.15}]})
    assert Infrared(angles_deg=(0.0,), sigma=0.0).read(low, (0.5, 0, 0))[0] == \
        pytest.approx(0.5)
    assert Infrared(angles_deg=(0.0,), sigma=0.0, height=0.2).read(low, (0.5, 0, 0))[0] == 0.8


def test_infrared_angle_count_checks():
    with pytest.raises(ValueError, match=r"^Infrared.angles_deg must hold 1 to 100000 angles, "
                                         r"got 0$"):
        Infrared(angles_deg=())
    assert len(Infrared(angles_deg=(10.0,)).angles_deg) == 1


def _exactly(exc, msg):
    import re

    return pytest.raises(exc, match="^" + re.escape(msg) + "$")


def test_infrared_and_laser_argument_messages(box):
    with _exactly(ValueError, "Infrared.max_range must be a finite number > 0, got 0"):
        Infrared(max_range=0)
    with _exactly(ValueError, "Infrared.sigma must be a finite number >= 0, got -1"):
        Infrared(sigma=-1)
    with _exactly(ValueError, "Infrared.height must be a finite number >= 0, got -0.1"):
        Infrared(height=-0.1)
    assert Infrared(height=0.0, sigma=0.0).height == 0.0
    with _exactly(ValueError, "Infrared.angles_deg must have shape (n,), got (1, 2)"):
        Infrared(angles_deg=[[0.0, 1.0]])
    assert len(Infrared(angles_deg=np.zeros(100_000)).angles_deg) == 100_000
    with _exactly(TypeError, "rng must be a numpy.random.Generator or None, got 'x'"):
        Infrared().read(box, (1, 1, 0), rng="x")
    with _exactly(ValueError, "ranges must have shape (n,), got (1, 1)"):
        Laser().points([[1.0]], [0.0], (0, 0, 0))
    with _exactly(ValueError, "angles must have shape (n,), got (1, 1)"):
        Laser().points([1.0], [[0.0]], (0, 0, 0))
    with _exactly(ValueError, "ranges contains negative values"):
        Laser().points([-1.0], [0.0], (0, 0, 0))


def test_infrared_noise_is_clipped_to_its_range(box):
    ir = Infrared(angles_deg=(0.0, 90.0), max_range=0.8, sigma=2.0)
    r = np.array([ir.read(box, (9.9, 1.0, 0.0), np.random.default_rng(s)) for s in range(30)])
    assert r.min() == 0.0 and r.max() == 0.8
    e = np.random.default_rng(4).normal(0.0, 2.0, 2)
    np.testing.assert_array_equal(ir.read(box, (9.9, 1.0, 0.0), np.random.default_rng(4)),
                                  np.clip(np.array([0.1, 0.8]) + e, 0.0, 0.8))
