"""Nearest-neighbour sensor model p(y|x) = sum_j lambda_j(y) phi(x|x_j(y)) (Porta eq. 5)."""

import numpy as np
import pytest

from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.geometry import wrap_angle


def _model(n=40, q=3, j=5, seed=0):
    rng = np.random.default_rng(seed)
    feats = rng.normal(size=(n, q))
    poses = np.column_stack([rng.uniform(0, 3, n), rng.uniform(0, 2, n),
                             rng.uniform(-np.pi, np.pi, n)])
    return NearestNeighbourSensorModel.fit(feats, poses, j, pose_sigma=[0.3, 0.3, 0.2],
                                           periodic=[False, False, True]), rng


def test_neighbours_sorted_and_weights_normalised():
    m, rng = _model()
    y = rng.normal(size=3)
    idx, lam = m.neighbours(y)
    d = np.linalg.norm(m.features[idx] - y, axis=1)
    assert np.all(np.diff(d) >= 0)
    brute = np.argsort(np.linalg.norm(m.features - y, axis=1), kind="stable")[:5]
    np.testing.assert_array_equal(idx, brute)
    assert lam.sum() == pytest.approx(1.0)
    assert np.all(np.diff(lam) <= 1e-15)  # closer neighbours weigh more
    # precomputed training neighbours include the image itself first
    np.testing.assert_array_equal(m.train_neighbours[:, 0], np.arange(m.n_train))


def test_likelihood_equals_explicit_sum_with_wrapped_angles():
    m, rng = _model()
    y = rng.normal(size=3)
    x = np.column_stack([rng.uniform(0, 3, 7), rng.uniform(0, 2, 7), rng.uniform(-4, 4, 7)])
    idx, lam = m.neighbours(y)
    expect = np.zeros(7)
    for i in range(7):
        for j, n in enumerate(idx):
            dxy = x[i, :2] - m.poses[n, :2]
            dth = wrap_angle(x[i, 2] - m.poses[n, 2])
            expect[i] += lam[j] * np.exp(-0.5 * ((dxy / 0.3) ** 2).sum() - 0.5 * (dth / 0.2) ** 2) \
                / ((2 * np.pi) ** 1.5 * 0.3 * 0.3 * 0.2)
    np.testing.assert_allclose(m.likelihood(y, x), expect, rtol=1e-12)
    # an angle and the same angle + 2 pi give the same likelihood
    x2 = x.copy()
    x2[:, 2] += 2 * np.pi
    np.testing.assert_allclose(m.likelihood(y, x2), expect, rtol=1e-9)


def test_sample_comes_from_the_neighbour_mixture():
    m, rng = _model(j=1)
    y = m.features[3]
    s = m.sample(y, 4000, np.random.default_rng(5))
    assert s.shape == (4000, 3) and np.all(np.abs(s[:, 2]) <= np.pi)
    np.testing.assert_allclose(s[:, :2].mean(0), m.poses[3, :2], atol=0.03)


def test_general_dimensions_for_other_papers():
    rng = np.random.default_rng(3)
    m = NearestNeighbourSensorModel.fit(rng.normal(size=(20, 8)), rng.normal(size=(20, 2)), 4,
                                        pose_sigma=0.5)
    assert m.likelihood(rng.normal(size=8), rng.normal(size=(6, 2))).shape == (6,)


def test_bad_inputs_raise():
    rng = np.random.default_rng(0)
    f, p = rng.normal(size=(5, 2)), rng.normal(size=(5, 3))
    with pytest.raises(ValueError, match="n_neighbours"):
        NearestNeighbourSensorModel.fit(f, p, 6)
    with pytest.raises(ValueError, match="pose_sigma"):
        NearestNeighbourSensorModel.fit(f, p, 2, pose_sigma=0.0)
    with pytest.raises(ValueError, match="NaN"):
        NearestNeighbourSensorModel.fit(np.full((5, 2), np.nan), p, 2)
    with pytest.raises(ValueError, match="equal N"):
        NearestNeighbourSensorModel.fit(f, p[:4], 2)
    m = NearestNeighbourSensorModel.fit(f, p, 2)
    with pytest.raises(ValueError, match="NaN"):
        m.neighbours(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="values"):
        m.neighbours(np.zeros(3))
    with pytest.raises(ValueError, match="bandwidth_rule"):
        NearestNeighbourSensorModel.fit(f, p, 2, bandwidth_rule="median")


def test_mixture_is_eq5_as_a_normalised_density_in_the_pose():
    m, rng = _model()
    y = rng.normal(size=3)
    centres, lam = m.mixture(y)
    idx, lam2 = m.neighbours(y)
    np.testing.assert_array_equal(centres, m.poses[idx])
    np.testing.assert_array_equal(lam, lam2)
    # p(y | x) of eq. (5) is the mixture's density: it integrates to one over (x, y, theta)
    # (Monte Carlo over a box that holds the mass, the angle over the whole circle)
    n = 400_000
    box_lo, box_hi = np.array([-2.0, -2.0, -np.pi]), np.array([5.0, 4.0, np.pi])
    x = rng.uniform(box_lo, box_hi, size=(n, 3))
    vol = np.prod(box_hi - box_lo)
    est = m.likelihood(y, x).mean() * vol
    assert est == pytest.approx(1.0, abs=0.03)
    with pytest.raises(ValueError, match="one observation"):
        m.mixture(rng.normal(size=(2, 3)))


@pytest.mark.parametrize("sigma, match", [
    ([1e-120, 1e-120, 1e-120], "peak density"),  # overflows: phi would be inf * 0 = NaN
    ([1e120, 1e120, 1e120], "peak density"),  # underflows: every likelihood 0
    ([0.3, np.inf, 0.3], "pose_sigma must be finite"),
])
def test_widths_outside_float_range_are_refused_naming_the_argument(sigma, match):
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match=match) as e:
        NearestNeighbourSensorModel.fit(rng.normal(size=(5, 2)), rng.normal(size=(5, 3)), 2,
                                        pose_sigma=sigma)
    assert "pose_sigma" in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("h", [1e-170, 1e170])
def test_feature_bandwidth_whose_square_leaves_float_range_is_refused(h):
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="feature_bandwidth h"):
        NearestNeighbourSensorModel.fit(rng.normal(size=(5, 2)), rng.normal(size=(5, 3)), 2,
                                        feature_bandwidth=h)


def test_observation_whose_distances_overflow_is_refused():
    m, _ = _model()
    with pytest.raises(ValueError, match="observation features too large"):
        m.neighbours(np.full(3, 1e200))
    idx, lam = m.neighbours(np.full(3, 1e100))  # large but representable: still well defined
    assert np.all(np.isfinite(lam)) and lam.sum() == pytest.approx(1.0)
