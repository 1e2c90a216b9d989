"""Expected localization error (Kröse et al. 2002, sec. 5.1, reconstructed): closed form."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.appearance.parzen import ParzenModel
from repro.appearance.risk import (
    expected_loss_numerical,
    heldout_risk,
    loo_log_weights,
    loo_risk,
    loo_risk_literal,
)


def _data(seed, n=30, q=2, noise=0.3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 4, (n, 2))
    # features that depend on the position, plus noise: a toy appearance
    y = np.column_stack([np.sin(x[:, 0]) + x[:, 1], np.cos(x[:, 1]) * x[:, 0]])[:, :q]
    return x, y + rng.normal(0, noise, y.shape)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(2, 25), q=st.integers(1, 4),
       log_h=st.floats(-2.5, 1.0))
def test_closed_form_loo_equals_literal_double_loop(seed, n, q, log_h):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 4, (n, 2))
    y = rng.normal(size=(n, q))
    h = 10.0 ** log_h
    assert loo_risk(y, x, h) == pytest.approx(loo_risk_literal(y, x, h), rel=1e-10, abs=1e-12)


def test_leave_one_out_excludes_the_sample_itself():
    """With y = x and a tiny h, the LOO posterior of sample n sits on its nearest *other* sample.

    If sample n voted for itself its posterior would sit on x_n and the risk would be ~2h^2.
    """
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 10, (40, 2))
    h = 1e-4
    d2 = ((x[:, None] - x[None]) ** 2).sum(-1)
    np.fill_diagonal(d2, np.inf)
    nn = d2.min(axis=1).mean()
    assert nn > 0.05
    assert loo_risk(x, x, h) == pytest.approx(nn + 2 * h * h, rel=1e-9)
    lw = loo_log_weights(x, h)
    assert np.all(np.isneginf(np.diag(lw)))
    # the held-out risk of the training set scored by the full model is ~0 instead
    assert heldout_risk(x, x, x, x, h) < 1e-6


def test_loo_risk_does_not_depend_on_a_sample_scoring_itself():
    """Moving sample 0's own position changes only the other samples' terms."""
    x, y = _data(1)
    _, per = loo_risk(y, x, 0.3, per_sample=True)
    x2 = x.copy()
    x2[0] += [5.0, -3.0]
    # sample 0's expected loss is measured from x2[0] now, so compute it by hand
    lw = loo_log_weights(y, 0.3)[0]
    w = np.exp(lw)
    expect0 = (w * ((x2 - x2[0]) ** 2).sum(1)).sum() + 2 * 0.3**2
    _, per2 = loo_risk(y, x2, 0.3, per_sample=True)
    assert per2[0] == pytest.approx(expect0, rel=1e-12)


@pytest.mark.parametrize("h", [0.15, 0.4, 1.0])
def test_closed_form_equals_numerical_integration_of_eq5(h):
    x, y = _data(2, n=20)
    model = ParzenModel(x, y, h)
    _, per_loo = loo_risk(y, x, h, per_sample=True)
    for n in (0, 7, 13):
        num = expected_loss_numerical(model, y[n], x[n], exclude=n)
        assert num == pytest.approx(per_loo[n], rel=1e-6)
    rng = np.random.default_rng(3)
    xt = rng.uniform(0, 4, (3, 2))
    yt = y[:3] + rng.normal(0, 0.2, (3, 2))
    _, per_test = heldout_risk(y, x, yt, xt, h, per_sample=True)
    for i in range(3):
        assert expected_loss_numerical(model, yt[i], xt[i]) == pytest.approx(per_test[i],
                                                                             rel=1e-6)


def test_numerical_integration_refuses_a_huge_grid():
    x, y = _data(2, n=20)
    with pytest.raises(ValueError, match="max_cells"):
        expected_loss_numerical(ParzenModel(x, y, 0.5), y[0], x[0], cell=1e-3)


def test_heldout_risk_rejects_mismatched_features():
    x, y = _data(4)
    with pytest.raises(ValueError, match="dimensions"):
        heldout_risk(y, x, np.zeros((3, 5)), x[:3], 0.5)
    with pytest.raises(ValueError, match="positions"):
        loo_risk(y, x[:, :1], 0.5)
    with pytest.raises(ValueError, match="at least 2"):
        loo_risk(y[:1], x[:1], 0.5)
