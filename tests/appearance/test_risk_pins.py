"""The risk of sec. 5.1 (Kröse et al. 2002, our reconstruction) on cases small enough to do by
hand: two samples, where the leave-one-out posterior of each sits on the other, and the grid
of the numerical integration (training positions whose kernel g_y is within e^-40 of the
largest, padded by 8 h, cells of h / 4)."""

import math
import re

import numpy as np
import pytest

from repro.appearance.parzen import ParzenModel
from repro.appearance.risk import (
    expected_loss_numerical,
    expected_losses,
    heldout_risk,
    loo_log_weights,
    loo_risk,
    loo_risk_literal,
)


def test_two_samples_by_hand():
    """N = 2: each LOO posterior is the other sample, E = |x_1 - x_2|^2 + 2 h^2."""
    x = np.array([[0.0, 0.0], [3.0, 4.0]])
    y = np.array([[0.0], [1.0]])
    h = 0.5
    lw = loo_log_weights(y, h)
    np.testing.assert_array_equal(lw, [[-np.inf, 0.0], [0.0, -np.inf]])
    risk, per = loo_risk(y, x, h, per_sample=True)
    np.testing.assert_allclose(per, [25.5, 25.5], rtol=1e-15)
    assert risk == pytest.approx(25.5, rel=1e-15)
    assert loo_risk(y, x, h) == risk
    assert loo_risk_literal(y, x, h) == pytest.approx(25.5, rel=1e-15)


def test_three_samples_weights_by_hand():
    """w_nm = g_y(y_n - y_m) / sum_{k != n} g_y(y_n - y_k): Gaussian in the feature distance."""
    y = np.array([[0.0], [1.0], [3.0]])
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    h = 1.0
    w = np.exp(loo_log_weights(y, h))
    e = [math.exp(-d * d / 2) for d in (1.0, 3.0, 2.0)]  # pairs (0,1), (0,2), (1,2)
    expect = np.array([[0, e[0], e[1]], [e[0], 0, e[2]], [e[1], e[2], 0]])
    expect /= expect.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(w, expect, rtol=1e-13, atol=0)
    d2 = np.array([[0, 1, 4], [1, 0, 5], [4, 5, 0]], float)
    losses = (expect * d2).sum(axis=1) + 2.0
    risk, per = loo_risk(y, x, h, per_sample=True)
    np.testing.assert_allclose(per, losses, rtol=1e-13)
    assert risk == pytest.approx(losses.mean(), rel=1e-13)
    # expected_losses normalises any (unnormalised) log weights
    np.testing.assert_allclose(expected_losses(loo_log_weights(y, h) + 5.0, x, x, h), losses,
                               rtol=1e-13)


def test_heldout_risk_by_hand():
    x = np.array([[0.0, 0.0], [2.0, 0.0]])
    y = np.array([[0.0], [10.0]])
    xt = np.array([[0.0, 1.0], [2.0, 2.0]])
    yt = np.array([[0.0], [10.0]])  # each test image sits on one training image
    risk, per = heldout_risk(y, x, yt, xt, 0.1, per_sample=True)
    np.testing.assert_allclose(per, [1.0 + 0.02, 4.0 + 0.02], rtol=1e-12)
    assert risk == pytest.approx(2.52, rel=1e-12)
    assert heldout_risk(y, x, yt, xt, 0.1) == risk
    # halfway in feature space: the posterior splits evenly
    r = heldout_risk(y, x, [[5.0]], [[1.0, 0.0]], 0.1)
    assert r == pytest.approx(1.0 + 0.02, rel=1e-12)


def _grid_error(model, y, **kw):
    with pytest.raises(ValueError) as err:
        expected_loss_numerical(model, y, [0.0, 0.0], max_cells=1, **kw)
    nx, ny = map(int, re.match(r"numerical integration grid of (\d+) x (\d+) cells",
                               str(err.value)).groups())
    return nx, ny


def test_numerical_grid_covers_the_kept_samples_padded_by_8h_in_cells_of_h_over_4():
    model = ParzenModel([[0.0, 0.0], [1.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], 1.0)
    # x from -8 to 9 and y from -8 to 8 in steps of 0.25
    assert _grid_error(model, [0.0, 0.0]) == (69, 65)
    assert _grid_error(model, [0.0, 0.0], pad=2.0) == (21, 17)
    assert _grid_error(model, [0.0, 0.0], cell=0.5) == (35, 33)


def test_numerical_grid_keeps_samples_exactly_e40_below_the_largest_kernel():
    # d^2 = 80 in feature space: log g_y is exactly 40 below the nearest sample's: kept
    model = ParzenModel([[0.0, 0.0], [20.0, 0.0]], [[0.0, 0.0], [8.0, 4.0]], 1.0)
    assert _grid_error(model, [0.0, 0.0]) == (4 * 36 + 1, 65)
    # a little further: left out
    far = ParzenModel([[0.0, 0.0], [20.0, 0.0]], [[0.0, 0.0], [8.0, 4.01]], 1.0)
    assert _grid_error(far, [0.0, 0.0]) == (65, 65)
    # leaving the near sample out keeps only the far one
    assert _grid_error(model, [0.0, 0.0], exclude=0) == (65, 65)


def test_numerical_expected_loss_with_exclude_equals_the_model_without_that_sample():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 2, (5, 2))
    y = rng.normal(size=(5, 2))
    full = ParzenModel(x, y, 0.4)
    part = ParzenModel(np.delete(x, 2, 0), np.delete(y, 2, 0), 0.4)
    a = expected_loss_numerical(full, y[2], x[2], exclude=2, cell=0.05)
    b = expected_loss_numerical(part, y[2], x[2], cell=0.05)
    assert a == pytest.approx(b, rel=1e-10)
    closed = expected_losses(part.log_posterior_weights(y[2]), x[2:3], part.positions, 0.4)[0]
    assert a == pytest.approx(closed, rel=1e-3)


def test_numerical_grid_limit_is_4_million_cells_by_default():
    # 41 x 97561 = 4,000,001 cells: one more than the default limit
    model = ParzenModel([[0.0, 0.0], [0.0, 39007.8]], [[0.0], [0.0]], 1.0)
    msg = ("numerical integration grid of 41 x 97561 cells exceeds max_cells = 4000000; "
           "use a larger cell")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        expected_loss_numerical(model, [0.0], [0.0, 0.0], cell=0.4)


def test_numerical_grid_at_exactly_max_cells_is_allowed():
    model = ParzenModel([[0.0, 0.0], [1.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], 1.0)
    assert _grid_error(model, [0.0, 0.0]) == (69, 65)
    r = expected_loss_numerical(model, [0.0, 0.0], [0.0, 0.0], max_cells=69 * 65)
    assert r == pytest.approx(0.5 + 2.0, rel=1e-3)  # half at 0, half at 1 m^2, + 2 h^2


def test_numerical_expected_loss_for_an_observation_far_from_every_image():
    """log p(x, y) is about -5000 everywhere: the integrand is shifted by its largest value."""
    model = ParzenModel([[0.0, 0.0], [2.0, 0.0]], [[0.0], [1.0]], 1.0)
    got = expected_loss_numerical(model, [100.0], [1.0, 0.0])
    closed = expected_losses(model.log_posterior_weights([[100.0]]), [[1.0, 0.0]],
                             model.positions, 1.0)[0]
    assert np.isfinite(got) and got == pytest.approx(closed, rel=1e-3)


def test_training_and_test_messages_name_their_set():
    import re as _re

    bad = np.zeros((3, 3))
    ok = np.zeros((3, 2))
    for call in (lambda: heldout_risk(ok, bad, ok, ok, 1.0),
                 lambda: loo_risk_literal(ok, bad, 1.0)):
        with pytest.raises(ValueError, match="^" + _re.escape(
                "training positions must have shape (N, 2), got (3, 3)") + "$"):
            call()
    with pytest.raises(ValueError, match="^" + _re.escape(
            "test features and positions must be finite") + "$"):
        heldout_risk(ok, ok, np.full((3, 2), np.nan), ok, 1.0)
