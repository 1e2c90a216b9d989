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
    # the walking rows (part 2) are timed by run_wpg; `python -m repro bench` runs both
    return rows if quick else rows + run_wpg(quick)


# --------------------------------------------------------------------------- part 2

def _wpg_case():
    from repro.humanoid.qp import Support, WPGParams
    p = WPGParams()
    com = np.array([[0.01, 0.04], [0.05, -0.02], [0.0, 0.0]])
    sup = Support(foot=np.array([0.0, 0.05]), theta=0.1, side=1, remaining=5,
                  centre=np.array([0.0, 0.05]), half=np.asarray(p.foot_half))
    return p, com, sup


def slsqp_solve(qp):
    """The same QP by scipy's generic SLSQP (the baseline)."""
    from scipy.optimize import minimize
    res = minimize(lambda z: 0.5 * z @ qp.H @ z + qp.g @ z, np.zeros(len(qp.g)),
                   jac=lambda z: qp.H @ z + qp.g, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda z: qp.h - qp.G @ z,
                                 "jac": lambda z: -qp.G}], options={"maxiter": 500})
    return res.x


def run_wpg(quick: bool = False) -> list[BenchRow]:
    """One WPG QP (N = 16, build + DAQP; baseline the same QP by SLSQP) and one full control
    cycle of Algorithm 1 (baseline: the same cycle with RANSAC PnP at every step)."""
    from repro.humanoid.qp import build_qp, plan
    from repro.paths import DATA
    from repro.world import load_world

    p, com, sup = _wpg_case()
    v, th = [0.1, 0.03], [0.2, 0.3, 0.3]

    def slow(fn):
        # SLSQP takes 0.1-3 s per call here: one timed call in quick mode, else 3 repeats
        if quick:
            t0 = time.perf_counter()
            fn()
            return time.perf_counter() - t0
        return per_call(fn, repeats=3, min_time=0.0)

    note = "baseline: one call" if quick else ""
    rows = [BenchRow("WPG QP (eq 10), N = 16, build + DAQP", per_call(
        lambda: plan(p, com, sup, v, th)), "same QP by scipy SLSQP",
        slow(lambda: slsqp_solve(build_qp(p, com, sup, v, th))), target_s=1e-3, note=note)]
    world = load_world(DATA / "worlds" / "humanoid_room.json")
    pts = np.vstack([world.map_points, map_points(200, seed=1)])
    cycle, cycle_ransac = control_cycles(world, pts)
    rows.append(BenchRow(f"control cycle (PnP, directions, 3 views, QP), {len(pts)} points",
                         per_call(cycle, repeats=3), "same cycle, RANSAC PnP from scratch",
                         per_call(cycle_ransac, repeats=3), target_s=1.5e-3))
    return rows


def walk_poses(n: int = 40) -> list[np.ndarray]:
    """Camera poses one step (5 cm, up to 2.3 deg) apart, walking towards the wall and back."""
    k = np.arange(n)
    y = 2.0 + 0.05 * np.minimum(k, n - k)
    th = np.pi / 2 + 0.04 * np.sin(0.3 * k)
    return [np.array([4.0, yy, tt]) for yy, tt in zip(y, th, strict=True)]


def control_cycles(world, pts):
    """One control cycle of Algorithm 1 as :func:`repro.humanoid.controller.run` does it
    (localization by :class:`~repro.humanoid.localization.Tracker` from the previous pose,
    directions and 3 views, one WPG QP) at successive poses of :func:`walk_poses`, and the
    same cycle with PnP from scratch (RANSAC, :func:`~repro.humanoid.localization.localize`)
    at every step."""
    from repro.humanoid.controller import persistent_heading
    from repro.humanoid.localization import Tracker, localize
    from repro.humanoid.qp import plan

    p, com, sup = _wpg_case()
    v, th = [0.1, 0.03], [0.2, 0.3, 0.3]
    poses = walk_poses()
    tracker = Tracker(world, pts, NAO, np.random.default_rng(0))
    rng = np.random.default_rng(0)
    step = [0, 0]

    def cycle():
        step[0] += 1
        loc = tracker(poses[step[0] % len(poses)])
        heading, _ = persistent_heading(pts, loc.pose, NAO, 1.0)
        plan(p, com, sup, v, th)
        return heading

    def cycle_ransac():
        step[1] += 1
        loc = localize(world, pts, poses[step[1] % len(poses)], NAO, rng)
        heading, _ = persistent_heading(pts, loc.pose, NAO, 1.0)
        plan(p, com, sup, v, th)
        return heading

    return cycle, cycle_ransac
