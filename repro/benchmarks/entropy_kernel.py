"""Benchmark P-C2 (exact): the compiled H(u) kernel against the vectorised numpy evaluation
and the literal Fig. 1 (Porta et al. 2003, sec. V), in one run, and the arithmetic limit.

Same inputs as :mod:`repro.benchmarks.entropy` (22 pan actions, 352 training points on the
paper's 2 x 8 x 22 grid, J = 10, particles uniform over the configuration space).

Arithmetic limit: :func:`repro.active.entropy_kernel.operation_counts` counts the logarithms
and multiply-adds the kernel must do; :func:`~repro.active.entropy_kernel.throughput` measures
this machine's time per operation for them (in cache, same run); their product is the time
below which the kernel cannot go without doing less work.  The ratio of that row is
kernel time / limit: how far the kernel is from it.  Everything is measured twice: in wall
time and in process CPU time (all threads; numpy's BLAS may use two), which the load of a
shared machine inflates much less.
"""

from __future__ import annotations

import time

import numpy as np

from repro.active.entropy import entropy_fast, entropy_fig1_literal, select_action
from repro.active.entropy_kernel import (
    arithmetic_limit,
    evaluate,
    operation_counts,
    throughput,
)
from repro.bench import BenchRow, per_call
from repro.benchmarks.entropy import paper_problem

# issue 15's targets for the exact H(u) of all 22 pans: seconds per evaluation by particle count
TARGETS = {150: 1e-3, 5000: 50e-3}


def limit_curve(sizes=(50, 150, 500, 1500, 5000), repeats: int = 3,
                clock=time.process_time) -> dict:
    """Kernel time against the arithmetic limit over particle counts, in one run (P-C2).

    For each particle count I in ``sizes``: the operation counts of one exact H(u) evaluation
    of the 22 pans (:func:`~repro.active.entropy_kernel.operation_counts`, uniform particles
    as in :func:`~repro.benchmarks.entropy.paper_problem`), this machine's seconds per
    operation (:func:`~repro.active.entropy_kernel.throughput`, measured once, same clock),
    their product (the limit) and the kernel's best time over ``repeats`` (each at least
    0.05 s of calls).  ``clock`` defaults to the process's CPU time, which other load on a
    shared machine inflates much less than wall time.

    Returns
    -------
    dict with ``sizes``, ``per_op`` (seconds per log, fma, exp, numpy_log), ``ops`` (a list of
    count dicts, deterministic), ``limit_s`` and ``kernel_s`` (lists, machine-dependent).
    """
    per_op = throughput(clock=clock)
    out = {"sizes": list(sizes), "per_op": per_op, "ops": [], "limit_s": [], "kernel_s": []}
    for n in sizes:
        prob = paper_problem(int(n), seed=1)
        evaluate(*prob)  # compile or load the cached kernel
        ops = operation_counts(*prob)
        out["ops"].append(ops)
        out["limit_s"].append(arithmetic_limit(ops, per_op))
        out["kernel_s"].append(min(per_call(lambda p=prob: evaluate(*p), min_time=0.05,
                                            repeats=1, clock=clock) for _ in range(repeats)))
    return out


def run(quick: bool = False) -> list[BenchRow]:
    """Kernel and numpy exact H(u) at 150 and 5000 particles; literal at 150; limits."""
    rows = []
    rep = 3 if quick else 7
    small = paper_problem(150)
    evaluate(*small)  # compile or load the cached kernel
    t0 = time.perf_counter()
    h_lit = entropy_fig1_literal(*small)
    t_lit = time.perf_counter() - t0
    h_k = evaluate(*small)
    same = bool(np.allclose(h_k, h_lit, rtol=1e-9, atol=1e-9)
                and select_action(h_k) == select_action(h_lit))
    lit = "literal Fig. 1, 150 particles"
    big = paper_problem(5000, seed=1)
    for clock, tag in ((time.perf_counter, ""), (time.process_time, " (CPU time)")):
        thr = throughput(clock=clock)
        for n, target, prob in ((150, TARGETS[150], small), (5000, TARGETS[5000], big)):
            t_k = min(per_call(lambda p=prob: evaluate(*p), min_time=0.1, repeats=1,
                               clock=clock) for _ in range(rep))
            t_np = min(per_call(lambda p=prob: entropy_fast(*p), min_time=0.1, repeats=1,
                                clock=clock) for _ in range(rep))
            ops = operation_counts(*prob)
            limit = arithmetic_limit(ops, thr)
            name = f"H(u) exact, compiled kernel, 22 actions, {n} particles{tag}"
            diff = np.abs(evaluate(*prob) - entropy_fast(*prob)).max()
            note = (f"same H and choice as literal: {same}" if n == 150 else
                    f"max |H - numpy exact| = {diff:.1e}")
            rows.append(BenchRow(name, t_k,
                                 f"H(u) exact, numpy (entropy_fast), {n} particles{tag}", t_np,
                                 target_s=target, note=note))
            if n == 150 and not tag:
                rows.append(BenchRow(name, t_k, lit, t_lit, target_s=target))
            # the name stays the same from run to run (runs are compared by name)
            rows.append(BenchRow(
                f"H(u) arithmetic limit (logs + mult-adds), {n} particles{tag}", limit, name,
                t_k, note=(f"ratio = kernel / limit; {ops['logs']:.3g} logs x "
                           f"{thr['log'] * 1e9:.2f} ns + {ops['fma']:.3g} mult-adds x "
                           f"{thr['fma'] * 1e9:.2f} ns + {ops['exps']:.3g} exps x "
                           f"{thr['exp'] * 1e9:.2f} ns; numpy log "
                           f"{thr['numpy_log'] * 1e9:.2f} ns")))
    return rows
