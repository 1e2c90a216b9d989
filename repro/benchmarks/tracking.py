"""Benchmarks of the Kluge 2002 tracker (T-C2).

- one full cycle: segment a 361-beam scan with 20 objects and associate them with the previous
  scan's objects (paper: about 50 ms on a Pentium II 333 MHz; target <= 1 ms);
- association of 500 objects (target <= 20 ms);
- the same gated bipartite network solved by ``networkx.max_flow_min_cost`` (baseline, same
  run, identical assignments checked here).
"""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, per_call, timed_row
from repro.tracking.association import flow_assign, flow_assign_networkx
from repro.tracking.segmentation import segment_scan

__all__ = ["run", "synthetic_scan", "crowd_pair", "cost_growth", "growth_exponent"]


def synthetic_scan(n_objects: int = 20, seed: int = 0, n_beams: int = 361, max_range=10.0):
    """A 180 deg scan of ``n_objects`` person-sized discs in front of a wall (exact ranges)."""
    rng = np.random.default_rng(seed)
    ang = np.linspace(-np.pi / 2, np.pi / 2, n_beams)
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    r = np.full(n_beams, max_range)
    with np.errstate(divide="ignore"):
        r = np.minimum(r, np.where(d[:, 0] > 1e-9, 8.0 / d[:, 0], np.inf))  # wall x = 8
    # disc bearings spread over the field of view so that they do not all overlap
    bear = np.sort(rng.uniform(-1.45, 1.45, n_objects))
    dist = rng.uniform(1.5, 7.0, n_objects)
    c = np.column_stack([dist * np.cos(bear), dist * np.sin(bear)])
    for cx, cy in c:
        b = d @ np.array([cx, cy])
        disc = b * b - (cx * cx + cy * cy - 0.25**2)
        t = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        r = np.minimum(r, np.where(t > 0, t, np.inf))
    return np.minimum(r, max_range), ang


def crowd_pair(n: int, seed: int = 0, step: float = 0.3, density: float = 0.5):
    """Centres of gravity of ``n`` objects in two successive scans: uniform positions at
    ``density`` objects per m^2, each moved by N(0, step) (m), 5 % vanishing, 5 % new."""
    rng = np.random.default_rng(seed)
    side = np.sqrt(n / density)
    old = rng.uniform(0, side, (n, 2))
    new = old + rng.normal(0, step, old.shape)
    keep = rng.random(n) > 0.05
    extra = rng.uniform(0, side, (n - int(keep.sum()), 2))
    new = np.vstack([new[keep], extra])
    return old, new[rng.permutation(len(new))]


def _cycle(ranges, angles, prev_cog, gate):
    obj = segment_scan(ranges, angles, (0.0, 0.0, 0.0), max_range=10.0)
    return flow_assign(prev_cog, obj.cog, gate)


def cost_growth(sizes=(10, 20, 50, 100, 200, 500, 1000), gate: float = 1.0,
                networkx_up_to: int = 1000, min_time: float = 0.05):
    """Seconds per association for growing object counts at a constant density (crowd_pair):
    the fast flow (as the tracker calls it) and the networkx reference on the literal network,
    in the same run.  Returns a list of dicts (n, flow_s, networkx_s or None, identical or
    None; identical = the two assignments are equal pair for pair)."""
    out = []
    for n in sizes:
        old, new = crowd_pair(n, seed=n)
        t_f = per_call(lambda o=old, w=new: flow_assign(o, w, gate), min_time=min_time,
                       repeats=3)
        row = {"n": int(n), "flow_s": t_f, "networkx_s": None, "identical": None}
        if n <= networkx_up_to:
            t_n = per_call(lambda o=old, w=new: flow_assign_networkx(o, w, gate),
                           min_time=min_time, repeats=3)
            a = flow_assign(old, new, gate)
            b = flow_assign_networkx(old, new, gate)
            row["networkx_s"] = t_n
            row["identical"] = bool(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]))
        out.append(row)
    return out


def growth_exponent(n, seconds) -> float:
    """Slope ``b`` of the least-squares line ``log t = a + b log n`` (cost ~ n^b)."""
    n = np.asarray(n, dtype=float)
    t = np.asarray(seconds, dtype=float)
    if n.shape != t.shape or n.size < 2:
        raise ValueError(f"need >= 2 (n, seconds) pairs of equal length, got {n.size}, {t.size}")
    if np.any(n <= 0) or np.any(t <= 0):
        raise ValueError("object counts and times must be > 0 for a log-log fit")
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def rows(quick: bool = False):
    """The tracking cycle, and the association against networkx (same objects, alternating
    rounds; identical assignments checked)."""
    rounds = 3 if quick else 7
    gate = 1.0
    r0, a0 = synthetic_scan(20, seed=1)
    r1, a1 = synthetic_scan(20, seed=2)
    prev = segment_scan(r0, a0, (0.0, 0.0, 0.0), max_range=10.0).cog
    n_obj = len(segment_scan(r1, a1, (0.0, 0.0, 0.0), max_range=10.0))
    yield timed_row(f"tracking cycle: segment 361 beams ({n_obj} objects) + flow association",
                    lambda: _cycle(r1, a1, prev, gate), target_s=1e-3, rounds=rounds,
                    note="paper ~50 ms on a Pentium II 333 MHz")
    for n, target in ((20, None), (500, 20e-3)):
        old, new = crowd_pair(n, seed=n)
        same = all(np.array_equal(x, y) for x, y in
                   zip(flow_assign(old, new, gate), flow_assign_networkx(old, new, gate),
                       strict=True))
        yield timed_row(f"flow association, {n} objects",
                        lambda o=old, w=new: flow_assign(o, w, gate),
                        "networkx max_flow_min_cost",
                        lambda o=old, w=new: flow_assign_networkx(o, w, gate),
                        target_s=target, rounds=rounds, note=f"identical assignments: {same}")


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))
