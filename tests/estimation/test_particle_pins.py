"""Pins of the auxiliary particle filter (Pitt and Shephard 1999; Porta et al. 2003, sec. III-B)
to its equations: first-stage weights pi p(y|mu), multinomial auxiliary indices, and the
second-stage weights p(y | x_new) / p(y | mu_k) when the action adds noise.

The filter's random draws are replayed from an identically seeded generator, so every weight
is checked against the formula, not only for summing to one."""

import numpy as np
import pytest

from repro.estimation.particle import AuxiliaryParticleFilter, uniform_poses
from repro.geometry import wrap_angle

PER = np.array([False, False, True])
LOW, HIGH = np.array([0.0, 0.0, -np.pi]), np.array([4.0, 2.0, np.pi])


def _lik(p):
    """A smooth, strictly positive, non-symmetric likelihood (so that ratios are not 1)."""
    p = np.atleast_2d(p)
    return np.exp(-((p[:, 0] - 2.2) ** 2) / 0.5 - (p[:, 1] - 0.7) ** 2 - 0.3 * np.cos(p[:, 2]))


def _replay(x0, w0, delta, sigma, seed):
    """The step written out from the equations with the same random draws."""
    rng = np.random.default_rng(seed)
    mu = x0 + delta
    mu[:, 2] = wrap_angle(mu[:, 2])
    first = w0 * _lik(mu)
    k = rng.choice(len(x0), size=len(x0), p=first / first.sum())
    new = mu[k] + rng.normal(size=mu.shape) * sigma
    new[:, 2] = wrap_angle(new[:, 2])
    w = _lik(new) / _lik(mu)[k]
    return new, w / w.sum(), float(np.log(first.sum())), k


@pytest.mark.parametrize("seed", [0, 5])
def test_second_stage_weights_are_the_likelihood_ratio_with_motion_noise(seed):
    rng = np.random.default_rng(100 + seed)
    x0 = uniform_poses(60, LOW, HIGH, rng, PER)
    delta = np.array([0.2, -0.1, 0.3])
    sigma = np.array([0.15, 0.1, 0.2])
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(seed), periodic=PER)
    # non-uniform prior weights, so that pi_{t-1} must enter the first stage
    w0 = rng.random(60) + 0.1
    w0 /= w0.sum()
    pf.weights = w0.copy()
    info = pf.step(_lik, delta=delta, noise_sigma=sigma)
    new, w, log_ev, _ = _replay(x0, w0, delta, sigma, seed)
    np.testing.assert_allclose(pf.particles, new, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pf.weights, w, rtol=1e-12, atol=0)
    assert info.log_evidence == pytest.approx(log_ev, rel=1e-12)
    assert not info.collapsed
    # the weights really differ from uniform (the check above is not trivially satisfied)
    assert np.ptp(pf.weights) > 1e-3


def test_weighted_mean_after_a_noisy_step_uses_the_second_stage_weights():
    """The estimate sum_j pi_j x_j with pi_j = p(y|x_j)/p(y|mu_kj), normalised."""
    x0 = uniform_poses(40, LOW, HIGH, np.random.default_rng(9), PER)
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(2), periodic=PER)
    sigma = np.array([0.3, 0.3, 0.0])
    pf.step(_lik, delta=np.zeros(3), noise_sigma=sigma)
    new, w, _, _ = _replay(x0, np.full(40, 1 / 40), np.zeros(3), sigma, 2)
    np.testing.assert_allclose(pf.mean()[:2], w @ new[:, :2], rtol=1e-12)


def test_noise_free_step_draws_indices_from_the_first_stage_weights():
    x0 = uniform_poses(50, LOW, HIGH, np.random.default_rng(4), PER)
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(8), periodic=PER)
    delta = np.array([0.1, 0.0, -0.5])
    info = pf.step(_lik, delta=delta)
    mu = x0 + delta
    mu[:, 2] = wrap_angle(mu[:, 2])
    first = _lik(mu) / 50
    k = np.random.default_rng(8).choice(50, size=50, p=first / first.sum())
    np.testing.assert_allclose(pf.particles, mu[k], atol=1e-12)
    np.testing.assert_allclose(pf.weights, 1 / 50)
    assert info.log_evidence == pytest.approx(np.log(first.sum()), rel=1e-12)
    assert info.n_distinct == len(np.unique(k))


def test_weighted_mean_and_spread_formulas():
    x = np.array([[0.0, 0.0, 3.0], [2.0, 1.0, -3.0], [1.0, 3.0, 0.0]])
    pf = AuxiliaryParticleFilter(x, np.random.default_rng(0), periodic=PER)
    pf.weights = np.array([0.5, 0.3, 0.2])
    m = pf.mean()
    np.testing.assert_allclose(m[:2], [0.5 * 0 + 0.3 * 2 + 0.2 * 1, 0.3 * 1 + 0.2 * 3])
    # circular mean of 3 and -3 rad (both near pi) lies near pi, not near 0
    th = np.arctan2(0.5 * np.sin(3) + 0.3 * np.sin(-3), 0.5 * np.cos(3) + 0.3 * np.cos(-3) + 0.2)
    assert m[2] == pytest.approx(th)
    mu = pf.weights @ x[:, :2]
    assert pf.spread() == pytest.approx(float(pf.weights @ ((x[:, :2] - mu) ** 2).sum(1)))


def test_collapse_floor_is_a_strict_threshold_on_the_best_likelihood():
    x0 = uniform_poses(20, LOW, HIGH, np.random.default_rng(1), PER)
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(1), periodic=PER, bounds=(LOW, HIGH),
                                 collapse_floor=0.5)
    info = pf.step(lambda p: np.full(len(p), 0.5))  # max == floor: collapsed
    assert info.collapsed
    pf2 = AuxiliaryParticleFilter(x0, np.random.default_rng(1), periodic=PER, bounds=(LOW, HIGH),
                                  collapse_floor=0.5)
    assert not pf2.step(lambda p: np.full(len(p), 0.51)).collapsed


def test_initial_particles_wrapped_and_uniform_weights():
    pf = AuxiliaryParticleFilter([[0.0, 0.0, 4.0]], np.random.default_rng(0), periodic=PER)
    assert pf.particles[0, 2] == pytest.approx(4.0 - 2 * np.pi)
    assert pf.weights.tolist() == [1.0]
    poses = uniform_poses(500, LOW, HIGH, np.random.default_rng(0), PER)
    assert np.all(poses >= LOW) and np.all(poses < HIGH)


def test_second_stage_collapse_reinitialises_from_the_recovery_sampler():
    """Motion noise carries every particle where p(y|x) = 0: all second-stage weights vanish."""
    x0 = np.array([[1.0, 1.0, 0.0], [1.1, 1.0, 0.0]])
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(0), periodic=PER, bounds=(LOW, HIGH))
    calls = []

    def recover(n, rng):
        calls.append(n)
        return np.full((n, 3), 2.0)

    def lik2(p):  # positive at the predicted points, zero after the noisy move
        calls.append("lik")
        return np.ones(len(p)) if len(calls) == 1 else np.zeros(len(p))

    info = pf.step(lik2, noise_sigma=[0.1, 0.1, 0.1], recover=recover)
    assert info.collapsed and info.log_evidence == -np.inf
    assert calls[-1] == 2
    np.testing.assert_array_equal(pf.particles, 2.0)
    np.testing.assert_allclose(pf.weights, 0.5)
    assert info.n_distinct == 1


def test_first_stage_collapse_without_recovery_uses_the_bounds_and_needs_them():
    x0 = uniform_poses(30, LOW, HIGH, np.random.default_rng(0), PER)
    pf = AuxiliaryParticleFilter(x0, np.random.default_rng(5), periodic=PER, bounds=(LOW, HIGH))
    info = pf.step(lambda p: np.full(len(p), np.nan))
    assert info.collapsed and info.log_evidence == -np.inf
    expected = uniform_poses(30, LOW, HIGH, np.random.default_rng(5), PER)
    np.testing.assert_allclose(pf.particles, expected)
    bare = AuxiliaryParticleFilter(x0, np.random.default_rng(5), periodic=PER)
    with pytest.raises(RuntimeError, match="bounds"):
        bare.step(lambda p: np.zeros(len(p)))
    bad = AuxiliaryParticleFilter(x0, np.random.default_rng(5), periodic=PER)
    with pytest.raises(ValueError, match="recovery sampler"):
        bad.step(lambda p: np.zeros(len(p)), recover=lambda n, r: np.zeros((n, 2)))


def test_uniform_poses_and_filter_bad_input():
    with pytest.raises(ValueError, match="bounds"):
        uniform_poses(3, [0.0, 1.0], [1.0, 0.0], np.random.default_rng(0))
    with pytest.raises(ValueError, match="bounds"):
        uniform_poses(3, [0.0], [1.0, 2.0], np.random.default_rng(0))
    flat = uniform_poses(4, [0.0, 5.0], [1.0, 5.0], np.random.default_rng(0))
    assert np.all(flat[:, 1] == 5.0)
    ang = uniform_poses(200, [3.0], [3.5], np.random.default_rng(0), periodic=[True])
    assert np.all(ang < np.pi) and np.any(ang < 0)  # wrapped
    noper = uniform_poses(50, [3.0], [3.5], np.random.default_rng(0), periodic=[False])
    assert np.all(noper >= 3.0)
    with pytest.raises(ValueError, match="shape"):
        AuxiliaryParticleFilter(np.zeros(3), np.random.default_rng(0))
    with pytest.raises(ValueError, match="NaN"):
        AuxiliaryParticleFilter([[np.nan, 0.0]], np.random.default_rng(0))
    pf = AuxiliaryParticleFilter(np.zeros((3, 2)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="shape"):
        pf.step(lambda p: np.ones(2))
    with pytest.raises(ValueError, match="negative"):
        pf.step(lambda p: -np.ones(3))
    assert pf.n == 3 and not pf.periodic.any()
