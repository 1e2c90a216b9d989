"""Parzen model and risk at the numeric edges: widths so small that every kernel underflows,
so large that all samples look alike, features whose squared distances overflow. No NaN ever
comes out: a ratio is computed in the documented log-space fallback (relative to the nearest
sample), anything else that is 0 everywhere raises naming h or the array."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.appearance.parzen import GridLikelihood, ParzenModel
from repro.appearance.risk import (
    expected_loss_numerical,
    expected_losses,
    heldout_risk,
    loo_log_weights,
    loo_risk,
    loo_risk_literal,
)

WIDTHS = st.floats(-150, 150).map(lambda e: 10.0 ** e)
SCALES = st.sampled_from([1e-3, 1.0, 1e3, 1e6])


def _data(seed, n=12, q=3, scale=1.0):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, 10, (n, 2)), rng.normal(0, scale, (n, q))


def _nearest_weights(y_obs, feats, exclude=None):
    """The h -> 0 limit of w_n(y): all weight on the nearest feature (ties shared)."""
    d2 = ((feats - y_obs) ** 2).sum(1)
    if exclude is not None:
        d2[exclude] = np.inf
    w = (d2 == d2.min()).astype(float)
    return w / w.sum()


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10 ** 6), WIDTHS, SCALES)
def test_posterior_weights_are_finite_and_normalised_for_any_width(seed, h, scale):
    x, y = _data(seed, scale=scale)
    m = ParzenModel(x, y, h)
    obs = y[0] + scale * 3.0
    w = m.posterior_weights(obs)[0]
    lw = m.log_posterior_weights(obs, exclude=1)[0]
    assert np.all(np.isfinite(w)) and w.min() >= 0 and math.isclose(w.sum(), 1.0)
    assert not np.isnan(lw).any() and lw[1] == -np.inf
    assert math.isclose(float(np.exp(lw).sum()), 1.0, rel_tol=1e-9)
    if h < 1e-20 * scale:  # far below the distances: the documented limit
        np.testing.assert_allclose(w, _nearest_weights(obs, y), atol=1e-12)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10 ** 6), WIDTHS, SCALES)
def test_loo_risk_equals_the_literal_double_loop_for_any_width(seed, h, scale):
    x, y = _data(seed, n=8, scale=scale)
    fast, literal = loo_risk(y, x, h), loo_risk_literal(y, x, h)
    assert math.isfinite(fast) and math.isclose(fast, literal, rel_tol=1e-9, abs_tol=1e-12)
    lw = loo_log_weights(y, h)
    assert np.all(np.diag(lw) == -np.inf) and not np.isnan(lw).any()
    r = heldout_risk(y, x, y[:3] + 5 * scale, x[:3], h)
    assert math.isfinite(r)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10 ** 6), WIDTHS, st.sampled_from([1.0, 1e4, 1e8]))
def test_likelihoods_never_nan_they_are_finite_minus_inf_or_raise_naming_h(seed, h, far):
    x, y = _data(seed)
    m = ParzenModel(x * far, y, h)
    rng = np.random.default_rng(seed + 1)
    cells = rng.uniform(-far, 11 * far, (15, 2))
    for obs in (y[2], y[2] + 40.0):
        try:
            ll = m.log_likelihood(obs, cells)
        except ValueError as exc:
            assert "h = " in str(exc) and "\n" not in str(exc)
            continue
        assert not np.isnan(ll).any() and not (ll == np.inf).any()
        grid = GridLikelihood(m, cells)(obs)
        np.testing.assert_allclose(grid, ll, rtol=1e-9, atol=1e-9)
        assert np.array_equal(np.isneginf(grid), np.isneginf(ll))
        try:
            p = m.posterior_grid(obs, cells)
        except ValueError as exc:
            assert "h = " in str(exc) and np.isneginf(ll).all()
            continue
        assert np.all(np.isfinite(p)) and math.isclose(p.sum(), 1.0)


def test_posterior_grid_of_an_observation_far_from_every_feature_uses_relative_weights():
    x, y = _data(3)
    m = ParzenModel(x, y, 1e-150)
    obs = y[4] + 1e6  # every g_y underflows: log p(y|x) itself is -inf everywhere
    with pytest.raises(ValueError, match="h = 1e-150"):
        m.log_likelihood(obs, x)
    p = m.posterior_grid(obs, x)
    nearest = int(np.argmin(((y - obs) ** 2).sum(1)))
    assert p[nearest] == 1.0  # the training position of the nearest feature


@pytest.mark.parametrize("scale", [1e155, 1e200])
def test_features_whose_squared_distances_overflow_are_refused(scale, refuses):
    x, y = _data(0)
    refuses(lambda: ParzenModel(x, y * scale, 1.0).posterior_weights(y[0] * scale),
            ValueError, "squared distances between the observations y and the features")
    refuses(lambda: loo_risk(y * scale, x, 1.0), ValueError, "between the features overflow")
    refuses(lambda: ParzenModel(x * scale, y, 1.0).log_likelihood(y[0], x * scale),
            ValueError, "positions x and the training positions overflow")


def test_weights_without_a_finite_entry_and_an_empty_integration_are_refused(refuses):
    x, y = _data(1)
    lw = np.full((2, len(x)), -np.inf)
    refuses(lambda: expected_losses(lw, x[:2], x, 0.1), ValueError, "without a finite weight")
    refuses(lambda: expected_losses(np.zeros((3, 2)), x[:2], x, 0.1), ValueError,
            "log_w must have shape")
    m = ParzenModel(x, y, 1e-150)
    refuses(lambda: expected_loss_numerical(m, y[0] + 1e5, x[0], cell=0.1, pad=0.0),
            ValueError, "p\\(x, y\\) is 0 on the whole integration grid at h = 1e-150")
    refuses(lambda: loo_risk_literal(y[:1], x[:1], 0.1), ValueError, "at least 2 samples")
    refuses(lambda: loo_risk_literal(y, x, 0.0), ValueError, "kernel width h")
