"""The nearest-neighbour sensor model (Porta et al. 2003, eq. 5) pinned to its reconstruction:
default bandwidth h = median over training images of the distance to the nearest ("nearest")
or J-th nearest ("kth") other training image; lambda_j ~ exp(-||y - y_j||^2 / 2 h^2);
phi a product of 1-D normal densities with wrapped angular differences."""

import math

import numpy as np
import pytest

from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _data(seed=0, n=15, q=3):
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n, q)) * [1.0, 2.0, 0.5]
    x = np.column_stack([rng.uniform(0, 4, n), rng.uniform(0, 2, n),
                         rng.uniform(-np.pi, np.pi, n)])
    return y, x


def _kth_distance_median(y, rank):
    n = len(y)
    per = []
    for i in range(n):
        d = sorted(math.dist(y[i], y[k]) for k in range(n) if k != i)
        per.append(d[rank - 1])
    return float(np.median(per))


@pytest.mark.parametrize("j", [1, 3, 6])
def test_bandwidth_rules_are_the_median_neighbour_distance_of_the_stated_rank(j):
    y, x = _data()
    near = NearestNeighbourSensorModel.fit(y, x, j, 0.5)
    assert near.feature_bandwidth == pytest.approx(_kth_distance_median(y, 1), rel=1e-9)
    kth = NearestNeighbourSensorModel.fit(y, x, j, 0.5, bandwidth_rule="kth")
    assert kth.feature_bandwidth == pytest.approx(_kth_distance_median(y, j), rel=1e-9)
    if j > 1:
        assert kth.feature_bandwidth > near.feature_bandwidth


def test_kth_rule_with_j_equal_to_n_uses_the_farthest_other_image():
    y, x = _data(n=7)
    m = NearestNeighbourSensorModel.fit(y, x, 7, 0.5, bandwidth_rule="kth")
    assert m.feature_bandwidth == pytest.approx(_kth_distance_median(y, 6), rel=1e-9)


def test_explicit_bandwidth_and_fallbacks():
    y, x = _data()
    assert NearestNeighbourSensorModel.fit(y, x, 3, 0.5, feature_bandwidth=0.7) \
        .feature_bandwidth == 0.7
    same = NearestNeighbourSensorModel.fit(np.zeros((4, 2)), x[:4], 2, 0.5)
    assert same.feature_bandwidth == 1.0  # identical images: the rule gives 0
    one = NearestNeighbourSensorModel.fit(y[:1], x[:1], 1, 0.5)
    assert one.feature_bandwidth == 1.0
    with pytest.raises(ValueError, match="bandwidth_rule"):
        NearestNeighbourSensorModel.fit(y, x, 3, 0.5, bandwidth_rule="mean")
    with pytest.raises(ValueError, match="feature_bandwidth"):
        NearestNeighbourSensorModel.fit(y, x, 3, 0.5, feature_bandwidth=0.0)


def test_lambdas_and_likelihood_from_the_formula():
    y, x = _data(1)
    sig = np.array([0.3, 0.4, 0.25])
    m = NearestNeighbourSensorModel.fit(y, x, 4, sig, periodic=[False, False, True],
                                        feature_bandwidth=0.8)
    obs = np.array([0.1, -0.3, 0.2])
    d2 = ((y - obs) ** 2).sum(1)
    idx = np.argsort(d2, kind="stable")[:4]
    lam = np.exp(-d2[idx] / (2 * 0.8**2))
    lam /= lam.sum()
    got_idx, got_lam = m.neighbours(obs)
    np.testing.assert_array_equal(got_idx, idx)
    np.testing.assert_allclose(got_lam, lam, rtol=1e-12)
    poses = np.array([[1.0, 1.0, 3.1], [2.0, 0.5, -3.1], [0.0, 0.0, 0.0]])
    expected = []
    for p in poses:
        tot = 0.0
        for jj, lj in zip(idx, lam, strict=True):
            dth = (p[2] - x[jj, 2] + np.pi) % (2 * np.pi) - np.pi
            diff = np.array([p[0] - x[jj, 0], p[1] - x[jj, 1], dth])
            dens = np.prod(np.exp(-0.5 * (diff / sig) ** 2) / (np.sqrt(2 * np.pi) * sig))
            tot += lj * dens
        expected.append(tot)
    np.testing.assert_allclose(m.likelihood(obs, poses), expected, rtol=1e-12)
    assert m.peak_density == pytest.approx(np.prod(1 / (np.sqrt(2 * np.pi) * sig)))
    # the precomputed training neighbours are the same computation
    i0, l0 = m.neighbours(y[5])
    np.testing.assert_array_equal(m.train_neighbours[5], i0)
    np.testing.assert_allclose(m.train_lambdas[5], l0)
    np.testing.assert_allclose(m.likelihood_train(5, poses), m.likelihood(y[5], poses))


def test_kth_rule_is_the_median_distance_for_an_even_number_of_images():
    # for even N the median averages the two middle distances; sqrt(median(d^2)) would
    # average the two middle squared distances instead (fixed bug)
    y, x = _data(n=6)
    m = NearestNeighbourSensorModel.fit(y, x, 6, 0.5, bandwidth_rule="kth")
    assert m.feature_bandwidth == pytest.approx(_kth_distance_median(y, 5), rel=1e-9)
    near = NearestNeighbourSensorModel.fit(y, x, 6, 0.5)
    assert near.feature_bandwidth == pytest.approx(_kth_distance_median(y, 1), rel=1e-9)


def test_sample_draws_a_component_by_lambda_then_gaussian_noise_and_wraps():
    """Re-initialisation draws (sec. III-C): component j with probability lambda_j(y), then
    x = x_j(y) + N(0, diag(sigma^2)), angles wrapped; one choice, then one normal block."""
    y, x = _data(2)
    sig = np.array([0.3, 0.2, 1.5])
    m = NearestNeighbourSensorModel.fit(y, x, 4, sig, periodic=[False, False, True],
                                        feature_bandwidth=1.0)
    obs = y[3] + 0.1
    got = m.sample(obs, 200, np.random.default_rng(7))
    idx, lam = m.neighbours(obs)
    rng = np.random.default_rng(7)
    comp = rng.choice(4, size=200, p=lam)
    expect = x[idx[comp]] + rng.normal(size=(200, 3)) * sig
    expect[:, 2] = (expect[:, 2] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(got, expect, rtol=0, atol=1e-12)
    assert got.shape == (200, 3) and np.all(np.abs(got[:, 2]) <= np.pi)
    flat = NearestNeighbourSensorModel.fit(y, x[:, :2], 2, 0.1)
    assert flat.sample(obs, 3, np.random.default_rng(0)).shape == (3, 2)


def test_defaults_and_small_training_sets():
    y, x = _data(n=12)
    m = NearestNeighbourSensorModel.fit(y, x)
    assert m.n_neighbours == 10
    np.testing.assert_array_equal(m.pose_sigma, [1.0, 1.0, 1.0])
    assert m.periodic.dtype == bool and not m.periodic.any()
    assert x[:, m.periodic].shape == (12, 0)  # a boolean mask, usable as an index
    # N = 2: the rule's median distance is the one distance between the two images
    two = NearestNeighbourSensorModel.fit(np.array([[0.0, 0.0], [3.0, 4.0]]), x[:2], 1, 0.5)
    assert two.feature_bandwidth == pytest.approx(5.0, rel=1e-12)
    # periodic given as 0 / 1 is a mask, not a list of column indices
    a = NearestNeighbourSensorModel.fit(y, x, 3, 0.5, periodic=[0, 0, 1])
    b = NearestNeighbourSensorModel.fit(y, x, 3, 0.5, periodic=[False, False, True])
    np.testing.assert_array_equal(a.periodic, b.periodic)
    poses = np.array([[1.0, 1.0, 3.1], [0.0, 0.5, -3.0]])
    np.testing.assert_allclose(a.likelihood(y[0], poses), b.likelihood(y[0], poses), rtol=1e-14)
    np.testing.assert_array_equal(a.sample(y[0], 5, np.random.default_rng(1)),
                                  b.sample(y[0], 5, np.random.default_rng(1)))


def test_neighbour_ties_are_broken_by_training_index():
    rng = np.random.default_rng(5)
    feats = rng.integers(0, 3, size=(60, 1)).astype(float)  # many equal distances
    x = rng.uniform(size=(60, 2))
    m = NearestNeighbourSensorModel.fit(feats, x, 25, 0.5, feature_bandwidth=1.0)
    for obs in ([0.0], [1.0], [0.4]):
        d2 = (feats[:, 0] - obs[0]) ** 2
        expect = np.lexsort((np.arange(60), d2))[:25]  # by distance, then by index
        np.testing.assert_array_equal(m.neighbours(obs)[0], expect)


def test_lambdas_of_a_far_observation_stay_finite():
    """lambda_j ~ exp(-(d_j^2 - d_1^2) / 2h^2): shifted by the nearest distance, so an
    observation far from every training image still has weights that sum to one."""
    y = np.array([[0.0], [0.5], [1.0]])
    x = np.zeros((3, 2))
    m = NearestNeighbourSensorModel.fit(y, x, 3, 0.5, feature_bandwidth=0.1)
    idx, lam = m.neighbours([100.0])
    np.testing.assert_array_equal(idx, [2, 1, 0])
    d2 = (100.0 - y[idx, 0]) ** 2
    expect = np.exp(-(d2 - d2[0]) / (2 * 0.01))
    np.testing.assert_allclose(lam, expect / expect.sum(), rtol=1e-12)
    assert lam.sum() == pytest.approx(1.0)


def test_integer_features_are_converted():
    y, x = _data(3)
    yi = np.rint(y * 10).astype(int)
    a = NearestNeighbourSensorModel.fit(yi, x, 3, 0.5)
    b = NearestNeighbourSensorModel.fit(yi.astype(float), x, 3, 0.5)
    assert a.feature_bandwidth == b.feature_bandwidth
    np.testing.assert_array_equal(a.train_neighbours, b.train_neighbours)
    np.testing.assert_array_equal(a.train_lambdas, b.train_lambdas)
