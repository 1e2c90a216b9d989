"""PCA by SVD (Kröse et al. 2002, sec. 3): orthonormal eigenimages, variance kept."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.appearance.pca import fit_pca


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 30), d=st.integers(2, 40), q=st.integers(1, 8), seed=st.integers(0, 2**31))
def test_components_are_orthonormal_and_features_centred(n, d, q, seed):
    rng = np.random.default_rng(seed)
    z = rng.normal(size=(n, d)) * rng.uniform(0.1, 10, size=d)
    q = min(q, n, d)
    pca = fit_pca(z, q)
    v = pca.components
    assert v.shape == (d, q)
    np.testing.assert_allclose(v.T @ v, np.eye(q), atol=1e-9)
    y = pca.transform(z)
    np.testing.assert_allclose(y.mean(axis=0), 0.0, atol=1e-8 * max(1.0, np.abs(z).max()))
    # features are uncorrelated with variances equal to the leading eigenvalues
    cov = np.cov(y, rowvar=False).reshape(q, q)
    np.testing.assert_allclose(cov, np.diag(pca.explained_variance[:q]),
                               atol=1e-8 * max(1.0, cov.max()))
    curve = pca.variance_curve()
    assert np.all(np.diff(curve) >= -1e-12) and curve[-1] == pytest.approx(1.0)
    assert 0.0 <= pca.variance_kept() <= 1.0 + 1e-12


def test_full_rank_reconstruction_is_exact_and_matches_eigendecomposition():
    rng = np.random.default_rng(1)
    z = rng.normal(size=(12, 7))
    pca = fit_pca(z, 7)
    np.testing.assert_allclose(pca.inverse_transform(pca.transform(z)), z, atol=1e-10)
    evals = np.linalg.eigvalsh(np.cov(z, rowvar=False))[::-1]
    np.testing.assert_allclose(pca.explained_variance, evals, rtol=1e-9)


def test_images_of_any_shape_and_single_image():
    rng = np.random.default_rng(2)
    imgs = rng.integers(0, 255, size=(10, 6, 8, 3)).astype(np.uint8)
    pca = fit_pca(imgs, 3)
    batch = pca.transform(imgs)
    assert batch.shape == (10, 3)
    np.testing.assert_allclose(pca.transform(imgs[4]), batch[4])
    assert pca.transform(imgs[:1]).shape == (1, 3)


def test_degenerate_inputs_raise_one_clear_error():
    with pytest.raises(ValueError, match="empty"):
        fit_pca(np.zeros((0, 5)), 1)
    with pytest.raises(ValueError, match="NaN"):
        fit_pca(np.array([[0.0, np.nan], [1.0, 2.0]]), 1)
    with pytest.raises(ValueError, match="n_features"):
        fit_pca(np.ones((3, 4)), 4)
    pca = fit_pca(np.random.default_rng(0).normal(size=(5, 4)), 2)
    with pytest.raises(ValueError, match="pixels"):
        pca.transform(np.ones(3))
    with pytest.raises(ValueError, match="NaN"):
        pca.transform(np.full(4, np.nan))
    # identical images: no variance, nothing kept, no division by zero
    flat = fit_pca(np.ones((4, 3)), 1)
    assert flat.variance_kept() == 0.0
