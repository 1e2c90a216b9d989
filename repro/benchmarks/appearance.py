"""Benchmarks for Kröse et al. (2002): the expected localization error and its gradient.

Targets (issue 11): leave-one-out risk + gradient for N = 400 training images, d = 2048 pixels,
q = 5 features in <= 10 ms, >= 50x faster than a literal double loop over sample pairs;
fitting the supervised projection to convergence in < 30 s on one core.

Everything is timed with BLAS limited to one thread (``threadpoolctl``): the targets are for
one core, and on a shared machine a multi-threaded BLAS on these small matrices only fights
the other processes for the cores. Each row's baseline is timed with it in alternating rounds
(:func:`repro.bench.measure`).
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
from repro.bench import BenchRow, timed_row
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


def _fit_seconds(q: int = 5) -> tuple[float, object, int, int]:
    """CPU seconds of the calling thread to fit the supervised projection on the notebook's
    training set (one fit; BLAS on one thread)."""
    cfg = KroseConfig()
    z, x = study.training_data(cfg)
    pca = study.pca(cfg)
    h = study.best_h(cfg)[q]
    t0 = time.thread_time()
    fit = fit_supervised(pca, z, x, q, h, n_components=cfg.n_components, maxiter=cfg.maxiter)
    return time.thread_time() - t0, fit, len(x), cfg.n_components


def rows(quick: bool = False):
    """Risk + gradient against the literal loop (same N, alternating rounds; the literal loop
    takes seconds per call, so it runs once per round in the first rounds), and one fit.

    ``quick`` (the notebook) compares at N = 100 and times the fast version at N = 400 alone.
    """
    with threadpool_limits(1, user_api="blas"):
        yield from _rows(quick)


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))


def _rows(quick: bool):
    z, x, w, h = risk_problem()
    d2x = sq_dists(x, x)  # constant during a fit, as in fit_supervised
    rounds = 3 if quick else 7
    n_lit = 100 if quick else len(z)
    zl, xl = z[:n_lit] - z[:n_lit].mean(axis=0), x[:n_lit]
    r_fast, g_fast = loo_risk_and_grad(zl, xl, w, h)
    r_lit, g_lit = loo_risk_and_grad_literal(zl, xl, w, h)
    same = bool(abs(r_fast - r_lit) <= 1e-10 * abs(r_lit)
                and np.allclose(g_fast, g_lit, rtol=1e-8, atol=1e-10 * np.abs(g_lit).max()))
    d2l = sq_dists(xl, xl)
    base = f"literal double loop over sample pairs, N = {n_lit}"
    note = f"position distances precomputed; same as the literal loop: {same}"
    slow = {"baseline_rounds": 2 if quick else 3, "baseline_min_time": 0.0}
    if n_lit == len(z):
        yield timed_row("LOO risk + gradient, N = 400, d = 2048, q = 5",
                        lambda: loo_risk_and_grad(z, x, w, h, d2x=d2x), base,
                        lambda: loo_risk_and_grad_literal(zl, xl, w, h), target_s=10e-3,
                        note=note, rounds=rounds, **slow)
    else:
        yield timed_row("LOO risk + gradient, N = 400, d = 2048, q = 5",
                        lambda: loo_risk_and_grad(z, x, w, h, d2x=d2x), target_s=10e-3,
                        note="position distances precomputed", rounds=rounds)
        yield timed_row(f"LOO risk + gradient, N = {n_lit}, d = 2048, q = 5",
                        lambda: loo_risk_and_grad(zl, xl, w, h, d2x=d2l), base,
                        lambda: loo_risk_and_grad_literal(zl, xl, w, h), note=note,
                        rounds=rounds, **slow)
    t_fit, fit, n, k = _fit_seconds()
    yield BenchRow(f"supervised projection fit to convergence (N = {n}, K = {k}, q = 5; "
                   f"{fit.n_iter} iterations)", t_fit, target_s=30.0,
                   note=f"converged: {fit.converged}; one fit, CPU time")
