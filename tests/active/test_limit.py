"""Operation counts of the compiled exact H(u) and the arithmetic limit (repro.active.limit):
the counts equal those of a counted evaluation; the limit is counts x seconds per operation."""

import math

import numpy as np
import pytest

from repro.active.entropy import EntropyModel, entropy_fig1_literal, shift_poses
from repro.active.limit import arithmetic_limit, operation_counts, throughput
from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _counted_case(copies=False):
    """A small grid case where every term of Fig. 1 has g > 0 (no 0 log 0 skipped)."""
    rng = np.random.default_rng(7)
    pos = np.array([(0.6 * a, 0.7 * b) for b in range(2) for a in range(3)])
    ori = np.deg2rad(np.linspace(-150, 150, 5))
    poses = np.column_stack([np.repeat(pos, 5, 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, 4,
                                          pose_sigma=[0.35, 0.4, 0.3],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.6, 0.7, ori[1] - ori[0]])
    x = np.column_stack([rng.uniform(0.0, 1.2, 9), rng.uniform(0.0, 0.7, 9),
                         rng.uniform(-np.pi, np.pi, 9)])
    if copies:
        x = x[[0, 0, 1, 2, 2, 2, 3, 4, 4]]
    w = rng.random(9) + 0.1
    shifts = np.zeros((4, 3))
    shifts[:, 2] = ori[:4] - ori[2]
    shifts[3, :2] = [0.6, 0.0]  # a second position shift: two groups of actions
    return model, x, w, shifts


@pytest.mark.parametrize("copies", [False, True])
def test_operation_counts_match_a_counted_evaluation(monkeypatch, copies):
    model, x, w, shifts = _counted_case(copies)
    calls = []
    real_log = math.log
    monkeypatch.setattr(math, "log", lambda v: calls.append(v) or real_log(v))
    entropy_fig1_literal(model, x, w, shifts)
    monkeypatch.undo()
    ops = operation_counts(model, x, w, shifts)
    nq = len(np.unique(x, axis=0))
    # logs: the literal Fig. 1 takes one math.log per (u, y in Y_u, particle) term with g > 0;
    # the kernel one per (u, y, distinct state)
    assert all(v > 0 for v in calls)
    assert ops["logs"] * len(x) == len(calls) * nq
    # rows and multiply-adds counted by brute force from the definitions
    sen = model.sensor
    ys = [set(model.snap(shift_poses(x, s[None], sen.periodic)[0]).tolist()) for s in shifts]
    rows = sum(len(y) for y in ys)
    n_ori = len(model.grid_orientations)
    s_y = [len({int(nb) % n_ori for nb in sen.train_neighbours[y]}) for y in range(sen.n_train)]
    groups = {}
    for u, s in enumerate(shifts):
        groups.setdefault(tuple(s[:2]), set()).update(ys[u])
    fma = (sum(s_y[y] for yu in ys for y in yu)
           + sum(len(g) for g in groups.values()) * sen.n_neighbours) * nq
    n_off = len({round(float(v), 9) for v in
                 np.mod(shifts[:, 2, None] - model.grid_orientations[None, :], 2 * np.pi).ravel()})
    assert ops == {"particles": len(x), "states": nq, "rows": rows, "logs": rows * nq,
                   "fma": fma, "exps": (len(groups) * len(model.grid_positions) + n_off) * nq}


def test_arithmetic_limit_is_counts_times_seconds():
    ops = {"logs": 10, "exps": 2, "fma": 100}
    per = {"log": 2.0, "exp": 7.0, "fma": 0.5, "fma_peak": 0.25}
    assert arithmetic_limit(ops, per) == 10 * 2.0 + 2 * 7.0 + 100 * 0.25
    assert arithmetic_limit(ops, per, fma="fma") == 10 * 2.0 + 2 * 7.0 + 100 * 0.5


def test_throughput_measures_every_operation():
    t = throughput(n=64, repeats=20, rounds=1)
    assert set(t) == {"log", "exp", "fma", "fma_peak"}
    assert all(0 < v < 1e-6 for v in t.values())


def test_operation_counts_need_a_grid():
    model, x, w, shifts = _counted_case()
    with pytest.raises(ValueError, match="product-grid"):
        operation_counts(model, x[:, :2], w, shifts[:, :2])
