"""Item functions of part 1 (perception): H-M1, H-F2, H-F3, H-T1, H-T1-sim, H-F4.

Each ``h_*(config, n_seeds) -> dict`` computes exactly what ``results/<ITEM>.json`` records
(the registry, the notebook, the robustness study and ``repro item`` call them). Sweeps that a
notebook also plots or checks over seeds go through :func:`repro.registry.shared`, so the
notebook's second call returns the same trials without running them again.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro import registry
from repro.experiments.humanoid.perception import (
    S2_BOXES,
    HumanoidConfig,
    approach,
    approach_summary,
    directions_in_scenarios,
    evaluate_scenarios,
    pnp_noise_sweep,
    recompute_table1,
    single_entry_fixes,
)
from repro.humanoid.criteria import goodness
from repro.humanoid.evaluate import SIDES

#: Table 1's dispersion ranking per scenario, largest first (S1: 2.67, 1.71, 0.84; S2: 2.93,
#: 2.69, 1.44), the paper's data used only for comparison
PAPER_D_RANK = {1: "mlr", 2: "rlm"}
#: H-T1-sim's deciding experiment: synthetic-view horizons (m) tried with each S2_BOXES
HORIZONS = (0.5, 1.0, 2.0)
NO_ECCENTRICITY = (0.0, 0.4, 0.1)
#: H-F3's deciding experiment: the cloud's centroid this far below the optical axis (m; the
#: floor set-up puts it about 0.19 m below)
F3_OFFSETS = (0.0, 0.05, 0.1, 0.15, 0.2)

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
    """H-F2: the three directions (deg from the camera's x axis, 90 = ahead along the y axis)
    per scenario and situation; ``s1_left``: scenario-1 directions left of the y axis (of 6);
    ``right_shift``: situations where scenario 2 turns theta_m and theta_r right;
    ``s2_right``: situations with a scenario-2 direction right of the y axis."""
    dirs = directions_in_scenarios(cfg)
    f2 = {"scenario_map": cfg.scenario_map, "directions": cfg.directions}
    for sit in ("start", "walked"):
        for sc in (1, 2):
            row = dirs[(dirs.situation == sit) & (dirs.scenario == sc)].iloc[0]
            for k in ("l", "m", "r"):
                f2[f"s{sc}_{sit}_{k}"] = float(row[f"theta_{k}_deg"])
    f2.update(_f2_tests(f2))
    # deciding experiment: scenario 2's points in the other boxes of S2_BOXES
    boxes = [b for b in S2_BOXES if b != cfg.s2_box]
    alt = {b: _f2_tests(h_f2_angles(replace(cfg, s2_box=b))) for b in boxes}
    f2["boxes_paper"] = sum(a["right_shift"] == 2 and a["s2_right"] == 2 for a in alt.values())
    f2["boxes"] = "; ".join(f"{b}: right turn {a['right_shift']}/2, right-hand direction "
                            f"{a['s2_right']}/2" for b, a in alt.items())
    return f2


def h_f2_angles(cfg: HumanoidConfig) -> dict:
    """The twelve angles of H-F2 (deg), keyed ``s<scenario>_<situation>_<l|m|r>``."""
    dirs = directions_in_scenarios(cfg)
    return {f"s{r.scenario}_{r.situation}_{k}": float(getattr(r, f"theta_{k}_deg"))
            for r in dirs.itertuples() for k in "lmr"}


def _f2_tests(f2: dict) -> dict:
    sits = ("start", "walked")
    return {"s1_left": int(sum(f2[f"s1_{s}_{k}"] > 90 for s in sits for k in "lmr")),
            "s2_right": int(sum(np.nanmin([f2[f"s2_{s}_{k}"] for k in "lmr"]) < 90
                                for s in sits)),
            "right_shift": int(sum(f2[f"s2_{s}_m"] < f2[f"s1_{s}_m"]
                                   and f2[f"s2_{s}_r"] < f2[f"s1_{s}_r"] for s in sits))}


F3_KEYS = ("dist_e_peak", "dist_d_peak", "dist_p_falls", "p_at_d_peak_frac",
           "p_last_over_d_peak")


def h_f3(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-F3: the approach of Fig. 3 summarised (peaks, crossing, when the population falls),
    at ``cfg.object_height`` and, as the deciding experiment, at the other set-up
    (``other_*``: the cloud on the floor, or at eye height)."""
    out = approach_summary(approach(cfg)[0])
    other = "floor" if cfg.object_height == "eye" else "eye"
    alt = approach_summary(approach(replace(cfg, object_height=other, object_offset_m=0.0))[0])
    out.update({f"other_{k}": alt[k] for k in F3_KEYS})
    out.update(object_height=cfg.object_height, object_offset_m=cfg.object_offset_m,
               other_height=other, image_bounds=cfg.image_bounds)
    # deciding experiment: the centroid at each offset below the optical axis
    ok = []
    for off in F3_OFFSETS:
        a = approach_summary(approach(replace(cfg, object_height="eye",
                                              object_offset_m=off))[0])
        out[f"off_{round(100 * off)}cm_e_first"] = bool(a["dist_e_peak"] > a["dist_d_peak"])
        out[f"off_{round(100 * off)}cm_p_frac"] = a["p_at_d_peak_frac"]
        if (a["dist_e_peak"] > a["dist_d_peak"] and a["p_at_d_peak_frac"] >= 0.9
                and a["p_last_over_d_peak"] <= 0.8):
            ok.append(off)
    out["n_offsets"], out["n_offsets_paper"] = len(F3_OFFSETS), len(ok)
    out["offsets_paper"] = ", ".join(f"{100 * o:.0f} cm" for o in ok) or "none"
    return out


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


def _ranked(values) -> list[str]:
    """SIDES ordered by ``values``, largest first (NaN last)."""
    v = np.nan_to_num(np.asarray(values, float), nan=-np.inf)
    return [SIDES[i] for i in np.argsort(-v, kind="stable")]


def _winners(evals) -> dict:
    """Winner, runner-up and the winner without the eccentricity term, per scenario."""
    out = {}
    for sc, ev in evals.items():
        order = _ranked(ev.f)
        out[f"s{sc}_best"], out[f"s{sc}_second"] = order[0], order[1]
        out[f"s{sc}_best_no_e"] = _ranked(goodness(ev.C, NO_ECCENTRICITY))[0]
    return out


def _paper_reason(w: dict) -> bool:
    """Scenario 1 picks the middle; scenario 2 the left, which loses to the right without
    the eccentricity term (sec. 5.2's reading of Table 1)."""
    return w["s1_best"] == "middle" and w["s2_best"] == "left" and w["s2_best_no_e"] == "right"


def h_t1_sim(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-T1-sim: Table 1 on our two scenarios (criteria, goodness, winner and runner-up of
    each scenario, and its winner without eccentricity), with the deciding experiment: the
    winners at each horizon of HORIZONS with scenario 2's points in each box of S2_BOXES
    (``n_variants_paper``: variants where both scenarios pick as the paper does, for its
    reason)."""
    evals = evaluate_scenarios(cfg, "start")
    t1s = {**_winners(evals), "horizon": cfg.horizon, "weights": list(cfg.weights)}
    for sc, ev in evals.items():
        for k, side in enumerate(SIDES):
            for j, crit in enumerate("edp"):
                t1s[f"s{sc}_{crit}_{side[0]}"] = float(ev.C[k, j])
            t1s[f"s{sc}_f_{side[0]}"] = float(ev.f[k])
    variants = []
    for base in ("fig1", "room"):
        for box in S2_BOXES:
            for h in HORIZONS:
                c = replace(cfg, scenario_map=base, s2_box=box, horizon=h)
                variants.append((base, box, h, _winners(evaluate_scenarios(c, "start"))))
    t1s["n_variants"] = len(variants)
    t1s["n_variants_paper"] = sum(_paper_reason(w) for *_, w in variants)
    t1s["n_variants_s1_middle"] = sum(w["s1_best"] == "middle" for *_, w in variants)
    t1s["n_variants_s1_middle_fig1"] = sum(w["s1_best"] == "middle" for base, *_, w in variants
                                           if base == "fig1")
    t1s["n_variants_s2_left"] = sum(w["s2_best"] == "left" for *_, w in variants)
    t1s["variants_s2_left"] = "; ".join(
        f"{base} map, {box} box, {h:g} m (S1 {w['s1_best']}, without e S2 {w['s2_best_no_e']})"
        for base, box, h, w in variants if w["s2_best"] == "left") or "none"
    return t1s


def f4_summary(d: dict) -> dict:
    """H-F4's values from the dispersion of the three views of each scenario (``{1: (d_l,
    d_m, d_r), 2: ...}``): views with d > 1, the range of d, and in how many scenarios the
    ranking of d over (l, m, r) is Table 1's (PAPER_D_RANK)."""
    d_all = np.concatenate([np.asarray(v, float) for v in d.values()])
    ranks = {sc: "".join(s[0] for s in _ranked(v)) for sc, v in d.items()}
    return {"n_views": int(np.isfinite(d_all).sum()), "n_views_d_gt1": int((d_all > 1).sum()),
            "d_min": float(np.nanmin(d_all)), "d_max": float(np.nanmax(d_all)),
            **{f"d_rank_s{sc}": r for sc, r in ranks.items()},
            "d_rank_match": int(sum(ranks[sc] == PAPER_D_RANK[sc] for sc in ranks))}


def h_f4(cfg: HumanoidConfig, n_seeds: int = 1) -> dict:
    """H-F4: how many of the six predicted views have a dispersion ellipse bigger than the
    image (d > 1), the range of d and whether its ranking over the views is Table 1's
    (``dispersion='covariance'``: d of U^T U / n, i.e. d / p, a control)."""
    evals = evaluate_scenarios(cfg, "start")
    d = {sc: ev.C[:, 1] / (np.maximum(ev.C[:, 2], 1) if cfg.dispersion == "covariance" else 1)
         for sc, ev in evals.items()}
    return {**f4_summary(d), "dispersion": cfg.dispersion}
