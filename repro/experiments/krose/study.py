"""Kröse et al. (2002) experiments: features, kernel width, supervised projections, risks, Markov.

Everything trained depends only on the training set (deterministic); the seeds vary the test
runs (people, odometry and compass errors, pixel noise).  Fitted models are cached per config.

* :func:`h_scan` - leave-one-out training risk of PCA features for every q and h (K-F3), and
  :func:`best_h` - the width used for q (the scan's minimum; training data only).
* :func:`supervised` - the supervised projection for q at that width (K-F2);
  :func:`compared` - the projection compared with PCA (``cfg.projection``: the supervised one
  or, as a negative control, a random orthonormal one).
* ``cfg.model_selection = "holdout"`` takes h, K and the iteration count from
  :mod:`repro.experiments.krose.selection` instead (a deciding experiment of K-C1).
* :func:`risk_trial` - one test run scored by every projection and q (K-F2, K-C1).
* :func:`markov_trial` - grid Markov localization along one test run, PCA vs supervised
  features on the same images and odometry (unknown start).
* :func:`trial` - the CLI entry point (``python -m repro run krose``): :func:`risk_trial`.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from repro.appearance.parzen import GridLikelihood, ParzenModel, lse, sq_dists
from repro.appearance.pca import PCA, fit_pca
from repro.appearance.risk import expected_losses, heldout_risk, loo_risk
from repro.appearance.supervised import SupervisedProjection, fit_supervised, random_projection
from repro.estimation.grid_markov import GridMarkov
from repro.experiments.krose import scene
from repro.experiments.krose.config import KroseConfig

__all__ = [
    "training_data", "pca", "features", "h_scan", "best_h", "supervised", "test_data",
    "risk_trial", "markov_trial", "trial", "METHODS", "test_h_scan", "change_trial", "CHANGES",
    "methods", "compared", "model_key", "test_h_trial", "random_proj", "noisy_h_scan",
    "noisy_loo_risk", "noisy_images",
]

METHODS = ("pca", "supervised")


def methods(cfg: KroseConfig) -> tuple[str, str]:
    """The two projections a trial compares: PCA and ``cfg.projection``."""
    return ("pca", cfg.projection)


def model_key(cfg: KroseConfig) -> KroseConfig:
    """Fields the trained models depend on (data + K + h grid + optimiser + selection)."""
    from dataclasses import replace

    return replace(cfg.data_key(), markov_q=1, n_components=cfg.n_components, q_max=cfg.q_max,
                   h_grid=tuple(cfg.h_grid), h_tolerance=cfg.h_tolerance, maxiter=cfg.maxiter,
                   projection=cfg.projection, random_seed=cfg.random_seed,
                   observation=cfg.observation, model_selection=cfg.model_selection,
                   holdout_fraction=cfg.holdout_fraction,
                   selection_components=tuple(cfg.selection_components))


_model_key = model_key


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
    """Features (M, q) of unit-length images ``z`` (M, d): PCA (Y = Z V), supervised or random.

    With ``cfg.observation == "none"`` every feature is 0 (the uninformative control)."""
    if method not in ("pca", "supervised", "random"):
        raise ValueError(f"method must be one of ('pca', 'supervised', 'random'), got "
                         f"{method!r}")
    if cfg.observation == "none":
        z = np.asarray(z, float)
        return np.zeros(q) if z.ndim == 1 else np.zeros((z.shape[0], q))
    if method == "pca":
        p = pca(cfg)
        return (np.asarray(z, float) - p.mean) @ p.components[:, :q]
    if method == "supervised":
        return supervised(cfg, q).transform(z)
    return random_proj(cfg, q).transform(z)


@functools.lru_cache(maxsize=4)
def _h_scan(cfg: KroseConfig, grid: tuple) -> pd.DataFrame:
    z, x = training_data(cfg)
    yk = pca(cfg).transform(z)
    if cfg.observation == "none":
        yk = np.zeros_like(yk)
    rows = [{"q": q, "h": h, "loo_risk": loo_risk(yk[:, :q], x, h)}
            for q in range(1, cfg.q_max + 1) for h in grid]
    return pd.DataFrame(rows)


def h_scan(cfg: KroseConfig, grid: tuple | None = None) -> pd.DataFrame:
    """Leave-one-out training risk (m^2) of PCA features, columns q, h, loo_risk, over
    ``grid`` (default ``cfg.h_grid``; K-F3 scans ``cfg.h_scan_grid``)."""
    g = tuple(float(h) for h in (cfg.h_grid if grid is None else grid))
    return _h_scan(_model_key(cfg), g).copy()


def noisy_loo_risk(features, noisy_features, positions, h: float) -> float:
    """Leave-one-out risk (m^2) with noisy held-out images: sample n is scored by its noisy
    image's features against the clean features of the other N - 1 training samples."""
    y, yn = np.asarray(features, float), np.asarray(noisy_features, float)
    a = -sq_dists(yn, y) / (2.0 * h * h)
    np.fill_diagonal(a, -np.inf)
    log_w = a - lse(a, axis=1, keepdims=True)
    return float(expected_losses(log_w, positions, positions, h).mean())


def noisy_images(cfg: KroseConfig) -> np.ndarray:
    """Unit-length images (N, d) at the training positions with the test's compass error and
    pixel noise (the ``"sensor"`` training renders of :func:`scene.training_set`)."""
    from dataclasses import replace

    return training_data(replace(cfg, train_disturbance="sensor"))[0]


@functools.lru_cache(maxsize=2)
def _noisy_h_scan(cfg: KroseConfig, grid: tuple) -> pd.DataFrame:
    z, x = training_data(cfg)
    p = pca(cfg)
    yk, ykn = p.transform(z), p.transform(noisy_images(cfg))
    if cfg.observation == "none":
        yk, ykn = np.zeros_like(yk), np.zeros_like(ykn)
    rows = [{"q": q, "h": h, "noisy_risk": noisy_loo_risk(yk[:, :q], ykn[:, :q], x, h)}
            for q in range(1, cfg.q_max + 1) for h in grid]
    return pd.DataFrame(rows)


def noisy_h_scan(cfg: KroseConfig, grid: tuple | None = None) -> pd.DataFrame:
    """:func:`noisy_loo_risk` of PCA features (columns q, h, noisy_risk) over ``grid``
    (default ``cfg.h_scan_grid``): the K-F3 risk on noisy held-out images."""
    g = tuple(float(h) for h in (cfg.h_scan_grid if grid is None else grid))
    return _noisy_h_scan(_model_key(cfg), g).copy()


def best_h(cfg: KroseConfig, tolerance: float | None = None) -> dict[int, float]:
    """q -> the kernel width used with q features (training data only).

    The largest width in ``cfg.h_grid`` whose leave-one-out PCA risk is within
    ``tolerance`` (default ``cfg.h_tolerance``) of the scan's minimum; ``tolerance=0`` gives
    the minimum itself. With ``cfg.model_selection == "holdout"`` the same rule on the risk of
    the held-out part of the grid (:func:`repro.experiments.krose.selection.selected_h`).
    """
    if cfg.model_selection == "holdout":
        from repro.experiments.krose import selection

        return selection.selected_h(cfg, tolerance)
    return widest_within(h_scan(cfg), "loo_risk",
                         cfg.h_tolerance if tolerance is None else float(tolerance))


def widest_within(scan: pd.DataFrame, column: str, tolerance: float) -> dict[int, float]:
    """q -> the largest h of ``scan`` (columns q, h, ``column``) whose risk is within
    ``tolerance`` (a fraction) of that q's minimum."""
    out = {}
    for q, d in scan.groupby("q"):
        ok = d[column] <= (1.0 + tolerance) * d[column].min()
        out[int(q)] = float(d.loc[ok, "h"].max())
    return out


@functools.lru_cache(maxsize=32)
def _supervised(cfg: KroseConfig, q: int) -> SupervisedProjection:
    if cfg.model_selection == "holdout":
        from repro.experiments.krose import selection

        return selection.refit(cfg, q)
    z, x = training_data(cfg)
    return fit_supervised(pca(cfg), z, x, q, best_h(cfg)[q], n_components=cfg.n_components,
                          maxiter=cfg.maxiter)


def _check_q(cfg: KroseConfig, q: int) -> int:
    if not 1 <= q <= cfg.q_max:
        raise ValueError(f"q must be in [1, {cfg.q_max}], got {q}")
    return int(q)


def supervised(cfg: KroseConfig, q: int) -> SupervisedProjection:
    """The supervised projection with q features at the width :func:`best_h` gives q."""
    return _supervised(_model_key(cfg), _check_q(cfg, q))


@functools.lru_cache(maxsize=32)
def _random(cfg: KroseConfig, q: int) -> SupervisedProjection:
    rng = np.random.default_rng([cfg.random_seed, q])
    return random_projection(pca(cfg), q, cfg.n_components, rng)


def random_proj(cfg: KroseConfig, q: int) -> SupervisedProjection:
    """A random orthonormal projection of q features in the span of the first K principal
    components (seeded by ``cfg.random_seed`` and q): K-C1's negative control."""
    return _random(_model_key(cfg), _check_q(cfg, q))


def compared(cfg: KroseConfig, q: int) -> SupervisedProjection:
    """The projection compared with PCA: :func:`supervised` or :func:`random_proj`
    (``cfg.projection``)."""
    return supervised(cfg, q) if cfg.projection == "supervised" else random_proj(cfg, q)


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
    for q in cfg.q_values:
        for method in methods(cfg):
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
    Rows: change, q, method, test_risk (the q of ``qs`` up to ``cfg.q_max``).
    """
    qs = tuple(q for q in qs if q <= cfg.q_max)
    z, x = training_data(cfg)
    run = scene.test_run(cfg, seed)
    hs = best_h(cfg)
    rows = []
    for name, key in CHANGES:
        zt = scene.normalise(run[key])
        for q in qs:
            for method in methods(cfg):
                r = heldout_risk(features(cfg, method, q, z), x, features(cfg, method, q, zt),
                                 run["positions"], hs[q])
                rows.append({"change": name, "q": q, "method": method, "test_risk": r})
    return rows


def mean_estimate_loss(train_features, train_positions, test_features, test_positions,
                       h: float) -> float:
    """Mean squared error (m^2) of the posterior mean E[x | y] = sum_n w_n(y) x_n as a point
    estimate (the loss of an estimate, not the expected loss under the posterior)."""
    x = np.asarray(train_positions, float)
    log_w = ParzenModel(x, train_features, h).log_posterior_weights(test_features)
    w = np.exp(log_w - log_w.max(axis=1, keepdims=True))
    w /= w.sum(axis=1, keepdims=True)
    return float(((w @ x - np.asarray(test_positions, float)) ** 2).sum(axis=1).mean())


def test_h_scan(cfg: KroseConfig, seed: int, qs=(1, 2, 3, 5, 10), grid: tuple | None = None
                ) -> pd.DataFrame:
    """Test-set risk of PCA features over ``grid`` (default ``cfg.h_grid``) for one run
    (K-F3's test curves): ``test_risk`` (sec. 5.1, reconstructed) and ``test_mean_loss``
    (:func:`mean_estimate_loss`, a deciding experiment of K-F3)."""
    z, x = training_data(cfg)
    zt, xt, _ = test_data(cfg, seed)
    rows = []
    for q in qs:
        y, yt = features(cfg, "pca", q, z), features(cfg, "pca", q, zt)
        rows += [{"q": q, "h": h, "test_risk": heldout_risk(y, x, yt, xt, h),
                  "test_mean_loss": mean_estimate_loss(y, x, yt, xt, h)}
                 for h in (cfg.h_grid if grid is None else grid)]
    return pd.DataFrame(rows)


def test_h_trial(cfg: KroseConfig, seed: int) -> list[dict]:
    """:func:`test_h_scan` of one run for every q over ``cfg.h_scan_grid``, as rows (q, h,
    test_risk), for :func:`run_trials`."""
    return test_h_scan(cfg, seed, qs=cfg.q_values, grid=cfg.h_scan_grid).to_dict("records")


def markov_trial(cfg: KroseConfig, seed: int, keep_beliefs: bool = False) -> list[dict]:
    """Grid Markov localization along test run ``seed`` with PCA and supervised features.

    Unknown start (uniform belief over the free cells); at every image: motion step with the
    reported odometry, observation step with log p(y | x) of the Parzen model (eq 5) with
    q = ``cfg.markov_q`` features and the width of :func:`best_h`. A third filter
    (method ``"none"``) runs on the same odometry with every feature 0, so p(y | x) is flat:
    what the map and the odometry alone achieve.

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
    for method in (*methods(cfg), "none"):
        # no observations ("none", or every feature 0): p(y | x) is the same in every cell, so
        # the observation step leaves the belief as it is (the map and the odometry alone)
        blind = method == "none" or cfg.observation == "none"
        if not blind:
            model = ParzenModel(x, features(cfg, method, q, z), h)
            lik = GridLikelihood(model, cells)
            yt = features(cfg, method, q, zt)
        bel = markov.uniform()
        for t in range(len(xt)):
            if t > 0:
                bel = markov.predict(bel, run["odometry"][t])
            if blind:
                ll = np.zeros(grid.n_free)
            else:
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


def trial(config: KroseConfig, seed: int) -> list[dict]:
    """CLI entry: :func:`risk_trial` for one test-run seed."""
    return risk_trial(config, seed)
