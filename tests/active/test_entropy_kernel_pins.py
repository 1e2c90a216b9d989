"""The compiled kernel's logarithm and argument checks (repro.active.entropy_kernel)."""

import math

import numpy as np
import pytest

from repro.active.entropy_kernel import fast_log


@pytest.mark.parametrize("bad", [np.inf, np.nan, 0.0, -1.0, 1e-310])
def test_fast_log_refuses_what_it_cannot_take(bad):
    with pytest.raises(ValueError, match=r"^fast_log needs finite numbers >= the smallest "
                                         r"normal double$"):
        fast_log(np.array([1.0, bad]))


def test_fast_log_of_integers_and_extremes():
    """Integer input is converted; the extremes of the normal range are exact to 1 ulp."""
    got = fast_log(np.array([1, 2, 10]))
    np.testing.assert_allclose(got, [0.0, math.log(2), math.log(10)], rtol=2e-16, atol=0)
    tiny, big = 2.2250738585072014e-308, np.finfo(float).max
    np.testing.assert_allclose(fast_log(np.array([tiny, big])), [math.log(tiny), math.log(big)],
                               rtol=2e-16)
