"""Parzen observation model, Kröse et al. (2002) eqs 5-8."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.appearance.parzen import GridLikelihood, ParzenModel, lse


def _kde(**kwargs):
    # imported here: only these two tests need scikit-learn, whose import takes about a
    # second that every pytest worker would otherwise spend collecting this file
    from sklearn.neighbors import KernelDensity

    return KernelDensity(**kwargs)


def _data(seed, n=40, q=3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 5, (n, 2))
    y = rng.normal(size=(n, q))
    return x, y


@pytest.mark.parametrize("h, q", [(0.3, 1), (0.7, 3), (1.5, 6)])
def test_eq6_equals_sklearn_kernel_density_on_concatenated_vectors(h, q):
    x, y = _data(0, q=q)
    model = ParzenModel(x, y, h)
    kde = _kde(kernel="gaussian", bandwidth=h).fit(np.hstack([x, y]))
    rng = np.random.default_rng(1)
    xq = rng.uniform(-1, 6, (25, 2))
    yq = rng.normal(size=(25, q))
    ours = model.log_joint(xq, yq)
    np.testing.assert_allclose(ours, kde.score_samples(np.hstack([xq, yq])), rtol=0, atol=1e-10)


def test_eq7_equals_sklearn_on_positions_and_eq5_is_their_ratio():
    x, y = _data(2)
    model = ParzenModel(x, y, 0.6)
    kde = _kde(kernel="gaussian", bandwidth=0.6).fit(x)
    xq = np.random.default_rng(3).uniform(0, 5, (30, 2))
    np.testing.assert_allclose(model.log_marginal_x(xq), kde.score_samples(xq), atol=1e-10)
    yq = y[7]
    expected = model.log_joint(xq, np.repeat(yq[None], 30, axis=0)) - model.log_marginal_x(xq)
    np.testing.assert_allclose(model.log_likelihood(yq, xq), expected, atol=1e-10)
    lgx, lpx = model.log_gx(xq), model.log_marginal_x(xq)
    np.testing.assert_allclose(model.log_likelihood(yq, xq, log_gx=lgx, log_px=lpx), expected,
                               atol=1e-10)


def test_closed_form_posterior_is_the_normalised_joint():
    """p(x|y) = sum_n w_n(y) g_x(x - x_n) equals p(x, y) / p(y) with p(y) = int p(x,y) dx."""
    x, y = _data(4, n=15, q=2)
    model = ParzenModel(x, y, 0.4)
    xq = np.random.default_rng(5).uniform(0, 5, (50, 2))
    yq = np.repeat(y[3:4] + 0.1, 50, axis=0)
    direct = model.log_joint(xq, yq) - model.log_marginal_y(yq)
    np.testing.assert_allclose(model.log_posterior_density(yq[0], xq), direct, atol=1e-10)
    np.testing.assert_allclose(model.posterior_weights(yq[0]).sum(), 1.0, atol=1e-12)


def test_exclude_equals_the_model_without_that_sample():
    x, y = _data(6, n=20)
    full = ParzenModel(x, y, 0.5)
    less = ParzenModel(np.delete(x, 4, 0), np.delete(y, 4, 0), 0.5)
    xq = np.random.default_rng(7).uniform(0, 5, (10, 2))
    yq = np.random.default_rng(8).normal(size=(10, 3))
    np.testing.assert_allclose(full.log_joint(xq, yq, exclude=4), less.log_joint(xq, yq))
    w = full.posterior_weights(yq, exclude=4)
    assert np.all(w[:, 4] == 0.0)
    np.testing.assert_allclose(np.delete(w, 4, 1), less.posterior_weights(yq), atol=1e-12)
    np.testing.assert_allclose(full.log_likelihood(yq[0], xq, exclude=4),
                               less.log_likelihood(yq[0], xq), atol=1e-10)


@settings(max_examples=60, deadline=None)
@given(log_h=st.floats(-6, 6), seed=st.integers(0, 2**31), q=st.integers(1, 6),
       with_prior=st.booleans())
def test_posterior_over_grid_sums_to_one_and_is_finite_for_any_h(log_h, seed, q, with_prior):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 10, (25, 2))
    y = rng.normal(size=(25, q)) * 10.0
    model = ParzenModel(x, y, 10.0 ** log_h)
    gx, gy = np.meshgrid(np.linspace(-2, 12, 15), np.linspace(-2, 12, 12))
    cells = np.column_stack([gx.ravel(), gy.ravel()])
    prior = None
    if with_prior:
        prior = np.log(rng.uniform(0, 1, len(cells)))
        prior[rng.uniform(size=len(cells)) < 0.3] = -np.inf
        prior[0] = 0.0
    p = model.posterior_grid(rng.normal(size=q) * 30.0, cells, log_prior=prior)
    assert np.all(np.isfinite(p)) and np.all(p >= 0)
    assert p.sum() == pytest.approx(1.0, abs=1e-12)
    if with_prior:
        assert np.all(p[np.isneginf(prior)] == 0.0)


def test_lse_matches_scipy_and_handles_all_minus_inf():
    from scipy.special import logsumexp

    a = np.random.default_rng(0).normal(size=(5, 7)) * 300
    np.testing.assert_allclose(lse(a, axis=1), logsumexp(a, axis=1), rtol=1e-14)
    b = np.full((2, 3), -np.inf)
    assert np.all(lse(b, axis=1) == -np.inf)


@pytest.mark.parametrize("h", [0.0, -1.0, np.nan, np.inf, "wide", 1e-200])
def test_bad_kernel_width_is_one_clear_error(h):
    x, y = _data(0)
    with pytest.raises(ValueError, match="kernel width h"):
        ParzenModel(x, y, h)


def test_bad_shapes_and_values_are_rejected():
    x, y = _data(0)
    with pytest.raises(ValueError, match="positions"):
        ParzenModel(x[:, :1], y, 1.0)
    with pytest.raises(ValueError, match="features"):
        ParzenModel(x, y[:-1], 1.0)
    model = ParzenModel(x, y, 1.0)
    with pytest.raises(ValueError, match="q = 3"):
        model.log_gy(np.zeros(2))
    with pytest.raises(ValueError, match="NaN"):
        model.log_gy(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="exclude"):
        model.log_marginal_x(x[:2], exclude=40)
    with pytest.raises(ValueError, match="zero probability"):
        model.posterior_grid(y[0], x[:3], log_prior=np.full(3, -np.inf))


@settings(max_examples=40, deadline=None)
@given(log_h=st.floats(-3, 1), seed=st.integers(0, 2**31), far=st.floats(0, 50))
def test_grid_likelihood_equals_the_log_space_eq5_for_any_h(log_h, seed, far):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 5, (30, 2))
    y = rng.normal(size=(30, 2))
    model = ParzenModel(x, y, 10.0 ** log_h)
    cells = rng.uniform(-1, 6, (40, 2))
    lik = GridLikelihood(model, cells)
    obs = rng.normal(size=2) + far  # far: every g_y underflows against some cells
    full = model.log_likelihood(obs, cells)
    np.testing.assert_allclose(lik(obs), full, rtol=1e-9, atol=1e-9)
    rows = rng.uniform(size=40) < 0.5
    part = lik(obs, rows)
    np.testing.assert_allclose(part[rows], full[rows], rtol=1e-9, atol=1e-9)
    assert np.all(np.isnan(part[~rows]))
