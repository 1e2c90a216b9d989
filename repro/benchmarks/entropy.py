"""Benchmark P-C2: entropy evaluation of all 22 pan actions (Porta et al. 2003, sec. V).

Paper: "the entropy evaluation for all actions takes less than 0.2 seconds in a Pentium IV at
1.8GHz" with 150 particles, N = 352 training images, J = 10.  Measured here in one run:

* the literal Fig. 1 algorithm (Python loops over actions, particles and observations) -- the
  baseline;
* the vectorised exact evaluation (phi at the shifted particles, O(U I^2 J));
* the vectorised O(U I^2) variant (particles snapped to their closest training point);
* both fast variants with 5,000 particles.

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


def _once(fn) -> float:
    """Seconds for one call (for the slow baselines, which take seconds per call)."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def run(quick: bool = False) -> list[BenchRow]:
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
    return [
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
