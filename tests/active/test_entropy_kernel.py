"""Compiled exact H(u) (Porta et al. 2003, Fig. 1): equal to the literal algorithm."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.active.entropy import EntropyModel, entropy_fig1_literal, select_action, shift_poses
from repro.active.entropy_kernel import arithmetic_limit, evaluate, fast_log, operation_counts
from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _model(rng, nx, ny, no, j, grid=True):
    """Training poses on an (nx x ny positions) x (no pans) grid, or scattered (not a grid)."""
    pos = np.array([(0.6 * a, 0.7 * b) for b in range(ny) for a in range(nx)])
    ori = np.deg2rad(np.linspace(-150, 150, no)) if no > 1 else np.zeros(1)
    poses = np.column_stack([np.repeat(pos, no, 0), np.tile(ori, len(pos))])
    if not grid:
        poses = poses + rng.normal(scale=0.05, size=poses.shape)
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses,
                                          min(j, len(poses)),
                                          pose_sigma=[0.35, 0.4, rng.uniform(0.1, 0.4)],
                                          periodic=[False, False, True])
    step = ori[1] - ori[0] if no > 1 else 1.0
    return EntropyModel.build(sen, [0.6, 0.7, step]), ori


def _case(seed, n_part, translate):
    rng = np.random.default_rng(seed)
    nx, ny, no, j = (int(v) for v in rng.integers([1, 1, 2, 1], [5, 3, 9, 8]))
    model, ori = _model(rng, nx, ny, no, j)
    x = np.column_stack([rng.uniform(-0.5, 0.6 * nx, n_part), rng.uniform(-0.5, 0.7 * ny, n_part),
                         rng.uniform(-np.pi, np.pi, n_part)])
    w = rng.random(n_part)
    w[rng.random(n_part) < 0.1] = 0.0  # zero weights are dropped
    w[0] += 1e-3
    shifts = np.zeros((no, 3))
    shifts[:, 2] = ori - ori[int(rng.integers(no))]
    if translate:  # actions that also move the camera (several position shifts)
        shifts[:, :2] = rng.normal(scale=0.4, size=(no, 2)).round(1)
    return model, x, w, shifts


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 300), translate=st.booleans())
def test_kernel_equals_literal_fig1_both_paths(seed, n_part, translate):
    # n_part up to 300 crosses the 256-particle block boundary
    model, x, w, shifts = _case(seed, n_part, translate)
    assert model.is_grid
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    for general in (False, True):
        h = evaluate(model, x, w, shifts, force_general=general)
        np.testing.assert_allclose(h, h_lit, rtol=1e-9, atol=1e-9)
        # the chosen action is the literal argmin, or ties with it to 1e-9 (then either is right)
        assert h_lit[select_action(h)] <= h_lit.min() + 1e-9


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 80))
def test_kernel_equals_literal_without_grid(seed, n_part):
    rng = np.random.default_rng(seed)
    model, _ = _model(rng, 3, 2, 4, 3, grid=False)
    assert not model.is_grid
    x = np.column_stack([rng.uniform(-0.5, 1.8, n_part), rng.uniform(-0.5, 1.4, n_part),
                         rng.uniform(-np.pi, np.pi, n_part)])
    w = rng.random(n_part) + 1e-3
    shifts = rng.normal(scale=0.3, size=(5, 3))
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    h = evaluate(model, x, w, shifts)
    np.testing.assert_allclose(h, h_lit, rtol=1e-9, atol=1e-9)
    assert h_lit[select_action(h)] <= h_lit.min() + 1e-9  # the argmin, up to 1e-9 ties


def test_kernel_keeps_terms_of_far_particles_and_underflow():
    # particles far from every training pose: G underflows to 0 for some (0 log 0 = 0) and is
    # tiny but positive for others; both must match the literal evaluation
    rng = np.random.default_rng(3)
    model, ori = _model(rng, 2, 1, 3, 2)
    x = np.array([[0.0, 0.0, 0.1], [40.0, 0.0, 0.0], [3.0, 0.5, 2.0]])
    w = np.array([0.5, 0.2, 0.3])
    shifts = np.zeros((3, 3))
    shifts[:, 2] = ori
    h = evaluate(model, x, w, shifts)
    assert np.all(np.isfinite(h))
    np.testing.assert_allclose(h, entropy_fig1_literal(model, x, w, shifts), rtol=1e-9,
                               atol=1e-9)


def test_fast_log_matches_numpy():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.lognormal(0, 30, 20000), [2.2250738585072014e-308, 1.0, 2.0,
                                                      np.sqrt(0.5), np.sqrt(2.0), 1.7e308]])
    x = x[(x >= 2.2250738585072014e-308) & np.isfinite(x)]
    got, ref = fast_log(x), np.log(x)
    assert np.all(np.abs(got - ref) <= 4e-16 * np.maximum(np.abs(ref), 1e-300) + 1e-300)
    with pytest.raises(ValueError, match="smallest normal"):
        fast_log(np.array([0.0]))


def test_bad_shapes_are_rejected():
    rng = np.random.default_rng(1)
    model, _ = _model(rng, 2, 1, 3, 2)
    with pytest.raises(ValueError, match="shifts"):
        evaluate(model, np.zeros((2, 3)), np.ones(2), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="weights"):
        evaluate(model, np.zeros((2, 3)), np.ones(3), np.zeros((3, 3)))


def _counted_case():
    """A small grid case where every term of Fig. 1 has g > 0 (no 0 log 0 skipped)."""
    rng = np.random.default_rng(7)
    model, ori = _model(rng, 3, 2, 5, 4)
    x = np.column_stack([rng.uniform(0.0, 1.2, 9), rng.uniform(0.0, 0.7, 9),
                         rng.uniform(-np.pi, np.pi, 9)])
    w = rng.random(9) + 0.1
    shifts = np.zeros((4, 3))
    shifts[:, 2] = ori[:4] - ori[2]
    shifts[3, :2] = [0.6, 0.0]  # a second position shift: two groups of actions
    return model, x, w, shifts


def test_operation_counts_match_a_counted_evaluation(monkeypatch):
    model, x, w, shifts = _counted_case()
    # logs: the literal Fig. 1 takes one math.log per (u, y in Y_u, i) term with g > 0
    calls = []
    real_log = math.log
    monkeypatch.setattr(math, "log", lambda v: calls.append(v) or real_log(v))
    entropy_fig1_literal(model, x, w, shifts)
    monkeypatch.undo()
    assert all(v > 0 for v in calls)
    ops = operation_counts(model, x, w, shifts)
    ni, nu, n = len(x), len(shifts), model.sensor.n_train
    assert ops["logs"] == len(calls)
    # rows and multiply-adds counted by brute force from the definitions
    sen = model.sensor
    ys = [set(model.snap(shift_poses(x, s[None], sen.periodic)[0]).tolist()) for s in shifts]
    rows = sum(len(y) for y in ys)
    n_ori = len(model.grid_orientations)
    m_y = [len({int(nb) % n_ori for nb in sen.train_neighbours[y]}) for y in range(n)]
    groups = {}
    for u, s in enumerate(shifts):
        groups.setdefault(tuple(s[:2]), set()).update(ys[u])
    fma = (sum(m_y[y] for yu in ys for y in yu) + sum(len(g) for g in groups.values())
           * sen.n_neighbours + 2 * rows) * ni
    n_off = len({round(float(v), 9) for v in
                 np.mod(shifts[:, 2, None] - model.grid_orientations[None, :], 2 * np.pi).ravel()})
    assert ops == {"rows": rows, "logs": rows * ni, "logs_other": ni + nu * n, "fma": fma,
                   "exps": (len(groups) * len(model.grid_positions) + n_off) * ni}


def test_arithmetic_limit_is_counts_times_seconds():
    ops = {"logs": 10, "logs_other": 3, "exps": 2, "fma": 100}
    per = {"log": 2.0, "numpy_log": 5.0, "exp": 7.0, "fma": 0.5}
    assert arithmetic_limit(ops, per) == 10 * 2.0 + 3 * 5.0 + 2 * 7.0 + 100 * 0.5
