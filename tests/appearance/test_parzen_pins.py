"""The Parzen model of Kröse et al. (2002, eqs 5-8) pinned: leave-one-out (``exclude``) on
every density equals the model without that sample, the closed-form posterior weights per
observation row, and stability for narrow kernels (log space, shifted exponentials)."""

import numpy as np
import pytest

from repro.appearance.parzen import ParzenModel


def _pair(seed=0, n=6, q=2):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 3, (n, 2))
    y = rng.normal(size=(n, q))
    return x, y


@pytest.mark.parametrize("k", [0, 3, 5])
def test_every_density_with_exclude_is_the_model_without_that_sample(k):
    x, y = _pair()
    full = ParzenModel(x, y, 0.6)
    part = ParzenModel(np.delete(x, k, 0), np.delete(y, k, 0), 0.6)
    rng = np.random.default_rng(1)
    xq, yq = rng.uniform(0, 3, (4, 2)), rng.normal(size=(4, 2))
    np.testing.assert_allclose(full.log_marginal_y(yq, exclude=k), part.log_marginal_y(yq),
                               rtol=1e-12)
    np.testing.assert_allclose(full.log_marginal_x(xq, exclude=k), part.log_marginal_x(xq),
                               rtol=1e-12)
    np.testing.assert_allclose(full.log_joint(xq, yq, exclude=k), part.log_joint(xq, yq),
                               rtol=1e-12)
    np.testing.assert_allclose(full.log_posterior_density(yq[0], xq, exclude=k),
                               part.log_posterior_density(yq[0], xq), rtol=1e-12)
    np.testing.assert_allclose(full.log_likelihood(yq[0], xq, exclude=k),
                               part.log_likelihood(yq[0], xq), rtol=1e-12)
    lpx = full.log_marginal_x(xq, exclude=k)
    np.testing.assert_allclose(full.log_likelihood(yq[0], xq, exclude=k, log_px=lpx),
                               part.log_likelihood(yq[0], xq), rtol=1e-12)
    w = full.posterior_weights(yq, exclude=k)
    assert np.all(w[:, k] == 0.0)
    np.testing.assert_allclose(np.delete(w, k, 1), part.posterior_weights(yq), rtol=1e-12)
    np.testing.assert_allclose(full.posterior_grid(yq[0], xq, exclude=k),
                               part.posterior_grid(yq[0], xq), rtol=1e-12)


def test_posterior_weights_per_row_by_hand_and_for_narrow_kernels():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    y = np.array([[0.0], [1.0], [3.0]])
    m = ParzenModel(x, y, 1.0)
    obs = np.array([[0.0], [3.0]])
    expect = np.exp(-0.5 * (obs - y.T) ** 2)
    expect /= expect.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(m.posterior_weights(obs), expect, rtol=1e-13)
    np.testing.assert_allclose(np.exp(m.log_posterior_weights(obs)), expect, rtol=1e-13)
    # h = 1e-3: log g_y ~ -5e5 for a unit distance; the weights must not be 0/0
    narrow = ParzenModel(x, y, 1e-3)
    w = narrow.posterior_weights([[0.4], [2.9]])
    np.testing.assert_array_equal(w, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(np.exp(narrow.log_posterior_weights([[0.4], [2.9]])), w)


def test_log_kernels_have_the_normalising_constants_of_eq8():
    x = np.array([[0.0, 0.0]])
    y = np.array([[0.0, 0.0, 0.0]])
    h = 0.5
    m = ParzenModel(x, y, h)
    # g_y(0) = (2 pi)^(-q/2) h^(-q), q = 3; g_x(0) = (2 pi h^2)^(-1)
    assert m.log_gy([0.0, 0.0, 0.0])[0, 0] == pytest.approx(-1.5 * np.log(2 * np.pi)
                                                           - 3 * np.log(h), rel=1e-14)
    assert m.log_gx([0.0, 0.0])[0, 0] == pytest.approx(-np.log(2 * np.pi * h * h), rel=1e-14)
    assert m.log_gx([0.3, 0.4])[0, 0] == pytest.approx(-np.log(2 * np.pi * h * h)
                                                      - 0.25 / (2 * h * h), rel=1e-14)


def test_inputs_are_stored_as_float_arrays():
    m = ParzenModel([[0, 0], [1, 0]], [1, 2], 1)
    assert isinstance(m.positions, np.ndarray) and m.positions.dtype == float
    assert m.features.shape == (2, 1) and m.features.dtype == float
    assert isinstance(m.h, float) and m.h == 1.0
    assert ParzenModel(np.zeros((2, 2)), np.zeros((2, 3)), "0.5").h == 0.5


def test_leaving_one_of_two_samples_out_is_allowed():
    m = ParzenModel([[0.0, 0.0], [1.0, 0.0]], [[0.0], [1.0]], 0.5)
    w = m.posterior_weights([[0.2]], exclude=0)
    np.testing.assert_array_equal(w, [[0.0, 1.0]])
    assert np.isfinite(m.log_marginal_x([[0.0, 0.0]], exclude=1)[0])


@pytest.mark.parametrize("span", [0.0, 0.5, 3.0])
def test_grid_likelihood_with_a_narrow_band_is_still_exact(span):
    """With a band of a few nats most of the mass of a wide kernel lies outside it: the rows
    whose left-out bound is not negligible must be recomputed over all samples."""
    from repro.appearance.parzen import GridLikelihood

    rng = np.random.default_rng(2)
    x = rng.uniform(0, 3, (40, 2))
    y = rng.normal(size=(40, 2))
    m = ParzenModel(x, y, 0.8)
    cells = rng.uniform(0, 3, (25, 2))
    g = GridLikelihood(m, cells, span=span)
    for obs in (y[3], y[3] + 2.0, np.zeros(2)):
        np.testing.assert_allclose(g(obs), m.log_likelihood(obs, cells), rtol=1e-12)
    rows = np.zeros(25, bool)
    rows[[1, 7]] = True
    got = g(y[3], rows=rows)
    np.testing.assert_allclose(got[rows], m.log_likelihood(y[3], cells)[rows], rtol=1e-12)
    assert np.all(np.isnan(got[~rows]))
