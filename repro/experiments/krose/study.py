"""Kröse et al. (2002) experiments: features, kernel width, supervised projections, risks, Markov.

Everything trained depends only on the training set (deterministic); the seeds vary the test
runs (people, odometry and compass errors, pixel noise).  Fitted models are cached per config.

* :func:`h_scan` - leave-one-out training risk of PCA features for every q and h (K-F3), and
  :func:`best_h` - the width used for q (the scan's minimum; training data only).
* :func:`supervised` - the supervised projection for q at that width (K-F2).
* :func:`risk_trial` - one test run scored by every projection and q (K-F2, K-C1).
* :func:`markov_trial` - grid Markov localization along one test run, PCA vs supervised
  features on the same images and odometry (unknown start).
* :func:`trial` - the CLI entry point (``python -m repro run krose``): :func:`risk_trial`.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from repro.appearance.parzen import GridLikelihood, ParzenModel
from repro.appearance.pca import PCA, fit_pca
from repro.appearance.risk import heldout_risk, loo_risk
from repro.appearance.supervised import SupervisedProjection, fit_supervised
from repro.estimation.grid_markov import GridMarkov
from repro.experiments.krose import scene
from repro.experiments.krose.config import KroseConfig

__all__ = [
    "training_data", "pca", "features", "h_scan", "best_h", "supervised", "test_data",
    "risk_trial", "markov_trial", "trial", "METHODS", "test_h_scan", "change_trial", "CHANGES",
    "over_seeds",
]

METHODS = ("pca", "supervised")


def _model_key(cfg: KroseConfig) -> KroseConfig:
    """Fields the trained models depend on (data + K + h grid + optimiser)."""
    from dataclasses import replace

    return replace(cfg.data_key(), markov_q=1, n_components=cfg.n_components, q_max=cfg.q_max,
                   h_grid=tuple(cfg.h_grid), h_tolerance=cfg.h_tolerance, maxiter=cfg.maxiter)


def training_data(cfg: KroseConfig) -> tuple[np.ndarray, np.ndarray]:
    """Unit-length training images z (N, d) and their positions x (N, 2)."""
    imgs, pos = scene.training_set(cfg)
    return scene.normalise(imgs), pos


@functools.lru_cache(maxsize=2)
def _pca(cfg: KroseConfig) -> PCA:
    z, _ = training_data(cfg)
    return fit_pca(z, cfg.n_components)


def pca(cfg: KroseConfig) -> PCA:
    """PCA by SVD of the training images with K = ``cfg.n_components`` eigenimages."""
    return _pca(_model_key(cfg))


def features(cfg: KroseConfig, method: str, q: int, z: np.ndarray) -> np.ndarray:
    """Features (M, q) of unit-length images ``z`` (M, d): PCA (Y = Z V) or supervised."""
    if method == "pca":
        p = pca(cfg)
        return (np.asarray(z, float) - p.mean) @ p.components[:, :q]
    if method == "supervised":
        return supervised(cfg, q).transform(z)
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")


@functools.lru_cache(maxsize=2)
def _h_scan(cfg: KroseConfig) -> pd.DataFrame:
    z, x = training_data(cfg)
    yk = pca(cfg).transform(z)
    rows = [{"q": q, "h": h, "loo_risk": loo_risk(yk[:, :q], x, h)}
            for q in range(1, cfg.q_max + 1) for h in cfg.h_grid]
    return pd.DataFrame(rows)


def h_scan(cfg: KroseConfig) -> pd.DataFrame:
    """Leave-one-out training risk (m^2) of PCA features, columns q, h, loo_risk (K-F3)."""
    return _h_scan(_model_key(cfg)).copy()


def best_h(cfg: KroseConfig, tolerance: float | None = None) -> dict[int, float]:
    """q -> the kernel width used with q features (training data only).

    The largest width in ``cfg.h_grid`` whose leave-one-out PCA risk is within
    ``tolerance`` (default ``cfg.h_tolerance``) of the scan's minimum; ``tolerance=0`` gives
    the minimum itself.
    """
    tol = cfg.h_tolerance if tolerance is None else float(tolerance)
    out = {}
    for q, d in h_scan(cfg).groupby("q"):
        ok = d["loo_risk"] <= (1.0 + tol) * d["loo_risk"].min()
        out[int(q)] = float(d.loc[ok, "h"].max())
    return out


@functools.lru_cache(maxsize=32)
def _supervised(cfg: KroseConfig, q: int) -> SupervisedProjection:
    z, x = training_data(cfg)
    return fit_supervised(pca(cfg), z, x, q, best_h(cfg)[q], n_components=cfg.n_components,
                          maxiter=cfg.maxiter)


def supervised(cfg: KroseConfig, q: int) -> SupervisedProjection:
    """The supervised projection with q features at the width :func:`best_h` gives q."""
    if not 1 <= q <= cfg.q_max:
        raise ValueError(f"q must be in [1, {cfg.q_max}], got {q}")
    return _supervised(_model_key(cfg), int(q))


def test_data(cfg: KroseConfig, seed: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """Unit-length test images z (T, d), true positions (T, 2), and the whole run dict."""
    run = scene.test_run(cfg, seed)
    return scene.normalise(run["images"]), run["positions"], run


def risk_trial(cfg: KroseConfig, seed: int) -> list[dict]:
    """Test-set expected localization error of one run for every projection and q.

    Rows: q, method, h, test_risk (m^2), train_loo (m^2, leave-one-out), test_rms_m.
    """
    z, x = training_data(cfg)
    zt, xt, _ = test_data(cfg, seed)
    hs = best_h(cfg)
    rows = []
    for q in range(1, cfg.q_max + 1):
        for method in METHODS:
            y, yt = features(cfg, method, q, z), features(cfg, method, q, zt)
            r_test = heldout_risk(y, x, yt, xt, hs[q])
            rows.append({"q": q, "method": method, "h": hs[q], "test_risk": r_test,
                         "train_loo": loo_risk(y, x, hs[q]), "test_rms_m": float(
                             np.sqrt(r_test)), "n_test": len(xt)})
    return rows


CHANGES = (("unchanged", "images_unchanged"), ("+ moved objects", "images_moved"),
           ("+ people", "images_people"), ("+ pixel noise (test images)", "images"))


def change_trial(cfg: KroseConfig, seed: int, qs=(3, 5, 10)) -> list[dict]:
    """Test risk of one run's positions with the changes added one at a time (diagnostic).

    The same off-grid views rendered with nothing changed, then with the moved objects, then
    with the people, then with pixel noise (the real test images); the compass error is in all.
    Rows: change, q, method, test_risk.
    """
    z, x = training_data(cfg)
    run = scene.test_run(cfg, seed)
    hs = best_h(cfg)
    rows = []
    for name, key in CHANGES:
        zt = scene.normalise(run[key])
        for q in qs:
            for method in METHODS:
                r = heldout_risk(features(cfg, method, q, z), x, features(cfg, method, q, zt),
                                 run["positions"], hs[q])
                rows.append({"change": name, "q": q, "method": method, "test_risk": r})
    return rows


def test_h_scan(cfg: KroseConfig, seed: int, qs=(1, 2, 3, 5, 10)) -> pd.DataFrame:
    """Test-set risk of PCA features over ``cfg.h_grid`` for one run (K-F3's test curves)."""
    z, x = training_data(cfg)
    zt, xt, _ = test_data(cfg, seed)
    rows = []
    for q in qs:
        y, yt = features(cfg, "pca", q, z), features(cfg, "pca", q, zt)
        rows += [{"q": q, "h": h, "test_risk": heldout_risk(y, x, yt, xt, h)}
                 for h in cfg.h_grid]
    return pd.DataFrame(rows)


def markov_trial(cfg: KroseConfig, seed: int, keep_beliefs: bool = False) -> list[dict]:
    """Grid Markov localization along test run ``seed`` with PCA and supervised features.

    Unknown start (uniform belief over the free cells); at every image: motion step with the
    reported odometry, observation step with log p(y | x) of the Parzen model (eq 5) with
    q = ``cfg.markov_q`` features and the width of :func:`best_h`.

    Rows: method, step, error_m (posterior mean vs truth), exp_sq_error (m^2), and, with
    ``keep_beliefs``, the belief array.
    """
    q = cfg.markov_q
    h = best_h(cfg)[q]
    z, x = training_data(cfg)
    zt, xt, run = test_data(cfg, seed)
    grid = scene.position_grid(cfg)
    cells = grid.cells
    markov = GridMarkov(grid, cfg.motion_sigma0, cfg.motion_sigma_per_m)
    rows = []
    for method in METHODS:
        model = ParzenModel(x, features(cfg, method, q, z), h)
        lik = GridLikelihood(model, cells)
        yt = features(cfg, method, q, zt)
        bel = markov.uniform()
        for t in range(len(xt)):
            if t > 0:
                bel = markov.predict(bel, run["odometry"][t])
            # cells whose belief has underflowed to exactly 0 stay 0: skip their likelihood
            active = bel[grid.free] > 0.0
            ll = lik(yt[t], active)
            ll[~active] = 0.0
            bel = markov.update(bel, ll)
            est = markov.mean(bel)
            row = {"method": method, "step": t, "error_m": float(np.hypot(*(est - xt[t]))),
                   "exp_sq_error": markov.expected_sq_error(bel, xt[t]),
                   "est_x": float(est[0]), "est_y": float(est[1]),
                   "true_x": float(xt[t, 0]), "true_y": float(xt[t, 1])}
            if keep_beliefs:
                row["belief"] = bel
            rows.append(row)
    return rows


def over_seeds(fn, cfg: KroseConfig, seeds, desc: str | None = None) -> pd.DataFrame:
    """Rows of ``fn(cfg, seed)`` for every seed, serially (the trained models stay cached),
    with a ``seed`` column and a progress bar (:func:`repro.progress.progress`)."""
    from repro.progress import progress

    rows = []
    for s in progress(list(seeds), desc=desc or fn.__name__, leave=False):
        rows += [{"seed": int(s), **r} for r in fn(cfg, int(s))]
    return pd.DataFrame(rows)


def trial(config: KroseConfig, seed: int) -> list[dict]:
    """CLI entry: :func:`risk_trial` for one test-run seed."""
    return risk_trial(config, seed)
