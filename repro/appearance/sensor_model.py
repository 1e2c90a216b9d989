"""Nearest-neighbour appearance sensor model p(y | x).

Porta, Terwijn and Kröse (2003), sec. III-C and eq. (5), after Vlassis et al. (2002): for an
observation with PCA features y, take the J training points whose features are closest to y,
x_j(y), and write

    p(y | x) = sum_{j=1}^{J} lambda_j(y) phi(x | x_j(y))                               (5)

with lambda_j(y) weights that favour the closer neighbours and phi a Gaussian in pose space.
The paper does not give lambda or the Gaussian's width; our choices (documented in the
notebook as a reconstruction) are

* lambda_j(y) proportional to exp(-||y - y_j||^2 / (2 h^2)), normalised to sum to one, with one
  feature-space bandwidth h for the whole model (default: the median, over the training images,
  of the distance to their nearest other training image);
* phi(x | x_j) a product of one-dimensional normal densities, one standard deviation per pose
  dimension, periodic dimensions (angles) using the wrapped difference in (-pi, pi].

The module knows nothing about cameras or grids: features of any dimension q, poses of any
dimension D (e.g. (x, y) for Kröse's panoramic images, (x, y, theta) for Porta's pan camera).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from repro.geometry import wrap_angle

__all__ = ["NearestNeighbourSensorModel"]


def _sq_dists(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between rows of a (M, q) and b (N, q), clipped at 0."""
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
    return np.maximum(d2, 0.0)


@dataclass
class NearestNeighbourSensorModel:
    """p(y|x) = sum_j lambda_j(y) phi(x | x_j(y)) over the J nearest training images (eq. 5).

    Build with :meth:`fit`; the neighbours and weights of every training image are precomputed
    (``train_neighbours``, ``train_lambdas``) because the entropy evaluation (Fig. 1) only ever
    needs eq. (5) for observations y that are training images.

    Attributes
    ----------
    features : numpy.ndarray, shape (N, q)
        PCA features y_n of the training images.
    poses : numpy.ndarray, shape (N, D)
        Poses x_n at which they were taken.
    n_neighbours : int
        J.
    pose_sigma : numpy.ndarray, shape (D,)
        Standard deviation of phi in each pose dimension.
    periodic : numpy.ndarray of bool, shape (D,)
        Which pose dimensions are angles (wrapped differences).
    feature_bandwidth : float
        h in lambda_j(y) ~ exp(-||y - y_j||^2 / 2h^2).
    """

    features: np.ndarray
    poses: np.ndarray
    n_neighbours: int
    pose_sigma: np.ndarray
    periodic: np.ndarray
    feature_bandwidth: float
    train_neighbours: np.ndarray = field(repr=False, default=None)
    train_lambdas: np.ndarray = field(repr=False, default=None)

    # ------------------------------------------------------------------ construction
    @classmethod
    def fit(
        cls,
        features: np.ndarray,
        poses: np.ndarray,
        n_neighbours: int = 10,
        pose_sigma: np.ndarray | float = 1.0,
        periodic: np.ndarray | None = None,
        feature_bandwidth: float | None = None,
        bandwidth_rule: str = "nearest",
    ) -> NearestNeighbourSensorModel:
        """Build the model from a supervised training set T = {(x_n, y_n)}.

        Parameters
        ----------
        features : array_like, shape (N, q)
        poses : array_like, shape (N, D)
        n_neighbours : int
            J, 1 <= J <= N.
        pose_sigma : float or array_like, shape (D,)
            Standard deviations of phi (metres / radians), all > 0.
        periodic : array_like of bool, shape (D,), optional
            Angular dimensions (default: none).
        feature_bandwidth : float, optional
            h; by default set by ``bandwidth_rule`` (1.0 if the rule gives zero, e.g. for
            identical images).
        bandwidth_rule : "nearest" | "kth"
            Default h: the median over the training images of the distance to their nearest
            ("nearest") or J-th nearest ("kth") other training image.

        Raises
        ------
        ValueError
            On empty or non-finite data, mismatched shapes, bad J or non-positive widths.
        """
        y = np.asarray(features, dtype=np.float64)
        x = np.asarray(poses, dtype=np.float64)
        if y.ndim != 2 or x.ndim != 2 or y.shape[0] != x.shape[0] or y.shape[0] == 0:
            raise ValueError(
                f"features (N, q) and poses (N, D) must be non-empty with equal N, "
                f"got {y.shape} and {x.shape}"
            )
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(x))):
            raise ValueError("training features or poses contain NaN or inf")
        n, dim = x.shape
        j = int(n_neighbours)
        if not 1 <= j <= n:
            raise ValueError(f"n_neighbours must be in [1, {n}], got {n_neighbours}")
        sigma = np.broadcast_to(np.asarray(pose_sigma, dtype=np.float64), (dim,)).copy()
        if not np.all(sigma > 0):
            raise ValueError(f"pose_sigma must be > 0, got {sigma}")
        if not np.all(np.isfinite(sigma)):
            raise ValueError(f"pose_sigma must be finite, got {sigma}")
        with np.errstate(over="ignore", under="ignore"):
            peak = float(np.prod(1.0 / (np.sqrt(2.0 * np.pi) * sigma)))
        if not 0.0 < peak < np.inf:
            # phi's peak density prod_d 1 / (sqrt(2 pi) sigma_d) overflows or underflows: every
            # likelihood would be NaN (inf * 0) or 0, the filter's weights meaningless
            raise ValueError(f"pose_sigma {sigma} gives phi a peak density of {peak!r}, outside "
                             "float64's range: use pose units in which sigma is nearer 1")
        per = (
            np.zeros(dim, dtype=bool)
            if periodic is None
            else np.broadcast_to(np.asarray(periodic, dtype=bool), (dim,)).copy()
        )
        if feature_bandwidth is None:
            if n > 1:
                d2 = _sq_dists(y, y)
                np.fill_diagonal(d2, np.inf)
                if bandwidth_rule not in ("nearest", "kth"):
                    raise ValueError(f"bandwidth_rule must be 'nearest' or 'kth', "
                                     f"got {bandwidth_rule!r}")
                rank = 1 if bandwidth_rule == "nearest" else min(j, n - 1)
                kth = np.sort(d2, axis=1)[:, rank - 1]
                # the median of the distances (for even N the mean of the two middle ones),
                # not the root of the median squared distance, which differs for even N
                h = float(np.median(np.sqrt(kth)))
            else:
                h = 0.0
            if not h > 0:
                h = 1.0
        else:
            h = float(feature_bandwidth)
            if not h > 0:
                raise ValueError(f"feature_bandwidth must be > 0, got {feature_bandwidth}")
        if not 0.0 < 2.0 * h * h < np.inf:
            # lambda_j = exp(-(d_j^2 - d_1^2) / 2h^2): 2h^2 of 0 or inf makes them NaN
            raise ValueError(f"feature_bandwidth h = {h!r}: 2 h^2 = {2.0 * h * h!r} is outside "
                             "float64's range; the weights lambda_j would be NaN")
        model = cls(y, x, j, sigma, per, h)
        model.train_neighbours, model.train_lambdas = model.neighbours(y)
        return model

    # ------------------------------------------------------------------ pieces of eq. (5)
    @property
    def n_train(self) -> int:
        return int(self.poses.shape[0])

    @property
    def peak_density(self) -> float:
        """Largest value phi can take, prod_d 1 / (sqrt(2 pi) sigma_d)."""
        return float(np.prod(1.0 / (np.sqrt(2.0 * np.pi) * self.pose_sigma)))

    def neighbours(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The J nearest training images x_j(y) and weights lambda_j(y).

        Parameters
        ----------
        y : array_like, shape (q,) or (M, q)

        Returns
        -------
        idx : numpy.ndarray of int, shape (J,) or (M, J)
            Training indices, nearest first (ties broken by index).
        lam : numpy.ndarray, shape (J,) or (M, J)
            lambda_j(y) = exp(-(d_j^2 - d_1^2) / 2h^2) / sum, which sums to one.

        Raises
        ------
        ValueError
            If y has the wrong length or contains NaN/inf.
        """
        yq = np.asarray(y, dtype=np.float64)
        single = yq.ndim == 1
        yq = np.atleast_2d(yq)
        if yq.shape[1] != self.features.shape[1]:
            raise ValueError(f"feature vector has {yq.shape[1]} values, model uses "
                             f"{self.features.shape[1]}")
        if not np.all(np.isfinite(yq)):
            raise ValueError("observation features contain NaN or inf")
        with np.errstate(over="ignore", invalid="ignore"):
            d2 = _sq_dists(yq, self.features)
        if not np.all(np.isfinite(d2)):
            # features near 1e154 square to inf (and inf - inf to NaN): the neighbours and
            # weights would be garbage
            raise ValueError("observation features too large: their squared distances to the "
                             "training features overflow float64")
        idx = np.argsort(d2, axis=1, kind="stable")[:, : self.n_neighbours]
        dj = np.take_along_axis(d2, idx, axis=1)
        logw = -(dj - dj[:, :1]) / (2.0 * self.feature_bandwidth**2)
        lam = np.exp(logw)
        lam /= lam.sum(axis=1, keepdims=True)
        if single:
            return idx[0], lam[0]
        return idx, lam

    def phi(self, x: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """Gaussian phi(x | c) = prod_d N(x_d - c_d; 0, sigma_d^2), broadcasting over leading dims.

        Parameters
        ----------
        x, centres : array_like, shape (..., D)

        Returns
        -------
        numpy.ndarray
            Densities with the broadcast leading shape.
        """
        diff = np.asarray(x, dtype=np.float64) - np.asarray(centres, dtype=np.float64)
        if self.periodic.any():
            diff = np.where(self.periodic, wrap_angle(diff), diff)
        z = diff / self.pose_sigma
        return self.peak_density * np.exp(-0.5 * (z * z).sum(axis=-1))

    def likelihood_from(self, idx: np.ndarray, lam: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Eq. (5) for given neighbours: sum_j lam_j phi(x | poses[idx_j]) for poses x (I, D)."""
        x = np.asarray(x, dtype=np.float64)
        centres = self.poses[np.asarray(idx)]  # (J, D)
        ph = self.phi(x[..., None, :], centres)  # (..., J)
        return ph @ np.asarray(lam, dtype=np.float64)

    def mixture(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (5) for observation y as a Gaussian mixture in the pose: the centres x_j(y)
        (J, D) and weights lambda_j(y) (J,); its standard deviations are ``pose_sigma``.
        phi is a normalised density in x and the lambdas sum to one, so p(y | x) read as a
        function of x integrates to one (the filter of
        :meth:`repro.estimation.particle.AuxiliaryParticleFilter.step_adapted` samples it)."""
        idx, lam = self.neighbours(y)
        if np.asarray(idx).ndim != 1:
            raise ValueError("mixture takes one observation y of shape (q,)")
        return self.poses[idx], lam

    def likelihood(self, y: np.ndarray, x: np.ndarray) -> np.ndarray:
        """p(y | x) of eq. (5) for one observation y (q,) at poses x (I, D) -> (I,)."""
        idx, lam = self.neighbours(y)
        return self.likelihood_from(idx, lam, x)

    def likelihood_train(self, n: int, x: np.ndarray) -> np.ndarray:
        """p(y_n | x) for the n-th training image, from the precomputed neighbours."""
        return self.likelihood_from(self.train_neighbours[n], self.train_lambdas[n], x)

    def sample(self, y: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
        """Draw n poses from p(y | x), read as a mixture of Gaussians in x (normalised eq. 5).

        Used by the particle filter to re-initialise after all weights collapse.

        Returns
        -------
        numpy.ndarray, shape (n, D)
            Periodic dimensions wrapped to [-pi, pi).
        """
        idx, lam = self.neighbours(y)
        comp = rng.choice(len(idx), size=int(n), p=lam)
        noise = rng.normal(size=(int(n), self.poses.shape[1])) * self.pose_sigma
        out = self.poses[idx[comp]] + noise
        if self.periodic.any():
            out[:, self.periodic] = wrap_angle(out[:, self.periodic])
        return out
