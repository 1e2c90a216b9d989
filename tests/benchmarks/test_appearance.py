"""The appearance benchmark's problem is what it says, and its two versions agree."""

import numpy as np

from repro.appearance.supervised import loo_risk_and_grad, loo_risk_and_grad_literal
from repro.benchmarks.appearance import risk_problem


def test_risk_problem_sizes_centred_and_orthonormal():
    z, x, w, h = risk_problem()
    assert z.shape == (400, 2048) and x.shape == (400, 2) and w.shape == (2048, 5)
    np.testing.assert_allclose(z.mean(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose(w.T @ w, np.eye(5), atol=1e-12)
    assert h > 0


def test_benchmarked_and_literal_versions_agree_on_a_small_problem():
    z, x, w, h = risk_problem(n=40, d=64, q=3, seed=2)
    r, g = loo_risk_and_grad(z, x, w, h)
    rl, gl = loo_risk_and_grad_literal(z, x, w, h)
    assert abs(r - rl) <= 1e-12 * rl
    np.testing.assert_allclose(g, gl, rtol=1e-9, atol=1e-12 * np.abs(gl).max())
