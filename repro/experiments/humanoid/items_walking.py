"""Item functions of part 2 (walking): H-WPG, H-F1, H-F7, H-C1.

Each ``h_*(config, n_seeds) -> dict`` computes exactly what ``results/<ITEM>.json`` records;
the trials (walks) go through :func:`repro.runner.run_trials` inside sweeps memoised by
:func:`repro.registry.shared`, so the notebook's plots and spread checks reuse them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from repro import registry
from repro.experiments.humanoid.perception import room
from repro.experiments.humanoid.walking import (
    CIRCLE,
    CIRCLE_MAX_TIME,
    ISOTROPIC,
    WalkConfig,
    closed_loop_example,
    closed_loop_trial,
    open_loop_trial,
    preview_demo,
    summarise_f1,
    target_of,
    wpg_demo,
)
from repro.humanoid.walk import NO_SLIP

__all__ = ["TASKS", "INITS", "F1_SLIPS_DEG", "f7_keys", "f7_seeds", "f1_walks", "f1_slip_sweep",
           "f7_runs", "c1_runs", "controller_runs", "run_config", "h_wpg", "h_f1", "h_f7", "h_c1"]

TASKS = ("reach", "circle")
INITS = ("left", "right")
#: H-F1's deciding sweep: mean yaw slip per step (deg; ours is -1), for both maps
F1_SLIPS_DEG = (0.0, -0.5, -1.0, -2.0, -3.0, -4.0)
PAPER_LOST_M = 0.77  # sec. 3: the lost walks' mean distance
LOSSES = {"winner change": "winner", "angle flip": "flip", "points leaving": "leaving"}


def f7_keys(cfg: WalkConfig) -> tuple:
    """Fig. 7's panels (and the circle/reach ones it does not draw): (task, controller,
    initialisation) for the two controllers of ``cfg.compare``."""
    return tuple((task, ctl, init) for ctl in cfg.compare for task in TASKS for init in INITS)


def h_wpg(cfg: WalkConfig, n_seeds: int = 1) -> dict:
    """H-WPG: the QP walking forward (ZMP slack of every solution) and Kajita's preview
    control on given footsteps (ZMP error), with the cart-table model's A[2,2]."""
    from repro.humanoid.cart_table import CartTable

    wpg = cfg.wpg
    ct = CartTable(wpg.T, wpg.h)
    demo = wpg_demo(wpg, n_samples=48, v=(0.1, 0.0), yaw_rate=0.0)
    prev = preview_demo()
    err = np.abs(np.concatenate([prev["x"]["zmp"] - prev["ref"][:, 0],
                                 prev["y"]["zmp"] - prev["ref"][:, 1]]))
    settled = int(0.5 / prev["T"])
    return {"min_zmp_margin_m": float(demo["margins"].min()), "n_qps": len(demo["margins"]),
            "N": wpg.N, "T": wpg.T, "n_steps": len(demo["footprints"]) - 2,
            "walk_m": float(demo["com"][-1, 0] - demo["com"][0, 0]), "v_ref": 0.1,
            "preview_max_err_m": float(err.max()),
            "preview_settled_err_m": float(max(
                np.abs(prev["x"]["zmp"] - prev["ref"][:, 0])[-settled:].max(),
                np.abs(prev["y"]["zmp"] - prev["ref"][:, 1])[-settled:].max())),
            "a33": float(ct.A[2, 2])}


@registry.shared
def f1_walks(cfg: WalkConfig, n_seeds: int) -> pd.DataFrame:
    """H-F1's open-loop straight walks (root seed 1), one row per walk."""
    from repro.runner import run_trials

    return run_trials(open_loop_trial, cfg, n_seeds=n_seeds, root_seed=1, progress=False)


@registry.shared
def f1_slip_sweep(cfg: WalkConfig, n_seeds: int) -> pd.DataFrame:
    """H-F1's deciding sweep: the first ``n_seeds`` walks of :func:`f1_walks` for both maps
    (the left cluster and PTAM's first map) at each mean yaw slip of :data:`F1_SLIPS_DEG`."""
    from repro.runner import run_trials

    rows = []
    for m in ("left", "ptam"):
        for mu in F1_SLIPS_DEG:
            c = replace(cfg, f1_map=m, slippage=replace(cfg.slippage,
                                                        mu_theta=float(np.radians(mu))))
            # a few short walks per setting: in this process (a worker pool costs more)
            d = run_trials(open_loop_trial, c, n_seeds=n_seeds, root_seed=1, progress=False,
                           workers=1)
            lost = d.loc[~d["localized"], "lost_distance_m"]
            rows.append({"map": m, "mu_theta_deg": mu, "n": len(d),
                         "localized": int(d["localized"].sum()),
                         "lost_mean_m": float(lost.mean()) if len(lost) else float("nan"),
                         "yaw_end_mean_deg": float(d["yaw_end_deg"].mean())})
    return pd.DataFrame(rows)


def _crossing(x, y, level: float) -> float:
    """The first x where the piecewise-linear y(x) reaches ``level`` (NaN if it never does)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    for k in range(len(x) - 1):
        a, b = y[k], y[k + 1]
        if np.isfinite(a) and np.isfinite(b) and (a - level) * (b - level) <= 0 and a != b:
            return float(x[k] + (level - a) / (b - a) * (x[k + 1] - x[k]))
    return float("nan")


def h_f1(cfg: WalkConfig, n_seeds: int) -> dict:
    """H-F1: the first eight open-loop walks and all ``n_seeds`` in groups of eight, with
    the deciding experiment: the same walks with PTAM's first map (``ptam_*``), and the mean
    slip at which each map's lost walks are lost after the paper's 0.77 m on average
    (``slip_077_<map>_deg``, from the first eight walks at each slip of F1_SLIPS_DEG), and
    the same walks without slip (``noslip_*``: are the losses the slip's doing?)."""
    out = summarise_f1(f1_walks(cfg, n_seeds))
    other = "ptam" if cfg.f1_map == "left" else "left"
    alt = summarise_f1(f1_walks(replace(cfg, f1_map=other), n_seeds))
    out.update({f"{other}_{k}": alt[k] for k in ("localized_first", "frac_localized",
                                                  "lost_mean_first_m", "lost_std_first_m",
                                                  "lost_mean_m", "lost_std_m",
                                                  "n_visible_start", "longest_is_leftmost")})
    out["f1_map"] = cfg.f1_map
    # the same walk with the slip fixed at its mean (no spread): a deterministic drift
    sl = cfg.slippage
    mean = open_loop_trial(replace(cfg, slippage=replace(sl, sigma_theta=0.0, sigma_side=0.0)),
                           0)
    out["mean_slip_yaw_end_deg"] = mean["yaw_end_deg"]
    out["mean_slip_lateral_end_m"] = mean["lateral_end_m"]
    still = summarise_f1(f1_walks(replace(cfg, slippage=NO_SLIP), n_seeds))
    out["noslip_frac_localized"] = still["frac_localized"]
    out["noslip_lost_mean_m"] = still["lost_mean_m"]
    sweep = f1_slip_sweep(cfg, min(8, n_seeds))
    for m, d in sweep.groupby("map"):
        out[f"slip_077_{m}_deg"] = _crossing(d["mu_theta_deg"], d["lost_mean_m"], PAPER_LOST_M)
        for r in d.itertuples():
            out[f"lost_{m}_{abs(r.mu_theta_deg):g}deg_m".replace(".", "p")] = r.lost_mean_m
    out["slip_deg"] = float(np.degrees(cfg.slippage.mu_theta))
    return out


C1_ROOT_SEED = 3  # H-C1's runs (and H-F7's panels among them)


def f7_seed_count(n_seeds: int) -> int:
    """How many of H-C1's seeds Fig. 7 needs: ``n_seeds``, or more if the first ``n_seeds``
    do not start from both sides (left for an even seed, right for an odd one)."""
    from repro.runner.keys import trial_seeds

    n = max(1, n_seeds)
    while len({s % 2 for s in trial_seeds(n, C1_ROOT_SEED)}) < 2:
        n += 1
    return n


def f7_seeds(n_seeds: int) -> dict[str, int]:
    """Fig. 7's seeds: the first of H-C1's seeds (:func:`f7_seed_count` of them) that starts
    facing each cluster."""
    from repro.runner.keys import trial_seeds

    out = {}
    for s in trial_seeds(f7_seed_count(n_seeds), C1_ROOT_SEED):
        out.setdefault("left" if s % 2 == 0 else "right", s)
    return out


@registry.shared
def f7_runs(cfg: WalkConfig, n_seeds: int) -> dict:
    """The runs (with logs) of Fig. 7's panels (:func:`f7_keys`), each at its
    initialisation's seed of :func:`f7_seeds`: the same runs as H-C1's for those seeds."""
    seeds = f7_seeds(n_seeds)
    return {key: closed_loop_example(replace(cfg, task=key[0], controller=key[1],
                                             init=key[2]), seeds[key[2]])[0]
            for key in f7_keys(cfg)}


def h_f7(cfg: WalkConfig, n_seeds: int) -> dict:
    """H-F7: which runs of the tested controller succeed and which of the baseline's are lost,
    in Fig. 7's panels: H-C1's runs (``n_seeds`` seeds) at the first seed of each
    initialisation (:func:`f7_seeds`; more seeds than ``n_seeds`` if those do not start from
    both sides)."""
    df = c1_runs(cfg, f7_seed_count(n_seeds))
    seeds = f7_seeds(n_seeds)
    cp = cfg.control
    test, base = cfg.compare
    runs = {}
    for task, ctl, init in f7_keys(cfg):
        row = df[(df["task"] == task) & (df["controller"] == ctl) & (df["seed"] == seeds[init])]
        runs[task, ctl, init] = row["outcome"].iloc[0]

    def outcomes(ctl):
        return ", ".join(f"{k[0]} {k[2]} {o}" for k, o in runs.items() if k[1] == ctl)

    return {"pers_success": sum(o in ("reached", "completed") for k, o in runs.items()
                                if k[1] == test),
            "cent_lost": sum(o == "lost" for k, o in runs.items() if k[1] == base),
            "pers_outcomes": outcomes(test), "cent_outcomes": outcomes(base),
            "tested": test, "baseline": base,
            "target": str(target_of(cfg, room(cfg.world))),
            "target_wall_m": cfg.target_wall_m, "circle_centre": str(CIRCLE["centre"]),
            "circle_radius": CIRCLE["radius"], "lam": cp.lam, "lam_theta": cp.lam_theta,
            "v_max": cp.v_max, "circle_max_time": CIRCLE_MAX_TIME,
            "seed_left": seeds["left"], "seed_right": seeds["right"]}


@registry.shared
def controller_runs(cfg: WalkConfig, n_seeds: int) -> pd.DataFrame:
    """``n_seeds`` closed-loop runs of ``cfg.task`` with ``cfg.controller`` (root seed 3),
    the initialisation alternating left/right with the seed's parity."""
    from repro.runner import run_trials

    return run_trials(closed_loop_trial, cfg, n_seeds=n_seeds, root_seed=C1_ROOT_SEED,
                      progress=False)


def c1_runs(cfg: WalkConfig, n_seeds: int) -> pd.DataFrame:
    """H-C1's closed-loop runs: each task and each controller of ``cfg.compare`` over
    ``n_seeds`` seeds (:func:`controller_runs`; a run does not depend on the controller it
    is compared with, so a control that replaces one controller reuses the other's runs)."""
    base = replace(cfg, compare=WalkConfig.compare, init="alternate")
    frames = [controller_runs(run_config(replace(base, task=task, controller=ctl)), n_seeds)
              .assign(task=task, controller=ctl)
              for task in TASKS for ctl in cfg.compare]
    return pd.concat(frames, ignore_index=True)


def run_config(cfg: WalkConfig) -> WalkConfig:
    """``cfg`` with the fields its task and controller do not read set to their defaults, so
    that runs which cannot differ share one memoised sweep: the circle ignores the reach
    target, and the centroid and target controllers ignore lines 5-8's options."""
    d = WalkConfig()
    if cfg.task != "reach":
        cfg = replace(cfg, target_wall_m=d.target_wall_m)
    if cfg.controller != "persistent":
        cfg = replace(cfg, eccentricity=d.eccentricity, control=replace(
            cfg.control, commitment=d.control.commitment, iso_hold=d.control.iso_hold,
            weights=d.control.weights))
    return cfg


def h_c1(cfg: WalkConfig, n_seeds: int) -> dict:
    """H-C1: success and loss rates per task and controller (``pers_*`` the tested one,
    ``cent_*`` the baseline of ``cfg.compare``), per initialisation too (H-F7's panels over
    seeds), where the baseline's runs are lost, and what preceded each loss of the tested
    controller (:func:`repro.experiments.humanoid.walking.loss_attribution`)."""
    df = c1_runs(cfg, n_seeds)
    test, base = cfg.compare
    g = df.groupby(["task", "controller"])
    ok, lost = g["success"].mean(), g["lost"].mean()
    cent_lost = df[(df["controller"] == base) & df["lost"]]
    pers = df[df["controller"] == test]
    pers_lost = pers[pers["lost"]]
    out = {"n_seeds": n_seeds, "tested": test, "baseline": base,
           "target_wall_m": cfg.target_wall_m,
           "pers_reach": float(ok["reach", test]),
           "pers_circle": float(ok["circle", test]),
           "pers_lost_reach": float(lost["reach", test]),
           "pers_lost_circle": float(lost["circle", test]),
           "cent_lost_reach": float(lost["reach", base]),
           "cent_lost_circle": float(lost["circle", base]),
           "cent_lost_dist_m": float(cent_lost["net_m"].median()),
           "pers_switch_frac": float(pers_lost["switch_before_loss"].mean()),
           "n_pers_lost": len(pers_lost),
           **{f"loss_{short}": int((pers_lost["loss"] == name).sum())
              for name, short in LOSSES.items()},
           "flip_iso": int(((pers_lost["loss"] == "angle flip")
                            & (pers_lost["iso_at_jump"] >= ISOTROPIC)).sum()),
           "jump_iso": int((pers_lost["iso_at_jump"] >= ISOTROPIC).sum()),
           "iso_step_frac": float(pers["iso_frac"].mean()),
           "isotropic": ISOTROPIC}
    for (task, ctl, init), d in df.groupby(["task", "controller", "init"]):
        out[f"n_{task}_{init}"] = len(d)
        if ctl == test:
            out[f"pers_{task}_{init}"] = float(d["success"].mean())
        if ctl == base:
            out[f"cent_lost_{task}_{init}"] = float(d["lost"].mean())
    for task in TASKS:
        lt = pers_lost[pers_lost["task"] == task]
        for name, short in LOSSES.items():
            out[f"loss_{short}_{task}"] = int((lt["loss"] == name).sum())
        out[f"flip_iso_{task}"] = int(((lt["loss"] == "angle flip")
                                       & (lt["iso_at_jump"] >= ISOTROPIC)).sum())
        out[f"jump_iso_{task}"] = int((lt["iso_at_jump"] >= ISOTROPIC).sum())
        out[f"iso_step_frac_{task}"] = float(pers.loc[pers["task"] == task, "iso_frac"].mean())
    return out
