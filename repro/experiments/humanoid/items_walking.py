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
from repro.experiments.humanoid.walking import (
    CIRCLE,
    CIRCLE_MAX_TIME,
    REACH_TARGET,
    WalkConfig,
    closed_loop_example,
    closed_loop_trial,
    open_loop_trial,
    preview_demo,
    summarise_f1,
    wpg_demo,
)

__all__ = ["TASKS", "CONTROLLERS", "F7_KEYS", "f7_seed", "f1_walks", "f7_runs", "c1_runs",
           "h_wpg", "h_f1", "h_f7", "h_c1"]

TASKS = ("reach", "circle")
CONTROLLERS = ("persistent", "centroid")
#: the six panels of Fig. 7 and the two not drawn there: (task, controller, initialisation)
F7_KEYS = tuple((task, ctl, init) for ctl in CONTROLLERS for task in TASKS
                for init in ("left", "right"))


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


def h_f1(cfg: WalkConfig, n_seeds: int) -> dict:
    """H-F1: the first eight open-loop walks and all ``n_seeds`` in groups of eight."""
    return summarise_f1(f1_walks(cfg, n_seeds))


def f7_seed() -> int:
    """The seed of Fig. 7's runs (the first child of root seed 2)."""
    return int(np.random.SeedSequence(2).spawn(1)[0].generate_state(1)[0])


@registry.shared
def f7_runs(cfg: WalkConfig) -> dict:
    """The runs (with logs) of every (task, controller, initialisation) of :data:`F7_KEYS`."""
    seed = f7_seed()
    return {key: closed_loop_example(replace(cfg, task=key[0], controller=key[1],
                                             init=key[2]), seed)[0] for key in F7_KEYS}


def h_f7(cfg: WalkConfig, n_seeds: int = 1) -> dict:
    """H-F7: which persistent runs succeed and which centroid runs are lost (one seed)."""
    runs = f7_runs(cfg)
    cp = cfg.control
    ok = {k: r.outcome in ("reached", "completed") for k, r in runs.items()}

    def outcomes(ctl):
        return ", ".join(f"{k[0]} {k[2]} {r.outcome}" for k, r in runs.items() if k[1] == ctl)

    return {"pers_success": sum(v for k, v in ok.items() if k[1] == "persistent"),
            "cent_lost": sum(r.outcome == "lost" for k, r in runs.items()
                             if k[1] == "centroid"),
            "pers_outcomes": outcomes("persistent"), "cent_outcomes": outcomes("centroid"),
            "target": str(REACH_TARGET), "circle_centre": str(CIRCLE["centre"]),
            "circle_radius": CIRCLE["radius"], "lam": cp.lam, "lam_theta": cp.lam_theta,
            "v_max": cp.v_max, "circle_max_time": CIRCLE_MAX_TIME, "seed": f7_seed()}


@registry.shared
def c1_runs(cfg: WalkConfig, n_seeds: int) -> pd.DataFrame:
    """H-C1's closed-loop runs: each task and controller over ``n_seeds`` seeds (root seed 3),
    the initialisation alternating left/right with the seed's parity."""
    from repro.runner import run_trials

    frames = [run_trials(closed_loop_trial,
                         replace(cfg, task=task, controller=ctl, init="alternate"),
                         n_seeds=n_seeds, root_seed=3, progress=False)
              .assign(task=task, controller=ctl)
              for task in TASKS for ctl in CONTROLLERS]
    return pd.concat(frames, ignore_index=True)


def h_c1(cfg: WalkConfig, n_seeds: int) -> dict:
    """H-C1: success and loss rates per task and controller, where the centroid runs are
    lost, and how many persistent losses follow a jump of the chosen direction."""
    df = c1_runs(cfg, n_seeds)
    g = df.groupby(["task", "controller"])
    ok, lost = g["success"].mean(), g["lost"].mean()
    cent_lost = df[(df["controller"] == "centroid") & df["lost"]]
    pers_lost = df[(df["controller"] == "persistent") & df["lost"]]
    return {"n_seeds": n_seeds,
            "pers_reach": float(ok["reach", "persistent"]),
            "pers_circle": float(ok["circle", "persistent"]),
            "pers_lost_reach": float(lost["reach", "persistent"]),
            "pers_lost_circle": float(lost["circle", "persistent"]),
            "cent_lost_reach": float(lost["reach", "centroid"]),
            "cent_lost_circle": float(lost["circle", "centroid"]),
            "cent_lost_dist_m": float(cent_lost["net_m"].median()),
            "pers_switch_frac": float(pers_lost["switch_before_loss"].mean())}
