"""What notebook 03 checks against ``data/reference/P.json``: every value a rule or template
of the P rows reads (and the summary prints).

:func:`spread_values` gives, for each value that is a statistic over runs, the per-run values
it is computed from (``check_spread`` derives the statistic, its bootstrap standard error and
the tolerance from them); :func:`exact_values` the deterministic ones (counts of the
configuration, P-F2's noise-free comparison, the PCA, the seeded median run), checked with
``check``. Both read the memoised sweeps the items read (:mod:`.items`), so no run is
repeated.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.experiments.porta.analysis import NEAR_CM, final_states, paired_difference, per_run
from repro.experiments.porta.config import POLICIES, PortaConfig
from repro.experiments.porta.items import (
    ABLATIONS,
    MAIN_ROOT,
    ablation_runs,
    main_runs,
    other_proposal,
)
from repro.experiments.porta.trials import merged_decisions, policy_runs

#: P-F3 names that are medians over runs; the rest of the P-F3, P-F4, P-C1 spreads are means
MEDIAN = ("median_img", "distinct_after")


def _f3_values(df, t: str, suffix: str, n_images: int) -> dict:
    out = {f"P-F3/median_img{k}_cm{suffix}": per_run(df, t, k, "error_cm")
           for k in range(1, n_images + 1)}
    out[f"P-F3/minus_random_img4_cm{suffix}"] = paired_difference(df, t, "random", 4)[2]
    return out


def _f4_values(df, t: str, trigger_var: float, suffix: str) -> dict:
    runs = final_states(df[df["policy"] == t], trigger_var).sort_values(["test", "trial"])
    near = runs["collapsed"] & (runs["final_error_cm"] < NEAR_CM)
    cols = {"several_at_start": runs["several_at_start"], "collapsed": runs["collapsed"],
            "correct": runs["correct"], "collapsed_correct": runs["collapsed_correct"],
            "collapsed_near": near}
    return {f"P-F4/frac_{k}{suffix}": v.to_numpy(float) for k, v in cols.items()}


def spread_values(cfg: PortaConfig, n_seeds: int) -> dict[str, np.ndarray]:
    """``{"<ITEM>/<name>": per-run values}`` of every value over runs that the P rules read.

    One value per run (test position, trial), in the order of the runs; for the merged
    choices, one per decision."""
    t = cfg.policy
    df = main_runs(cfg, n_seeds)
    dfo = main_runs(cfg, n_seeds, other_proposal(cfg))
    abl = ablation_runs(cfg, n_seeds, "all", tuple(dict.fromkeys((t, "random"))))
    out: dict[str, np.ndarray] = {}
    for d, suffix in ((df, ""), (dfo, "_other"), (abl, "_ablated")):
        out.update(_f3_values(d, t, suffix, cfg.n_images))
        out.update(_f4_values(d, t, cfg.trigger_var, suffix))
    out["P-F3/mean_img4_cm_fixed"] = per_run(df, "fixed", 4, "error_cm")
    choices = merged_decisions(cfg, n_seeds, root_seed=MAIN_ROOT)
    out["P-F3/merged_same_choice"] = choices["same_choice"].to_numpy(float)
    merged = policy_runs(replace(cfg, merge_duplicates=True), n_seeds, root_seed=MAIN_ROOT,
                         policies=("entropy",))
    out["P-F3/median_img4_cm_merged"] = per_run(merged, "entropy", 4, "error_cm")
    out["P-C1/success_merged"] = per_run(merged, "entropy", 4, "success")
    out["P-C1/success_many"] = per_run(df, t, 4, "success")
    out["P-C1/within_75cm_many"] = (per_run(df, t, 4, "error_cm") < 75.0).astype(float)
    out["P-C1/distinct_after_img1_median"] = per_run(df, t, 1, "n_distinct")
    out["P-C1/success_other"] = per_run(dfo, t, 4, "success")
    for p in POLICIES:
        out[f"P-C1/success_{p}_many"] = per_run(df, p, 4, "success")
        out[f"P-C1/success_{p}_other"] = per_run(dfo, p, 4, "success")
    for name in ABLATIONS:
        out[f"P-C1/success_ablate_{name}"] = per_run(ablation_runs(cfg, n_seeds, name),
                                                     "entropy", 4, "success")
    return out


def statistic(key: str) -> str:
    """The statistic of a :func:`spread_values` key: "median" or "mean"."""
    return "median" if key.split("/")[1].startswith(MEDIAN) else "mean"


def resolution(key: str, values: np.ndarray) -> float:
    """The smallest step of the statistic: 1/n for a rate over n runs, 1 for a median of
    whole counts, 0 for a continuous mean or median."""
    name = key.split("/")[1]
    if name.startswith(("success", "within", "frac")) or name == "merged_same_choice":
        return 1.0 / len(values)
    return 1.0 if name.startswith("distinct") else 0.0


def exact_values(results: dict[str, dict]) -> dict[str, float]:
    """``{"<ITEM>/<name>": value}`` of the deterministic values the P rules read, from the
    recorded ``results`` of each item (``{"P-F2": {...}, ...}``)."""
    names = {
        "P-F2": ("train_ratio", "same_pose_ratio", "to_train_desk", "to_train_other_median",
                 "change_desk", "pans_changed", "n_views", "offset_test_cm", "threshold_ratio",
                 "crossing_offset_cm"),
        "P-F3": ("n_many", "n_ablation"),
        "P-F4": ("n_runs", "collapse_var_m2", "n_ablation", "median_test",
                 "median_final_error_cm", "median_first_spread_m2", "median_final_spread_m2",
                 "median_collapsed", "median_correct"),
        "P-C1": ("n_many", "n_ablation", "variance_kept", "q70", "better_is_default"),
    }
    return {f"{item}/{n}": results[item][n] for item, ns in names.items() for n in ns}


def standard_errors(results: dict[str, dict]) -> dict[str, float]:
    """The standard errors the P-F3 rule reads (of the paired differences from random): each
    checked with a tolerance of a quarter of its value (the spread of the difference itself
    is checked, within a factor of 2, with ``P-F3/minus_random_img4_cm<suffix>``)."""
    return {f"P-F3/minus_random_img4_se{s}": results["P-F3"][f"minus_random_img4_se{s}"]
            for s in ("", "_other", "_ablated")}

