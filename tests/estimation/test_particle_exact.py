"""The auxiliary particle filter against exact Bayes on a grid (Pitt and Shephard 1999; the
sensor model of Porta et al. 2003, eq. 5, a Gaussian mixture over a few training points).

Both steps, the generic one (first-stage weights pi^i p(y | mu^i), particles from the action
model, second-stage weights p(y | x) / p(y | mu^k)) and the fully adapted one (particles from
the mixture times the action model), target

    p(x_t | y_1..t)  ~  p(y_t | x_t) sum_i pi^i N(x_t; mu^i, Q).

The grid posterior is computed by brute force on a fine grid (no sampling); a filter with
many particles must match its mean, covariance and the probability of a region within a few
Monte Carlo standard errors (computed from the filter's own effective sample size), and its
log evidence to quadrature accuracy.
"""

import numpy as np
import pytest

from repro.estimation.particle import AuxiliaryParticleFilter

# three "training points" with their weights lambda_j and phi's width: eq. (5) in 2-D
CENTRES = np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 1.1]])
LAM = np.array([0.5, 0.3, 0.2])
SIGMA = np.array([0.35, 0.45])
# a prior particle set (five states) and a noisy action
PRIOR_X = np.array([[0.1, 0.2], [0.9, -0.2], [1.5, 1.0], [-0.6, 0.7], [0.4, 0.5]])
PRIOR_W = np.array([0.3, 0.25, 0.2, 0.15, 0.1])
DELTA = np.array([0.15, -0.1])
Q = np.array([0.3, 0.25])
GRID = np.linspace(-3.0, 4.0, 561)
N_PART = 60_000


def _normal(x, mean, sd):
    return np.exp(-0.5 * ((x - mean) / sd) ** 2) / (np.sqrt(2 * np.pi) * sd)


def _lik(x):
    """p(y | x) of eq. (5) at points x (..., 2), by the formula."""
    out = 0.0
    for c, lam in zip(CENTRES, LAM, strict=True):
        out = out + lam * _normal(x[..., 0], c[0], SIGMA[0]) * _normal(x[..., 1], c[1], SIGMA[1])
    return out


def _grid_moments(density):
    """Mean, covariance and P(x_0 > 0.5) of a density on GRID x GRID, by quadrature."""
    gx, gy = np.meshgrid(GRID, GRID, indexing="ij")
    cell = (GRID[1] - GRID[0]) ** 2
    mass = density.sum() * cell
    p = density * cell / mass
    m = np.array([(p * gx).sum(), (p * gy).sum()])
    cov = np.array([[(p * (gx - m[0]) ** 2).sum(), (p * (gx - m[0]) * (gy - m[1])).sum()],
                    [0.0, (p * (gy - m[1]) ** 2).sum()]])
    cov[1, 0] = cov[0, 1]
    return m, cov, float(p[gx > 0.5].sum()), mass


def _exact_posterior():
    """p(y | x) sum_i pi^i N(x; mu^i, Q) on the grid, and its mass (= the evidence)."""
    gx, gy = np.meshgrid(GRID, GRID, indexing="ij")
    pts = np.stack([gx, gy], axis=-1)
    prior = sum(w * _normal(gx, mu[0], Q[0]) * _normal(gy, mu[1], Q[1])
                for mu, w in zip(PRIOR_X + DELTA, PRIOR_W, strict=True))
    return _grid_moments(_lik(pts) * prior)


def _filter(seed):
    """A filter holding the five prior states, each repeated about pi^i N_PART times, the
    copies' weights summing to pi^i exactly."""
    counts = np.round(PRIOR_W * N_PART).astype(int)
    pf = AuxiliaryParticleFilter(np.repeat(PRIOR_X, counts, axis=0), np.random.default_rng(seed))
    pf.weights = np.repeat(PRIOR_W / counts, counts)
    return pf


def _agree(pf, m, cov, p_region):
    """The weighted particles' mean, covariance and region probability within 5 standard
    errors of the exact ones (standard errors from the effective sample size)."""
    w, x = pf.weights, pf.particles
    ess = 1.0 / np.sum(w**2)
    mean = w @ x
    np.testing.assert_array_less(np.abs(mean - m), 5 * np.sqrt(np.diag(cov) / ess))
    d = x - mean
    c = (w[:, None] * d).T @ d
    # the variance of a sample variance is about 2 var^2 / n for near-Gaussian marginals
    np.testing.assert_array_less(np.abs(np.diag(c) - np.diag(cov)),
                                 5 * np.sqrt(2.0 / ess) * np.diag(cov) + 1e-3)
    assert abs(c[0, 1] - cov[0, 1]) < 5 * np.sqrt((cov[0, 0] * cov[1, 1] + cov[0, 1] ** 2)
                                                  / ess)
    p = float(w[x[:, 0] > 0.5].sum())
    assert abs(p - p_region) < 5 * np.sqrt(p_region * (1 - p_region) / ess)


@pytest.mark.parametrize("seed", [0, 1])
def test_generic_step_with_second_stage_weights_matches_exact_bayes(seed):
    m, cov, p_region, evidence = _exact_posterior()
    pf = _filter(seed)
    info = pf.step(_lik, delta=DELTA, noise_sigma=Q)
    assert not info.collapsed
    w = pf.weights
    assert np.ptp(w) > 0  # the second-stage weights p(y | x) / p(y | mu^k) are not all equal
    _agree(pf, m, cov, p_region)


@pytest.mark.parametrize("seed", [0, 1])
def test_fully_adapted_step_matches_exact_bayes_and_its_evidence(seed):
    m, cov, p_region, evidence = _exact_posterior()
    pf = _filter(seed)
    info = pf.step_adapted(CENTRES, LAM, SIGMA, delta=DELTA, noise_sigma=Q)
    assert not info.collapsed
    np.testing.assert_allclose(pf.weights, 1.0 / pf.n)  # second stage: all equal
    _agree(pf, m, cov, p_region)
    # log evidence: log sum_i pi^i int p(y|x) N(x; mu^i, Q) dx, exact in closed form vs grid
    assert info.log_evidence == pytest.approx(np.log(evidence), abs=1e-6)


def test_first_stage_weights_are_the_exact_predictive_likelihood():
    """With one particle per prior state, the evidence is sum_i pi^i p(y | x^i), the
    convolution of the mixture with the action noise, checked against quadrature."""
    pf = AuxiliaryParticleFilter(PRIOR_X, np.random.default_rng(0))
    pf.weights = PRIOR_W
    info = pf.step_adapted(CENTRES, LAM, SIGMA, delta=DELTA, noise_sigma=Q)
    gx, gy = np.meshgrid(GRID, GRID, indexing="ij")
    pts = np.stack([gx, gy], axis=-1)
    cell = (GRID[1] - GRID[0]) ** 2
    pred = [(_lik(pts) * _normal(gx, mu[0], Q[0]) * _normal(gy, mu[1], Q[1])).sum() * cell
            for mu in PRIOR_X + DELTA]
    assert info.log_evidence == pytest.approx(np.log(PRIOR_W @ pred), abs=1e-6)


def test_adapted_step_from_the_uniform_prior_is_the_truncated_mixture():
    low, high = np.array([-0.5, -0.4]), np.array([1.6, 1.0])
    x0 = np.random.default_rng(5).uniform(low, high, size=(N_PART, 2))
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(6), bounds=(low, high),
                                 prior="uniform")
    info = pf.step_adapted(CENTRES, LAM, SIGMA)
    assert pf.prior is None and not info.collapsed
    assert np.all((pf.particles >= low) & (pf.particles <= high))
    gx, gy = np.meshgrid(GRID, GRID, indexing="ij")
    inside = (gx >= low[0]) & (gx <= high[0]) & (gy >= low[1]) & (gy <= high[1])
    dens = _lik(np.stack([gx, gy], axis=-1)) * inside
    m, cov, p_region, mass = _grid_moments(dens)
    _agree(pf, m, cov, p_region)
    # evidence: the mixture's mass in the box over the box's area (acceptance-rate estimate)
    area = np.prod(high - low)
    assert np.exp(info.log_evidence) * area == pytest.approx(mass, rel=0.02)


def test_two_steps_from_the_uniform_prior_match_a_grid_bayes_filter():
    """Uniform p(x_0) on a box, image 1, a noisy move, image 2 (another mixture): the grid
    filter convolves with the action noise and multiplies by the likelihood."""
    low, high = np.array([-1.0, -1.0]), np.array([2.0, 2.0])
    c2, lam2 = CENTRES[::-1] + [0.2, 0.1], np.array([0.6, 0.25, 0.15])
    rng = np.random.default_rng(11)
    pf = AuxiliaryParticleFilter(rng.uniform(low, high, size=(N_PART, 2)), rng,
                                 bounds=(low, high), prior="uniform")
    pf.step_adapted(CENTRES, LAM, SIGMA)
    pf.step_adapted(c2, lam2, SIGMA, delta=DELTA, noise_sigma=Q)
    # the grid filter
    h = GRID[1] - GRID[0]
    gx, gy = np.meshgrid(GRID, GRID, indexing="ij")
    pts = np.stack([gx, gy], axis=-1)
    inside = (gx >= low[0]) & (gx <= high[0]) & (gy >= low[1]) & (gy <= high[1])
    post1 = _lik(pts) * inside
    kx = _normal(GRID[:, None] - GRID[None, :], DELTA[0], Q[0]) * h  # (to, from)
    ky = _normal(GRID[:, None] - GRID[None, :], DELTA[1], Q[1]) * h
    pred = kx @ post1 @ ky.T
    lik2 = sum(lj * _normal(gx, c[0], SIGMA[0]) * _normal(gy, c[1], SIGMA[1])
               for c, lj in zip(c2, lam2, strict=True))
    m, cov, p_region, _ = _grid_moments(pred * lik2)
    _agree(pf, m, cov, p_region)


def test_periodic_dimension_matches_the_wrapped_grid():
    """An angle: centres near +-pi, the particles' mean angle and spread against the grid on
    the circle (the nearest-image Gaussian of the filter is exact to 1e-30 at this width)."""
    per = np.array([True])
    centres = np.array([[3.0], [-3.05], [0.5]])
    lam = np.array([0.5, 0.4, 0.1])
    sig = np.array([0.2])
    rng = np.random.default_rng(2)
    x0 = rng.uniform(-np.pi, np.pi, size=(N_PART, 1))
    pf = AuxiliaryParticleFilter(x0, rng, periodic=per, bounds=([-np.pi], [np.pi]),
                                 prior="uniform")
    pf.step_adapted(centres, lam, sig)
    pf.step_adapted(centres + 0.3, lam[::-1], sig, delta=[0.3], noise_sigma=[0.15])
    th = np.linspace(-np.pi, np.pi, 4001)[:-1]

    def wrapped(c, s):
        d = (th - c + np.pi) % (2 * np.pi) - np.pi
        return _normal(d, 0.0, s)

    post1 = sum(lj * wrapped(c, sig[0]) for c, lj in zip(centres[:, 0], lam, strict=True))
    dth = th[1] - th[0]
    kernel = np.array([wrapped(t + 0.3, 0.15) for t in th]) * dth  # (from, to)
    pred = post1 @ kernel
    post2 = pred * sum(lj * wrapped(c, sig[0])
                       for c, lj in zip(centres[:, 0] + 0.3, lam[::-1], strict=True))
    p = post2 / post2.sum()
    z = p @ np.exp(1j * th)
    zp = pf.weights @ np.exp(1j * pf.particles[:, 0])
    assert abs(np.angle(zp / z)) < 0.01
    assert abs(abs(zp) - abs(z)) < 0.01
    assert np.all((pf.particles >= -np.pi) & (pf.particles < np.pi))


def test_noise_free_adapted_step_keeps_the_parents_and_tiny_densities_still_weigh():
    x = np.array([[0.0, 0.0], [30.0, 0.0]])
    pf = AuxiliaryParticleFilter(x, np.random.default_rng(0))
    # centres 40 sigma from the nearer particle: every density underflows, the log space does
    # not, and all the weight goes to the nearer particle
    info = pf.step_adapted(np.array([[14.0, 0.0]]), [1.0], [0.35, 0.35])
    assert not info.collapsed and np.isfinite(info.log_evidence)
    assert info.log_evidence < -700  # exp() of it is 0 in float64
    np.testing.assert_array_equal(pf.particles, np.repeat(x[:1], 2, axis=0))


@pytest.mark.parametrize("call, match", [
    (lambda pf: pf.step_adapted([[0.0, 0.0]], [0.0], [1.0, 1.0]), "weights must be J >= 1"),
    (lambda pf: pf.step_adapted([[0.0, 0.0]], [1.0], [1.0, 0.0]), "sigma must be 2 values > 0"),
    (lambda pf: pf.step_adapted([[0.0, np.nan]], [1.0], [1.0, 1.0]), "centres"),
    (lambda pf: pf.step_adapted([[0.0, 0.0, 0.0]], [1.0], [1.0, 1.0]), "centres"),
    (lambda pf: pf.step_adapted([[0.0, 0.0]], [-1.0], [1.0, 1.0]), "weights"),
    (lambda pf: pf.step_adapted([[0.0, 0.0]], [1.0], [1.0, 1.0], noise_sigma=[-1, 0]),
     "noise_sigma"),
])
def test_adapted_step_bad_input_is_one_line_naming_the_argument(call, match):
    pf = AuxiliaryParticleFilter(np.zeros((3, 2)), np.random.default_rng(0))
    with pytest.raises(ValueError, match=match) as e:
        call(pf)
    assert "\n" not in str(e.value)


def test_uniform_prior_needs_bounds_and_the_full_circle():
    x = np.zeros((2, 2))
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="needs bounds"):
        AuxiliaryParticleFilter(x, rng, prior="uniform")
    with pytest.raises(ValueError, match="full circle|periodic"):
        AuxiliaryParticleFilter(x, rng, periodic=[False, True], prior="uniform",
                                bounds=([0, 0], [1, 1]))
    with pytest.raises(ValueError, match="prior must be"):
        AuxiliaryParticleFilter(x, rng, prior="gaussian")


def test_no_mass_in_the_box_is_a_collapse_that_recovers():
    low, high = np.array([0.0, 0.0]), np.array([1.0, 1.0])
    pf = AuxiliaryParticleFilter(np.full((20, 2), 0.5), np.random.default_rng(0),
                                 bounds=(low, high), prior="uniform")
    info = pf.step_adapted(np.array([[50.0, 50.0]]), [1.0], [0.1, 0.1])
    assert info.collapsed
    assert np.all((pf.particles >= low) & (pf.particles <= high))  # uniform over the bounds
