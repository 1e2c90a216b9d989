"""Entropy of Fig. 1 (Porta et al. 2003, eq. 4) in nats, on both sides of the sparse / dense
switch of ``entropy_fast`` at sizes where the switch itself picks the path (no tuning knobs),
against the literal Fig. 1 loops and against an independent evaluation written here.

The switch (``repro.active.entropy.entropy_fast``): on a product grid with pure pan shifts the
BLAS path runs when R J > _DENSE_RATIO U N O (R: pairs (u, y in Y_u), J neighbours, U actions,
N training images, O orientations), i.e. when the particles spread over most views; a few
concentrated particles take the sparse path."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import repro.active.entropy as ent
from repro.active.entropy import (
    EntropyModel,
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    entropy_snapped_literal,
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
    """Record which exact path entropy_fast takes."""

    def __init__(self, monkeypatch):
        self.calls = []
        for name in ("_glogg_dense", "_glogg_sparse"):
            orig = getattr(ent, name)

            def wrap(*a, _orig=orig, _name=name, **k):
                self.calls.append(_name)
                return _orig(*a, **k)

            monkeypatch.setattr(ent, name, wrap)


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
    h_fast = entropy_fast(model, x, w, shifts)
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    h_ind = _independent_entropy(model, x, w, shifts)
    np.testing.assert_allclose(h_fast, h_lit, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(h_fast, h_ind, rtol=1e-9, atol=1e-12)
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
    h = entropy_fast(model, x, [1.0], shifts)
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
