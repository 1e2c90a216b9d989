"""Entropy of Fig. 1 (Porta et al. 2003, eq. 4) in nats, on both sides of the sparse / dense
switch of the numpy evaluation ``entropy_vectorised`` at sizes where the switch itself picks
the path (no tuning knobs), against the literal Fig. 1 loops, the compiled kernel
(``entropy_fast``) and an independent evaluation written here.

The switch (``repro.active.vectorised``): on a product grid with pure pan shifts the
BLAS path runs when R J > _DENSE_RATIO U N O (R: pairs (u, y in Y_u), J neighbours, U actions,
N training images, O orientations), i.e. when the particles spread over most views; a few
concentrated particles take the sparse path."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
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
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _grid_model(nx=3, ny=2, no=6, j=4, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.array([(0.75 * i, 0.75 * k) for k in range(ny) for i in range(nx)])
    ori = np.linspace(-np.pi, np.pi, no, endpoint=False)
    poses = np.column_stack([np.repeat(pos, no, 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, j,
                                          pose_sigma=[0.375, 0.375, 0.3],
                                          periodic=[False, False, True])
    return EntropyModel.build(sen, [0.75, 0.75, ori[1] - ori[0]]), ori


def _independent_entropy(model, x, w, shifts):
    """-sum_{y in Y_u} sum_i g log(g / p(y|u)), g = pi_i p(y | x_i(u)), natural log, with the
    closest training point found by brute force over the scaled, wrapped distance."""
    sen = model.sensor
    w = np.asarray(w, float) / np.sum(w)
    out = []
    for s in shifts:
        xs = x + s
        xs[:, 2] = (xs[:, 2] + np.pi) % (2 * np.pi) - np.pi
        diff = xs[:, None, :] - sen.poses[None]
        diff[..., 2] = (diff[..., 2] + np.pi) % (2 * np.pi) - np.pi
        k = np.argmin(((diff / model.snap_scale) ** 2).sum(-1), axis=1)
        h = 0.0
        for y in np.unique(k):
            p = w[k == y].sum()
            g = w * sen.likelihood(sen.features[y], xs)
            g = g[g > 0]
            h -= float(np.sum(g * np.log(g / p)))
        out.append(h)
    return np.array(out)


class _Spy:
    """Record which path entropy_vectorised takes."""

    def __init__(self, monkeypatch):
        self.calls = []
        for name in ("_glogg_dense", "_glogg_sparse"):
            orig = getattr(vec, name)

            def wrap(*a, _orig=orig, _name=name, **k):
                self.calls.append(_name)
                return _orig(*a, **k)

            monkeypatch.setattr(vec, name, wrap)


def _case(seed, n_part, spread, now, no=6):
    model, ori = _grid_model(no=no, seed=seed % 5)
    rng = np.random.default_rng(seed)
    if spread:
        x = np.column_stack([rng.uniform(-0.3, 1.8, n_part), rng.uniform(-0.3, 1.05, n_part),
                             rng.uniform(-np.pi, np.pi, n_part)])
    else:  # particles concentrated around one pose
        x = np.array([0.75, 0.0, ori[now % no]]) + rng.normal(scale=0.05, size=(n_part, 3))
    w = rng.random(n_part) + 1e-3
    shifts = np.zeros((no, 3))
    shifts[:, 2] = ori - ori[now % no]
    return model, x, w, shifts


def _check(model, x, w, shifts):
    h_fast = entropy_vectorised(model, x, w, shifts)
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    h_ind = _independent_entropy(model, x, w, shifts)
    np.testing.assert_allclose(h_fast, h_lit, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(h_fast, h_ind, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(entropy_fast(model, x, w, shifts), h_lit, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(entropy_snapped_fast(model, x, w, shifts),
                               entropy_snapped_literal(model, x, w, shifts), rtol=1e-9,
                               atol=1e-12)
    return h_fast


@pytest.mark.parametrize("spread,n_part,path", [(False, 3, "_glogg_sparse"),
                                                (True, 120, "_glogg_dense")])
def test_both_sides_of_the_switch_are_reached_and_agree(monkeypatch, spread, n_part, path):
    model, x, w, shifts = _case(1, n_part, spread, now=2)
    spy = _Spy(monkeypatch)
    _check(model, x, w, shifts)
    assert spy.calls and set(spy.calls) == {path}
    assert ent.fast_path(model, x, w, shifts) == path.removeprefix("_glogg_")


@settings(max_examples=4, deadline=None)
@given(seed=st.integers(0, 2**20), n_part=st.integers(1, 80), spread=st.booleans(),
       now=st.integers(0, 5))
@example(seed=0, n_part=1, spread=False, now=0)  # one particle: sparse, one y per action
@example(seed=3, n_part=4, spread=False, now=3)  # concentrated: sparse
@example(seed=1, n_part=100, spread=True, now=1)  # spread over every view: dense
@example(seed=2, n_part=60, spread=True, now=5)  # near the switch
def test_fast_equals_literal_and_independent_in_every_regime(seed, n_part, spread, now):
    _check(*_case(seed, n_part, spread, now))


def test_entropy_is_in_nats_for_one_particle():
    """One particle: Y_u = {y}, p(y|u) = 1, H(u) = -g ln g with g = p(y | x(u))."""
    model, ori = _grid_model()
    x = np.array([[0.8, 0.1, 0.2]])
    shifts = np.zeros((2, 3))
    shifts[1, 2] = ori[1] - ori[0]
    h = entropy_vectorised(model, x, [1.0], shifts)
    np.testing.assert_allclose(entropy_fast(model, x, [1.0], shifts), h, rtol=1e-12)
    for u in range(2):
        xs = x + shifts[u]
        diff = xs - model.sensor.poses
        diff[:, 2] = (diff[:, 2] + np.pi) % (2 * np.pi) - np.pi
        k = int(np.argmin(((diff / model.snap_scale) ** 2).sum(1)))
        g = float(model.sensor.likelihood(model.sensor.features[k], xs)[0])
        assert h[u] == pytest.approx(-g * math.log(g), rel=1e-12)
    np.testing.assert_allclose(h, entropy_fig1_literal(model, x, [1.0], shifts), rtol=1e-12)


def test_dense_path_with_underflow_uses_0_log_0(monkeypatch):
    """Far particles (phi underflows to 0) on the dense path: the safe recomputation."""
    model, x, w, shifts = _case(4, 120, True, now=0)
    x[:5, 0] += 80.0
    spy = _Spy(monkeypatch)
    h = _check(model, x, w, shifts)
    assert "_glogg_dense" in spy.calls and np.all(np.isfinite(h))


# ------------------------------------------------------------- thresholds and argument checks
def test_trigger_is_strictly_above_the_threshold():
    """End of sec. IV-B: action selection runs when the variance *exceeds* the threshold."""
    x = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 1.0]])
    w = np.array([0.5, 0.5])
    assert ent.particle_spread(x, w) == 1.0  # exactly: mean (1, 0), both 1 m away
    assert not ent.should_trigger(x, w, 1.0)
    assert ent.should_trigger(x, w, np.nextafter(1.0, 0.0))


def test_split_particle_with_one_copy_is_the_identity_and_bad_input_raises():
    x = np.array([[0.0, 1.0, 0.5], [1.0, 2.0, -0.5]])
    w = np.array([0.25, 0.75])
    xd, wd = ent.split_particle(x, w, 1, 1)
    np.testing.assert_array_equal(xd, x)
    np.testing.assert_array_equal(wd, w)
    xd, wd = ent.split_particle(x, w, 1, 3)
    np.testing.assert_array_equal(xd, np.vstack([x, x[1], x[1]]))
    np.testing.assert_allclose(wd, [0.25, 0.25, 0.25, 0.25])
    with pytest.raises(ValueError, match=r"^particles \(I, D\) and weights \(I,\) expected"):
        ent.split_particle(x, w[:1], 0, 2)
    with pytest.raises(ValueError, match=r"^particles \(I, D\) and weights \(I,\) expected"):
        ent.split_particle(x[0], w[:1], 0, 2)
    with pytest.raises(ValueError, match=r"^k must be >= 1 copies, got 0"):
        ent.split_particle(x, w, 0, 0)
    with pytest.raises(ValueError, match=r"^particle index i must be in \[0, 2\), got 2"):
        ent.split_particle(x, w, 2, 2)
    with pytest.raises(ValueError, match=r"^particle index i must be in \[0, 2\), got -1"):
        ent.split_particle(x, w, -1, 2)


def test_duplication_change_with_unnormalised_weights_is_log_k_times_g():
    """H_dup - H = log(k) pi_i sum_{y in Y_u} p(y | x_i(u)) with pi_i = w_i / sum w."""
    model, ori = _grid_model()
    x = np.array([[0.8, 0.1, 0.2], [0.1, 0.7, -1.0], [1.4, 0.2, 2.9]])
    w = np.array([2.0, 1.0, 5.0])  # sum 8: pi = w / 8
    shifts = np.zeros((3, 3))
    shifts[:, 2] = [0.0, ori[1] - ori[0], np.pi - 0.1]  # the last one wraps
    got = ent.duplication_change(model, x, w, shifts, 0, 3)
    for u in range(3):
        xs = x + shifts[u]
        xs[:, 2] = (xs[:, 2] + np.pi) % (2 * np.pi) - np.pi
        ys = set()
        for p in xs:
            diff = p - model.sensor.poses
            diff[:, 2] = (diff[:, 2] + np.pi) % (2 * np.pi) - np.pi
            ys.add(int(np.argmin(((diff / model.snap_scale) ** 2).sum(1))))
        g = sum(float(model.sensor.likelihood(model.sensor.features[y], xs[:1])[0]) for y in ys)
        assert got[u] == pytest.approx(math.log(3) * (2.0 / 8.0) * g, rel=1e-12)
    xd, wd = ent.split_particle(x, w, 0, 3)
    np.testing.assert_allclose(entropy_fig1_literal(model, xd, wd, shifts)
                               - entropy_fig1_literal(model, x, w, shifts), got, rtol=1e-9)
    assert np.all(ent.duplication_change(model, x, w, shifts, 0, 1) == 0.0)


def test_entropy_merged_uses_the_evaluation_it_is_given_and_entropy_fast_by_default():
    model, ori = _grid_model()
    x = np.array([[0.8, 0.1, 0.2], [0.8, 0.1, 0.2], [0.1, 0.7, -1.0]])
    w = np.array([1.0, 1.0, 2.0])
    shifts = np.zeros((2, 3))
    shifts[1, 2] = ori[1] - ori[0]
    seen = []

    def spy(m, xm, wm, s):
        seen.append((xm.copy(), wm.copy()))
        return np.full(len(s), 7.0)

    np.testing.assert_array_equal(ent.entropy_merged(model, x, w, shifts, evaluate=spy), 7.0)
    (xm, wm), = seen
    np.testing.assert_array_equal(xm, x[[0, 2]])
    np.testing.assert_allclose(wm, [0.5, 0.5])
    np.testing.assert_allclose(ent.entropy_merged(model, x, w, shifts),
                               entropy_fast(model, x[[0, 2]], [0.5, 0.5], shifts), rtol=1e-12)


@pytest.mark.parametrize("spread,n_part,path", [(False, 7, "_glogg_sparse"),
                                                (True, 121, "_glogg_dense")])
def test_small_blocks_give_the_same_entropy(monkeypatch, spread, n_part, path):
    """The block sizes only change how the work is cut: with blocks of a few particles or
    rows (sizes that do not divide the counts) both paths still equal Fig. 1."""
    model, x, w, shifts = _case(5, n_part, spread, now=1)
    n, no = model.sensor.n_train, len(model.grid_orientations)
    monkeypatch.setattr(vec, "_BLOCK", 3 * n_part)  # sparse: 16 rows per block at least
    monkeypatch.setattr(vec, "_DENSE_BLOCK", 5 * len(shifts) * n)  # dense: 5 particles
    monkeypatch.setattr(vec, "_V_BLOCK", 11 * no * n + 7)  # dense: V for 11 particles
    spy = _Spy(monkeypatch)
    _check(model, x, w, shifts)
    assert set(spy.calls) == {path}


@pytest.mark.parametrize("translate", [False, True])
def test_anisotropic_pose_sigma_on_a_grid(translate):
    """phi is a product of per-dimension normals: sigma_x != sigma_y must not be mixed up on
    the grid factorisation (position factor of every position shift)."""
    rng = np.random.default_rng(11)
    pos = np.array([(0.5 * i, 0.9 * k) for k in range(2) for i in range(4)])
    ori = np.linspace(-np.pi, np.pi, 5, endpoint=False)
    poses = np.column_stack([np.repeat(pos, 5, 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, 3,
                                          pose_sigma=[0.2, 0.6, 0.35],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.5, 0.9, ori[1] - ori[0]])
    assert model.is_grid
    x = np.column_stack([rng.uniform(-0.2, 1.7, 9), rng.uniform(-0.2, 1.1, 9),
                         rng.uniform(-np.pi, np.pi, 9)])
    w = rng.random(9) + 0.1
    shifts = np.zeros((5, 3))
    shifts[:, 2] = ori - ori[2]
    if translate:
        shifts[:, :2] = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.4], [0.3, 0.0], [-0.2, 0.1]]
    _check(model, x, w, shifts)


def test_grid_plans_are_cached_per_shift_set_and_the_cache_is_bounded():
    model, ori = _grid_model()
    shifts = np.zeros((3, 3))
    shifts[:, 2] = ori[:3]
    plan = vec._grid_plan(model, shifts)
    assert vec._grid_plan(model, shifts.copy()) is plan  # same shifts: the cached plan
    for k in range(70):
        s = shifts.copy()
        s[0, 2] += 1e-3 * (k + 1)
        vec._grid_plan(model, s)
        assert 1 <= len(model._plans) <= 64
    assert vec._grid_plan(model, shifts) is not plan  # evicted when the cache was cleared
