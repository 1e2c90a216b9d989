"""Benchmark P-C2: entropy evaluation of all 22 pan actions (Porta et al. 2003, sec. V).

Paper: "the entropy evaluation for all actions takes less than 0.2 seconds in a Pentium IV at
1.8GHz" with 150 particles, N = 352 training images, J = 10.  Measured here in one run:

* the literal Fig. 1 algorithm (Python loops over actions, particles and observations) -- the
  baseline;
* the vectorised exact evaluation (phi at the shifted particles, O(U I^2 J));
* the vectorised O(U I^2) variant (particles snapped to their closest training point);
* both fast variants with 5,000 particles;
* the growth of the cost of Fig. 1 in I and J (:func:`growth`): the paper's O(U I^2 J) for the
  literal algorithm and O(U I^2), free of J, with x_i(u) snapped to its closest training point.

Inputs: the paper's training geometry (2 x 8 grid, 0.75 m, 22 orientations over [-154, 154]
deg), random 5-D features (timing does not depend on the image content), particles uniform
over the configuration space (the worst case: almost every particle proposes its own view).
"""

from __future__ import annotations

import time

import numpy as np

from repro.active.entropy import (
    EntropyModel,
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    entropy_snapped_literal,
    select_action,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.bench import BenchRow, per_call

N_PAN = 22


def paper_problem(n_particles: int = 150, seed: int = 0):
    """(model, particles, weights, shifts) with the paper's sizes."""
    rng = np.random.default_rng(seed)
    xs = 1.125 + 0.75 * np.arange(8)
    ys = np.array([1.6, 2.35])
    pans = np.deg2rad(np.linspace(-154, 154, N_PAN))
    pos = np.array([(x, y) for y in ys for x in xs])
    poses = np.column_stack([np.repeat(pos, N_PAN, 0), np.tile(pans, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 5)), poses, 10,
                                          pose_sigma=[0.375, 0.375, np.deg2rad(7.33)],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.75, 0.75, pans[1] - pans[0]])
    parts = np.column_stack([rng.uniform(0.75, 6.75, n_particles),
                             rng.uniform(1.225, 2.725, n_particles),
                             rng.uniform(-np.pi, np.pi, n_particles)])
    w = rng.random(n_particles)
    shifts = np.zeros((N_PAN, 3))
    shifts[:, 2] = pans - pans[N_PAN // 2]
    return model, parts, w / w.sum(), shifts


def growth_problem(n_particles: int, n_neighbours: int, n_actions: int = 2, seed: int = 0):
    """(model, particles, weights, shifts) on which Fig. 1 does exactly U I^2 J steps.

    The paper's 2 x 8 positions, 0.75 m apart, with 24 orientations over the full circle (15 deg
    apart), random 5-D features, J neighbours.  The particles sit near distinct training points
    (at most a third of a spacing away) and the actions pan by whole grid steps, so every
    shifted particle proposes its own view: |Y_u| = I, the worst case the paper's bound
    counts.
    """
    rng = np.random.default_rng(seed)
    n_ori = 24
    xs, ys = 0.75 * np.arange(8), 0.75 * np.arange(2)
    ori = np.linspace(-np.pi, np.pi, n_ori, endpoint=False)
    pos = np.array([(x, y) for y in ys for x in xs])
    poses = np.column_stack([np.repeat(pos, n_ori, 0), np.tile(ori, len(pos))])
    if not 1 <= n_particles <= len(poses):
        raise ValueError(f"n_particles must be in [1, {len(poses)}], got {n_particles}")
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 5)), poses,
                                          n_neighbours, pose_sigma=[0.375, 0.375, 0.13],
                                          periodic=[False, False, True])
    step = ori[1] - ori[0]
    model = EntropyModel.build(sen, [0.75, 0.75, step])
    cells = rng.choice(len(poses), size=n_particles, replace=False)
    jitter = rng.uniform(-1 / 3, 1 / 3, size=(n_particles, 3)) * [0.75, 0.75, step]
    parts = poses[cells] + jitter
    w = rng.random(n_particles)
    shifts = np.zeros((n_actions, 3))
    shifts[:, 2] = step * 3 * np.arange(n_actions)
    return model, parts, w / w.sum(), shifts


def _exponent(sizes, seconds) -> float:
    """Slope of log(seconds) against log(size): least squares over the sizes."""
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


def growth(sizes_i=(32, 64, 128), sizes_j=(8, 16, 32, 64), j_fixed: int = 8,
           i_fixed: int = 32, rounds: int = 3) -> dict:
    """Growth exponents of the cost of Fig. 1 in I (particles) and J (neighbours), one run.

    Times the literal algorithm with the J terms evaluated one by one
    (``entropy_fig1_literal(..., scalar=True)``, so that time is proportional to the number of
    steps) and the snapped literal variant (eq. 5 looked up), on :func:`growth_problem` with
    I in ``sizes_i`` (J = ``j_fixed``) and J in ``sizes_j`` (I = ``i_fixed``).  Each size is
    timed once per round, the rounds interleaved, and the fastest round kept; the clock is the
    thread's CPU time, so other processes on a shared machine do not count.  The exponents
    are log-log least-squares slopes.

    Returns
    -------
    dict with ``exponent_{I,J}_{literal,snapped}``, the sizes, and the seconds per size
    (``seconds_{I,J}_{literal,snapped}``: lists, machine-dependent).
    """
    fns = {"literal": lambda *a: entropy_fig1_literal(*a, scalar=True),
           "snapped": entropy_snapped_literal}
    cases = [("I", n, j_fixed) for n in sizes_i] + [("J", j, i_fixed) for j in sizes_j]
    problems = {(i, j): growth_problem(i, j) for _, i, j in
                [(a, b, c) if a == "I" else (a, c, b) for a, b, c in cases]}
    best = {}
    for _ in range(int(rounds)):
        for (i, j), prob in problems.items():
            for name, fn in fns.items():
                t0 = time.thread_time()
                fn(*prob)
                t = time.thread_time() - t0
                best[name, i, j] = min(t, best.get((name, i, j), np.inf))
    out = {"sizes_I": list(sizes_i), "sizes_J": list(sizes_j), "J_fixed": j_fixed,
           "I_fixed": i_fixed}
    for name in fns:
        t_i = [best[name, i, j_fixed] for i in sizes_i]
        t_j = [best[name, i_fixed, j] for j in sizes_j]
        out[f"seconds_I_{name}"], out[f"seconds_J_{name}"] = t_i, t_j
        out[f"exponent_I_{name}"] = _exponent(sizes_i, t_i)
        out[f"exponent_J_{name}"] = _exponent(sizes_j, t_j)
    return out


def _once(fn) -> float:
    """Seconds for one call (for the slow baselines, which take seconds per call)."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def growth_rows(g: dict) -> list[BenchRow]:
    """The last two sizes of each sweep of :func:`growth` as rows: the ratio is the time at
    the larger size over the time at the smaller one (CPU seconds)."""
    i0, i1 = g["sizes_I"][-2:]
    j0, j1 = g["sizes_J"][-2:]
    return [
        BenchRow(f"Fig. 1 literal (scalar), I = {i0}, J = {g['J_fixed']}",
                 g["seconds_I_literal"][-2], f"I = {i1}", g["seconds_I_literal"][-1],
                 note=f"ratio {(i1 / i0) ** 2:.0f} expected (I^2); exponent in I "
                      f"{g['exponent_I_literal']:.2f}"),
        BenchRow(f"Fig. 1 literal (scalar), J = {j0}, I = {g['I_fixed']}",
                 g["seconds_J_literal"][-2], f"J = {j1}", g["seconds_J_literal"][-1],
                 note=f"ratio {j1 / j0:.0f} expected (J); exponent in J "
                      f"{g['exponent_J_literal']:.2f}"),
        BenchRow(f"snapped literal, J = {j0}, I = {g['I_fixed']}", g["seconds_J_snapped"][-2],
                 f"J = {j1}", g["seconds_J_snapped"][-1],
                 note=f"ratio 1 expected (free of J); exponent in J "
                      f"{g['exponent_J_snapped']:.2f}"),
    ]


def run(quick: bool = False, with_growth: bool = True) -> list[BenchRow]:
    """Time per call of each evaluation of all 22 actions; ratios against the literal Fig. 1.

    Fast variants: best of several repeats of :func:`repro.bench.per_call`; the slow ones
    (seconds per call) are timed once (exact with 5000 particles: best of 3 unless ``quick``).
    """
    model, x, w, s = paper_problem(150)
    h_fast = entropy_fast(model, x, w, s)
    t0 = time.perf_counter()
    h_lit = entropy_fig1_literal(model, x, w, s)
    t_lit = time.perf_counter() - t0
    same = bool(np.allclose(h_fast, h_lit, rtol=1e-9, atol=1e-9)
                and select_action(h_fast) == select_action(h_lit))
    mt, rep = (0.05, 5) if quick else (0.2, 7)

    def best(fn) -> float:
        # best of ``rep`` repeats (each >= mt seconds): robust to other load on a shared machine
        return min(per_call(fn, min_time=mt, repeats=1) for _ in range(rep))

    t_fast = best(lambda: entropy_fast(model, x, w, s))
    t_snap = best(lambda: entropy_snapped_fast(model, x, w, s))
    big = paper_problem(5000, seed=1)
    t_snap_big = best(lambda: entropy_snapped_fast(*big))
    entropy_fast(*big)  # warm-up
    t_fast_big = min(_once(lambda: entropy_fast(*big)) for _ in range(1 if quick else 3))
    base = "literal Fig. 1, 150 particles"
    rows = [
        BenchRow(base, t_lit, target_s=0.2,
                 note="paper: < 0.2 s on a Pentium IV 1.8 GHz (different machine and code)"),
        BenchRow("H(u) exact (Fig. 1 vectorised), 22 actions, 150 particles", t_fast, base, t_lit,
                 target_s=1e-3, note=f"same H and choice as literal: {same}"),
        BenchRow("H(u) snapped O(U I^2), 22 actions, 150 particles", t_snap, base, t_lit,
                 target_s=1e-3),
        BenchRow("H(u) snapped O(U I^2), 22 actions, 5000 particles", t_snap_big,
                 "H(u) exact, 5000 particles", t_fast_big, target_s=50e-3),
        BenchRow("H(u) exact (Fig. 1 vectorised), 22 actions, 5000 particles", t_fast_big, base,
                 t_lit, target_s=50e-3),
    ]
    return rows + (growth_rows(growth()) if with_growth else [])
