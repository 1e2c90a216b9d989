"""Humanoid: promising directions + the evaluation of three synthetic views (Algorithm 1,
lines 5-8) for one camera pose; one WPG QP; one full control cycle.

Target (DESIGN.md): <= 2 ms with 10,000 map points. Baseline measured with it, in alternating
rounds (:func:`repro.bench.measure`): the per-point Python version of the same computation
(:mod:`repro.humanoid.literal`), which the tests show equal to the vectorised one. The control
cycle (target 1.5 ms, issue 26) is compared with the same cycle evaluating the views point by
point, and with the same cycle solving PnP from scratch (RANSAC) at every step.
"""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, timed_row
from repro.humanoid.camera import NAO
from repro.humanoid.evaluate import evaluate_pose
from repro.humanoid.literal import evaluate_pose_literal

POSE = np.array([4.0, 2.0, np.pi / 2])


def map_points(n: int, seed: int = 0) -> np.ndarray:
    """``n`` points spread over the room of ``humanoid_room.json`` ahead of the start pose."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, 8, n), rng.uniform(2.5, 6, n), rng.uniform(0, 2, n)])


def rows(quick: bool = False):
    """Part 1 (directions and views), then, unless ``quick``, part 2 (:func:`wpg_rows`)."""
    rounds = 3 if quick else 7
    for n in (100, 10_000):
        pts = map_points(n)
        yield timed_row(f"directions + 3 views, {n:,} map points",
                        lambda pts=pts: evaluate_pose(pts, POSE, NAO, 1.0),
                        "per-point Python loops",
                        lambda pts=pts: evaluate_pose_literal(pts, POSE, NAO, 1.0),
                        target_s=2e-3 if n == 10_000 else None, rounds=rounds,
                        baseline_rounds=2 if n > 1000 else None,
                        baseline_min_time=0.0 if n > 1000 else None)
    if not quick:
        yield from wpg_rows(quick)


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))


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


def wpg_rows(quick: bool = False):
    """One WPG QP (N = 16, build + DAQP; baseline the same QP by SLSQP) and one full control
    cycle of Algorithm 1 (baselines: the same cycle with the per-point evaluation of part 1,
    and with RANSAC PnP at every step)."""
    from repro.humanoid.qp import build_qp, plan
    from repro.paths import DATA
    from repro.world import load_world

    p, com, sup = _wpg_case()
    v, th = [0.1, 0.03], [0.2, 0.3, 0.3]
    rounds = 3 if quick else 7
    # SLSQP takes 0.1-3 s per call here: one call per round, in the first rounds
    yield timed_row("WPG QP (eq 10), N = 16, build + DAQP", lambda: plan(p, com, sup, v, th),
                    "same QP by scipy SLSQP", lambda: slsqp_solve(build_qp(p, com, sup, v, th)),
                    target_s=1e-3, rounds=rounds, baseline_rounds=1 if quick else 3,
                    baseline_min_time=0.0)
    world = load_world(DATA / "worlds" / "humanoid_room.json")
    pts = np.vstack([world.map_points, map_points(200, seed=1)])
    cycle, cycle_literal, cycle_ransac = control_cycles(world, pts)
    name = f"control cycle (PnP, directions, 3 views, QP), {len(pts)} points"
    yield timed_row(name, cycle, "same cycle, per-point Python views", cycle_literal,
                    target_s=1.5e-3, rounds=rounds)
    yield timed_row(name, cycle, "same cycle, RANSAC PnP from scratch", cycle_ransac,
                    target_s=1.5e-3, rounds=rounds)


def run_wpg(quick: bool = False) -> list[BenchRow]:
    return list(wpg_rows(quick))


def walk_poses(n: int = 40) -> list[np.ndarray]:
    """Camera poses one step (5 cm, up to 2.3 deg) apart, walking towards the wall and back."""
    k = np.arange(n)
    y = 2.0 + 0.05 * np.minimum(k, n - k)
    th = np.pi / 2 + 0.04 * np.sin(0.3 * k)
    return [np.array([4.0, yy, tt]) for yy, tt in zip(y, th, strict=True)]


def control_cycles(world, pts):
    """One control cycle of Algorithm 1 as :func:`repro.humanoid.controller.run` does it
    (localization by :class:`~repro.humanoid.localization.Tracker` from the previous pose,
    directions and 3 views, one WPG QP) at successive poses of :func:`walk_poses`; the same
    cycle with the per-point Python evaluation of the views; and the same cycle with PnP from
    scratch (RANSAC, :func:`~repro.humanoid.localization.localize`) at every step."""
    from repro.humanoid.controller import persistent_heading
    from repro.humanoid.localization import Tracker, localize
    from repro.humanoid.qp import plan

    p, com, sup = _wpg_case()
    v, th = [0.1, 0.03], [0.2, 0.3, 0.3]
    poses = walk_poses()
    tracker = Tracker(world, pts, NAO, np.random.default_rng(0))
    tracker_lit = Tracker(world, pts, NAO, np.random.default_rng(0))
    rng = np.random.default_rng(0)
    step = [0, 0, 0]

    def cycle():
        step[0] += 1
        loc = tracker(poses[step[0] % len(poses)])
        heading, _ = persistent_heading(pts, loc.pose, NAO, 1.0)
        plan(p, com, sup, v, th)
        return heading

    def cycle_literal():
        step[1] += 1
        loc = tracker_lit(poses[step[1] % len(poses)])
        ev = evaluate_pose_literal(pts, loc.pose, NAO, 1.0)
        plan(p, com, sup, v, th)
        return ev

    def cycle_ransac():
        step[2] += 1
        loc = localize(world, pts, poses[step[2] % len(poses)], NAO, rng)
        heading, _ = persistent_heading(pts, loc.pose, NAO, 1.0)
        plan(p, com, sup, v, th)
        return heading

    return cycle, cycle_literal, cycle_ransac
