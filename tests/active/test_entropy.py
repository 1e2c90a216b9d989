"""Entropy-based action selection (Porta et al. 2003, Fig. 1): fast == literal."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.active.entropy import (
    EntropyModel,
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    entropy_snapped_literal,
    particle_spread,
    select_action,
    should_trigger,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel, wrap_angle


def _grid_model(nx=3, ny=2, no=5, j=4, q=3, seed=0, full_circle=False):
    rng = np.random.default_rng(seed)
    pos = np.array([(0.75 * i, 0.75 * k) for k in range(ny) for i in range(nx)])
    ori = (np.linspace(-np.pi, np.pi, no, endpoint=False) if full_circle
           else np.deg2rad(np.linspace(-154, 154, no)))
    poses = np.column_stack([np.repeat(pos, no, 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), q)), poses, j,
                                          pose_sigma=[0.375, 0.375, 0.2],
                                          periodic=[False, False, True])
    step = ori[1] - ori[0]
    return EntropyModel.build(sen, [0.75, 0.75, step]), ori


def _random_model(n=25, j=3, seed=0):
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(0, 3, n), rng.uniform(0, 1, n),
                             rng.uniform(-np.pi, np.pi, n)])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(n, 2)), poses, j,
                                          pose_sigma=[0.4, 0.4, 0.3],
                                          periodic=[False, False, True])
    return EntropyModel.build(sen, [0.75, 0.75, 0.25])


def _particles(rng, n, lo=(-0.4, -0.4), hi=(2.0, 1.2)):
    return np.column_stack([rng.uniform(lo[0], hi[0], n), rng.uniform(lo[1], hi[1], n),
                            rng.uniform(-np.pi, np.pi, n)])


def _pan_shifts(ori, now):
    s = np.zeros((len(ori), 3))
    s[:, 2] = ori - ori[now]
    return s


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 25), full=st.booleans())
def test_fast_equals_literal_fig1_on_random_grid_cases(seed, n_part, full):
    model, ori = _grid_model(seed=seed % 7, full_circle=full)
    assert model.is_grid
    rng = np.random.default_rng(seed)
    x, w = _particles(rng, n_part), rng.random(n_part) + 1e-3
    shifts = _pan_shifts(ori, int(rng.integers(len(ori))))
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    h_fast = entropy_fast(model, x, w, shifts)
    np.testing.assert_allclose(h_fast, h_lit, rtol=1e-9, atol=1e-9)
    assert select_action(h_fast) == select_action(h_lit)
    hs_lit = entropy_snapped_literal(model, x, w, shifts)
    hs_fast = entropy_snapped_fast(model, x, w, shifts)
    np.testing.assert_allclose(hs_fast, hs_lit, rtol=1e-9, atol=1e-9)
    assert select_action(hs_fast) == select_action(hs_lit)


def test_fast_equals_literal_without_grid_and_with_general_shifts():
    model = _random_model()
    assert not model.is_grid
    rng = np.random.default_rng(4)
    x, w = _particles(rng, 12), rng.random(12)
    shifts = rng.normal(scale=0.3, size=(6, 3))
    np.testing.assert_allclose(entropy_fast(model, x, w, shifts),
                               entropy_fig1_literal(model, x, w, shifts), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(entropy_snapped_fast(model, x, w, shifts),
                               entropy_snapped_literal(model, x, w, shifts), rtol=1e-9,
                               atol=1e-9)


def test_uniform_grid_snap_equals_brute_force_minimiser():
    model, ori = _grid_model(nx=8, ny=2, no=22)
    rng = np.random.default_rng(0)
    x = np.column_stack([rng.uniform(-3, 9, 5000), rng.uniform(-3, 4, 5000),
                         rng.uniform(-7, 7, 5000)])
    diff = x[:, None, :] - model.sensor.poses[None]
    diff[..., 2] = wrap_angle(diff[..., 2])
    brute = np.argmin(((diff / model.snap_scale) ** 2).sum(-1), axis=1)
    np.testing.assert_array_equal(model.snap(x), brute)


def test_snapped_table_is_eq5_at_training_poses():
    model, _ = _grid_model()
    sen = model.sensor
    for y in (0, 7, 13):
        np.testing.assert_allclose(model.table[y], sen.likelihood_train(y, sen.poses),
                                   rtol=1e-12)


def test_concentrated_particles_at_distinct_views_prefer_the_informative_action():
    """Two hypotheses that look alike at pan 0 but differ elsewhere: H is lower elsewhere."""
    model, ori = _grid_model(nx=3, ny=1, no=5, j=2)
    # make training images 0..4 (position 0) and 10..14 (position 2) identical except at one
    # orientation; then one action separates the hypotheses and must have the lowest entropy
    sen = model.sensor
    feats = sen.features.copy()
    feats[10:15] = feats[0:5]
    feats[10 + 4] += 50.0
    sen2 = NearestNeighbourSensorModel.fit(feats, sen.poses, 2, pose_sigma=sen.pose_sigma,
                                           periodic=sen.periodic)
    m2 = EntropyModel.build(sen2, model.snap_scale)
    x = np.array([sen.poses[2], sen.poses[12]])  # both looking at ori[2]
    h = entropy_fast(m2, x, np.array([0.5, 0.5]), _pan_shifts(ori, 2))
    assert select_action(h) == 4


def test_zero_weight_particles_are_dropped_and_bad_weights_raise():
    model, ori = _grid_model()
    rng = np.random.default_rng(1)
    x, w = _particles(rng, 6), rng.random(6)
    w0 = w.copy()
    w0[2] = 0.0
    keep = np.arange(6) != 2
    shifts = _pan_shifts(ori, 0)
    np.testing.assert_allclose(entropy_fast(model, x, w0, shifts),
                               entropy_fast(model, x[keep], w[keep], shifts), rtol=1e-12)
    assert np.all(np.isfinite(entropy_fig1_literal(model, x, w0, shifts)))
    for bad, msg in ((np.zeros(6), "zero"), (np.full(6, np.nan), "NaN"), (-w, "negative")):
        with pytest.raises(ValueError, match=msg):
            entropy_fast(model, x, bad, shifts)
        with pytest.raises(ValueError, match=msg):
            entropy_snapped_fast(model, x, bad, shifts)
    with pytest.raises(ValueError, match="no particles"):
        entropy_fast(model, x[:0], w[:0], shifts)


def test_select_action_and_trigger():
    assert select_action([3.0, 1.0, 1.0, 2.0]) == 1  # first minimum, as Fig. 1's strict <
    assert select_action([np.nan, 2.0, 1.5]) == 2
    with pytest.raises(ValueError):
        select_action([np.nan, np.nan])
    x = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 1.0]])
    w = np.array([0.5, 0.5])
    assert particle_spread(x, w) == pytest.approx(1.0)
    assert should_trigger(x, w, 0.5) and not should_trigger(x, w, 1.5)


def test_non_uniform_grid_snap_and_entropy_match_brute_force():
    rng = np.random.default_rng(6)
    pos = np.array([(x, y) for y in (0.0, 0.8) for x in (0.0, 0.5, 1.7)])  # uneven in x
    ori = np.deg2rad([-150.0, -60.0, 10.0, 100.0])
    poses = np.column_stack([np.repeat(pos, len(ori), 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, 3,
                                          pose_sigma=[0.3, 0.3, 0.4],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.6, 0.8, 1.2])
    assert model.is_grid and model._uniform is None
    x = _particles(rng, 400, lo=(-1, -1), hi=(3, 2))
    diff = x[:, None, :] - poses[None]
    diff[..., 2] = wrap_angle(diff[..., 2])
    brute = np.argmin(((diff / model.snap_scale) ** 2).sum(-1), axis=1)
    np.testing.assert_array_equal(model.snap(x), brute)
    w = rng.random(9)
    shifts = _pan_shifts(ori, 1)
    np.testing.assert_allclose(entropy_fast(model, x[:9], w, shifts),
                               entropy_fig1_literal(model, x[:9], w, shifts), rtol=1e-9,
                               atol=1e-9)
