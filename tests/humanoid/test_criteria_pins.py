"""The visibility criteria and the goodness pinned (eqs 5-7): image centre, scatter matrix, the
collinearity threshold of its determinant at its boundary, each degenerate view, the column
normalisation with zero and missing columns, the weights, ties, and the dispersion ellipse."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid import criteria as CR
from repro.humanoid.criteria import (
    best,
    dispersion,
    dispersion_ellipse,
    eccentricity,
    goodness,
    image_centre,
    normalise_columns,
    scatter,
    scatter_det,
    view_criteria,
)

SIZE = (640, 480)


def test_constants():
    assert CR.WEIGHTS == (0.5, 0.4, 0.1) and CR.COLLINEAR_RTOL == 1e-10


def test_image_centre_is_in_opencv_pixel_coordinates():
    np.testing.assert_array_equal(image_centre((640, 480)), (319.5, 239.5))
    np.testing.assert_array_equal(image_centre((3, 2)), (1.0, 0.5))


def test_scatter_by_hand():
    uv = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 3.0]])  # mean (1, 1)
    np.testing.assert_allclose(scatter(uv), [[2.0, 0.0], [0.0, 6.0]])
    uv = np.array([[0.0, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(scatter(uv), [[0.5, 0.5], [0.5, 0.5]])
    np.testing.assert_array_equal(scatter(np.zeros((0, 2))), np.zeros((2, 2)))
    np.testing.assert_array_equal(scatter([]), np.zeros((2, 2)))


def test_scatter_det_threshold_is_relative_and_strict():
    S = np.array([[4.0, 1.0], [1.0, 9.0]])
    assert scatter_det(S) == 35.0
    tiny = CR.COLLINEAR_RTOL * 4.0 * 9.0
    suv = math.sqrt(36.0 - tiny)  # det = 36 - suv^2 = tiny, up to rounding
    S2 = np.array([[4.0, suv], [suv, 9.0]])
    det = 4.0 * 9.0 - suv * suv
    assert scatter_det(S2) == (det if det > tiny else 0.0)
    S3 = np.array([[4.0, 6.0], [6.0, 9.0]])  # exactly collinear: det 0
    assert scatter_det(S3) == 0.0
    S4 = np.array([[4.0, math.sqrt(36.0 - 10 * tiny)], [0.0, 9.0]])
    S4[1, 0] = S4[0, 1]
    assert scatter_det(S4) == pytest.approx(10 * tiny, rel=1e-3)  # ten times: kept
    S5 = np.array([[4.0, math.sqrt(36.0 - 0.1 * tiny)], [0.0, 9.0]])
    S5[1, 0] = S5[0, 1]
    assert scatter_det(S5) == 0.0  # a tenth: taken as collinear
    assert type(scatter_det(S)) is float


@pytest.mark.parametrize("uv, e, d, p", [
    (np.zeros((0, 2)), 0.0, 0.0, 0.0),
    (np.array([[319.5, 239.5]]), 0.0, 0.0, 1.0),
    (np.array([[322.5, 243.5]]), 5.0, 0.0, 1.0),  # 3-4-5 from the centre
    (np.array([[0.0, 0.0], [10.0, 10.0]]), math.hypot(314.5, 234.5), 0.0, 2.0),  # collinear
    (np.array([[309.5, 239.5], [329.5, 239.5], [319.5, 229.5], [319.5, 249.5]]), 0.0,
     math.pi * math.sqrt(200 * 200) / (640 * 480), 4.0),
])
def test_view_criteria_by_hand(uv, e, d, p):
    got = view_criteria(uv, SIZE)
    np.testing.assert_allclose(got, [e, d, p], atol=1e-12)
    assert eccentricity(uv, SIZE) == pytest.approx(e, abs=1e-12)
    assert dispersion(uv, SIZE) == pytest.approx(d, abs=1e-12)


def test_dispersion_uses_w_times_h_not_its_half_sizes():
    uv = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])  # det(U^T U) = 16
    assert dispersion(uv, (100, 50)) == pytest.approx(math.pi * 4 / 5000)
    assert dispersion(uv, (50, 100)) == pytest.approx(math.pi * 4 / 5000)
    assert view_criteria(uv, (100, 50))[1] == pytest.approx(math.pi * 4 / 5000)


def test_criteria_refuse_non_finite_pixels():
    for f in (eccentricity, dispersion, view_criteria):
        with pytest.raises(ValueError, match="^uv: pixel coordinates contain NaN"):
            f(np.array([[1.0, np.inf]]), SIZE)
    with pytest.raises(ValueError, match="^uv:"):
        scatter(np.array([[1.0, np.nan], [2.0, 3.0]]))


def test_flat_input_is_read_as_pairs():
    np.testing.assert_allclose(view_criteria([319.5, 239.5, 322.5, 243.5], SIZE)[[0, 2]],
                               [2.5, 2.0])


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 30), du=st.floats(-50, 50),
       dv=st.floats(-50, 50))
def test_dispersion_ignores_a_shift_and_eccentricity_moves_with_it(seed, n, du, dv):
    uv = np.random.default_rng(seed).uniform(100, 400, (n, 2))
    e, d, p = view_criteria(uv, SIZE)
    e2, d2, p2 = view_criteria(uv + (du, dv), SIZE)
    assert d2 == pytest.approx(d, rel=1e-6, abs=1e-9) and p2 == p == n
    c = np.array([319.5, 239.5])
    assert e2 == pytest.approx(np.hypot(*(c - uv.mean(axis=0) - (du, dv))), rel=1e-9)


# --------------------------------------------------------------------------- goodness

def test_normalise_columns():
    C = np.array([[3.0, 0.0, np.nan], [4.0, 0.0, 2.0]])
    got = normalise_columns(C)
    np.testing.assert_allclose(got[:, 0], [0.6, 0.8])
    np.testing.assert_array_equal(got[:, 1], [0.0, 0.0])  # an all-zero column stays zero
    assert np.isnan(got[0, 2]) and got[1, 2] == 1.0  # NaN takes no part in the norm


def test_goodness_weights_each_normalised_column():
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(goodness(C), [0.5, 0.4, 0.1])
    np.testing.assert_allclose(goodness(C, weights=(1.0, 2.0, 3.0)), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(goodness(2 * C), [0.5, 0.4, 0.1])


def test_goodness_rewards_eccentricity():
    C = np.array([[10.0, 1.0, 5.0], [20.0, 1.0, 5.0]])
    f = goodness(C)
    assert f[1] > f[0] and best(f) == 1


def test_goodness_refuses_bad_input():
    with pytest.raises(ValueError, match=r"^C: expected a \(k, 3\) matrix"):
        goodness(np.ones(3))
    with pytest.raises(ValueError, match=r"^C: expected a \(k, 3\)"):
        goodness(np.ones((2, 4)))
    for w in ((1.0, 2.0), (1.0, np.nan, 0.0), (1.0, np.inf, 0.0), ((1.0, 2.0, 3.0),)):
        with pytest.raises(ValueError, match="^weights: expected three finite numbers"):
            goodness(np.ones((3, 3)), weights=w)
    with pytest.raises(ValueError, match="^C: criteria must be >= 0"):
        goodness(np.array([[1.0, -1e-12, 1.0]]))
    f = goodness(np.array([[0.0, 0.0, 0.0], [np.nan] * 3]))  # zero and NaN are fine
    assert f[0] == 0.0 and np.isnan(f[1])


@pytest.mark.parametrize("f, want", [([0.1, 0.3, 0.2], 1), ([0.3, 0.3, 0.2], 0),
                                     ([0.2, 0.3, 0.3], 1), ([np.nan, 0.1, 0.2], 2),
                                     ([0.5, np.nan, 0.2], 0), ([np.nan, np.nan, -1.0], 2),
                                     ([0.0], 0)])
def test_best_is_the_first_largest_finite_goodness(f, want):
    assert best(f) == want and type(best(f)) is int


def test_best_refuses_no_finite_goodness():
    for f in ([np.nan, np.nan], [], [np.nan]):
        with pytest.raises(ValueError, match="^f: no direction has a finite goodness"):
            best(f)


# --------------------------------------------------------------------------- ellipse

def test_dispersion_ellipse_by_hand():
    uv = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 1.0], [2.0, -1.0]])  # mean (2, 0)
    centre, axes, angle = dispersion_ellipse(uv)
    np.testing.assert_allclose(centre, (2.0, 0.0))
    np.testing.assert_allclose(axes, (math.sqrt(8.0), math.sqrt(2.0)))  # major first
    assert abs(math.sin(angle)) == pytest.approx(0.0, abs=1e-12)  # along u
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    _, axes2, angle2 = dispersion_ellipse(uv @ rot.T)  # turned 90 deg: along v
    np.testing.assert_allclose(axes2, axes)
    assert abs(math.cos(angle2)) == pytest.approx(0.0, abs=1e-12)
    assert math.pi * np.prod(axes) == pytest.approx(math.pi * math.sqrt(
        np.linalg.det(scatter(uv))))


def test_dispersion_ellipse_of_degenerate_views():
    c, a, ang = dispersion_ellipse(np.zeros((0, 2)))
    assert np.all(np.isnan(c)) and a.tolist() == [0.0, 0.0] and ang == 0.0
    c, a, _ = dispersion_ellipse(np.array([[3.0, 4.0]]))
    np.testing.assert_array_equal(c, (3.0, 4.0))
    np.testing.assert_array_equal(a, (0.0, 0.0))
    _, a, _ = dispersion_ellipse(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))
    assert a[1] == pytest.approx(0.0, abs=1e-7) and a[0] == pytest.approx(2.0)
