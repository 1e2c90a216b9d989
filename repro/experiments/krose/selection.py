"""Model selection on a held-out part of the training grid (a deciding experiment of K-C1).

``cfg.model_selection = "holdout"``: a seeded random share ``cfg.holdout_fraction`` of the
training positions is held out; the models are fitted on the rest and scored on it with the
held-out risk of sec. 5.1 (the fitted part's Parzen model, the held-out images' features).

1. **h** for every q: the largest width in ``cfg.h_grid`` whose held-out risk of PCA features
   (the PCA of the fitted part) is within ``cfg.h_tolerance`` of the minimum (the default
   rule of :func:`repro.experiments.krose.study.best_h`, on held-out instead of
   leave-one-out risk). PCA and supervised features use it, as in the default.
2. **The number of free directions** q (K - q): one supervised fit on the fitted part for
   every K in ``cfg.selection_components`` (K >= q), at that h.
3. **Early stopping**: the held-out risk after every optimiser iteration of each fit; the
   (K, iteration) with the lowest held-out risk wins (iteration 0 is the PCA start, so the
   selection may also choose PCA itself).
4. The supervised projection is then refitted on the whole grid with that K and that many
   iterations (:func:`refit`); the Parzen model keeps all training positions, as the
   default does.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from repro.appearance.pca import fit_pca
from repro.appearance.risk import heldout_risk
from repro.appearance.supervised import SupervisedProjection, fit_supervised
from repro.experiments.krose.config import KroseConfig

__all__ = ["holdout_split", "heldout_h_scan", "selected_h", "selection", "refit"]


def holdout_split(cfg: KroseConfig) -> tuple[np.ndarray, np.ndarray]:
    """Indices (fitted, held out) of the training positions, seeded by ``cfg.train_seed``."""
    from repro.experiments.krose import study

    n = len(study.training_data(cfg)[1])
    rng = np.random.default_rng([cfg.train_seed, 5])
    held = np.sort(rng.choice(n, size=int(round(cfg.holdout_fraction * n)), replace=False))
    fit = np.setdiff1d(np.arange(n), held)
    return fit, held


@functools.lru_cache(maxsize=2)
def _parts(cfg: KroseConfig):
    from repro.experiments.krose import study

    z, x = study.training_data(cfg)
    fit, held = holdout_split(cfg)
    p = fit_pca(z[fit], cfg.n_components)
    return z[fit], x[fit], z[held], x[held], p


@functools.lru_cache(maxsize=2)
def _heldout_h_scan(cfg: KroseConfig) -> pd.DataFrame:
    zf, xf, zh, xh, p = _parts(cfg)
    yf, yh = p.transform(zf), p.transform(zh)
    rows = [{"q": q, "h": h, "heldout_risk": heldout_risk(yf[:, :q], xf, yh[:, :q], xh, h)}
            for q in range(1, cfg.q_max + 1) for h in cfg.h_grid]
    return pd.DataFrame(rows)


def heldout_h_scan(cfg: KroseConfig) -> pd.DataFrame:
    """Held-out risk (m^2) of PCA features of the fitted part, columns q, h, heldout_risk."""
    from repro.experiments.krose import study

    return _heldout_h_scan(study.model_key(cfg)).copy()


def selected_h(cfg: KroseConfig, tolerance: float | None = None) -> dict[int, float]:
    """q -> h chosen on the held-out risk (step 1 of the module doc)."""
    from repro.experiments.krose import study

    tol = cfg.h_tolerance if tolerance is None else float(tolerance)
    return study.widest_within(heldout_h_scan(cfg), "heldout_risk", tol)


@functools.lru_cache(maxsize=32)
def _selection(cfg: KroseConfig, q: int) -> dict:
    zf, xf, zh, xh, p = _parts(cfg)
    h = selected_h(cfg)[q]
    ykf, ykh = p.transform(zf), p.transform(zh)
    paths = {}
    for k in sorted({int(k) for k in cfg.selection_components if k >= q}):
        def monitor(a, k=k):
            return heldout_risk(ykf[:, :k] @ a, xf, ykh[:, :k] @ a, xh, h)

        fit = fit_supervised(p, zf, xf, q, h, n_components=k, maxiter=cfg.maxiter,
                             monitor=monitor)
        paths[k] = np.asarray(fit.monitored)
    best = min(((float(v.min()), k, int(v.argmin())) for k, v in paths.items()))
    return {"q": q, "h": h, "k": best[1], "n_iter": best[2], "heldout_risk": best[0],
            "heldout_risk_pca": float(paths[best[1]][0]),
            "paths": {k: v.tolist() for k, v in paths.items()}}


def selection(cfg: KroseConfig, q: int) -> dict:
    """The choice for q: ``h``, ``k`` (K), ``n_iter`` (iterations kept), the held-out risk
    of that choice and of PCA (``heldout_risk``, ``heldout_risk_pca``), and the held-out risk
    after every iteration of every fit (``paths``: K -> list)."""
    from repro.experiments.krose import study

    return _selection(study.model_key(cfg), int(q))


def refit(cfg: KroseConfig, q: int) -> SupervisedProjection:
    """The supervised projection for q refitted on the whole grid with the selected K and
    iteration count, at the selected h (step 4)."""
    from repro.experiments.krose import study

    sel = selection(cfg, q)
    z, x = study.training_data(cfg)
    return fit_supervised(study.pca(cfg), z, x, q, sel["h"], n_components=sel["k"],
                          maxiter=sel["n_iter"])
