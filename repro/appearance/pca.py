"""Principal component analysis of an image set, computed by SVD.

Follows Kröse, Vlassis and Bunschoten (2002), section 3, which Porta, Terwijn and Kröse (2003)
reuse for their pan-camera images: the N images (each a d-vector) are stacked as the rows of
an N x d matrix, the mean image is subtracted, and the singular value decomposition

    Z = U L V^T

gives the eigenvectors of the covariance matrix of the images as the columns of V (d x q), the
*eigenimages*.  The features of an image z are y = (z - z_mean) V (the rows of Y = Z V).

The module is independent of the robot: any image set (flattened or not, grey or colour), any
number of features q.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PCA", "fit_pca", "flatten_images"]


def flatten_images(images: np.ndarray) -> np.ndarray:
    """Stack images ``(N, ...)`` into an ``(N, d)`` float64 matrix (one image per row).

    Parameters
    ----------
    images : array_like, shape (N, ...)
        N images of any shape (H, W) or (H, W, C); uint8 or float.

    Returns
    -------
    numpy.ndarray, shape (N, d)
        Float64 rows, d = product of the per-image shape.
    """
    arr = np.asarray(images)
    if arr.ndim < 2:
        raise ValueError(f"images must have shape (N, ...) with at least 2 dims, got {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"cannot fit PCA on an empty image set (shape {arr.shape})")
    return arr.reshape(arr.shape[0], -1).astype(np.float64)


@dataclass(frozen=True)
class PCA:
    """A fitted linear projection ``y = (z - mean) @ components``.

    Attributes
    ----------
    mean : numpy.ndarray, shape (d,)
        Mean image z_bar (Kröse et al. 2002, sec. 3).
    components : numpy.ndarray, shape (d, q)
        Orthonormal eigenimages, the first q columns of V in Z = U L V^T.
    singular_values : numpy.ndarray, shape (r,)
        All singular values l_i of the centred image matrix (r = min(N, d)), descending.
    n_samples : int
        Number N of training images.
    """

    mean: np.ndarray
    components: np.ndarray
    singular_values: np.ndarray
    n_samples: int

    @property
    def n_features(self) -> int:
        """Number q of kept eigenvectors."""
        return int(self.components.shape[1])

    @property
    def explained_variance(self) -> np.ndarray:
        """Eigenvalues of the sample covariance, l_i^2 / (N - 1), for every component."""
        return self.singular_values**2 / max(self.n_samples - 1, 1)

    def variance_kept(self, q: int | None = None) -> float:
        """Fraction of the total image variance kept by the first ``q`` eigenvectors.

        Parameters
        ----------
        q : int, optional
            Number of features (default: the fitted q).

        Returns
        -------
        float
            sum_{i<=q} l_i^2 / sum_i l_i^2, in [0, 1]; 0.0 when the images have no variance.
        """
        q = self.n_features if q is None else int(q)
        ev = self.explained_variance
        total = float(ev.sum())
        if total <= 0.0:
            return 0.0
        return float(ev[:q].sum() / total)

    def variance_curve(self) -> np.ndarray:
        """Cumulative fraction of variance kept for q = 1 .. r."""
        ev = self.explained_variance
        total = float(ev.sum())
        if total <= 0.0:
            return np.zeros_like(ev)
        return np.cumsum(ev) / total

    def transform(self, images: np.ndarray) -> np.ndarray:
        """Project images onto the eigenspace: Y = (Z - z_bar) V  (Kröse et al., sec. 3).

        Parameters
        ----------
        images : array_like, shape (M, ...) or (...) for one image
            Images with the same number of pixels d as the training set.

        Returns
        -------
        numpy.ndarray, shape (M, q) or (q,)
        """
        arr = np.asarray(images, dtype=np.float64)
        d = self.mean.shape[0]
        if arr.ndim >= 2 and int(np.prod(arr.shape[1:])) == d:
            single, z = False, arr.reshape(arr.shape[0], d)
        elif arr.size == d:
            single, z = True, arr.reshape(1, d)
        else:
            raise ValueError(f"images of shape {arr.shape} do not have the {d} pixels of the PCA")
        if not np.all(np.isfinite(z)):
            raise ValueError("images contain NaN or inf; cannot project")
        y = (z - self.mean) @ self.components
        return y[0] if single else y

    def inverse_transform(self, features: np.ndarray) -> np.ndarray:
        """Reconstruct flattened images from features: z ~ z_bar + y V^T."""
        y = np.asarray(features, dtype=np.float64)
        return self.mean + y @ self.components.T


def fit_pca(images: np.ndarray, n_features: int) -> PCA:
    """Fit PCA by the SVD of the mean-centred image matrix (Kröse et al. 2002, sec. 3).

    Parameters
    ----------
    images : array_like, shape (N, ...)
        Training images, flattened internally to an N x d matrix Z.
    n_features : int
        Number q of eigenvectors to keep, 1 <= q <= min(N, d).

    Returns
    -------
    PCA
        The fitted projection.  The sign of each eigenvector is fixed so that its largest
        absolute entry is positive (SVD signs are otherwise arbitrary), which makes the result
        deterministic across LAPACK builds.

    Raises
    ------
    ValueError
        On an empty image set, non-finite pixels, or q outside [1, min(N, d)].
    """
    z = flatten_images(images)
    n, d = z.shape
    if n == 0 or d == 0:
        raise ValueError("cannot fit PCA on an empty image set")
    if not np.all(np.isfinite(z)):
        raise ValueError("training images contain NaN or inf")
    q = int(n_features)
    if not 1 <= q <= min(n, d):
        raise ValueError(f"n_features must be in [1, {min(n, d)}], got {n_features}")
    mean = z.mean(axis=0)
    zc = z - mean
    # Z = U L V^T ; economy SVD, V^T rows are the eigenvectors of Z^T Z.
    _, s, vt = np.linalg.svd(zc, full_matrices=False)
    v = vt[:q].T.copy()
    # deterministic sign convention
    idx = np.argmax(np.abs(v), axis=0)
    signs = np.sign(v[idx, np.arange(q)])
    signs[signs == 0] = 1.0
    v *= signs
    return PCA(mean=mean, components=v, singular_values=s, n_samples=n)
