"""Auxiliary particle filter (Pitt and Shephard) as used by Porta et al. (2003)."""

import numpy as np
import pytest

from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.estimation.particle import AuxiliaryParticleFilter, uniform_poses

PER = np.array([False, False, True])
LOW, HIGH = np.array([0.0, 0.0, -np.pi]), np.array([4.0, 2.0, np.pi])


def _appearance_world(seed=0):
    """A non-aliased synthetic appearance: features are a smooth injective map of the pose."""
    xs, ys = np.arange(0.25, 4.0, 0.5), np.arange(0.25, 2.0, 0.5)
    ths = np.deg2rad(np.arange(-180, 180, 20))
    poses = np.array([(x, y, t) for x in xs for y in ys for t in ths])

    def feat(p):
        p = np.atleast_2d(p)
        return np.column_stack([p[:, 0], p[:, 1], np.cos(p[:, 2]), np.sin(p[:, 2])]) * 10

    sen = NearestNeighbourSensorModel.fit(feat(poses), poses, 6, pose_sigma=[0.3, 0.3, 0.25],
                                          periodic=PER)
    return sen, feat


def test_filter_converges_on_a_pose_that_is_not_aliased():
    sen, feat = _appearance_world()
    rng = np.random.default_rng(3)
    truth = np.array([2.6, 1.3, 0.4])
    pf = AuxiliaryParticleFilter(uniform_poses(1500, LOW, HIGH, rng, PER), rng, periodic=PER,
                                 bounds=(LOW, HIGH))
    pan = 0.0
    for k in range(5):
        delta = 0.0 if k == 0 else 0.6
        pan += delta
        cam = truth + [0, 0, pan]
        y = feat(cam)[0] + rng.normal(scale=0.5, size=4)
        info = pf.step(lambda x, y=y: sen.likelihood(y, x), delta=[0.0, 0.0, delta])
        assert not info.collapsed
        assert pf.weights.sum() == pytest.approx(1.0)
    est = pf.mean()
    assert np.hypot(*(est[:2] - truth[:2])) < 0.3
    assert abs((est[2] - (truth[2] + pan) + np.pi) % (2 * np.pi) - np.pi) < 0.3
    assert pf.spread() < 0.1


def test_pan_shift_adds_no_noise_and_wraps():
    rng = np.random.default_rng(0)
    x = np.array([[1.0, 1.0, 3.0], [2.0, 0.5, -3.0]])
    pf = AuxiliaryParticleFilter(x, rng, periodic=PER)
    pf.shift([0.0, 0.0, 0.5])
    np.testing.assert_allclose(pf.particles[:, :2], x[:, :2])
    np.testing.assert_allclose(pf.particles[:, 2], [3.5 - 2 * np.pi, -2.5])
    # a noise-free step keeps only copies of shifted particles, with equal weights
    info = pf.step(lambda p: np.array([1.0, 3.0]), delta=[0.0, 0.0, 0.1])
    assert not info.collapsed
    shifted = {tuple(np.round(r, 12)) for r in pf.particles}
    assert shifted <= {(1.0, 1.0, round(3.6 - 2 * np.pi, 12)), (2.0, 0.5, -2.4)}
    np.testing.assert_allclose(pf.weights, 0.5)


def test_second_stage_weights_with_action_noise_sum_to_one():
    rng = np.random.default_rng(1)
    pf = AuxiliaryParticleFilter(uniform_poses(200, LOW, HIGH, rng, PER), rng, periodic=PER)
    pf.step(lambda p: np.exp(-((p[:, 0] - 2) ** 2)), delta=[0.1, 0, 0],
            noise_sigma=[0.05, 0.05, 0.02])
    assert pf.weights.sum() == pytest.approx(1.0) and np.all(pf.weights >= 0)


def test_collapse_recovers_from_the_sensor_model():
    sen, feat = _appearance_world()
    rng = np.random.default_rng(2)
    y = feat(np.array([1.0, 1.0, 0.0]))[0]
    pf = AuxiliaryParticleFilter(uniform_poses(100, LOW, HIGH, rng, PER), rng, periodic=PER,
                                 bounds=(LOW, HIGH))
    info = pf.step(lambda x: np.zeros(len(x)), recover=lambda n, r: sen.sample(y, n, r))
    assert info.collapsed and info.log_evidence == -np.inf
    np.testing.assert_allclose(pf.weights, 1 / 100)
    assert np.hypot(*(pf.mean()[:2] - [1.0, 1.0])) < 0.3  # restarted where the image says
    # NaN likelihoods count as zero; uniform fallback without a sampler
    info = pf.step(lambda x: np.full(len(x), np.nan))
    assert info.collapsed
    assert np.all(pf.particles[:, 0] >= 0) and np.all(pf.particles[:, 0] <= 4)
    # the floor: tiny but non-zero likelihoods also count as a collapse
    pf2 = AuxiliaryParticleFilter(pf.particles, rng, periodic=PER, bounds=(LOW, HIGH),
                                  collapse_floor=1e-6)
    assert pf2.step(lambda x: np.full(len(x), 1e-9)).collapsed
    pf3 = AuxiliaryParticleFilter(pf.particles, rng, periodic=PER)
    with pytest.raises(RuntimeError, match="collapsed"):
        pf3.step(lambda x: np.zeros(len(x)))


def test_same_seed_same_numbers_and_bad_input():
    def run(seed):
        rng = np.random.default_rng(seed)
        pf = AuxiliaryParticleFilter(uniform_poses(50, LOW, HIGH, rng, PER), rng, periodic=PER)
        pf.step(lambda p: np.exp(-p[:, 0]))
        return pf.particles

    np.testing.assert_array_equal(run(7), run(7))
    with pytest.raises(ValueError):
        AuxiliaryParticleFilter(np.zeros((0, 3)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="NaN"):
        AuxiliaryParticleFilter(np.full((2, 3), np.nan), np.random.default_rng(0))
    pf = AuxiliaryParticleFilter(np.zeros((3, 3)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="shape"):
        pf.step(lambda p: np.ones(2))
    with pytest.raises(ValueError, match="negative"):
        pf.step(lambda p: -np.ones(3))
