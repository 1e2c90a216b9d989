"""The kernel's vectorisable logarithm and exponential (repro.active.fastmath): accurate to
1e-15 over the whole double range, and refusing what they cannot take."""

import math

import numpy as np
import pytest

from repro.active.fastmath import TINY, fast_exp, fast_log


def test_fast_log_is_accurate_to_1e15_over_the_double_range():
    rng = np.random.default_rng(0)
    x = np.concatenate([np.exp(rng.uniform(-707, 709, 100_000)), rng.uniform(0.5, 2, 50_000),
                        [TINY, np.finfo(float).max, 1.0, 0.5, 2.0, math.sqrt(0.5),
                         math.sqrt(2.0), 2 ** 0.25, 2 ** -0.25, np.nextafter(1.0, 0.0),
                         np.nextafter(1.0, 2.0), np.nextafter(math.sqrt(0.5), 0.0)]])
    ref = np.array([math.log(v) for v in x])
    err = np.abs(fast_log(x) - ref)
    assert np.all(err <= 1e-15 * np.maximum(1.0, np.abs(ref)))
    assert np.max(err[np.abs(ref) < 1]) <= 4.5e-16  # near 1: a few units in the last place


def test_fast_exp_is_accurate_to_1e15_relative():
    rng = np.random.default_rng(1)
    z = -np.concatenate([rng.uniform(0, 708.3, 100_000), rng.uniform(0, 1, 50_000),
                         [0.0, 1e-300, 708.39, math.log(2) / 2]])
    ref = np.array([math.exp(v) for v in z])
    np.testing.assert_allclose(fast_exp(z), ref, rtol=1e-15, atol=0)
    assert fast_exp(np.array([-708.4, -745.0, -1e300])).tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("bad", [np.inf, np.nan, 0.0, -1.0, 1e-310])
def test_fast_log_refuses_what_it_cannot_take(bad):
    with pytest.raises(ValueError, match=r"^fast_log needs finite numbers >= the smallest "
                                         r"normal double$"):
        fast_log(np.array([1.0, bad]))


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan, 1e-9])
def test_fast_exp_refuses_what_it_cannot_take(bad):
    with pytest.raises(ValueError, match=r"^fast_exp needs finite numbers <= 0$"):
        fast_exp(np.array([-1.0, bad]))


def test_fast_log_of_integers_and_extremes():
    """Integer input is converted; the extremes of the normal range are exact to 1 ulp."""
    got = fast_log(np.array([1, 2, 10]))
    np.testing.assert_allclose(got, [0.0, math.log(2), math.log(10)], rtol=2e-16, atol=0)
    big = np.finfo(float).max
    np.testing.assert_allclose(fast_log(np.array([TINY, big])), [math.log(TINY), math.log(big)],
                               rtol=2e-16)
