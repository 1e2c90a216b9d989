"""Grid Markov localization (Kröse et al. 2002, sec. 2): motion and observation steps."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.estimation.grid_markov import GridMarkov, PositionGrid


def _grid(nx=9, ny=7, cell=0.25, seed=0):
    rng = np.random.default_rng(seed)
    free = rng.uniform(size=(ny, nx)) > 0.25
    free[0, 0] = True
    return PositionGrid(0.1 + cell * np.arange(nx), -0.3 + cell * np.arange(ny), free)


def _dense_predict(grid, belief, u, sigma):
    """eq 1 literally: for every free cell i, sum over cells j of N(c_i; c_j + u) b_j."""
    cells = grid.cells
    b = belief[grid.free]
    out = np.zeros(len(cells))
    for i, ci in enumerate(cells):
        for j, cj in enumerate(cells):
            d = ci - cj - u
            out[i] += np.exp(-0.5 * (d @ d) / sigma**2) * b[j]
    return grid.to_grid(out / out.sum())


@pytest.mark.parametrize("u", [(0.0, 0.0), (0.3, -0.1), (-0.6, 0.45)])
def test_separable_prediction_equals_the_dense_transition(u):
    grid = _grid()
    m = GridMarkov(grid, sigma0=0.1, sigma_per_m=0.2)
    rng = np.random.default_rng(1)
    b = grid.to_grid(rng.uniform(size=grid.n_free))
    b /= b.sum()
    fast = m.predict(b, u)
    np.testing.assert_allclose(fast, _dense_predict(grid, b, np.array(u), m.sigma(u)),
                               atol=1e-13)
    assert fast.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(fast[~grid.free] == 0.0)


def test_prediction_moves_a_peaked_belief_by_u():
    free = np.ones((40, 50), bool)
    grid = PositionGrid(np.arange(50) * 0.1, np.arange(40) * 0.1, free)
    m = GridMarkov(grid, sigma0=0.05, sigma_per_m=0.0)
    b = np.zeros_like(free, float)
    b[10, 10] = 1.0
    after = m.predict(b, (1.0, 0.5))
    np.testing.assert_allclose(m.mean(after), [2.0, 1.5], atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), scale=st.floats(1e-3, 1e6))
def test_update_gives_a_normalised_belief_for_any_likelihood_scale(seed, scale):
    grid = _grid(seed=seed % 7)
    m = GridMarkov(grid)
    rng = np.random.default_rng(seed)
    ll = rng.normal(size=grid.n_free) * scale
    b = m.update(m.uniform(), ll)
    assert np.all(np.isfinite(b)) and b.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(b[~grid.free] == 0.0)
    assert np.argmax(b[grid.free]) == np.argmax(ll)


def test_update_with_a_constant_likelihood_keeps_the_belief():
    grid = _grid()
    m = GridMarkov(grid)
    b = m.predict(m.uniform(), (0.2, 0.2))
    np.testing.assert_allclose(m.update(b, np.full(grid.n_free, -7.0)), b, atol=1e-15)


def test_mean_and_expected_error_of_a_point_belief():
    grid = _grid()
    m = GridMarkov(grid)
    b = np.zeros(grid.free.shape)
    b[0, 0] = 1.0
    np.testing.assert_allclose(m.mean(b), [grid.xs[0], grid.ys[0]])
    assert m.expected_sq_error(b, (grid.xs[0] + 0.3, grid.ys[0] - 0.4)) == pytest.approx(0.25)


def test_bad_inputs_are_clear_errors():
    grid = _grid()
    m = GridMarkov(grid)
    with pytest.raises(ValueError, match="shape"):
        m.predict(np.ones((2, 2)), (0, 0))
    with pytest.raises(ValueError, match="displacement"):
        m.predict(m.uniform(), (np.nan, 0))
    with pytest.raises(ValueError, match="one value per free cell"):
        m.update(m.uniform(), np.zeros(3))
    with pytest.raises(ValueError, match="NaN"):
        m.update(m.uniform(), np.full(grid.n_free, np.nan))
    with pytest.raises(ValueError, match="zero likelihood"):
        m.update(m.uniform(), np.full(grid.n_free, -np.inf))
    with pytest.raises(ValueError, match="sigma0"):
        GridMarkov(grid, sigma0=0.0)
    with pytest.raises(ValueError, match="no free cell"):
        PositionGrid(np.arange(3.0), np.arange(2.0), np.zeros((2, 3), bool))
