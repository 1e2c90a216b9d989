"""The supervised projection's literal reference (repro.appearance.supervised) where the kernel
weights would underflow without the shift by the largest exponent."""

import numpy as np
import pytest

from repro.appearance.supervised import loo_risk_and_grad, loo_risk_and_grad_literal


def test_literal_risk_and_gradient_for_a_narrow_kernel():
    """Kernel exponents of -1e4 and below: both versions shift by the largest one, so the
    weights do not underflow to 0 / 0."""
    rng = np.random.default_rng(8)
    z = rng.normal(size=(7, 4)) * 3.0
    x = rng.uniform(0, 2, (7, 2))
    w = np.linalg.qr(rng.normal(size=(4, 2)))[0]
    r, g = loo_risk_and_grad(z, x, w, 0.02)
    rl, gl = loo_risk_and_grad_literal(z, x, w, 0.02)
    assert np.isfinite(rl) and rl == pytest.approx(r, rel=1e-10)
    np.testing.assert_allclose(gl, g, rtol=1e-8, atol=1e-12)
