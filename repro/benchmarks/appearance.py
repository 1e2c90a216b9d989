"""Benchmarks for Kröse et al. (2002): the expected localization error and its gradient.

Targets (issue 11): leave-one-out risk + gradient for N = 400 training images, d = 2048 pixels,
q = 5 features in <= 10 ms, >= 50x faster than a literal double loop over sample pairs;
fitting the supervised projection to convergence in < 30 s on one core.

Everything is timed with BLAS limited to one thread (``threadpoolctl``): the targets are for
one core, and on a shared machine a multi-threaded BLAS on these small matrices only fights
the other processes for the cores.
"""

from __future__ import annotations

import time

import numpy as np
from threadpoolctl import threadpool_limits

from repro.appearance.parzen import sq_dists
from repro.appearance.supervised import (
    fit_supervised,
    loo_risk_and_grad,
    loo_risk_and_grad_literal,
)
from repro.bench import BenchRow, per_call
from repro.experiments.krose import KroseConfig, study

__all__ = ["run", "risk_problem"]


def risk_problem(n: int = 400, d: int = 2048, q: int = 5, seed: int = 0):
    """Centred random 'images' (n, d), positions on a 20 m square, an orthonormal W, h."""
    rng = np.random.default_rng(seed)
    z = rng.normal(size=(n, d)) / np.sqrt(d)
    x = rng.uniform(0, 20, (n, 2))
    z[:, :2] += 0.05 * x  # the images carry the position a little
    z -= z.mean(axis=0)
    w = np.linalg.qr(rng.normal(size=(d, q)))[0]
    return z, x, w, 0.05


def _cpu_per_call(fn, n: int = 20) -> float:
    """CPU seconds per call (process time): what one core spends, whatever the machine's load."""
    fn()
    t0 = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t0) / n


def _fit_seconds(q: int = 5) -> tuple[float, object, int, int]:
    """Seconds to fit the supervised projection on the notebook's training set (one fit)."""
    cfg = KroseConfig()
    z, x = study.training_data(cfg)
    pca = study.pca(cfg)
    h = study.best_h(cfg)[q]
    t0 = time.perf_counter()
    fit = fit_supervised(pca, z, x, q, h, n_components=cfg.n_components, maxiter=cfg.maxiter)
    return time.perf_counter() - t0, fit, len(x), cfg.n_components


def run(quick: bool = False) -> list[BenchRow]:
    """Risk + gradient (fast, best of repeats) against the literal loop (timed once).

    ``quick`` shortens the repeats of the fast version (for the notebook).
    """
    with threadpool_limits(1, user_api="blas"):
        return _run(quick)


def _run(quick: bool) -> list[BenchRow]:
    z, x, w, h = risk_problem()
    d2x = sq_dists(x, x)  # constant during a fit, as in fit_supervised
    mt, rep = (0.05, 3) if quick else (0.2, 7)

    def best(fn) -> float:
        # best of ``rep`` repeats (each >= mt seconds): robust to other load on the machine
        return min(per_call(fn, min_time=mt, repeats=1) for _ in range(rep))

    t_fast = best(lambda: loo_risk_and_grad(z, x, w, h, d2x=d2x))
    cpu = _cpu_per_call(lambda: loo_risk_and_grad(z, x, w, h, d2x=d2x), 5 if quick else 20)
    # the literal loop takes seconds at N = 400; quick mode compares at N = 100
    n_lit = 100 if quick else len(z)
    zl, xl = z[:n_lit] - z[:n_lit].mean(axis=0), x[:n_lit]
    r_fast, g_fast = loo_risk_and_grad(zl, xl, w, h)
    t0 = time.perf_counter()
    r_lit, g_lit = loo_risk_and_grad_literal(zl, xl, w, h)
    t_lit = time.perf_counter() - t0
    same = bool(abs(r_fast - r_lit) <= 1e-10 * abs(r_lit)
                and np.allclose(g_fast, g_lit, rtol=1e-8, atol=1e-10 * np.abs(g_lit).max()))
    d2l = sq_dists(xl, xl)
    t_fast_l = t_fast if n_lit == len(z) else best(
        lambda: loo_risk_and_grad(zl, xl, w, h, d2x=d2l))
    t_fit, fit, n, k = _fit_seconds()
    cpu_note = f"CPU time {cpu * 1e3:.1f} ms per call; position distances precomputed"
    base = f"literal double loop over sample pairs, N = {n_lit}"
    if n_lit == len(z):
        rows = [BenchRow("LOO risk + gradient, N = 400, d = 2048, q = 5", t_fast, base, t_lit,
                         target_s=10e-3, note=f"{cpu_note}; same as the literal loop: {same}")]
    else:
        rows = [BenchRow("LOO risk + gradient, N = 400, d = 2048, q = 5", t_fast,
                         target_s=10e-3, note=cpu_note),
                BenchRow(f"LOO risk + gradient, N = {n_lit}, d = 2048, q = 5", t_fast_l, base,
                         t_lit, note=f"same as the literal loop: {same}")]
    rows.append(BenchRow(f"supervised projection fit to convergence (N = {n}, K = {k}, q = 5; "
                         f"{fit.n_iter} iterations)", t_fit, target_s=30.0,
                         note=f"converged: {fit.converged}"))
    return rows
