"""Topological Markov update (Martín et al. eq 4 + eq 9): one predict + update per call.

Targets (DESIGN.md): <= 50 us for 100 states; <= 5 ms for 100,000 states (sparse). Baselines
timed with it in alternating rounds: the same step with the movement product by the sparse
matrix (100 states; the filter picks the dense product at this size), and the literal
per-state Python loops of eq 4 and eq 9 (both sizes). :func:`crossover` measures the movement
product alone, dense against sparse, over map sizes: where the sparse one becomes faster is
:data:`repro.estimation.markov.DENSE_MAX_STATES`.
"""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, measure, timed_row
from repro.estimation.markov import (
    DENSE_MAX_STATES,
    SensorModel,
    TopologicalMarkov,
    _dense_matvec,
    build_action_model,
)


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


def make_filter(rows: int, cols: int, seed: int = 0, path: str = "auto"):
    rng = np.random.default_rng(seed)
    T = build_action_model(grid_neighbors(rows, cols))
    n = 4 * rows * cols
    tabs = []
    for m in (9, 9, 9):
        t = rng.random((m, n)) + 0.05
        tabs.append(t / t.sum(axis=0))
    f = TopologicalMarkov(T, SensorModel(tabs), path=path)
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


def crossover(grids=((2, 2), (3, 3), (5, 5), (7, 7), (10, 10), (10, 15), (15, 15), (15, 20),
                     (20, 25)), rounds: int = 5) -> dict:
    """Seconds per movement product (the forward action), dense (the filter's
    column-major copy) against sparse (scipy CSR), in alternating rounds, over map sizes
    (4 states per node of a rows x cols grid); ``first_sparse``: the smallest size at which
    the sparse product is the faster one (None if never)."""
    sizes, dense_s, sparse_s = [], [], []
    for r, c in grids:
        f, bel, _ = make_filter(r, c, path="dense")
        t = f.transitions["F"]
        d = f._dense["F"]
        a, b = measure(lambda d=d, b=bel: _dense_matvec(d, b), lambda t=t, b=bel: t @ b,
                       rounds=rounds,
                       min_time=0.02)
        sizes.append(f.n_states)
        dense_s.append(a.cpu)
        sparse_s.append(b.cpu)
    first = next((n for n, d, s in zip(sizes, dense_s, sparse_s, strict=True) if s < d), None)
    return {"sizes": sizes, "dense_s": dense_s, "sparse_s": sparse_s, "first_sparse": first}


def rows(quick: bool = False):
    rounds = 3 if quick else 7
    f, bel, obs = make_filter(5, 5)  # 25 nodes -> 100 states
    fs = TopologicalMarkov(f.transitions, f.sensor, path="sparse")
    same = bool(np.array_equal(f.step(bel, "F", obs), fs.step(bel, "F", obs)))
    yield timed_row("Markov predict+update, 100 states (dense product)",
                    lambda: f.step(bel, "F", obs), "same step, sparse product",
                    lambda: fs.step(bel, "F", obs), target_s=50e-6, rounds=rounds,
                    note=f"identical beliefs: {same}; the filter's path at 100 states: "
                         f"{f.path} (dense up to {DENSE_MAX_STATES})")
    T = f.transitions["F"]
    csc = _lists(T)
    tabs = [t.tolist() for t in f.sensor.tables]
    belist = bel.tolist()
    yield timed_row("Markov predict+update, 100 states (dense product)",
                    lambda: f.step(bel, "F", obs), "literal per-state Python loops",
                    lambda: literal_step(csc, tabs, belist, obs), target_s=50e-6,
                    rounds=rounds)
    c = crossover(rounds=3 if quick else 5)
    k = c["sizes"].index(100)
    yield BenchRow("Markov movement product, 100 states, dense", c["dense_s"][k],
                   "sparse (scipy CSR), 100 states", c["sparse_s"][k],
                   note=f"sparse faster from {c['first_sparse']} states on (sizes "
                        f"{c['sizes'][0]}-{c['sizes'][-1]}); filter: dense up to "
                        f"{DENSE_MAX_STATES}")
    f, bel, obs = make_filter(125, 200)  # 25,000 nodes -> 100,000 states
    T = f.transitions["F"]
    csc = _lists(T)
    tabs = [t.tolist() for t in f.sensor.tables]
    belist = bel.tolist()
    yield timed_row("Markov predict+update, 100,000 states (sparse)",
                    lambda: f.step(bel, "F", obs), "literal per-state Python loops",
                    lambda: literal_step(csc, tabs, belist, obs), target_s=5e-3,
                    rounds=rounds, baseline_rounds=2, baseline_min_time=0.0,
                    note="a dense matrix would need 80 GB")


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))
