"""Criteria (eqs 5-6) on hand-computed cases; goodness (eq 7) and its scale invariance."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid.criteria import (
    best,
    dispersion,
    dispersion_ellipse,
    eccentricity,
    goodness,
    view_criteria,
)
from repro.humanoid.literal import criteria_literal, goodness_literal

SIZE = (640, 480)


def test_square_of_four_points_by_hand():
    uv = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])
    # mean (1, 1); centre (319.5, 239.5); U^T U = 4 I, det 16
    assert eccentricity(uv, SIZE) == pytest.approx(np.hypot(318.5, 238.5))
    assert dispersion(uv, SIZE) == pytest.approx(np.pi * 4 / (4 * 320 * 240))
    np.testing.assert_allclose(view_criteria(uv, SIZE)[2], 4)


def test_points_around_the_centre_have_zero_eccentricity():
    c = np.array([319.5, 239.5])
    uv = c + np.array([[-10.0, 0], [10, 0], [0, -5], [0, 5]])
    assert eccentricity(uv, SIZE) == pytest.approx(0.0, abs=1e-12)
    # U^T U = diag(200, 50): sqrt det = 100
    assert dispersion(uv, SIZE) == pytest.approx(np.pi * 100 / (640 * 480))
    centre, axes, _ = dispersion_ellipse(uv)
    np.testing.assert_allclose(centre, c)
    np.testing.assert_allclose(axes, [np.sqrt(200), np.sqrt(50)])


def test_degenerate_views():
    assert view_criteria(np.zeros((0, 2)), SIZE).tolist() == [0, 0, 0]
    one = np.array([[100.0, 100.0]])
    assert dispersion(one, SIZE) == 0.0 and eccentricity(one, SIZE) > 0
    line = np.array([[0.0, 0], [1, 1], [2, 2], [3, 3]])
    assert dispersion(line, SIZE) == pytest.approx(0.0, abs=1e-12)


def test_dispersion_is_a_scatter_matrix_measure_growing_with_n():
    rng = np.random.default_rng(1)
    uv = rng.uniform(0, 400, (50, 2))
    twice = np.vstack([uv, uv])  # same spread, twice the points: U^T U doubles, d doubles
    assert dispersion(twice, SIZE) == pytest.approx(2 * dispersion(uv, SIZE))


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(0, 40))
def test_criteria_equal_the_explicit_sums(seed, n):
    uv = np.random.default_rng(seed).uniform(-0.5, 639.5, (n, 2)) * [1, 0.75]
    np.testing.assert_allclose(view_criteria(uv, SIZE), criteria_literal(uv.tolist(), SIZE),
                               rtol=1e-9, atol=1e-12)


def test_goodness_by_hand_with_a_zero_column():
    C = np.array([[3.0, 0.0, 1.0], [4.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    f = goodness(C)
    r = 1 / np.sqrt(2)
    np.testing.assert_allclose(f, [0.5 * 0.6 + 0.1 * r, 0.5 * 0.8 + 0.1 * r, 0.0])
    assert best(f) == 1


def test_goodness_of_the_papers_table1_scenario1_by_hand():
    # columns (162, 245, 156), (1.71, 2.67, 0.84), (39, 49, 34); norms 332.57, 3.2800, 71.26
    C = np.array([[162, 1.71, 39], [245, 2.67, 49], [156, 0.84, 34]], float)
    np.testing.assert_allclose(goodness(C), [0.5068, 0.7627, 0.3847], atol=2e-4)


def test_missing_direction_gets_nan_and_is_never_best():
    C = np.array([[1.0, 2.0, 3.0], [np.nan] * 3, [2.0, 1.0, 3.0]])
    f = goodness(C)
    assert np.isnan(f[1]) and best(f) in (0, 2)
    np.testing.assert_allclose(f[[0, 2]], goodness(C[[0, 2]]))
    np.testing.assert_allclose(f, goodness_literal(C.tolist()), equal_nan=True)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 10_000), col=st.integers(0, 2),
       scale=st.floats(1e-3, 1e3))
def test_goodness_is_invariant_to_scaling_any_criterion_column(seed, col, scale):
    C = np.random.default_rng(seed).uniform(0, 100, (3, 3))
    C2 = C.copy()
    C2[:, col] *= scale
    np.testing.assert_allclose(goodness(C2), goodness(C), rtol=1e-12, atol=1e-14)


def test_bad_input():
    with pytest.raises(ValueError, match="C:"):
        goodness(np.ones((3, 2)))
    with pytest.raises(ValueError, match=">= 0"):
        goodness(-np.ones((3, 3)))
    with pytest.raises(ValueError, match="weights"):
        goodness(np.ones((3, 3)), weights=(1, 2))
    with pytest.raises(ValueError, match="uv"):
        eccentricity(np.array([[np.nan, 1.0]]), SIZE)
    with pytest.raises(ValueError, match="no direction"):
        best([np.nan, np.nan])
