"""Humanoid: promising directions + the evaluation of three synthetic views (Algorithm 1,
lines 5-8) for one camera pose.

Target (DESIGN.md): <= 2 ms with 10,000 map points. Baseline measured in the same run: the
per-point Python version of the same computation (:mod:`repro.humanoid.literal`), which the
tests show equal to the vectorised one. Besides wall time (``repro.bench.per_call``) the
10,000-point case is also timed in process CPU time, which a loaded shared machine inflates
less (time spent waiting for a core is not counted).
"""

from __future__ import annotations

import time

import numpy as np

from repro.bench import BenchRow, per_call
from repro.humanoid.camera import NAO
from repro.humanoid.evaluate import evaluate_pose
from repro.humanoid.literal import evaluate_pose_literal

POSE = np.array([4.0, 2.0, np.pi / 2])


def map_points(n: int, seed: int = 0) -> np.ndarray:
    """``n`` points spread over the room of ``humanoid_room.json`` ahead of the start pose."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, 8, n), rng.uniform(2.5, 6, n), rng.uniform(0, 2, n)])


def cpu_per_call(fn, n: int) -> float:
    """Process CPU seconds per call of ``fn`` over ``n`` calls (after one warm-up call)."""
    fn()
    t0 = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t0) / n


def run(quick: bool = False) -> list[BenchRow]:
    rows = []
    for n in (100, 10_000):
        pts = map_points(n)
        t_fast = per_call(lambda pts=pts: evaluate_pose(pts, POSE, NAO, 1.0))
        t_lit = per_call(lambda pts=pts: evaluate_pose_literal(pts, POSE, NAO, 1.0),
                         repeats=2 if quick or n > 1000 else 3,
                         min_time=0.0 if n > 1000 else 0.2)
        rows.append(BenchRow(f"directions + 3 views, {n:,} map points", t_fast,
                             "per-point Python loops", t_lit,
                             target_s=2e-3 if n == 10_000 else None))
    pts = map_points(10_000)
    rows.append(BenchRow("directions + 3 views, 10,000 map points (CPU time)",
                         cpu_per_call(lambda: evaluate_pose(pts, POSE, NAO, 1.0), 300),
                         "per-point Python loops (CPU time)",
                         cpu_per_call(lambda: evaluate_pose_literal(pts, POSE, NAO, 1.0), 2),
                         target_s=2e-3))
    return rows
