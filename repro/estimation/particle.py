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
configuration space.  The step reports ``collapsed = True``.  A likelihood that is NaN for
every particle (nothing could be evaluated) counts as such a collapse too; a likelihood that
is negative, infinite or NaN for only some particles is an error (``ValueError``), and so is
any non-finite pose, action or weight.  Likelihoods so small or so large that the weights
under- or overflow (1e-320, 1e308) are normalised in log space instead of collapsing.

Fully adapted step (:meth:`AuxiliaryParticleFilter.step_adapted`)
------------------------------------------------------------------
When the sensor model is a Gaussian mixture in the pose, as eq. (5) of Porta et al. is
(p(y | x) = sum_j lambda_j N(x; x_j(y), S), the J nearest training points of the image; Vlassis,
Terwijn and Kröse 2002 build their auxiliary particle filter on this model), and the action
model is Gaussian, x_t = x_{t-1} + delta + N(0, Q), Pitt and Shephard's filter can be *fully
adapted* (their sec. 3.2): the predictive likelihood and the optimal proposal are exact,

    first stage    lambda^i ~ pi^i p(y_t | x_{t-1}^i) = pi^i sum_j lambda_j N(x_j; mu^i, S + Q)
    proposal       (i, j) with probability ~ pi^i lambda_j N(x_j; mu^i, S + Q), then
                   x_t ~ N(m_ij, P),  P = (S^-1 + Q^-1)^-1,  m_ij = P (S^-1 x_j + Q^-1 mu^i)
    second stage   all weights equal

so every new particle is drawn from a component of the sensor-model mixture times the action
model around its parent. With Q = 0 in a dimension the particle keeps its parent's value
there. When the particles are a sample of a *uniform* prior over ``bounds`` (``prior=
"uniform"``, the paper's p(x_0)), the first adapted step uses that density instead of the
sample: the posterior p(x_1 | y_1) ~ p(y_1 | x) 1[x in box] is the mixture truncated to the
box, drawn exactly (by rejection). Everything is computed in log space (log-sum-exp), so
likelihoods that would under- or overflow as densities still weight the particles; the
Gaussian on an angle is the nearest-image (unwrapped) one, exact to O(exp(-2 pi^2 / s^2)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from repro.checks import as_array, as_callable, as_int, as_real, as_rng, show
from repro.geometry import wrap_angle

__all__ = ["AuxiliaryParticleFilter", "StepInfo", "distinct_rows", "uniform_poses"]

#: first-stage weight sums below this are normalised in log space (subnormal products lose
#: their relative precision)
TINY = 1e-280
#: rounds of rejection draws (each 4 x the particles still missing) before the first adapted
#: step from a uniform prior counts as a collapse (the mixture has no mass in the box)
MAX_REJECTION_ROUNDS = 50


def uniform_poses(n: int, low, high, rng: np.random.Generator, periodic=None) -> np.ndarray:
    """n poses uniform in the box [low, high) (periodic dims: pass [-pi, pi)).

    ``n`` an int >= 0; ``low`` <= ``high`` finite, shape (D,); ``periodic`` None or D bools.
    """
    n = as_int("n", n, lo=0)
    low, high = _check_box(low, high)
    rng = as_rng("rng", rng)
    per = _check_periodic(periodic, low.shape[0])
    out = rng.uniform(low, high, size=(int(n), low.shape[0]))
    if periodic is not None and np.any(per):
        out[:, per] = wrap_angle(out[:, per])
    return out


def distinct_rows(x: np.ndarray) -> int:
    """The number of distinct rows of ``x`` (R, D): ``len(np.unique(x, axis=0))``, with its
    equality (column by column ``==``: 0.0 equals -0.0, NaN equals nothing), at a fraction of
    its cost: the rows sorted by all columns, then neighbours compared."""
    x = np.asarray(x)
    if len(x) == 0:
        return 0
    s = x[np.lexsort(x.T[::-1])]
    return 1 + int(np.count_nonzero((s[1:] != s[:-1]).any(axis=1)))


def _check_box(low, high) -> tuple[np.ndarray, np.ndarray]:
    low = as_array("low", low, shape=(None,))
    high = as_array("high", high, shape=(None,))
    if low.shape != high.shape or low.size == 0 or np.any(high < low):
        raise ValueError(f"bad bounds low={show(low)}, high={show(high)}: need D >= 1 finite "
                         "values each with low <= high")
    return low, high


def _check_periodic(periodic, dim: int) -> np.ndarray:
    if periodic is None:
        return np.zeros(dim, bool)
    per = np.asarray(periodic)
    if per.dtype != bool or per.shape != (dim,):
        raise ValueError(f"periodic must be {dim} bools (True for angular dimensions), got "
                         f"{show(periodic)}")
    return per


def _check_lik(values, n: int) -> np.ndarray | None:
    """Likelihood values of n particles: finite, >= 0; None if every value is NaN."""
    lik = as_array("likelihood", values, finite=False)
    if lik.shape != (n,):
        raise ValueError(f"likelihood returned shape {lik.shape}, expected ({n},)")
    nan = np.isnan(lik)
    if nan.all():
        return None
    if np.any(lik < 0):
        raise ValueError(f"likelihood returned negative values (particle "
                         f"{int(np.flatnonzero(lik < 0)[0])}: {float(lik[lik < 0][0])!r})")
    bad = ~np.isfinite(lik)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"likelihood returned {float(lik[i])!r} for particle {i} (of {n}); "
                         "it must be finite (NaN only for every particle at once: a collapse)")
    return lik


def _logsumexp(a: np.ndarray, axis: int) -> np.ndarray:
    """log sum exp(a) along ``axis``, without under- or overflow (-inf where all are -inf)."""
    top = np.max(a, axis=axis, keepdims=True)
    safe = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(divide="ignore"):
        out = np.log(np.exp(a - safe).sum(axis=axis, keepdims=True)) + safe
    return np.squeeze(out, axis=axis)


def _log_normalise(logw: np.ndarray) -> tuple[np.ndarray, float]:
    """exp(logw) normalised, and log sum exp(logw), without under- or overflow."""
    top = logw.max()
    w = np.exp(logw - top)
    total = w.sum()
    return w / total, float(top + np.log(total))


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
        Re-initialise when max_i p(y | mu^i) <= collapse_floor (finite, >= 0; default 0: only
        when every likelihood is exactly zero, or NaN for every particle).
    prior : None or "uniform"
        "uniform": the particles are a sample of the uniform density over ``bounds`` (which
        must then be given, with the full circle [-pi, pi] in every periodic dimension); the
        first :meth:`step_adapted` uses that density itself (see the module doc). Any step
        forgets it.

    ``particles`` and ``weights`` are checked whenever they are set: finite poses of the
    initial shape, and non-negative finite weights summing to one.
    """

    def __init__(self, particles, rng: np.random.Generator, periodic=None, bounds=None,
                 collapse_floor: float = 0.0, prior: str | None = None):
        x = np.array(as_array("particles", particles, finite=False), dtype=np.float64)
        if x.ndim != 2 or x.shape[0] == 0 or x.shape[1] == 0:
            raise ValueError(f"particles must have shape (I, D) with I, D >= 1, got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("initial particles contain NaN or inf")
        self.rng = as_rng("rng", rng)
        self.periodic = _check_periodic(periodic, x.shape[1])
        if bounds is not None:
            if isinstance(bounds, (str, bytes)) or len(bounds) != 2:
                raise ValueError(f"bounds must be (low, high), got {show(bounds)}")
            bounds = _check_box(*bounds)
            if bounds[0].shape != (x.shape[1],):
                raise ValueError(f"bounds must have {x.shape[1]} values each, like a particle")
        self.bounds = bounds
        self.collapse_floor = as_real("collapse_floor", collapse_floor, lo=0)
        if prior not in (None, "uniform"):
            raise ValueError(f"prior must be None or 'uniform', got {show(prior)}")
        if prior == "uniform":
            if bounds is None:
                raise ValueError("prior='uniform' needs bounds (the box of the uniform density)")
            per = self.periodic
            if np.any(per) and not (np.allclose(bounds[0][per], -np.pi)
                                    and np.allclose(bounds[1][per], np.pi)):
                raise ValueError("prior='uniform' needs bounds [-pi, pi] in the periodic "
                                 f"dimensions, got low={show(bounds[0])}, high={show(bounds[1])}")
        self.prior = prior
        if np.any(self.periodic):
            x[:, self.periodic] = wrap_angle(x[:, self.periodic])
        self._shape = x.shape
        self.particles = x
        self.weights = np.full(x.shape[0], 1.0 / x.shape[0])

    @property
    def particles(self) -> np.ndarray:
        """(I, D) particle states."""
        return self._particles

    @particles.setter
    def particles(self, x) -> None:
        x = as_array("particles", x, shape=self._shape)
        self._particles = x

    @property
    def weights(self) -> np.ndarray:
        """(I,) normalised importance weights pi^i."""
        return self._weights

    @weights.setter
    def weights(self, w) -> None:
        w = as_array("weights", w, shape=(self._shape[0],), nonneg=True)
        if abs(w.sum() - 1.0) > 1e-9:
            raise ValueError(f"weights must sum to 1, got {float(w.sum())!r}")
        self._weights = w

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
        if isinstance(dims, (list, tuple)) and len(dims) == 0:
            raise ValueError("dims must be one or more dimension indices, got ()")
        d = as_array("dims", dims, kind="int")
        if d.ndim != 1 or d.size == 0 or d.min() < 0 or d.max() >= self._shape[1]:
            raise ValueError(f"dims must be one or more dimension indices in "
                             f"[0, {self._shape[1]}), got {show(dims)}")
        xs = self.particles[:, list(dims)]
        mu = self.weights @ xs
        return float(self.weights @ ((xs - mu) ** 2).sum(axis=1))

    # ---------------------------------------------------------------- steps
    def shift(self, delta) -> None:
        """Apply a noise-free action to every particle (pan: delta = (0, 0, dtheta))."""
        d = as_array("delta", delta, shape=(self._shape[1],))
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
        likelihood = as_callable("likelihood", likelihood)
        recover = as_callable("recover", recover, optional=True)
        self.prior = None
        dim = self.particles.shape[1]
        d = np.zeros(dim) if delta is None else as_array("delta", delta, shape=(dim,))
        sigma = None if noise_sigma is None else as_array("noise_sigma", noise_sigma,
                                                          shape=(dim,), nonneg=True)
        mu = self.particles + d  # 1. predicted points
        if np.any(self.periodic):
            mu[:, self.periodic] = wrap_angle(mu[:, self.periodic])
        lik_mu = _check_lik(likelihood(mu), self.n)
        if lik_mu is None or not lik_mu.max() > self.collapse_floor:
            self._reinitialise(recover)
            return StepInfo(True, -np.inf, self._distinct())
        first = self.weights * lik_mu  # 2.
        with np.errstate(over="ignore"):
            total = first.sum()
        if TINY < total < np.inf:
            p, log_total = first / total, None
        else:  # weights under- or overflow (likelihoods near 1e-320 or 1e308): log space
            both = (self.weights > 0) & (lik_mu > 0)
            if not both.any():
                self._reinitialise(recover)
                return StepInfo(True, -np.inf, self._distinct())
            logf = np.full(self.n, -np.inf)
            logf[both] = np.log(self.weights[both]) + np.log(lik_mu[both])
            p, log_total = _log_normalise(logf)
        k = self.rng.choice(self.n, size=self.n, p=p)  # 3. auxiliary indices
        new = mu[k].copy()
        if sigma is not None:  # 4. sample the action model
            new += self.rng.normal(size=new.shape) * sigma
            if np.any(self.periodic):
                new[:, self.periodic] = wrap_angle(new[:, self.periodic])
            lik_new = _check_lik(likelihood(new), self.n)
            if lik_new is None or not lik_new.max() > 0:
                self._reinitialise(recover)
                return StepInfo(True, -np.inf, self._distinct())
            with np.errstate(over="ignore"):
                w = lik_new / lik_mu[k]  # 5. second-stage weights (lik_mu[k] > 0)
                w_sum = w.sum()
            if np.isfinite(w_sum):
                self.weights = w / w_sum
            else:  # a ratio overflowed: normalise in log space
                logw = np.full(self.n, -np.inf)
                pos = lik_new > 0
                logw[pos] = np.log(lik_new[pos]) - np.log(lik_mu[k][pos])
                self.weights = _log_normalise(logw)[0]
        else:  # noise-free action: x^j = mu^{k_j}, second-stage weights are all one
            self.weights = np.full(self.n, 1.0 / self.n)
        self.particles = new
        log_evidence = float(np.log(total)) if log_total is None else log_total
        return StepInfo(False, log_evidence, self._distinct())

    def step_adapted(self, centres, weights, sigma, delta=None, noise_sigma=None,
                     recover: Callable[[int, np.random.Generator], np.ndarray] | None = None
                     ) -> StepInfo:
        """One fully adapted auxiliary-particle-filter step (Pitt and Shephard 1999, sec. 3.2)
        for a sensor model that is a Gaussian mixture in the pose (eq. 5 of Porta et al.).

        Parameters
        ----------
        centres : array_like, shape (J, D)
            x_j(y): the mixture's centres (the poses of the J nearest training images of y).
        weights : array_like, shape (J,)
            lambda_j(y) >= 0, not all zero (normalised here).
        sigma : array_like, shape (D,)
            Standard deviations of phi, > 0: p(y | x) = sum_j lambda_j N(x; x_j, diag sigma^2).
        delta : array_like, shape (D,), optional
            Mean displacement of the action (default none).
        noise_sigma : array_like, shape (D,), optional
            Std of the Gaussian action noise, >= 0 (default none: the pan of Porta et al.,
            sec. IV-B, adds no error; a particle then keeps its parent's value).
        recover : callable, optional
            As in :meth:`step`: where to restart when the mixture gives (numerically) no
            probability to the predicted particles, or none of it lies in the prior's box.

        Returns
        -------
        StepInfo
            ``log_evidence`` is log p(y_t | y_1..t-1) under this model: log sum_i pi^i
            p(y_t | x_{t-1}^i); for the uniform prior, log of the mixture's mass in the box
            (estimated by the acceptance rate of the rejection draws) over the box's volume.
        """
        recover = as_callable("recover", recover, optional=True)
        dim = self._shape[1]
        c = as_array("centres", centres, shape=(None, dim))
        lam = as_array("weights", weights, shape=(c.shape[0],), nonneg=True)
        if c.shape[0] == 0 or not lam.sum() > 0:
            raise ValueError(f"weights must be J >= 1 non-negative values, not all zero, got "
                             f"{show(weights)}")
        lam = lam / lam.sum()
        s = as_array("sigma", sigma, shape=(dim,))
        if not np.all(s > 0):
            raise ValueError(f"sigma must be {dim} values > 0, got {show(sigma)}")
        d = np.zeros(dim) if delta is None else as_array("delta", delta, shape=(dim,))
        q = np.zeros(dim) if noise_sigma is None else as_array("noise_sigma", noise_sigma,
                                                               shape=(dim,), nonneg=True)
        prior, self.prior = self.prior, None
        if prior == "uniform":
            return self._from_uniform(c, lam, s, d, recover)
        mu = self.particles + d
        if np.any(self.periodic):
            mu[:, self.periodic] = wrap_angle(mu[:, self.periodic])
        var = s**2 + q**2
        diff = c[None, :, :] - mu[:, None, :]  # (I, J, D): x_j - mu^i
        if np.any(self.periodic):
            diff[..., self.periodic] = wrap_angle(diff[..., self.periodic])
        with np.errstate(divide="ignore"):
            log_a = (np.log(lam)[None, :] - 0.5 * (diff**2 / var).sum(axis=2)
                     - 0.5 * np.log(2 * np.pi * var).sum())  # log lam_j N(x_j; mu^i, S + Q)
        log_pred = _logsumexp(log_a, axis=1)  # log p(y_t | x_{t-1}^i)
        floor = np.log(self.collapse_floor) if self.collapse_floor > 0 else -np.inf
        if not log_pred.max() > floor:  # in log space: densities below 1e-308 still count
            self._reinitialise(recover)
            return StepInfo(True, -np.inf, self._distinct())
        with np.errstate(divide="ignore"):
            log_first = np.log(self.weights) + log_pred  # first-stage weights
        p, log_evidence = _log_normalise(log_first)
        k = self.rng.choice(self.n, size=self.n, p=p)  # auxiliary indices
        comp = np.exp(log_a[k] - log_pred[k][:, None])  # p(j | i, y), rows sum to one
        u = self.rng.random(self.n)
        j = np.minimum((np.cumsum(comp, axis=1) < u[:, None]).sum(axis=1), c.shape[0] - 1)
        gain = q**2 / var  # m = mu + Q (S + Q)^-1 (x_j - mu), P = S Q (S + Q)^-1
        new = mu[k] + gain * diff[k, j]
        spread = np.sqrt(s**2 * gain)
        if np.any(spread > 0):
            new = new + self.rng.normal(size=new.shape) * spread
        if np.any(self.periodic):
            new[:, self.periodic] = wrap_angle(new[:, self.periodic])
        self.particles = new
        self.weights = np.full(self.n, 1.0 / self.n)  # second stage: all equal
        return StepInfo(False, float(log_evidence), self._distinct())

    def _from_uniform(self, c, lam, s, d, recover) -> StepInfo:
        """The first adapted step from the uniform prior: the mixture truncated to the box
        (shifted by ``d`` in the non-periodic dimensions), drawn by rejection."""
        per = self.periodic
        low, high = self.bounds[0] + np.where(per, 0.0, d), self.bounds[1] + np.where(per, 0.0, d)
        out = np.empty((0, self._shape[1]))
        drawn = n_inside = 0
        for _ in range(MAX_REJECTION_ROUNDS):
            need = self.n - len(out)
            if need == 0:
                break
            batch = 4 * need
            comp = self.rng.choice(len(lam), size=batch, p=lam)
            x = c[comp] + self.rng.normal(size=(batch, self._shape[1])) * s
            if np.any(per):
                x[:, per] = wrap_angle(x[:, per])
            inside = np.all((x >= low) & (x <= high) | per, axis=1)
            drawn += batch
            n_inside += int(inside.sum())
            out = np.vstack([out, x[inside][:need]])
        if len(out) < self.n:
            self._reinitialise(recover)
            return StepInfo(True, -np.inf, self._distinct())
        accepted = n_inside / drawn  # the mixture's mass in the box, estimated
        volume = float(np.prod(np.where(per, 2 * np.pi, high - low)))
        self.particles = out
        self.weights = np.full(self.n, 1.0 / self.n)
        return StepInfo(False, float(np.log(accepted) - np.log(volume)), self._distinct())

    def _reinitialise(self, recover) -> None:
        if recover is not None:
            x = as_array("recovery sampler output", recover(self.n, self.rng), finite=False)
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
        return distinct_rows(self.particles)
