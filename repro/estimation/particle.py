"""Auxiliary particle filter (Pitt and Shephard 1999) over a pose, as used by Porta et al. (2003).

The posterior p(x_{t-1} | u_{t-1}, y_{t-1}) is the particle set {(x^i, pi^i)}, i = 1..I
(sec. III-B); eq. (3) turns the prediction integral (eq. 2) into a sum over the particles, and
eq. (1) weights the prediction by the sensor model p(y_t | x_t).  One step of the auxiliary
particle filter (Pitt and Shephard, "Filtering via simulation", JASA 1999) is

1. mu^i = E[x_t | x_{t-1}^i, u_t]                              (predicted point of each particle)
2. first-stage weights  lambda^i ~ pi_{t-1}^i p(y_t | mu^i)
3. draw auxiliary indices k_j ~ lambda, j = 1..I               (multinomial, as in the paper)
4. x_t^j ~ p(x_t | x_{t-1}^{k_j}, u_t)                         (the action model)
5. second-stage weights pi_t^j ~ p(y_t | x_t^j) / p(y_t | mu^{k_j})

A pan-and-tilt action moves the camera orientation only and adds no error (Porta et al.,
sec. IV-B): step 4 is then the deterministic shift x_t^j = mu^{k_j} and the second-stage weights
are all one.  An optional Gaussian action noise is supported for robot motions.

Weight collapse: when every particle has (numerically) zero likelihood, or the best particle's
likelihood is below ``collapse_floor`` (an absolute threshold on p(y|x)), the particle set says
nothing about where the camera is.  The filter then re-initialises: the particles are drawn
from the sensor model itself (``recover`` callable, e.g.
:meth:`repro.appearance.sensor_model.NearestNeighbourSensorModel.sample` for the current
observation) with equal weights, or, if no such sampler is given, uniformly over the
configuration space.  The step reports ``collapsed = True``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from repro.geometry import wrap_angle

__all__ = ["AuxiliaryParticleFilter", "StepInfo", "uniform_poses"]


def uniform_poses(n: int, low, high, rng: np.random.Generator, periodic=None) -> np.ndarray:
    """n poses uniform in the box [low, high) (periodic dims: pass [-pi, pi))."""
    low = np.asarray(low, dtype=np.float64)
    high = np.asarray(high, dtype=np.float64)
    if low.shape != high.shape or np.any(high < low):
        raise ValueError(f"bad bounds low={low}, high={high}")
    out = rng.uniform(low, high, size=(int(n), low.shape[0]))
    if periodic is not None and np.any(periodic):
        per = np.asarray(periodic, bool)
        out[:, per] = wrap_angle(out[:, per])
    return out


@dataclass(frozen=True)
class StepInfo:
    """What happened in one filter step."""

    collapsed: bool  # all weights collapsed; particles re-initialised
    log_evidence: float  # log sum_i pi_{t-1}^i p(y_t | mu^i) (-inf when collapsed)
    n_distinct: int  # number of distinct particle states after the step


class AuxiliaryParticleFilter:
    """Auxiliary particle filter over poses of dimension D.

    Parameters
    ----------
    particles : array_like, shape (I, D)
        Initial particle states (e.g. uniform over the configuration space, p(x_0)).
    rng : numpy.random.Generator
        Source of every random draw of the filter.
    periodic : array_like of bool, shape (D,), optional
        Angular dimensions, kept wrapped to [-pi, pi).
    bounds : (low, high), optional
        Configuration-space box, used for the uniform fallback re-initialisation.
    collapse_floor : float
        Re-initialise when max_i p(y | mu^i) <= collapse_floor (default 0: only when every
        likelihood is exactly zero or not finite).
    """

    def __init__(self, particles, rng: np.random.Generator, periodic=None, bounds=None,
                 collapse_floor: float = 0.0):
        x = np.array(particles, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] == 0:
            raise ValueError(f"particles must have shape (I, D) with I >= 1, got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("initial particles contain NaN or inf")
        self.rng = rng
        self.periodic = (np.zeros(x.shape[1], bool) if periodic is None
                         else np.asarray(periodic, bool))
        self.bounds = bounds
        self.collapse_floor = float(collapse_floor)
        if np.any(self.periodic):
            x[:, self.periodic] = wrap_angle(x[:, self.periodic])
        self.particles = x
        self.weights = np.full(x.shape[0], 1.0 / x.shape[0])

    @property
    def n(self) -> int:
        return int(self.particles.shape[0])

    # ---------------------------------------------------------------- estimates
    def mean(self) -> np.ndarray:
        """Weighted mean of the particles (circular mean for periodic dimensions)."""
        w = self.weights
        m = w @ self.particles
        if np.any(self.periodic):
            th = self.particles[:, self.periodic]
            m[self.periodic] = np.arctan2(w @ np.sin(th), w @ np.cos(th))
        return m

    def spread(self, dims=(0, 1)) -> float:
        """Variance of the particle centres over ``dims``: trace of the weighted covariance."""
        xs = self.particles[:, list(dims)]
        mu = self.weights @ xs
        return float(self.weights @ ((xs - mu) ** 2).sum(axis=1))

    # ---------------------------------------------------------------- steps
    def shift(self, delta) -> None:
        """Apply a noise-free action to every particle (pan: delta = (0, 0, dtheta))."""
        d = np.asarray(delta, dtype=np.float64)
        self.particles = self.particles + d
        if np.any(self.periodic):
            self.particles[:, self.periodic] = wrap_angle(self.particles[:, self.periodic])

    def step(self, likelihood: Callable[[np.ndarray], np.ndarray], delta=None,
             noise_sigma=None, recover: Callable[[int, np.random.Generator], np.ndarray]
             | None = None) -> StepInfo:
        """One auxiliary-particle-filter step with action ``delta`` and observation likelihood.

        Parameters
        ----------
        likelihood : callable
            poses (I, D) -> p(y_t | x) (I,), non-negative.
        delta : array_like, shape (D,), optional
            Mean displacement of the action (default: none).
        noise_sigma : array_like, shape (D,), optional
            Std of Gaussian action noise (default none: a pan action adds no error).
        recover : callable, optional
            ``recover(I, rng) -> (I, D)`` particles to restart from when the weights collapse
            (e.g. samples of the sensor model for y_t).  Default: uniform over ``bounds``.

        Returns
        -------
        StepInfo
        """
        dim = self.particles.shape[1]
        d = np.zeros(dim) if delta is None else np.asarray(delta, dtype=np.float64)
        mu = self.particles + d  # 1. predicted points
        if np.any(self.periodic):
            mu[:, self.periodic] = wrap_angle(mu[:, self.periodic])
        lik_mu = np.asarray(likelihood(mu), dtype=np.float64)
        if lik_mu.shape != (self.n,):
            raise ValueError(f"likelihood returned shape {lik_mu.shape}, expected ({self.n},)")
        if np.any(lik_mu < 0):
            raise ValueError("likelihood returned negative values")
        first = self.weights * np.where(np.isfinite(lik_mu), lik_mu, 0.0)  # 2.
        total = first.sum()
        if (not np.isfinite(total) or total <= 0.0
                or not np.nanmax(np.where(np.isfinite(lik_mu), lik_mu, 0.0))
                > self.collapse_floor):
            self._reinitialise(recover)
            return StepInfo(True, -np.inf, self._distinct())
        k = self.rng.choice(self.n, size=self.n, p=first / total)  # 3. auxiliary indices
        new = mu[k].copy()
        if noise_sigma is not None:  # 4. sample the action model
            new += self.rng.normal(size=new.shape) * np.asarray(noise_sigma, dtype=np.float64)
            if np.any(self.periodic):
                new[:, self.periodic] = wrap_angle(new[:, self.periodic])
            lik_new = np.asarray(likelihood(new), dtype=np.float64)
            w = lik_new / lik_mu[k]  # 5. second-stage weights
            w = np.where(np.isfinite(w), w, 0.0)
            if not w.sum() > 0:
                self._reinitialise(recover)
                return StepInfo(True, -np.inf, self._distinct())
            self.weights = w / w.sum()
        else:  # noise-free action: x^j = mu^{k_j}, second-stage weights are all one
            self.weights = np.full(self.n, 1.0 / self.n)
        self.particles = new
        return StepInfo(False, float(np.log(total)), self._distinct())

    def _reinitialise(self, recover) -> None:
        if recover is not None:
            x = np.asarray(recover(self.n, self.rng), dtype=np.float64)
        elif self.bounds is not None:
            x = uniform_poses(self.n, self.bounds[0], self.bounds[1], self.rng, self.periodic)
        else:
            raise RuntimeError("all particle weights collapsed and the filter has neither a "
                               "recovery sampler nor bounds to re-initialise from")
        if x.shape != self.particles.shape or not np.all(np.isfinite(x)):
            raise ValueError(f"recovery sampler returned {x.shape}, expected "
                             f"{self.particles.shape} finite poses")
        if np.any(self.periodic):
            x[:, self.periodic] = wrap_angle(x[:, self.periodic])
        self.particles = x
        self.weights = np.full(self.n, 1.0 / self.n)

    def _distinct(self) -> int:
        return int(len(np.unique(self.particles, axis=0)))
