"""Supervised projection (Kröse et al. 2002, abstract and sec. 5; reconstructed)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import check_grad

from repro.appearance.parzen import sq_dists
from repro.appearance.pca import fit_pca
from repro.appearance.risk import loo_risk
from repro.appearance.supervised import (
    fit_supervised,
    loo_risk_and_grad,
    loo_risk_and_grad_literal,
    polar,
    subspace_risk_and_grad,
)


def _problem(seed, n=30, d=10, q=2):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 3, (n, 2))
    # images: a few directions carry the position, the rest is noise of larger variance
    z = rng.normal(size=(n, d)) * 1.5
    z[:, 0] += 0.8 * x[:, 0]
    z[:, 1] += 0.8 * x[:, 1]
    w = np.linalg.qr(rng.normal(size=(d, q)))[0]
    return z - z.mean(0), x, w


@pytest.mark.parametrize("h", [0.2, 0.7])
def test_vectorised_risk_and_gradient_equal_the_literal_double_loop(h):
    z, x, w = _problem(0)
    r, g = loo_risk_and_grad(z, x, w, h)
    rl, gl = loo_risk_and_grad_literal(z, x, w, h)
    assert r == pytest.approx(rl, rel=1e-12)
    np.testing.assert_allclose(g, gl, atol=1e-11 * max(1.0, np.abs(gl).max()))
    assert r == pytest.approx(loo_risk(z @ w, x, h), rel=1e-12)


@pytest.mark.parametrize("seed, h", [(1, 0.3), (2, 0.8), (3, 2.0)])
def test_gradient_matches_finite_differences(seed, h):
    z, x, w = _problem(seed, q=3)
    shape = w.shape

    def f(v):
        return loo_risk_and_grad(z, x, v.reshape(shape), h)[0]

    def g(v):
        return loo_risk_and_grad(z, x, v.reshape(shape), h)[1].ravel()

    err = check_grad(f, g, w.ravel(), epsilon=1e-7)
    assert err <= 1e-5 * max(1.0, np.linalg.norm(g(w.ravel())))


def test_subspace_gradient_through_the_polar_factor_matches_finite_differences():
    z, x, _ = _problem(4, d=8)
    rng = np.random.default_rng(5)
    b = rng.normal(size=(8, 3))
    d2 = sq_dists(x, x)

    def f(v):
        return subspace_risk_and_grad(v, z, x, 3, 0.5, d2)[0]

    def g(v):
        return subspace_risk_and_grad(v, z, x, 3, 0.5, d2)[1]

    assert check_grad(f, g, b.ravel(), epsilon=1e-7) <= 1e-5 * max(1.0, np.linalg.norm(
        g(b.ravel())))
    # the risk depends only on the subspace: B and B M give the same value
    m = rng.normal(size=(3, 3)) + 3 * np.eye(3)
    assert f(b.ravel()) == pytest.approx(f((b @ m).ravel()), rel=1e-10)


def test_polar_factor_is_orthonormal_and_rank_deficiency_is_an_error():
    b = np.random.default_rng(0).normal(size=(6, 3))
    a, minv = polar(b)
    np.testing.assert_allclose(a.T @ a, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(b @ minv, a, atol=1e-12)
    b[:, 2] = b[:, 0]
    with pytest.raises(ValueError, match="rank deficient"):
        polar(b)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31), q=st.integers(1, 3), k=st.integers(3, 7),
       log_h=st.floats(-1.0, 0.5))
def test_optimiser_never_raises_the_training_risk_above_the_pca_start(seed, q, k, log_h):
    q = min(q, k)
    rng = np.random.default_rng(seed)
    n, d = 25, 12
    x = rng.uniform(0, 3, (n, 2))
    imgs = rng.normal(size=(n, d))
    imgs[:, :2] += x
    pca = fit_pca(imgs, k)
    h = 10.0 ** log_h
    fit = fit_supervised(pca, imgs, x, q, h, n_components=k, maxiter=60)
    y0 = pca.transform(imgs)[:, :q]
    assert fit.risk_start == pytest.approx(loo_risk(y0, x, h), rel=1e-10)
    assert fit.risk <= fit.risk_start + 1e-12
    assert fit.risk == pytest.approx(loo_risk(fit.transform(imgs), x, h), rel=1e-9)
    w = fit.components
    np.testing.assert_allclose(w.T @ w, np.eye(q), atol=1e-9)
    vk = pca.components[:, :k]
    np.testing.assert_allclose(vk @ (vk.T @ w), w, atol=1e-9)  # inside the span of V_K


def test_supervised_projection_improves_a_problem_pca_gets_wrong():
    """PCA keeps the high-variance noise direction; the supervised projection finds position."""
    rng = np.random.default_rng(6)
    n = 60
    x = rng.uniform(0, 3, (n, 2))
    imgs = np.column_stack([rng.normal(0, 1.0, n), x[:, 0], x[:, 1], rng.normal(0, 0.05, n)])
    pca = fit_pca(imgs, 4)
    fit = fit_supervised(pca, imgs, x, 2, 0.3, n_components=4)
    assert fit.risk < 0.5 * fit.risk_start
    # the noise direction (first axis) is dropped
    assert np.abs(fit.components[0]).max() < 0.1


def test_fit_rejects_bad_arguments():
    rng = np.random.default_rng(7)
    imgs, x = rng.normal(size=(10, 6)), rng.uniform(size=(10, 2))
    pca = fit_pca(imgs, 3)
    with pytest.raises(ValueError, match="q must be"):
        fit_supervised(pca, imgs, x, 4, 0.5, n_components=3)
    with pytest.raises(ValueError, match="at least that many"):
        fit_supervised(pca, imgs, x, 2, 0.5, n_components=5)
    with pytest.raises(ValueError, match="positions"):
        fit_supervised(pca, imgs, x[:5], 2, 0.5, n_components=3)
    with pytest.raises(ValueError, match="kernel width"):
        fit_supervised(pca, imgs, x, 2, -1.0, n_components=3)


def test_monitor_sees_the_start_and_every_iteration_and_does_not_change_the_fit():
    rng = np.random.default_rng(11)
    n = 40
    x = rng.uniform(0, 3, (n, 2))
    imgs = np.column_stack([rng.normal(0, 1.0, n), x[:, 0], x[:, 1], rng.normal(0, 0.3, n),
                            rng.normal(0, 0.2, n)])
    pca = fit_pca(imgs, 5)
    yk = pca.transform(imgs)
    plain = fit_supervised(pca, imgs, x, 2, 0.3, n_components=5, maxiter=40)
    seen = fit_supervised(pca, imgs, x, 2, 0.3, n_components=5, maxiter=40,
                          monitor=lambda a: loo_risk(yk @ a, x, 0.3))
    np.testing.assert_array_equal(plain.components, seen.components)
    assert plain.monitored == () and len(seen.monitored) == seen.n_iter + 1
    assert seen.monitored[0] == pytest.approx(seen.risk_start, rel=1e-12)
    assert seen.monitored[-1] == pytest.approx(seen.risk, rel=1e-9)  # monitor = the objective


def test_zero_iterations_return_the_pca_start_and_a_start_can_be_given():
    rng = np.random.default_rng(12)
    imgs, x = rng.normal(size=(20, 6)), rng.uniform(size=(20, 2))
    pca = fit_pca(imgs, 4)
    none = fit_supervised(pca, imgs, x, 2, 0.5, n_components=4, maxiter=0)
    np.testing.assert_allclose(none.components, pca.components[:, :2], atol=1e-15)
    assert none.n_iter == 0 and none.risk == none.risk_start
    b0 = np.eye(4)[:, :2] + 0.3 * rng.normal(size=(4, 2))
    moved = fit_supervised(pca, imgs, x, 2, 0.5, n_components=4, maxiter=0, start=b0)
    assert moved.risk_start != pytest.approx(none.risk_start)
    with pytest.raises(ValueError, match="start must have shape"):
        fit_supervised(pca, imgs, x, 2, 0.5, n_components=4, start=np.eye(3))
    with pytest.raises(ValueError, match="maxiter"):
        fit_supervised(pca, imgs, x, 2, 0.5, n_components=4, maxiter=-1)


def test_random_projection_is_orthonormal_in_the_span_and_seeded():
    from repro.appearance.supervised import random_projection

    rng = np.random.default_rng(13)
    imgs = rng.normal(size=(30, 12))
    pca = fit_pca(imgs, 6)
    a = random_projection(pca, 3, 6, np.random.default_rng(1))
    b = random_projection(pca, 3, 6, np.random.default_rng(1))
    c = random_projection(pca, 3, 6, np.random.default_rng(2))
    w = a.components
    np.testing.assert_allclose(w.T @ w, np.eye(3), atol=1e-12)
    v = pca.components[:, :6]
    np.testing.assert_allclose(v @ (v.T @ w), w, atol=1e-12)
    np.testing.assert_array_equal(a.components, b.components)
    assert not np.allclose(a.components, c.components)
    assert np.isnan(a.risk) and a.n_iter == 0
    with pytest.raises(ValueError, match="q must be"):
        random_projection(pca, 7, 6, rng)
