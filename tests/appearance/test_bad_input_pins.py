"""Bad input to the appearance models gives one clear error line, pinned word for word (the
message is what a user reads), at the exact boundary of each check."""

import re

import numpy as np
import pytest

from repro.appearance.parzen import ParzenModel, _check_h
from repro.appearance.pca import fit_pca, flatten_images
from repro.appearance.risk import (
    expected_loss_numerical,
    heldout_risk,
    loo_log_weights,
    loo_risk,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.appearance.supervised import (
    SupervisedProjection,
    fit_supervised,
    loo_risk_and_grad,
    polar,
)


def exactly(msg):
    return pytest.raises(ValueError, match="^" + re.escape(msg) + "$")


def _parzen(n=4, q=3, h=0.5):
    rng = np.random.default_rng(0)
    return ParzenModel(rng.uniform(0, 2, (n, 2)), rng.normal(size=(n, q)), h)


# ------------------------------------------------------------------------------- Parzen
@pytest.mark.parametrize("h", [0.0, -1.0, np.inf, np.nan, 1e-170, 1e-300])
def test_kernel_width_must_be_positive_finite_and_squarable(h):
    with exactly(f"kernel width h must be positive and finite (h^2 representable), got {h!r}"):
        _check_h(h)


def test_kernel_width_bounds_are_exact():
    assert _check_h(1e-150) == 1e-150  # h^2 = 1e-300 is still a normal double
    assert _check_h("0.5") == 0.5
    with exactly("kernel width h must be a number, got 'wide'"):
        _check_h("wide")
    with exactly("kernel width h must be a number, got None"):
        _check_h(None)


def test_parzen_model_shape_checks():
    x, y = np.zeros((3, 2)), np.zeros((3, 2))
    with exactly("positions must have shape (N, 2), got (3, 3)"):
        ParzenModel(np.zeros((3, 3)), y, 1.0)
    with exactly("positions must have shape (N, 2), got (6,)"):
        ParzenModel(np.zeros(6), y, 1.0)
    with exactly("features must have shape (N, q) with N = 3 rows, got (2, 2)"):
        ParzenModel(x, np.zeros((2, 2)), 1.0)
    with exactly("features must have shape (N, q) with N = 3 rows, got (3, 2, 1)"):
        ParzenModel(x, np.zeros((3, 2, 1)), 1.0)
    with exactly("a Parzen model needs at least one training sample"):
        ParzenModel(np.zeros((0, 2)), np.zeros((0, 2)), 1.0)
    for bad in (np.inf, np.nan):
        xb = x.copy()
        xb[1, 0] = bad
        with exactly("positions and features must be finite"):
            ParzenModel(xb, y, 1.0)
        yb = y.copy()
        yb[2, 1] = bad
        with exactly("positions and features must be finite"):
            ParzenModel(x, yb, 1.0)
    one = ParzenModel(np.zeros((1, 2)), np.zeros(1), 1.0)  # 1-D features: one column
    assert one.n == 1 and one.q == 1


def test_parzen_query_checks():
    m = _parzen()
    with exactly("observations must have q = 3 features, got shape (1, 2)"):
        m.log_gy(np.zeros(2))
    with exactly("observations must have q = 3 features, got shape (2, 3, 1)"):
        m.log_gy(np.zeros((2, 3, 1)))
    with exactly("observations contain NaN or inf"):
        m.log_gy([0.0, np.inf, 0.0])
    with exactly("positions must have shape (M, 2), got (1, 3)"):
        m.log_gx(np.zeros(3))
    with exactly("positions must have shape (M, 2), got (2, 2, 1)"):
        m.log_gx(np.zeros((2, 2, 1)))
    with exactly("positions contain NaN or inf"):
        m.log_gx([np.nan, 0.0])
    with exactly("x and y must have the same number of rows, got 3 and 1"):
        m.log_joint(np.zeros((3, 2)), np.zeros((1, 3)))
    for bad in (4, -1):
        with exactly(f"exclude must index a training sample in [0, 4), got {bad!r}"):
            m.log_marginal_x(np.zeros((1, 2)), exclude=bad)
    m.log_marginal_x(np.zeros((1, 2)), exclude=3)  # the last sample is fine
    with exactly("cannot leave the only training sample out"):
        _parzen(n=1).log_marginal_y(np.zeros(3), exclude=0)
    cells = np.zeros((5, 2))
    with exactly("log_prior must have shape (5,), got (4,)"):
        m.posterior_grid(np.zeros(3), cells, log_prior=np.zeros(4))
    with exactly("the prior gives zero probability to every cell"):
        m.posterior_grid(np.zeros(3), cells, log_prior=np.full(5, -np.inf))


# ---------------------------------------------------------------------------------- PCA
def test_pca_checks():
    with exactly("images must have shape (N, ...) with at least 2 dims, got (5,)"):
        flatten_images(np.zeros(5))
    with exactly("cannot fit PCA on an empty image set (shape (0, 3))"):
        flatten_images(np.zeros((0, 3)))
    with exactly("cannot fit PCA on an empty image set (shape (2, 0))"):
        fit_pca(np.zeros((2, 0)), 1)
    imgs = np.arange(24.0).reshape(4, 2, 3) ** 1.5
    bad = imgs.copy()
    bad[1, 1, 2] = np.nan
    with exactly("training images contain NaN or inf"):
        fit_pca(bad, 1)
    with exactly("n_features must be in [1, 4], got 5"):
        fit_pca(imgs, 5)
    with exactly("n_features must be in [1, 4], got 0"):
        fit_pca(imgs, 0)
    assert fit_pca(imgs, 4).n_features == 4  # q = min(N, d) is allowed
    assert fit_pca(imgs.reshape(4, 6)[:, :3], 3).n_features == 3  # d < N: q up to d
    with exactly("n_features must be in [1, 3], got 4"):
        fit_pca(imgs.reshape(4, 6)[:, :3], 4)
    pca = fit_pca(imgs, 2)
    with exactly("images of shape (2, 5) do not have the 6 pixels of the PCA"):
        pca.transform(np.zeros((2, 5)))
    with exactly("images contain NaN or inf; cannot project"):
        pca.transform(np.full(6, np.inf))
    assert pca.transform(np.zeros((2, 3))).shape == (2,)  # one 2 x 3 image
    assert pca.transform(np.zeros((1, 2, 3))).shape == (1, 2)
    assert flatten_images(np.zeros((2, 3), np.uint8)).dtype == np.float64


# ---------------------------------------------------------------------------------- risk
def test_risk_checks():
    y, x = np.zeros((3, 2)), np.zeros((3, 2))
    with exactly("training positions must have shape (N, 2), got (3, 3)"):
        loo_risk(y, np.zeros((3, 3)), 1.0)
    with exactly("training features must have shape (N, q) with N = 3, got (2, 2)"):
        loo_risk(np.zeros((2, 2)), x, 1.0)
    with exactly("training features must have shape (N, q) with N = 3, got (3, 2, 1)"):
        loo_risk(np.zeros((3, 2, 1)), x, 1.0)
    with exactly("training features and positions must be finite"):
        loo_risk(np.full((3, 2), np.nan), x, 1.0)
    with exactly("training features and positions must be finite"):
        loo_risk(y, np.full((3, 2), np.inf), 1.0)
    with exactly("test positions must have shape (N, 2), got (2, 3)"):
        heldout_risk(y, x, np.zeros((2, 2)), np.zeros((2, 3)), 1.0)
    with exactly("test features have 1 dimensions, training 2"):
        heldout_risk(y, x, np.zeros(2), np.zeros((2, 2)), 1.0)
    with exactly("leave-one-out needs at least 2 samples, got 1"):
        loo_log_weights(np.zeros((1, 2)), 1.0)
    assert loo_log_weights(np.zeros(2), 1.0).shape == (2, 2)  # 1-D features, two samples
    m = _parzen()
    with exactly("numerical integration grid of 6 x 6 cells exceeds max_cells = 35; "
                 "use a larger cell"):
        expected_loss_numerical(ParzenModel(np.zeros((1, 2)), np.zeros((1, 3)), 1.0),
                                np.zeros(3), [0.0, 0.0], cell=4.0, pad=10.0, max_cells=35)
    assert expected_loss_numerical(ParzenModel(np.zeros((1, 2)), np.zeros((1, 3)), 1.0),
                                   np.zeros(3), [0.0, 0.0], cell=4.0, pad=10.0,
                                   max_cells=36) > 0
    assert m.n == 4


# ----------------------------------------------------------------------- sensor model
def test_sensor_model_checks():
    y, x = np.zeros((3, 2)), np.zeros((3, 3))
    with exactly("features (N, q) and poses (N, D) must be non-empty with equal N, got (3, 2) "
                 "and (2, 3)"):
        NearestNeighbourSensorModel.fit(y, x[:2], 1)
    with exactly("features (N, q) and poses (N, D) must be non-empty with equal N, got (0, 2) "
                 "and (0, 3)"):
        NearestNeighbourSensorModel.fit(y[:0], x[:0], 1)
    with exactly("features (N, q) and poses (N, D) must be non-empty with equal N, got (3,) "
                 "and (3, 3)"):
        NearestNeighbourSensorModel.fit(y[:, 0], x, 1)
    with exactly("features (N, q) and poses (N, D) must be non-empty with equal N, got (3, 2) "
                 "and (3,)"):
        NearestNeighbourSensorModel.fit(y, x[:, 0], 1)
    for arr in ("y", "x"):
        yb, xb = y.copy(), x.copy()
        (yb if arr == "y" else xb)[1, 1] = np.inf
        with exactly("training features or poses contain NaN or inf"):
            NearestNeighbourSensorModel.fit(yb, xb, 1)
    for j in (0, 4):
        with exactly(f"n_neighbours must be in [1, 3], got {j}"):
            NearestNeighbourSensorModel.fit(y, x, j)
    assert NearestNeighbourSensorModel.fit(y, x, 3).n_neighbours == 3
    with exactly("pose_sigma must be > 0, got [1. 0. 1.]"):
        NearestNeighbourSensorModel.fit(y, x, 1, pose_sigma=[1.0, 0.0, 1.0])
    with exactly("bandwidth_rule must be 'nearest' or 'kth', got 'mean'"):
        NearestNeighbourSensorModel.fit(y, x, 1, bandwidth_rule="mean")
    with exactly("feature_bandwidth must be > 0, got -0.5"):
        NearestNeighbourSensorModel.fit(y, x, 1, feature_bandwidth=-0.5)
    m = NearestNeighbourSensorModel.fit(np.eye(3)[:, :2], x, 2)
    with exactly("feature vector has 3 values, model uses 2"):
        m.neighbours(np.zeros(3))
    with exactly("observation features contain NaN or inf"):
        m.neighbours([0.0, np.nan])


# -------------------------------------------------------------------- supervised
def test_supervised_checks():
    z, x, w = np.zeros((4, 3)), np.zeros((4, 2)), np.eye(3)[:, :2]
    with exactly("need centred data z (N, D) and positions x (N, 2); got (4, 3) and (3, 2)"):
        loo_risk_and_grad(z, x[:3], w, 1.0)
    with exactly("need centred data z (N, D) and positions x (N, 2); got (4,) and (4, 2)"):
        loo_risk_and_grad(z[:, 0], x, w, 1.0)
    with exactly("need centred data z (N, D) and positions x (N, 2); got (4, 3) and (4,)"):
        loo_risk_and_grad(z, x[:, 0], w, 1.0)
    with exactly("projection must have shape (D, q) with D = 3, got (2, 2)"):
        loo_risk_and_grad(z, x, w[:2], 1.0)
    with exactly("projection must have shape (D, q) with D = 3, got (3,)"):
        loo_risk_and_grad(z, x, w[:, 0], 1.0)
    with exactly("leave-one-out needs at least 2 samples"):
        loo_risk_and_grad(z[:1], x[:1], w, 1.0)
    with exactly("projection parameter is rank deficient (singular values [1. 0.])"):
        polar(np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]))
    sp = SupervisedProjection(components=w, coefficients=np.eye(2), mean=np.zeros(3), h=1.0,
                              risk_start=1.0, risk=1.0, n_iter=0, n_eval=1, converged=True,
                              message="", seconds=0.0)
    with exactly("images have 4 pixels, the projection 3"):
        sp.transform(np.zeros(4))
    assert sp.transform(np.ones((2, 3))).shape == (2, 2)
    one = sp.transform(np.array([1.0, 2.0, 3.0]))
    assert one.shape == (2,)
    np.testing.assert_array_equal(one, [1.0, 2.0])
    rng = np.random.default_rng(0)
    imgs = rng.normal(size=(6, 5))
    pca = fit_pca(imgs, 3)
    pos = rng.uniform(size=(6, 2))
    with exactly("q must be in [1, n_components = 3], got 4"):
        fit_supervised(pca, imgs, pos, 4, 1.0, n_components=3)
    with exactly("q must be in [1, n_components = 3], got 0"):
        fit_supervised(pca, imgs, pos, 0, 1.0, n_components=3)
    with exactly("the PCA has 3 components, n_components = 4 needs at least that many"):
        fit_supervised(pca, imgs, pos, 1, 1.0, n_components=4)
    with exactly("positions must have shape (6, 2), got (5, 2)"):
        fit_supervised(pca, imgs, pos[:5], 1, 1.0, n_components=3)
