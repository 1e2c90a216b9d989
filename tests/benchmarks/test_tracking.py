"""Tracking benchmarks (T-C2): the growth exponent fit and the same-run comparison."""

import numpy as np
import pytest

from repro.benchmarks.tracking import cost_growth, growth_exponent


@pytest.mark.parametrize("b", [0.5, 1.0, 2.0])
def test_growth_exponent_recovers_a_power_law(b):
    n = np.array([10, 20, 50, 100, 1000])
    assert growth_exponent(n, 3e-6 * n**b) == pytest.approx(b)
    noisy = 3e-6 * n**b * np.exp(np.random.default_rng(0).normal(0, 0.05, n.size))
    assert growth_exponent(n, noisy) == pytest.approx(b, abs=0.1)


@pytest.mark.parametrize("n, t", [([10], [1.0]), ([10, 20], [1.0]), ([0, 10], [1.0, 2.0]),
                                  ([10, 20], [1.0, -2.0])])
def test_growth_exponent_refuses_bad_input(n, t):
    with pytest.raises(ValueError):
        growth_exponent(n, t)


def test_cost_growth_compares_with_networkx():
    rows = cost_growth(sizes=(10, 60), networkx_up_to=60, min_time=0.001)
    assert [r["n"] for r in rows] == [10, 60]
    assert all(r["identical"] for r in rows)
    assert all(r["flow_s"] > 0 and r["networkx_s"] > 0 for r in rows)
