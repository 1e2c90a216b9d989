import numpy as np
import pytest

from repro.humanoid.cart_table import CartTable


def test_matrices_are_the_exact_discretisation():
    m = CartTable(0.1, 0.26)
    # constant jerk u over T from (x, v, a): exact polynomial integration
    x0, u, T = np.array([0.3, -0.2, 0.5]), 1.7, 0.1
    exact = np.array([x0[0] + x0[1] * T + x0[2] * T ** 2 / 2 + u * T ** 3 / 6,
                      x0[1] + x0[2] * T + u * T ** 2 / 2, x0[2] + u * T])
    np.testing.assert_allclose(m.step(x0, u), exact, atol=1e-15)
    assert m.A[2, 2] == 1.0  # the paper prints T here
    np.testing.assert_allclose(m.c, [1, 0, -0.26 / 9.81])


def test_prediction_matches_simulation():
    m = CartTable(0.1, 0.26)
    rng = np.random.default_rng(0)
    x0, u = rng.normal(size=3), rng.normal(size=16)
    p = m.prediction(16)
    states = m.simulate(x0, u)
    np.testing.assert_allclose(p["Pps"] @ x0 + p["Ppu"] @ u, states[:, 0], atol=1e-12)
    np.testing.assert_allclose(p["Pvs"] @ x0 + p["Pvu"] @ u, states[:, 1], atol=1e-12)
    np.testing.assert_allclose(p["Pzs"] @ x0 + p["Pzu"] @ u, states @ m.c, atol=1e-12)


@pytest.mark.parametrize("kw", [{"T": 0.0, "h": 0.3}, {"T": 0.1, "h": -1.0}])
def test_bad_parameters(kw):
    with pytest.raises(ValueError):
        CartTable(**kw)
