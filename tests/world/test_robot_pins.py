"""Pins of the odometry model (repro.world.robot) to its analytic form.

Executed motion: d' = d (1 + sigma_d n1), dtheta' = dtheta + sigma_theta (|dtheta| + |d|) n2
+ slip |d|; the step is taken along theta + dtheta' - slip |d| / 2 (the drift spread over the
walk).  Walking straight in unit steps with slip s therefore turns the heading by s per metre
and the path is a polygon inscribed in a circle of radius ~1/s."""

import numpy as np
import pytest

from repro.geometry import wrap_angle
from repro.world.robot import OdometryNoise, Robot


def test_one_step_with_slip_only_matches_the_formula():
    r = Robot([1.0, 2.0, 0.3], OdometryNoise(slip=-0.1))
    r.move(2.0, 0.5)
    th = 0.5 - 0.1 * 2.0
    heading = 0.3 + th + 0.5 * 0.1 * 2.0
    np.testing.assert_allclose(r.pose, [1.0 + 2.0 * np.cos(heading), 2.0 + 2.0 * np.sin(heading),
                                        0.3 + th], atol=1e-12)


@pytest.mark.parametrize("slip", [0.08, -0.05])
def test_straight_walk_drifts_as_the_analytic_arc(slip):
    """n unit steps: heading n s; position = sum_k (cos, sin)((k + 1/2) s) (closed form)."""
    n = 20
    r = Robot([0.0, 0.0, 0.0], OdometryNoise(slip=slip))
    for _ in range(n):
        r.move(1.0, 0.0)
    k = np.arange(n)
    headings = (k + 0.5) * slip
    expected_xy = [np.cos(headings).sum(), np.sin(headings).sum()]
    # the same sum in closed form: sin(n s / 2) / sin(s / 2) (cos, sin)(n s / 2)
    closed = np.sin(n * slip / 2) / np.sin(slip / 2) * np.array([np.cos(n * slip / 2),
                                                                 np.sin(n * slip / 2)])
    np.testing.assert_allclose(expected_xy, closed, atol=1e-12)
    np.testing.assert_allclose(r.pose[:2], closed, atol=1e-9)
    assert r.pose[2] == pytest.approx(float(wrap_angle(n * slip)), abs=1e-12)
    # the sign of the slip decides the side of the drift (negative drifts to the right)
    assert np.sign(r.pose[1]) == np.sign(slip)


def test_backward_walk_slips_by_the_absolute_distance():
    r = Robot([0.0, 0.0, 0.0], OdometryNoise(slip=0.1))
    r.move(-1.0, 0.0)
    assert r.pose[2] == pytest.approx(0.1)
    np.testing.assert_allclose(r.pose[:2], [-np.cos(0.05), -np.sin(0.05)], atol=1e-12)


def test_noise_terms_scale_as_documented():
    """Replay n1, n2 from the same seed and check both noise laws exactly."""
    noise = OdometryNoise(sigma_d=0.1, sigma_theta=0.05, slip=0.02)
    r = Robot([0.0, 0.0, 0.0], noise)
    r.move(1.5, -0.4, np.random.default_rng(3))
    n1, n2 = np.random.default_rng(3).standard_normal(2)
    d = 1.5 * (1 + 0.1 * n1)
    th = -0.4 + 0.05 * (0.4 + 1.5) * n2 + 0.02 * 1.5
    heading = th - 0.5 * 0.02 * 1.5
    np.testing.assert_allclose(r.pose, [d * np.cos(heading), d * np.sin(heading), th],
                               atol=1e-12)


def test_noise_statistics_over_many_moves():
    """Distance error std = sigma_d d; heading error std = sigma_theta (|dtheta| + |d|)."""
    noise = OdometryNoise(sigma_d=0.1, sigma_theta=0.05)
    rng = np.random.default_rng(0)
    ds, ths = [], []
    for _ in range(4000):
        r = Robot([0.0, 0.0, 0.0], noise)
        r.move(2.0, 0.5, rng)
        ds.append(np.hypot(*r.pose[:2]))
        ths.append(r.pose[2])
    # 4000 samples: relative std error of a std estimate ~ 1 / sqrt(2 * 4000) ~ 1.1 %
    assert np.std(ds) == pytest.approx(0.1 * 2.0, rel=0.06)
    assert np.mean(ds) == pytest.approx(2.0, abs=0.02)
    assert np.std(ths) == pytest.approx(0.05 * 2.5, rel=0.06)
    assert np.mean(ths) == pytest.approx(0.5, abs=0.01)


@pytest.mark.parametrize("kw", [{"sigma_d": -0.1}, {"sigma_theta": np.inf}, {"slip": np.nan}])
def test_bad_noise_parameters_raise(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        OdometryNoise(**kw)
