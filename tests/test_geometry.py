"""wrap_angle: range and periodicity, and refusal of values without a direction."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from repro.geometry import wrap_angle

NAN, INF = float("nan"), float("inf")

BAD = [
    (lambda: wrap_angle(NAN), ValueError, "angle"),
    (lambda: wrap_angle(INF), ValueError, "angle"),
    (lambda: wrap_angle(-INF), ValueError, "angle"),
    (lambda: wrap_angle([0.0, NAN]), ValueError, "angle"),
    (lambda: wrap_angle(np.array([[1.0, INF]])), ValueError, "angle"),
    (lambda: wrap_angle(True), TypeError, "angle"),
    (lambda: wrap_angle([True, 1.0]), TypeError, "angle"),
    (lambda: wrap_angle("1"), TypeError, "angle"),
    (lambda: wrap_angle(None), TypeError, "angle"),
    (lambda: wrap_angle(1 + 2j), TypeError, "angle"),
    (lambda: wrap_angle([[1.0], [1.0, 2.0]]), ValueError, "angle"),
]


@pytest.mark.parametrize("call,exc,match", BAD, ids=range(len(BAD)))
def test_bad_argument_gives_one_clear_line(refuses, call, exc, match):
    refuses(call, exc, match)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e6, 1e6))
# the regimes random floats almost never hit: the ends of the range, odd multiples of pi, the
# floats next to -pi and pi (just below -pi the remainder rounds up to 2 pi), and tiny values
@example(-np.pi)
@example(np.pi)
@example(float(np.nextafter(-np.pi, -4.0)))
@example(float(np.nextafter(np.pi, 4.0)))
@example(float(np.nextafter(np.pi, 0.0)))
@example(3 * np.pi)
@example(-3 * np.pi)
@example(-7 * np.pi)
@example(2 * np.pi)
@example(-5e-324)
@example(0.0)
def test_wrapped_angle_in_range_and_same_direction(a):
    w = float(wrap_angle(a))
    assert -np.pi <= w < np.pi
    assert np.cos(w) == pytest.approx(np.cos(a), abs=1e-9)
    assert np.sin(w) == pytest.approx(np.sin(a), abs=1e-9)


def test_shapes_and_large_finite_values():
    assert wrap_angle(np.zeros((2, 3))).shape == (2, 3)
    assert wrap_angle(3 * np.pi) == pytest.approx(-np.pi)
    assert -np.pi <= wrap_angle(1e300) < np.pi  # finite, so still a direction
    assert wrap_angle(np.zeros(0)).shape == (0,)
