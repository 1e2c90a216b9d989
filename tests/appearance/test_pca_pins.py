"""PCA (Kröse et al. 2002, sec. 3) pinned to its definition: y = (z - z_mean) V with V the
leading eigenvectors of the covariance of the *centred* images."""

import numpy as np
import pytest

from repro.appearance.pca import fit_pca


def _images(seed=0, n=30, shape=(6, 5)):
    rng = np.random.default_rng(seed)
    basis = rng.normal(size=(3,) + shape)
    coef = rng.normal(size=(n, 3)) * [5.0, 2.0, 0.7]
    return 100.0 + np.tensordot(coef, basis, axes=1) + 0.01 * rng.normal(size=(n,) + shape)


def test_features_of_the_mean_image_are_zero():
    imgs = _images()
    pca = fit_pca(imgs, 3)
    np.testing.assert_allclose(pca.mean, imgs.reshape(len(imgs), -1).mean(0), rtol=1e-14)
    mean_img = imgs.mean(axis=0)
    np.testing.assert_allclose(pca.transform(mean_img[None]), 0.0, atol=1e-9)
    # training features are centred too
    np.testing.assert_allclose(pca.transform(imgs).mean(0), 0.0, atol=1e-9)


def test_a_shifted_data_set_gives_the_same_components_and_features():
    imgs = _images(1)
    a = fit_pca(imgs, 3)
    b = fit_pca(imgs + 57.0, 3)
    np.testing.assert_allclose(np.abs(a.components.T @ b.components), np.eye(3), atol=1e-9)
    np.testing.assert_allclose(b.components, a.components, atol=1e-9)  # same sign convention
    np.testing.assert_allclose(b.transform(imgs + 57.0), a.transform(imgs), atol=1e-7)
    np.testing.assert_allclose(b.singular_values, a.singular_values, rtol=1e-9, atol=1e-9)


def test_components_are_the_covariance_eigenvectors_and_variance_kept():
    imgs = _images(2)
    z = imgs.reshape(len(imgs), -1)
    pca = fit_pca(imgs, 3)
    cov = np.cov(z, rowvar=False)  # centred, N - 1
    evals, evecs = np.linalg.eigh(cov)
    order = np.argsort(evals)[::-1]
    evals, evecs = evals[order], evecs[:, order]
    np.testing.assert_allclose(np.abs(evecs[:, :3].T @ pca.components), np.eye(3), atol=1e-8)
    np.testing.assert_allclose(pca.explained_variance[:3], evals[:3], rtol=1e-8)
    assert pca.variance_kept(2) == pytest.approx(evals[:2].sum() / evals.sum(), rel=1e-8)
    assert pca.variance_kept() == pytest.approx(evals[:3].sum() / evals.sum(), rel=1e-8)
    np.testing.assert_allclose(pca.variance_curve(), np.cumsum(pca.explained_variance)
                               / pca.explained_variance.sum(), rtol=1e-12)
    assert pca.variance_curve()[-1] == pytest.approx(1.0)
    # sign convention: the largest absolute entry of each eigenvector is positive
    v = pca.components
    assert np.all(v[np.argmax(np.abs(v), axis=0), np.arange(3)] > 0)


def test_features_are_the_projection_of_the_centred_image():
    imgs = _images(3)
    pca = fit_pca(imgs, 2)
    z = imgs.reshape(len(imgs), -1)
    np.testing.assert_allclose(pca.transform(imgs), (z - z.mean(0)) @ pca.components, atol=1e-9)
    rec = pca.inverse_transform(pca.transform(imgs))
    np.testing.assert_allclose(rec, z.mean(0) + (z - z.mean(0)) @ pca.components
                               @ pca.components.T, atol=1e-9)
    assert pca.n_features == 2 and pca.n_samples == len(imgs)


def test_constant_images_keep_no_variance():
    pca = fit_pca(np.full((4, 3, 3), 7.0), 1)
    assert pca.variance_kept() == 0.0
    np.testing.assert_array_equal(pca.variance_curve(), 0.0)


def test_variance_fractions_of_images_with_little_variance():
    """The fractions are ratios: images varying by 1e-3 keep the same fractions."""
    imgs = _images(4)
    small = 1e-3 * (imgs - imgs.mean(0))
    a, b = fit_pca(imgs, 2), fit_pca(small, 2)
    assert float(b.explained_variance.sum()) < 1.0
    assert b.variance_kept() == pytest.approx(a.variance_kept(), rel=1e-9)
    np.testing.assert_allclose(b.variance_curve(), a.variance_curve(), rtol=1e-9)
    flat = fit_pca(np.full((4, 3, 3), 7.0), 1).variance_curve()
    assert flat.shape == (4,) and flat.dtype == float
