"""Entropy-based action selection (Porta et al. 2003, Fig. 1): every fast evaluation equals
the literal one (entropy_fast: the compiled kernel the experiments use; entropy_vectorised:
the numpy version, on both of its paths)."""

from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import repro.active.entropy as ent
import repro.active.vectorised as vec
from repro.active.entropy import (
    EntropyModel,
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    entropy_snapped_literal,
    entropy_vectorised,
    particle_spread,
    select_action,
    should_trigger,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.geometry import wrap_angle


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
    assert select_action([3.0, 1.0, 1.0, 2.0]) == 1  # lowest index among tied minima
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


# ------------------------------------------------------------- exact fast paths vs literal
@contextmanager
def _knobs(**values):
    """Temporarily set tuning constants of repro.active.vectorised (path, block sizes)."""
    old = {k: getattr(vec, k) for k in values}
    try:
        for k, v in values.items():
            setattr(vec, k, v)
        yield
    finally:
        for k, v in old.items():
            setattr(vec, k, v)


def _assert_same_as_literal(model, x, w, shifts):
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    for fn in (entropy_vectorised, entropy_fast):
        h_fast = fn(model, x, w, shifts)
        np.testing.assert_allclose(h_fast, h_lit, rtol=1e-9, atol=1e-9)
        # the choice rule treats actions within 1e-9 of the minimum as tied: the same choice
        assert select_action(h_fast) == select_action(h_lit)


@pytest.mark.parametrize("path", ["sparse", "dense"])
@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**31), nx=st.integers(1, 4), ny=st.integers(1, 3),
       no=st.integers(2, 9), j=st.integers(1, 6), n_part=st.integers(1, 30),
       full=st.booleans(), block=st.sampled_from([1, 64, 1 << 16]))
def test_fast_equals_literal_over_random_sizes(path, seed, nx, ny, no, j, n_part, full, block):
    """Both numpy paths (sparse, BLAS) and the kernel on random grid sizes, J, particle
    counts, blocks."""
    j = min(j, nx * ny * no)
    model, ori = _grid_model(nx=nx, ny=ny, no=no, j=j, seed=seed % 11, full_circle=full)
    rng = np.random.default_rng(seed)
    x = _particles(rng, n_part, lo=(-0.5, -0.5), hi=(0.75 * nx, 0.75 * ny))
    w = rng.random(n_part) + 1e-3
    now = int(rng.integers(no))
    shifts = _pan_shifts(ori, now)
    if rng.random() < 0.3:  # a subset of the pans, in random order
        shifts = shifts[rng.permutation(no)[: int(rng.integers(1, no + 1))]]
    ratio = 0.0 if path == "dense" else np.inf
    with _knobs(_DENSE_RATIO=ratio, _BLOCK=block, _DENSE_BLOCK=block, _V_BLOCK=block):
        _assert_same_as_literal(model, x, w, shifts)


def test_fast_equals_literal_on_grid_with_translations_and_underflow():
    """Grid model, shifts that also move the position (several position factors), and poses
    so far away that phi underflows to 0 (0 log 0 = 0 in every path)."""
    model, ori = _grid_model(nx=3, ny=2, no=5, j=3, seed=2)
    rng = np.random.default_rng(3)
    x = _particles(rng, 10)
    x[:3, 0] += 60.0  # phi = exp(-0.5 (60 / 0.375)^2) = 0 for these particles
    w = rng.random(10)
    shifts = rng.normal(scale=0.3, size=(4, 3))
    _assert_same_as_literal(model, x, w, shifts)
    pan = _pan_shifts(ori, 1)
    for ratio in (0.0, np.inf):
        with _knobs(_DENSE_RATIO=ratio, _BLOCK=8, _DENSE_BLOCK=8):
            _assert_same_as_literal(model, x, w, pan)
            _assert_same_as_literal(model, x, w, pan)  # cached plan gives the same numbers


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(3, 30), j=st.integers(1, 4),
       n_part=st.integers(1, 20), n_act=st.integers(1, 5))
def test_fast_equals_literal_without_grid_over_random_sizes(seed, n, j, n_part, n_act):
    model = _random_model(n=n, j=min(j, n), seed=seed % 13)
    assert not model.is_grid
    rng = np.random.default_rng(seed)
    x, w = _particles(rng, n_part), rng.random(n_part) + 1e-3
    _assert_same_as_literal(model, x, w, rng.normal(scale=0.4, size=(n_act, 3)))


# ------------------------------------------------------------- scalar literal, duplicates
def test_scalar_literal_and_table_snapped_equal_the_vector_literal():
    model, ori = _grid_model(nx=3, ny=2, no=5, j=4, seed=3)
    rng = np.random.default_rng(8)
    x, w = _particles(rng, 9), rng.random(9)
    shifts = _pan_shifts(ori, 2)
    np.testing.assert_allclose(entropy_fig1_literal(model, x, w, shifts, scalar=True),
                               entropy_fig1_literal(model, x, w, shifts), rtol=1e-12,
                               atol=1e-12)
    # the snapped literal looks eq. (5) up in the table: the same as phi at the snapped pose
    sen = model.sensor
    k = model.snap(x)
    np.testing.assert_allclose(model.table[:, k],
                               np.array([sen.likelihood_train(y, sen.poses[k])
                                         for y in range(sen.n_train)]), rtol=1e-12)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(2, 15), k=st.integers(2, 6))
def test_duplicating_a_particle_changes_fig1_by_log_k_times_its_g(seed, n_part, k):
    """The issue's finding: the same belief, k copies of one particle, H(u) + log k sum_y g."""
    model, ori = _grid_model(seed=seed % 5)
    rng = np.random.default_rng(seed)
    x, w = _particles(rng, n_part), rng.random(n_part) + 1e-3
    w /= w.sum()
    shifts = _pan_shifts(ori, int(rng.integers(len(ori))))
    i = int(rng.integers(n_part))
    xd, wd = ent.split_particle(x, w, i, k)
    assert len(xd) == n_part + k - 1 and wd.sum() == pytest.approx(w.sum())
    h, h_dup = entropy_fig1_literal(model, x, w, shifts), entropy_fig1_literal(model, xd, wd,
                                                                                shifts)
    pred = ent.duplication_change(model, x, w, shifts, i, k)
    np.testing.assert_allclose(h_dup - h, pred, rtol=1e-9, atol=1e-12)
    assert np.all(pred > 0)  # some g > 0 for every action here (phi never underflows)
    np.testing.assert_allclose(entropy_fast(model, xd, wd, shifts), h_dup, rtol=1e-9,
                               atol=1e-9)
    # merged: equal to the literal without duplicates, and invariant to the duplication
    for fn in (entropy_fig1_literal, entropy_fast):
        np.testing.assert_allclose(ent.entropy_merged(model, x, w, shifts, fn), h, rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(ent.entropy_merged(model, xd, wd, shifts, fn), h,
                                   rtol=1e-9, atol=1e-12)


def test_merge_identical_sums_weights_in_first_occurrence_order():
    x = np.array([[1.0, 0, 0], [0, 0, 0], [1.0, 0, 0], [2.0, 0, 0], [0, 0, 0]])
    w = np.array([1.0, 2.0, 3.0, 0.0, 4.0])
    xm, wm = ent.merge_identical(x, w)
    np.testing.assert_array_equal(xm, [[1.0, 0, 0], [0, 0, 0]])  # zero weight dropped
    np.testing.assert_allclose(wm, [0.4, 0.6])
    xu = np.array([[0.0, 1, 2], [3, 4, 5]])
    xm, wm = ent.merge_identical(xu, [1.0, 3.0])
    np.testing.assert_array_equal(xm, xu)
    np.testing.assert_allclose(wm, [0.25, 0.75])
    # equal weights after resampling: copies count as multiplicities
    model, ori = _grid_model()
    xr = np.repeat(_particles(np.random.default_rng(2), 4), [3, 1, 2, 1], axis=0)
    shifts = _pan_shifts(ori, 1)
    np.testing.assert_allclose(
        ent.entropy_merged(model, xr, np.ones(7), shifts, entropy_fig1_literal),
        entropy_fig1_literal(model, xr[[0, 3, 4, 6]], np.array([3, 1, 2, 1]) / 7, shifts),
        rtol=1e-12)


def test_duplication_change_refuses_bad_arguments():
    model, ori = _grid_model()
    x, w = _particles(np.random.default_rng(0), 3), np.array([0.5, 0.0, 0.5])
    s = _pan_shifts(ori, 0)
    for i, k, msg in ((3, 2, "index i"), (0, 0, "k must"), (1, 2, "zero weight")):
        with pytest.raises(ValueError, match=msg):
            ent.duplication_change(model, x, w, s, i, k)
        if msg != "zero weight":
            with pytest.raises(ValueError, match=msg):
                ent.split_particle(x, w, i, k)
    np.testing.assert_array_equal(ent.duplication_change(model, x, w, s, 0, 1), 0.0)


def test_growth_problem_is_the_worst_case_of_fig1_and_exponent_fit():
    from repro.benchmarks.entropy import _exponent, growth_problem

    for n_part, j in ((5, 3), (40, 8)):
        model, x, w, shifts = growth_problem(n_part, j, n_actions=3)
        assert model.sensor.n_neighbours == j and w.sum() == pytest.approx(1.0)
        xs = ent.shift_poses(x, shifts, model.sensor.periodic)
        for u in range(len(shifts)):  # every shifted particle proposes its own view
            assert len(np.unique(model.snap(xs[u]))) == n_part
    with pytest.raises(ValueError, match="n_particles"):
        growth_problem(1000, 4)
    sizes = np.array([8.0, 16, 32])
    assert _exponent(sizes, 3e-4 * sizes**2) == pytest.approx(2.0)
    assert _exponent(sizes, 5e-3 + 0 * sizes) == pytest.approx(0.0, abs=1e-12)


def test_median_round_slope_ignores_slow_rounds_that_per_size_minima_mix():
    from repro.benchmarks.entropy import _exponent, _median_slope, growth

    sizes = np.array([32.0, 64, 128])
    base = 1e-3 * sizes**2  # exponent 2
    # three rounds, each at its own speed (the machine's load), one with a burst on one size
    seconds = np.column_stack([base * 1.0, base * 1.4, base * 0.8])
    seconds[0, 2] *= 3.0
    assert _median_slope(sizes, seconds) == pytest.approx(2.0)
    # the fastest of each size comes from different rounds here and bends the slope
    assert abs(_exponent(sizes, seconds.min(axis=1)) - 2.0) > 0.05
    g = growth(sizes_i=(4, 8), sizes_j=(2, 4), i_fixed=4, j_fixed=2, rounds=3)
    assert set(g) >= {"exponent_I_literal", "exponent_J_snapped", "seconds_I_literal"}
    assert len(g["seconds_J_snapped"]) == 2 and min(g["seconds_I_literal"]) > 0
    with pytest.raises(ValueError, match="rounds"):
        growth(rounds=0)
