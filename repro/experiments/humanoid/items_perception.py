"""Item functions of part 1 (perception): H-M1, H-F2, H-F3, H-T1, H-T1-sim, H-F4.

Each ``h_*(config, n_seeds) -> dict`` computes exactly what ``results/<ITEM>.json`` records
(the registry, the notebook, the robustness study and ``repro item`` call them). Sweeps that a
notebook also plots or checks over seeds go through :func:`repro.registry.shared`, so the
notebook's second call returns the same trials without running them again.
"""

from __future__ import annotations

import numpy as np

from repro import registry
from repro.experiments.humanoid.perception import (
    HumanoidConfig,
    approach,
    approach_summary,
    directions_in_scenarios,
    evaluate_scenarios,
    pnp_noise_sweep,
    recompute_table1,
    single_entry_fixes,
)
from repro.humanoid.evaluate import SIDES

__all__ = ["pnp_sweep", "h_m1", "h_f2", "h_f3", "h_t1", "h_t1_sim", "h_f4"]


@registry.shared
def pnp_sweep(cfg: HumanoidConfig, n_seeds: int):
    """H-M1's trials: PnP at the start pose at every noise level, ``n_seeds`` noise draws
    (root seed 0)."""
    return pnp_noise_sweep(cfg, n_seeds, root_seed=0)


def h_m1(cfg: HumanoidConfig, n_seeds: int) -> dict:
    """H-M1: PnP errors from noise-free and noisy projections (medians over the draws)."""
    from repro.humanoid.localization import LOST_MIN_POINTS, PIXEL_SIGMA

    pnp = pnp_sweep(cfg, n_seeds)
    med = pnp.groupby("sigma_px")[["pos_err_m", "head_err_deg", "height_err_m",
                                   "n_inliers", "lost"]].median()
    return {"pos_err_noisefree_m": float(pnp.loc[pnp.sigma_px == 0, "pos_err_m"].max()),
            "median_pos_err_1px_m": float(med.loc[1.0, "pos_err_m"]),
            "median_head_err_1px_deg": float(med.loc[1.0, "head_err_deg"]),
            "median_pos_err_4px_m": float(med.loc[4.0, "pos_err_m"]),
            "lost_fraction_4px": float(pnp.loc[pnp.sigma_px == 4, "lost"].mean()),
            "n_visible_start": int(pnp["n_visible"].iloc[0]), "n_trials": n_seeds,
            "sigma_px": PIXEL_SIGMA, "min_points": LOST_MIN_POINTS}


def h_f2(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-F2: the three directions (deg) per scenario and situation, and the cluster tests."""
    dirs = directions_in_scenarios(cfg)
    f2 = {}
    for sit in ("start", "walked"):
        for sc in (1, 2):
            row = dirs[(dirs.situation == sit) & (dirs.scenario == sc)].iloc[0]
            for k in ("l", "m", "r"):
                f2[f"s{sc}_{sit}_{k}"] = float(row[f"theta_{k}_deg"])
    s1 = dirs[dirs.scenario == 1]
    f2["clusters_hit"] = int(s1["l_in_left"].sum() + s1["r_in_right"].sum())
    f2["right_shift"] = int(sum(f2[f"s2_{s}_m"] < f2[f"s1_{s}_m"]
                                and f2[f"s2_{s}_r"] < f2[f"s1_{s}_r"]
                                for s in ("start", "walked")))
    return f2


def h_f3(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-F3: the approach of Fig. 3 summarised (peaks, crossing, when the population falls)."""
    return approach_summary(approach(cfg)[0])


def h_t1(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-T1: Table 1's goodness recomputed from its printed criteria (a method check)."""
    t1 = recompute_table1(cfg.weights)
    tr = {f"t1_s{r.scenario}_{r.direction[0]}": float(r.f_recomputed) for r in t1.itertuples()}
    bad = t1[~t1["follows_within_rounding"]]
    tr.update({
        "n_recomputed": len(t1), "n_follow": int(t1["follows_within_rounding"].sum()),
        "n_follow_rounded": int(t1["follows_rounded"].sum()),
        "not_following": "; ".join(f"S{r.scenario} {r.direction} printed {r.f_printed:.2f}, "
                                   f"recomputed {r.f_recomputed:.3f} (range {r.f_min:.3f}-"
                                   f"{r.f_max:.3f})" for r in bad.itertuples()),
        "winners_same": bool((t1["winner_printed"] == t1["winner_recomputed"]).all()),
        "t1_s1_winner": t1[t1.scenario == 1]["winner_recomputed"].iloc[0],
        "t1_s2_winner": t1[t1.scenario == 2]["winner_recomputed"].iloc[0],
        "n_single_entry_fixes_s2": len(single_entry_fixes(2, cfg.weights)),
    })
    return tr


def h_t1_sim(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-T1-sim: Table 1 on our two scenarios (criteria, goodness and winner of each view)."""
    evals = evaluate_scenarios(cfg, "start")
    t1s = {"s1_best": SIDES[evals[1].best], "s2_best": SIDES[evals[2].best]}
    for sc, ev in evals.items():
        for k, side in enumerate(SIDES):
            for j, crit in enumerate("edp"):
                t1s[f"s{sc}_{crit}_{side[0]}"] = float(ev.C[k, j])
            t1s[f"s{sc}_f_{side[0]}"] = float(ev.f[k])
    return t1s


def h_f4(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-F4: how many of the six predicted views have a dispersion ellipse bigger than the
    image (d > 1), and the range of d."""
    evals = evaluate_scenarios(cfg, "start")
    d_all = np.concatenate([ev.C[:, 1] for ev in evals.values()])
    return {"n_views": int(np.isfinite(d_all).sum()), "n_views_d_gt1": int((d_all > 1).sum()),
            "d_min": float(np.nanmin(d_all)), "d_max": float(np.nanmax(d_all))}
