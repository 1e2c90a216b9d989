"""Summaries of the Kröse et al. (2002) trials: the numbers recorded for K-F2, K-C1 and K-M2.

Inputs are the tidy DataFrames of :func:`repro.experiments.krose.study.risk_trial` and
:func:`~repro.experiments.krose.study.markov_trial` rows with a ``seed`` column (as returned
by :func:`repro.runner.run_trials`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["risk_curves", "c1_summary", "markov_summary", "change_table",
           "per_seed", "markov_per_run", "compared_method"]


def risk_curves(df: pd.DataFrame) -> pd.DataFrame:
    """Per q and method: training LOO risk, and the test risk's median / quartiles over seeds."""
    g = df.groupby(["q", "method"])
    out = pd.DataFrame({
        "train_loo": g["train_loo"].first(),
        "test_median": g["test_risk"].median(),
        "test_q25": g["test_risk"].quantile(0.25),
        "test_q75": g["test_risk"].quantile(0.75),
        "test_sem": g["test_risk"].std(ddof=1) / np.sqrt(g["test_risk"].count()),
        "h": g["h"].first(),
    })
    return out.reset_index()


def compared_method(methods) -> str:
    """The projection compared with PCA among ``methods`` ("supervised", or "random" in the
    negative control): the results keep the names ``*_sup*`` for it."""
    other = [m for m in methods if m not in ("pca", "none")]
    if len(other) != 1:
        raise ValueError(f"expected PCA and one other projection, got {sorted(set(methods))}")
    return str(other[0])


def _paired(df: pd.DataFrame, value: str) -> pd.DataFrame:
    """(seed, q) x method table of ``value``."""
    return df.pivot_table(index=["seed", "q"], columns="method", values=value)


def c1_summary(df: pd.DataFrame) -> dict:
    """K-C1: is the supervised projection's test risk below PCA's, per q and per (q, seed)?

    Relative change = (R_supervised - R_pca) / R_pca (negative: supervised better). For the
    negative control the compared projection is the random one (:func:`compared_method`).
    """
    sup = compared_method(df["method"].unique())
    p = _paired(df, "test_risk")
    rel = (p[sup] - p["pca"]) / p["pca"]
    med = p.groupby("q").median()
    rel_med_q = ((med[sup] - med["pca"]) / med["pca"])
    train = df.groupby(["q", "method"])["train_loo"].first().unstack()
    rel_train = (train[sup] - train["pca"]) / train["pca"]
    qs = sorted(df["q"].unique())
    q5 = 5 if 5 in qs else qs[len(qs) // 2]
    return {
        "n_seeds": int(df["seed"].nunique()),
        "n_q": len(qs),
        "n_q_better": int((med[sup] < med["pca"]).sum()),
        "frac_pairs_better": float((rel < 0).mean()),
        "n_q_better_train": int((train[sup] < train["pca"]).sum()),
        "risk_sup_q5": float(med.loc[q5, sup]),
        "risk_pca_q5": float(med.loc[q5, "pca"]),
        "median_rel_change_test": float(np.median(rel_med_q)),
        "median_rel_change_train": float(np.median(rel_train)),
        "rel_change_test_by_q": [float(v) for v in rel_med_q.loc[qs]],
        "rel_change_train_by_q": [float(v) for v in rel_train.loc[qs]],
    }


def per_seed(df: pd.DataFrame, value: str = "test_risk") -> pd.DataFrame:
    """seed x (method, q) table of ``value`` from risk-trial rows (one value per test run)."""
    return df.pivot_table(index="seed", columns=["method", "q"], values=value)


def markov_per_run(df: pd.DataFrame, half: bool = True) -> pd.DataFrame:
    """seed x method: mean position error over the second half of each Markov run (m), or
    over the whole run (``half=False``)."""
    if half:
        df = df[df["step"] >= df.groupby("seed")["step"].transform("max") / 2]
    return df.groupby(["seed", "method"])["error_m"].mean().unstack()


def markov_summary(df: pd.DataFrame) -> dict:
    """K-M2: mean position error over the second half of each run and over the whole run,
    median over runs, for PCA, the compared projection and (``*_none``) the filter without
    observations (map and odometry alone)."""
    per = markov_per_run(df)
    sup = compared_method(per.columns)
    whole = markov_per_run(df, half=False)
    final = df[df["step"] == df.groupby("seed")["step"].transform("max")]
    fin = final.groupby(["seed", "method"])["error_m"].first().unstack()
    out = {
        "n_seeds_markov": int(per.shape[0]),
        "markov_err_pca": float(per["pca"].median()),
        "markov_err_sup": float(per[sup].median()),
        "markov_frac_sup_better": float((per[sup] < per["pca"]).mean()),
        "markov_final_pca": float(fin["pca"].median()),
        "markov_final_sup": float(fin[sup].median()),
        "markov_err_pca_sem": float(per["pca"].std(ddof=1) / np.sqrt(len(per))),
        "markov_err_sup_sem": float(per[sup].std(ddof=1) / np.sqrt(len(per))),
    }
    if "none" in per.columns:
        out.update({"markov_err_none": float(per["none"].median()),
                    "markov_all_pca": float(whole["pca"].median()),
                    "markov_all_sup": float(whole[sup].median()),
                    "markov_all_none": float(whole["none"].median())})
    return out


def change_table(df: pd.DataFrame) -> pd.DataFrame:
    """(q, change) x method table of the median test risk over runs of
    :func:`~repro.experiments.krose.study.change_trial` rows, with the supervised / PCA ratio."""
    tab = df.pivot_table(index=["q", "change"], columns="method", values="test_risk",
                         aggfunc="median", sort=False)
    tab["supervised / PCA"] = tab[compared_method(tab.columns)] / tab["pca"]
    return tab
