"""Topological Markov update (Martín et al. eq 4 + eq 9): one predict + update per call.

Targets (DESIGN.md): <= 50 us for 100 states; <= 5 ms for 100,000 states (sparse). Baselines
measured in the same run: a dense matrix-vector product (100 states) and the literal
per-state Python loops of eq 4 and eq 9 (both sizes).
"""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, per_call
from repro.estimation.markov import SensorModel, TopologicalMarkov, build_action_model


def grid_neighbors(rows: int, cols: int) -> np.ndarray:
    """A rows x cols grid of nodes (a large office floor), 4-connected."""
    n = rows * cols
    idx = np.arange(n).reshape(rows, cols)
    nb = -np.ones((n, 4), dtype=int)
    nb[idx[1:, :].ravel(), 0] = idx[:-1, :].ravel()  # north = row - 1
    nb[idx[:-1, :].ravel(), 2] = idx[1:, :].ravel()
    nb[idx[:, :-1].ravel(), 1] = idx[:, 1:].ravel()
    nb[idx[:, 1:].ravel(), 3] = idx[:, :-1].ravel()
    return nb


def make_filter(rows: int, cols: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    T = build_action_model(grid_neighbors(rows, cols))
    n = 4 * rows * cols
    tabs = []
    for m in (9, 9, 9):
        t = rng.random((m, n)) + 0.05
        tabs.append(t / t.sum(axis=0))
    f = TopologicalMarkov(T, SensorModel(tabs))
    bel = rng.random(n)
    return f, bel / bel.sum(), (3, 2, 4)


def literal_step(T_csc, tables, bel, obs):
    """Eq 4 as a per-state sum over predecessors, then eq 9 per state, in plain Python."""
    n = len(bel)
    new = [0.0] * n
    indptr, indices, data = T_csc
    for s in range(n):  # column s: p(. | s)
        b = bel[s]
        for j in range(indptr[s], indptr[s + 1]):
            new[indices[j]] += data[j] * b
    z = 0.0
    for s in range(n):
        p = new[s]
        for c, o in enumerate(obs):
            p *= tables[c][o][s]
        new[s] = p
        z += p
    return [v / z for v in new]


def _lists(T):
    c = T.tocsc()
    return c.indptr.tolist(), c.indices.tolist(), c.data.tolist()


def run() -> list[BenchRow]:
    rows = []
    f, bel, obs = make_filter(5, 5)  # 25 nodes -> 100 states
    T = f.transitions["F"]
    dense = T.toarray()
    t_fast = per_call(lambda: f.step(bel, "F", obs))

    def dense_step():
        b = dense @ bel
        b = b * f.sensor.likelihood(obs)
        return b / b.sum()

    t_dense = per_call(dense_step)
    csc = _lists(T)
    tabs = [t.tolist() for t in f.sensor.tables]
    belist = bel.tolist()
    t_lit = per_call(lambda: literal_step(csc, tabs, belist, obs), repeats=3)
    rows.append(BenchRow("Markov predict+update, 100 states (sparse)", t_fast,
                         "dense numpy matrix", t_dense, target_s=50e-6))
    rows.append(BenchRow("Markov predict+update, 100 states (sparse)", t_fast,
                         "literal per-state Python loops", t_lit, target_s=50e-6))

    f, bel, obs = make_filter(125, 200)  # 25,000 nodes -> 100,000 states
    T = f.transitions["F"]
    t_big = per_call(lambda: f.step(bel, "F", obs), repeats=3)
    csc = _lists(T)
    tabs = [t.tolist() for t in f.sensor.tables]
    belist = bel.tolist()
    t_big_lit = per_call(lambda: literal_step(csc, tabs, belist, obs), repeats=2,
                         min_time=0.0)
    rows.append(BenchRow("Markov predict+update, 100,000 states (sparse)", t_big,
                         "literal per-state Python loops", t_big_lit, target_s=5e-3,
                         note="a dense matrix would need 80 GB"))
    return rows
