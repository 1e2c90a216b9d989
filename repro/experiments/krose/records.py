"""The results dict of every item of Kröse, Vlassis and Bunschoten (2002): one function each.

``k_f1`` ... ``k_c1`` have the registry's signature ``(config, n_seeds) -> dict`` and return
exactly what ``results/<ITEM>.json`` records (:mod:`repro.experiments.krose.items`). The test
runs' sweeps that several items read go through :func:`repro.registry.shared`
(:func:`risk_sweep` for K-F2 and K-C1, and so on), so that the notebook, which plots them,
and the second item reuse the first one's trials. Trials run serially in this process with
one BLAS thread (:func:`one_thread`): the trained models stay cached and the numbers do not
depend on the machine's thread count.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd
from scipy.optimize import check_grad

from repro import registry
from repro.appearance.parzen import ParzenModel, sq_dists
from repro.appearance.risk import (
    expected_loss_numerical,
    heldout_risk,
    loo_risk,
    loo_risk_literal,
)
from repro.appearance.supervised import loo_risk_and_grad, loo_risk_and_grad_literal
from repro.experiments.krose import analysis, scene, study
from repro.experiments.krose.config import KroseConfig
from repro.runner import run_trials, trial_seeds

__all__ = ["ROOT_SEED", "one_thread", "risk_sweep", "markov_sweep", "change_sweep",
           "test_h_sweep", "m1_cases", "k_f1", "k_f2", "k_f3", "k_m1", "k_m2", "k_c1",
           "first_seed", "bracket", "f3_scans", "DECIDING", "k_c1_deciding", "fragility"]

ROOT_SEED = 11  # as python -m repro run krose --root-seed 11


def one_thread(fn):
    """Run ``fn`` with one BLAS thread (the notebook's setting), whoever calls it."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1, user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper


def _sweep(trial, cfg: KroseConfig, n_seeds: int, desc: str) -> pd.DataFrame:
    return run_trials(trial, cfg, n_seeds, root_seed=ROOT_SEED, workers=1, desc=desc)


@registry.shared
@one_thread
def risk_sweep(cfg: KroseConfig, n_seeds: int) -> pd.DataFrame:
    """:func:`study.risk_trial` over the test runs (K-F2, K-C1)."""
    return _sweep(study.risk_trial, cfg, n_seeds, "K-F2 test runs")


@registry.shared
@one_thread
def markov_sweep(cfg: KroseConfig, n_seeds: int) -> pd.DataFrame:
    """:func:`study.markov_trial` over the test runs (K-M2)."""
    return _sweep(study.markov_trial, cfg, n_seeds, "K-M2 Markov runs")


@registry.shared
@one_thread
def change_sweep(cfg: KroseConfig, n_seeds: int) -> pd.DataFrame:
    """:func:`study.change_trial` over the test runs (K-C1's diagnostic)."""
    return _sweep(study.change_trial, cfg, n_seeds, "changes one at a time")


@registry.shared
@one_thread
def test_h_sweep(cfg: KroseConfig, n_seeds: int) -> pd.DataFrame:
    """:func:`study.test_h_trial` over the test runs (K-F3's test curves)."""
    return _sweep(study.test_h_trial, cfg, n_seeds, "K-F3 test runs")


def first_seed(n_seeds: int = 1) -> int:
    """The seed of the first test run (the one the notebook shows)."""
    return trial_seeds(max(1, n_seeds), ROOT_SEED)[0]


# ------------------------------------------------------------------------------ items

@one_thread
def k_f1(cfg: KroseConfig, n_seeds: int = 1) -> dict:
    """K-F1: the training set's size, d, and the variance kept by q = 1, 5, 10 components."""
    z, _ = study.training_data(cfg)
    p = study.pca(cfg)
    n_train, d = z.shape
    return {"n_train": int(n_train), "d": int(d),
            "spacing": float(scene.spec(cfg)["meta"]["training_grid"]["spacing"]),
            **{f"var_q{q}": p.variance_kept(q) for q in (1, 5, 10)}}


@registry.shared
@one_thread
def m1_cases(cfg: KroseConfig, n_seeds: int = 1) -> tuple[list, dict]:
    """K-M1's checks on q = 5 PCA features at the width used for q = 5: the (closed form,
    numerical integral) pairs of the expected loss of a few training (leave-one-out) and
    test samples, and the results dict (see :func:`k_m1`)."""
    hs = study.best_h(cfg)
    h = hs[5]
    z, pos = study.training_data(cfg)
    run0 = scene.test_run(cfg, first_seed(n_seeds))
    y5 = study.features(cfg, "pca", 5, z)
    model5 = ParzenModel(pos, y5, h)
    _, per_loo = loo_risk(y5, pos, h, per_sample=True)
    z0 = scene.normalise(run0["images"])
    yt5 = study.features(cfg, "pca", 5, z0)
    _, per_test = heldout_risk(y5, pos, yt5, run0["positions"], h, per_sample=True)
    cases = [(per_loo[n], expected_loss_numerical(model5, y5[n], pos[n], exclude=n, cell=h / 2))
             for n in (0, 60, 120, 180)]
    cases += [(per_test[t], expected_loss_numerical(model5, yt5[t], run0["positions"][t],
                                                    cell=h / 2)) for t in (5, 30, 55)]
    rel_err = max(abs(a - b) / b for a, b in cases)
    lit_diff = abs(loo_risk(y5, pos, h) - loo_risk_literal(y5, pos, h))
    yk = study.pca(cfg).transform(z)
    w0 = np.eye(cfg.n_components)[:, :5]
    d2x = sq_dists(pos, pos)

    def f(v):
        return loo_risk_and_grad(yk, pos, v.reshape(w0.shape), h, d2x=d2x)[0]

    def g(v):
        return loo_risk_and_grad(yk, pos, v.reshape(w0.shape), h, d2x=d2x)[1].ravel()

    v_chk = (w0 + 0.01 * np.random.default_rng(0).normal(size=w0.shape)).ravel()
    grad_err = check_grad(f, g, v_chk, epsilon=1e-8) / np.linalg.norm(g(v_chk))
    # the literal pair loop gives the same gradient (on the first 60 samples, for time)
    yc = yk[:60] - yk[:60].mean(0)
    r_a, g_a = loo_risk_and_grad(yc, pos[:60], w0, h)
    r_b, g_b = loo_risk_and_grad_literal(yc, pos[:60], w0, h)
    lit_grad = float(np.abs(g_a - g_b).max() / np.abs(g_b).max())
    # a training image voting for itself: the full model scored on its own training set
    risk_self = heldout_risk(y5, pos, y5, pos, h)
    m1 = {"max_rel_err_numerical": rel_err, "literal_abs_diff": max(lit_diff, abs(r_a - r_b)),
          "literal_grad_rel_diff": lit_grad, "grad_rel_err": grad_err,
          "risk_with_self": risk_self, "loo_risk_check": float(per_loo.mean())}
    return cases, m1


def k_m1(cfg: KroseConfig, n_seeds: int = 1) -> dict:
    """K-M1: closed-form risk vs numerical integration, vectorised vs literal, gradient vs
    finite differences, and the risk if a sample could vote for itself."""
    return dict(m1_cases(cfg, n_seeds)[1])


def bracket(scan: pd.DataFrame, column: str, margin: float = 0.1) -> dict:
    """For every q of ``scan`` (columns q, h, ``column``): whether the risk's minimum over h
    lies strictly inside the scan with the risk at both ends at least ``margin`` above it.

    Returns ``n_bracket`` (how many q), ``n_interior`` (minimum inside), ``min_end_ratio``
    (over q, the smaller end's risk / the minimum; the rule needs >= 1 + margin),
    ``low_end_ratio`` (the same for the narrow end alone) and ``h_argmin`` (per q)."""
    piv = scan.pivot(index="h", columns="q", values=column).sort_index()
    ends = {q: float(min(piv[q].iloc[0], piv[q].iloc[-1]) / piv[q].min()) for q in piv}
    low = {q: float(piv[q].iloc[0] / piv[q].min()) for q in piv}
    inside = {q: piv[q].idxmin() not in (piv.index[0], piv.index[-1]) for q in piv}
    ok = {q: inside[q] and ends[q] >= 1.0 + margin for q in piv}
    return {"n_bracket": int(sum(ok.values())), "n_interior": int(sum(inside.values())),
            "min_end_ratio": min(ends.values()), "low_end_ratio": min(low.values()),
            "h_argmin": [float(piv[q].idxmin()) for q in piv]}


def f3_scans(cfg: KroseConfig, n_seeds: int) -> dict[str, pd.DataFrame]:
    """K-F3's scans over ``cfg.h_scan_grid`` (curve name -> columns q, h, risk):
    leave-one-out (``loo``), noisy held-out images (``noisy``), test runs (``test``, median),
    and the test runs scored by the squared error of the posterior mean (``test_mean``, a
    deciding experiment: the loss of a point estimate instead of the expected loss)."""
    grid = tuple(cfg.h_scan_grid)
    med = test_h_sweep(cfg, n_seeds).groupby(["q", "h"])[["test_risk", "test_mean_loss"]]
    med = med.median().reset_index()
    return {"loo": study.h_scan(cfg, grid).rename(columns={"loo_risk": "risk"}),
            "noisy": study.noisy_h_scan(cfg, grid).rename(columns={"noisy_risk": "risk"}),
            "test": med[["q", "h", "test_risk"]].rename(columns={"test_risk": "risk"}),
            "test_mean": med[["q", "h", "test_mean_loss"]].rename(
                columns={"test_mean_loss": "risk"})}


@one_thread
def k_f3(cfg: KroseConfig, n_seeds: int) -> dict:
    """K-F3: the risk of PCA features against h over ``cfg.h_scan_grid`` for q = 1 .. q_max,
    on three kinds of held-out data: leave-one-out on the training set (``loo``), the same
    with the held-out image re-rendered with the test's compass error and pixel noise
    (``noisy``) and the test runs (``test``, median over ``n_seeds`` runs); for each,
    :func:`bracket`. Also the widths chosen on ``cfg.h_grid`` (``h_used``, ``h_best``)."""
    grid = tuple(cfg.h_scan_grid)
    best = study.best_h(cfg, tolerance=0.0)
    hs = study.best_h(cfg)
    scans = f3_scans(cfg, n_seeds)
    out = {"h_best_q1": best[1], "h_best_q10": best[max(best)],
           "h_used": [hs[q] for q in sorted(hs)], "h_best": [best[q] for q in sorted(best)],
           "n_q": int(scans["loo"]["q"].nunique()), "h_min": min(grid), "h_max": max(grid),
           "h_grid_min": min(cfg.h_grid), "n_h": len(grid), "n_seeds_f3": int(n_seeds),
           "loo_min_q5": float(study.h_scan(cfg).query("q == 5")["loo_risk"].min())}
    for name, scan in scans.items():
        out.update({f"{k}_{name}": v for k, v in bracket(scan, "risk").items()})
    out["test_h_ratio_q5"] = out["h_argmin_test"][4] / out["h_argmin_loo"][4]
    out["h_best_test_q1"] = out["h_argmin_test"][0]
    out["h_best_test_q10"] = out["h_argmin_test"][-1]
    return out


@one_thread
def k_f2(cfg: KroseConfig, n_seeds: int) -> dict:
    """K-F2: training (leave-one-out) and test (median over runs) risk against q, PCA and the
    supervised projection."""
    cv = analysis.risk_curves(risk_sweep(cfg, n_seeds)).set_index(["q", "method"])
    qs = sorted(cv.index.get_level_values("q").unique())
    gain = [1 - cv.loc[(q, "supervised"), "train_loo"] / cv.loc[(q, "pca"), "train_loo"]
            for q in qs]
    lo, hi = qs[0], qs[-1]  # q = 1 and q = 10 at the default
    q5 = 5 if 5 in qs else qs[len(qs) // 2]
    return {"loo_pca_q1": cv.loc[(lo, "pca"), "train_loo"],
            "loo_pca_q10": cv.loc[(hi, "pca"), "train_loo"],
            "loo_sup_q5": cv.loc[(q5, "supervised"), "train_loo"],
            "test_pca_q1": cv.loc[(lo, "pca"), "test_median"],
            "test_pca_q10": cv.loc[(hi, "pca"), "test_median"],
            "test_sup_q1": cv.loc[(lo, "supervised"), "test_median"],
            "test_sup_q10": cv.loc[(hi, "supervised"), "test_median"],
            "min_rel_gain_loo": min(gain), "max_rel_gain_loo": max(gain),
            "n_seeds_f2": int(n_seeds),
            "n_iter_by_q": [study.supervised(cfg, q).n_iter for q in qs],
            "converged_by_q": [study.supervised(cfg, q).converged for q in qs],
            "loo_sup_by_q": [float(cv.loc[(q, "supervised"), "train_loo"]) for q in qs],
            "loo_pca_by_q": [float(cv.loc[(q, "pca"), "train_loo"]) for q in qs],
            "n_sup_rises": int(sum(cv.loc[(b, "supervised"), "train_loo"]
                                   > cv.loc[(a, "supervised"), "train_loo"]
                                   for a, b in zip(qs, qs[1:], strict=False)))}


@one_thread
def k_m2(cfg: KroseConfig, n_seeds: int) -> dict:
    """K-M2: grid Markov localization along the test runs, PCA vs supervised features."""
    df = markov_sweep(cfg, n_seeds)
    m2 = analysis.markov_summary(df)
    m2.update({"markov_q": cfg.markov_q, "n_steps": int(df["step"].max() + 1),
               "motion_sigma0": cfg.motion_sigma0, "motion_sigma_per_m": cfg.motion_sigma_per_m,
               "n_moved": len(scene.spec(cfg)["meta"]["test_moves"])})
    return m2


@one_thread
def k_c1(cfg: KroseConfig, n_seeds: int) -> dict:
    """K-C1: the supervised projection's test risk against PCA's for every q and run, and at
    the same positions with nothing changed (the diagnostic of the changes one at a time)."""
    c1 = analysis.c1_summary(risk_sweep(cfg, n_seeds))
    tab = analysis.change_table(change_sweep(cfg, n_seeds))
    unch = tab.xs("unchanged", level="change")
    c1["ratio_unchanged_q5"] = float(unch.loc[5, "supervised / PCA"])
    c1["ratio_unchanged_q10"] = float(unch.loc[10, "supervised / PCA"])
    sup = analysis.compared_method(tab.columns.drop("supervised / PCA"))
    for q in tab.index.get_level_values("q").unique():  # the changes in study.CHANGES order
        c1[f"chg_pca_q{q}"] = [float(v) for v in tab.loc[q, "pca"]]
        c1[f"chg_sup_q{q}"] = [float(v) for v in tab.loc[q, sup]]
    return c1


#: K-C1's deciding experiments: the item at another config (prefix -> changes)
DECIDING = {
    "dist": {"train_disturbance": "test"},
    "sel": {"model_selection": "holdout"},
    "both": {"train_disturbance": "test", "model_selection": "holdout"},
}
_C1_KEYS = ("n_q_better", "frac_pairs_better", "risk_sup_q5", "risk_pca_q5",
            "median_rel_change_test", "median_rel_change_train", "rel_change_test_by_q",
            "n_q_better_train")


@one_thread
def fragility(cfg: KroseConfig, n_seeds: int, q: int = 5, n_starts: int = 4,
              scale: float = 1e-9) -> dict:
    """How far the supervised fit's local minimum depends on the last bits: ``n_starts``
    fits for q from the PCA start plus independent N(0, ``scale``^2) perturbations of B
    (seeded), with their leave-one-out training risk and test risk (median over runs)."""
    from repro.appearance.supervised import fit_supervised

    z, x = study.training_data(cfg)
    h = study.best_h(cfg)[q]
    runs = [study.test_data(cfg, s)[:2] for s in trial_seeds(n_seeds, ROOT_SEED)]
    p = study.pca(cfg)
    y_pca = study.features(cfg, "pca", q, z)
    rng = np.random.default_rng([cfg.train_seed, 9])
    loo, test = [], []
    for _ in range(n_starts):
        b0 = np.eye(cfg.n_components)[:, :q] + scale * rng.normal(size=(cfg.n_components, q))
        f = fit_supervised(p, z, x, q, h, n_components=cfg.n_components, maxiter=cfg.maxiter,
                           start=b0)
        y = f.transform(z)
        loo.append(f.risk)
        test.append(float(np.median([heldout_risk(y, x, f.transform(zt), xt, h)
                                     for zt, xt in runs])))
    test_pca = float(np.median([heldout_risk(y_pca, x, study.features(cfg, "pca", q, zt), xt,
                                             h) for zt, xt in runs]))
    return {"frag_q": q, "frag_scale": scale, "frag_n_starts": n_starts, "frag_loo": loo,
            "frag_test": test,
            "frag_test_pca": test_pca, "frag_loo_min": min(loo), "frag_loo_max": max(loo),
            "frag_test_min": min(test), "frag_test_max": max(test)}


@one_thread
def k_c1_deciding(cfg: KroseConfig, n_seeds: int) -> dict:
    """K-C1's deciding experiments: :func:`k_c1`'s comparison (its keys prefixed) with the
    training panoramas rendered with the test's disturbances (``dist_``), with h, K and the
    iteration count chosen on a held-out part of the grid (``sel_``) and with both
    (``both_``); what the selection chose (``sel_k``, ``sel_n_iter``, ``sel_h`` per q, and
    the same for ``both_``); and the fit's dependence on its start (:func:`fragility`)."""
    from dataclasses import replace

    from repro.experiments.krose import selection

    out = {}
    for tag, changes in DECIDING.items():
        c = replace(cfg, **changes)
        c1 = analysis.c1_summary(risk_sweep(c, n_seeds))
        out.update({f"{tag}_{k}": c1[k] for k in _C1_KEYS})
        if c.model_selection == "holdout":
            sel = [selection.selection(c, q) for q in c.q_values]
            out[f"{tag}_k"] = [s["k"] for s in sel]
            out[f"{tag}_n_iter"] = [s["n_iter"] for s in sel]
            out[f"{tag}_h"] = [s["h"] for s in sel]
            out[f"{tag}_n_pca_chosen"] = sum(s["n_iter"] == 0 for s in sel)
    out.update(fragility(cfg, n_seeds))
    return out
