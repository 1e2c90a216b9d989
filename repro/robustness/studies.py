"""The robustness study of each paper: its open choices, its trials and its analyses.

Each ``_<letter>_study`` names the trials the notebook runs for the claims it recomputes and
the analyses that turn them into the recorded results. Where a notebook computes a results
dict inline, the function here repeats that computation (named after the notebook cell) so
that the rule reads the same names; the "ours" setting must give the table's verdict
(``tests/test_robustness.py`` and the run's log show it).

Seed counts are below the notebooks' where the 30-minute budget of ``make robustness`` on a
2-core machine requires it; each study's ``deviation`` note says so and ``REPRO_SCALE``
multiplies them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from repro.robustness.core import Choice, Part, Study

# ------------------------------------------------------------------------------ M (nb 01)

M_VARIANTS = (("unknown", "uniform", (True, True, True)), ("known", "known", (True, True, True)))
M_K_RECOVER, M_MIN_LOST = 5, 2  # nb 01, M-F12/F13: "a few" = 5 steps, lost = >= 2 steps


def _martin_config():
    from repro.experiments.martin import MartinConfig

    return MartinConfig()


@dataclass(frozen=True)
class MStudyConfig:
    """Notebook 01's settings: the simulation and filter config, and the sensor model's
    estimation (``alpha``: Laplace smoothing; ``n_per_state`` labelled renders per state)."""

    martin: object = field(default_factory=_martin_config)
    alpha: float = 0.5
    n_per_state: int = 10


@lru_cache(maxsize=4)
def _m_labelled(martin, n_per_state: int):
    from repro.experiments.martin_sensor import labelled_observations

    return labelled_observations(martin, n_per_state, 20240)


def m_localization(c: MStudyConfig, n_seeds: int) -> dict:
    """nb 01: the sensor model (``estimate_sensor_model``, seed 20240) and the paired
    unknown-/known-start localization walks (root seed 202), without the ablations."""
    from repro.experiments import martin as M
    from repro.experiments.martin_sensor import fit_sensor_model
    from repro.runner import run_trials

    data = _m_labelled(c.martin, c.n_per_state)
    model = fit_sensor_model(data["state"], data["obs"], data["topomap"].n_states,
                             M.n_values(c.martin), c.alpha)
    cfg = replace(c.martin, sensor_tables=tuple(model.tables), variants=M_VARIANTS)
    loc = run_trials(M.trial_localization, cfg, n_seeds, root_seed=202, progress=False)
    return {"labelled": data, "loc": loc}


def m_f5_f6(labelled: dict) -> dict:
    """nb 01, M-F5/F6: share of corridor and crossing renders whose detected count of lights
    and doors lies in [resolved, in view], and in the band widened by one."""
    tm = labelled["topomap"]
    corr = np.array([tm.nodes[s // 4].kind != "room" for s in labelled["state"]])
    out = {"n_renders": int(corr.sum())}
    for j, kind in enumerate(("light", "door")):
        det = labelled["det"][corr, j]
        lo, hi = labelled[f"{kind}s_resolved"][corr], labelled[f"{kind}s_in_view"][corr]
        out[f"{kind}_in_band"] = float(np.mean((lo <= det) & (det <= hi)))
        out[f"{kind}_in_band1"] = float(np.mean((lo - 1 <= det) & (det <= hi + 1)))
    return out


def m_f7(c1) -> dict:
    """nb 01, M-F7: the stops of the typical walk (accuracy closest to the median)."""
    from repro.experiments import martin_metrics as MM

    i = MM.closest_to_median(c1["accuracy"])
    row = c1.iloc[i]
    n_ok, n = int(row["n_correct"]), int(row["n_stops"])
    return {"typ_trial": int(row["trial"]), "typ_correct": n_ok, "typ_wrong": n - n_ok,
            "typ_accuracy": n_ok / n, "median_accuracy": float(c1["accuracy"].median())}


def m_summarise(data: dict, cfg: MStudyConfig) -> dict:
    from repro.experiments import martin as M
    from repro.experiments import martin_metrics as MM

    c1, loc = data["walks"], data["localization"]["loc"]
    n_states = data["localization"]["labelled"]["topomap"].n_states
    unk = loc[loc["variant"] == "unknown"].reset_index(drop=True)
    kno = loc[loc["variant"] == "known"].reset_index(drop=True)
    su = MM.unknown_start_stats(unk, n_states)
    sk = MM.known_start_stats(kno, unk, M_K_RECOVER, M_MIN_LOST)
    return {"M-C1": M.state_change_summary(c1), "M-F7": m_f7(c1),
            "M-F5/F6": m_f5_f6(data["localization"]["labelled"]),
            "M-F9/F10": {k: v for k, v in su.items() if k != "conv"},
            "M-F12/F13": {k: v for k, v in sk.items() if k != "longest"}}


def _m_study() -> Study:
    from repro.experiments import martin as M

    return Study(
        "M", ("M-C1", "M-F7", "M-F5/F6", "M-F9/F10", "M-F12/F13"), MStudyConfig,
        parts=(Part("walks", 10, 101, trial=M.trial_state_changes, config=lambda c: c.martin,
                    ignores=("alpha",)),
               Part("localization", 10, 202, run=m_localization,
                    ignores=("martin.debounce",))),
        summarise=m_summarise,
        choices=(
            Choice("martin.n_people", (0, 4, 8), "nb 01, Reconstruction: people are our choice"),
            Choice("martin.p_door_open", (0.1, 0.2, 0.4), "nb 01, Reconstruction: door rates"),
            Choice("martin.debounce", (1, 2, 3),
                   "nb 01, Reconstruction: the two-image confirmation (M-C1)"),
            Choice("alpha", (0.1, 0.5, 2.0),
                   "nb 01, Reconstruction: the sensor model's Laplace smoothing"),
        ), n_joint=1,
        notes={"deviation": "10 seeds per part instead of the notebook's 20 (walks and "
                            "localization), to fit the time budget; the localization walks "
                            "run the unknown- and known-start filters only (not the "
                            "notebook's ablations, which no rule reads)"})


# ------------------------------------------------------------------------------ K (nb 02)

def _k_over_seeds(fn: Callable) -> Callable:
    def run(cfg, n_seeds):
        from repro.experiments.krose import study
        from repro.runner import trial_seeds

        return study.over_seeds(fn, cfg, trial_seeds(n_seeds, 11), desc=fn.__name__)

    run.__qualname__ = run.__name__ = f"over_seeds_{fn.__name__}"
    run.__module__ = fn.__module__
    return run


def k_f2(risk_df, q_max: int) -> dict:
    """nb 02, K-F2: leave-one-out training risk of PCA at q = 1 and q_max, and the smallest
    relative gain of the supervised projection over PCA (training set) over q."""
    from repro.experiments.krose import analysis

    cv = analysis.risk_curves(risk_df).set_index(["q", "method"])["train_loo"]
    gain = [1 - cv[(q, "supervised")] / cv[(q, "pca")] for q in range(1, q_max + 1)]
    return {"loo_pca_q1": float(cv[(1, "pca")]), "loo_pca_q10": float(cv[(q_max, "pca")]),
            "min_rel_gain_loo": float(min(gain)), "max_rel_gain_loo": float(max(gain))}


def k_f3(scan) -> dict:
    """nb 02, K-F3: for how many q the leave-one-out risk has its minimum inside the h grid,
    and by how much both ends of the grid exceed it (the smaller ratio over q)."""
    piv = scan.pivot(index="h", columns="q", values="loo_risk")
    end_ratio = [float(min(piv[q].iloc[0], piv[q].iloc[-1]) / piv[q].min()) for q in piv]
    interior = [piv[q].idxmin() not in (piv.index[0], piv.index[-1]) for q in piv]
    return {"n_interior": int(sum(interior)), "n_q": len(interior),
            "min_end_ratio": min(end_ratio)}


def _k_h_scan(cfg, n_seeds):
    from repro.experiments.krose import study

    return study.h_scan(cfg)


K_TEST_SIDE = ("motion_sigma0", "motion_sigma_per_m")


def _k_study() -> Study:
    from repro.experiments.krose import KroseConfig, analysis, study

    def summarise(data, cfg):
        return {"K-F2": k_f2(data["risk"], cfg.q_max), "K-F3": k_f3(data["h_scan"]),
                "K-M2": analysis.markov_summary(data["markov"]),
                "K-C1": analysis.c1_summary(data["risk"])}

    return Study(
        "K", ("K-F2", "K-F3", "K-M2", "K-C1"), KroseConfig,
        parts=(Part("h_scan", 1, 11, run=_k_h_scan, ignores=K_TEST_SIDE),
               Part("risk", 4, 11, run=_k_over_seeds(study.risk_trial), ignores=K_TEST_SIDE),
               Part("markov", 4, 11, run=_k_over_seeds(study.markov_trial))),
        summarise=summarise,
        choices=(
            Choice("heading_sigma_deg", (3.0, 6.0),
                   "nb 02, Reconstruction: compass error (our choice)"),
            Choice("motion_sigma0", (0.025, 0.05, 0.1),
                   "nb 02, Reconstruction: the motion model's noise is ours"),
            Choice("motion_sigma_per_m", (0.075, 0.15, 0.3),
                   "nb 02, Reconstruction: the motion model's noise is ours"),
        ), n_joint=1, serial=True,
        notes={"deviation": "4 test runs (the first 4 of the notebook's 8 seeds, root seed "
                            "11), to fit the time budget; a change of the compass error "
                            "re-renders the data and retrains the models, so it has one other "
                            "value and the number of walkers (also a data choice) is not "
                            "varied; the motion model's choices reuse the trained models and "
                            "enter K-M2 only"})


# ------------------------------------------------------------------------------ P (nb 03)

def p_f4(df, trigger_var: float) -> dict:
    """nb 03, P-F4: share of the entropy runs that collapse (spread <= the trigger) onto the
    correct hypothesis, and onto any one."""
    from repro.experiments import porta

    runs = porta.final_states(df[df["policy"] == "entropy"], trigger_var)
    fracs = runs[["several_at_start", "collapsed", "correct", "collapsed_correct"]].mean()
    return {"n_runs": len(runs), **{f"frac_{k}": float(v) for k, v in fracs.items()}}


def _p_runs(cfg, n_seeds):
    from repro.experiments import porta

    return porta.run_policies(cfg, n_seeds, root_seed=1, progress=False)


def _p_study() -> Study:
    from repro.experiments import porta

    def summarise(data, cfg):
        df = data["policies"]
        many = lambda d: {f"{k}_many": v for k, v in d.items()}  # noqa: E731
        return {"P-F3": many(porta.error_summary(df)), "P-F4": p_f4(df, cfg.trigger_var),
                "P-C1": many(porta.success_summary(df))}

    return Study(
        "P", ("P-F3", "P-F4", "P-C1"), porta.default_config,
        parts=(Part("policies", 50, 1, run=_p_runs),), summarise=summarise,
        choices=(
            Choice("n_particles", (75, 100, 150), "paper: 'up to 150 particles'"),
            Choice("trigger_var", (0.01, 0.02, 0.04), "nb 03, Reconstruction: trigger"),
            Choice("sigma_xy", (0.25, 0.375, 0.5), "nb 03, Reconstruction: phi's spread"),
            Choice("sigma_theta_deg", (3.67, 7.33, 14.67),
                   "nb 03, Reconstruction: phi's angular spread"),
            Choice("pixel_noise", (1.5, 3.0, 6.0), "nb 03, Reconstruction: image noise"),
            Choice("fixed_stride", (5, 7, 9),
                   "nb 03, Reconstruction: the fixed baseline's pan step (coprime with 22)"),
        ), n_joint=3, serial=True,
        notes={"deviation": "50 runs per test position and policy (root seed 1) instead of "
                            "the notebook's 100, to fit the time budget"})


# ------------------------------------------------------------------------------ T (nb 04)

def t_a2(df) -> dict:
    """nb 04, T-A2: runs in which the robot followed the guide (on the true guide >= 90% of
    the cycles, within 3 m at the end) and the contacts."""
    followed = (df.guide_on_true_frac >= 0.9) & (df.end_guide_dist_m <= 3.0)
    return {"n_seeds": len(df), "runs_followed": int(followed.sum()),
            "contact_events_total": int(df.contact_events.sum()),
            "median_guide_dist_m": float(df.median_guide_dist_m.median())}


def _t_station(cfg, n_seeds):
    """nb 04, T-F4: the one detailed station run (seed 0), its pedestrians' coverage."""
    from repro.experiments import kluge as K

    return K.pedestrian_coverage(K.run_station(cfg, seed=0))


T_MAX_CYCLES = 1100  # nb 04, T-F3: just above the paper's 1073 cycles


def _t_guide(cfg, n_seeds):
    """nb 04, T-F3: guide runs on the parking place (seeds 0, 1, ...), each until the
    guide's track is lost or for ``T_MAX_CYCLES`` cycles."""
    from repro.experiments import kluge as K

    return [{k: v for k, v in K.trial_guide(cfg, seed, max_cycles=T_MAX_CYCLES).items()
             if k in ("cycles_tracked", "cause")} for seed in range(n_seeds)]


def t_f3(runs: list[dict]) -> dict:
    """nb 04, T-F3: median cycles the guide was tracked, and why the runs ended."""
    ended = [r["cause"] for r in runs if r["cause"] != "not lost"]
    return {"n_runs": len(runs),
            "median_cycles_tracked": float(np.median([r["cycles_tracked"] for r in runs])),
            "n_occluded": sum(c == "occluded" for c in ended),
            "n_lost_other": sum(c != "occluded" for c in ended)}


def _t_study() -> Study:
    from repro.experiments import kluge as K

    def summarise(data, cfg):
        return {"T-C1": K.tc1_summary(data["tc1"]), "T-A2": t_a2(data["following"]),
                "T-F4": data["station"], "T-F3": t_f3(data["guide"])}

    return Study(
        "T", ("T-F3", "T-F4", "T-A2", "T-C1"), lambda: K.SceneConfig(n_people=40),
        parts=(Part("tc1", 6, 1, trial=K.trial_tc1,
                    config=lambda c: replace(c, n_cycles=90, scan_hz=3.0,
                                             methods=("flow", "greedy"))),
               Part("following", 3, 5, trial=K.trial_following,
                    config=lambda c: replace(c, n_cycles=247, methods=("flow",))),
               Part("station", 1, 0, run=_t_station,
                    config=lambda c: replace(c, n_cycles=247, methods=("flow",))),
               Part("guide", 2, 0, run=_t_guide, ignores=("n_people",),
                    config=lambda c: replace(c, n_people=6, methods=("flow",)))),
        summarise=summarise,
        choices=(
            Choice("n_people", (20, 40, 60),
                   "nb 04: crowd density of the station (our choice; T-F3's parking place "
                   "keeps its six passers-by)"),
            Choice("split_dist", (0.2, 0.3, 0.45), "nb 04, Reconstruction: object extraction"),
            Choice("gate_margin", (0.15, 0.3, 0.5),
                   "nb 04: the local-search radius's margin (our choice)"),
        ), n_joint=1,
        notes={"deviation": "to fit the time budget, T-C1: the 3 Hz runs with 6 seeds "
                            "instead of 20, flow vs greedy (greedy_global is not in the rule); "
                            "T-A2: 3 runs instead of 10; T-F3: 2 guide runs instead of 5; "
                            "T-F4: its one run (seed 0) tracked with the flow only (the robot "
                            "follows the flow's tracks in both)"})


# ------------------------------------------------------------------------------ H (nb 05)

H_TASKS = ("reach", "circle")
H_CONTROLLERS = ("persistent", "centroid")


def h_c1_runs(cfg, n_seeds: int):
    """nb 05, H-C1: each task and controller over ``n_seeds`` seeds (root seed 3), the
    initialisation alternating with the seed's parity."""
    import pandas as pd

    from repro.experiments.humanoid import walking as HW
    from repro.runner import run_trials

    frames = [run_trials(HW.closed_loop_trial,
                         replace(cfg, task=task, controller=ctl, init="alternate"),
                         n_seeds, root_seed=3, progress=False).assign(task=task, controller=ctl)
              for task in H_TASKS for ctl in H_CONTROLLERS]
    return pd.concat(frames, ignore_index=True)


def h_c1(df) -> dict:
    """nb 05, H-C1: success and loss rates per task and controller."""
    g = df.groupby(["task", "controller"])
    ok, lost = g["success"].mean(), g["lost"].mean()
    return {"n_seeds": int(len(df) // (len(H_TASKS) * len(H_CONTROLLERS))),
            **{f"pers_{t}": float(ok[t, "persistent"]) for t in H_TASKS},
            **{f"pers_lost_{t}": float(lost[t, "persistent"]) for t in H_TASKS},
            **{f"cent_lost_{t}": float(lost[t, "centroid"]) for t in H_TASKS}}


def h_f7_runs(cfg, n_seeds: int) -> dict:
    """nb 05, H-F7: the outcome of one run (the notebook's seed) of every task, controller and
    initialisation."""
    from repro.experiments.humanoid import walking as HW

    seed = int(np.random.SeedSequence(2).spawn(1)[0].generate_state(1)[0])
    return {(task, ctl, init): HW.closed_loop_example(
                replace(cfg, task=task, controller=ctl, init=init), seed)[0].outcome
            for ctl in H_CONTROLLERS for task in H_TASKS for init in ("left", "right")}


def h_f7(outcomes: dict) -> dict:
    """nb 05, H-F7: persistent runs that succeed, centroid runs that are lost."""
    return {"pers_success": sum(o in ("reached", "completed") for k, o in outcomes.items()
                                if k[1] == "persistent"),
            "cent_lost": sum(o == "lost" for k, o in outcomes.items() if k[1] == "centroid")}


def _h_study() -> Study:
    from repro.experiments.humanoid import walking as HW

    return Study(
        "H", ("H-F1", "H-F7", "H-C1"), HW.walk_config,
        parts=(Part("open_loop", 24, 1, trial=HW.open_loop_trial),
               Part("fig7", 1, 2, run=h_f7_runs),
               Part("counts", 6, 3, run=h_c1_runs)),
        summarise=lambda data, cfg: {"H-F1": HW.summarise_f1(data["open_loop"]),
                                     "H-F7": h_f7(data["fig7"]), "H-C1": h_c1(data["counts"])},
        choices=(
            Choice("slippage.mu_theta", tuple(np.radians(d) for d in (-0.5, -1.0, -1.5)),
                   "nb 05, Reconstruction: slip yaw N(-1.0 deg, 1.5 deg) per step"),
            Choice("slippage.sigma_theta", tuple(np.radians(d) for d in (0.75, 1.5, 3.0)),
                   "nb 05, Reconstruction: slip yaw spread"),
            Choice("slippage.mu_side", (-0.0015, -0.003, -0.006),
                   "nb 05, Reconstruction: sideways slip N(-0.3, 0.5) cm"),
        ), n_joint=1,
        notes={"deviation": "H-C1: 6 seeds per task and controller instead of the "
                            "notebook's 20, to fit the time budget; H-F1 and H-F7 as the "
                            "notebook (24 open-loop walks, one run per H-F7 case)"})


STUDIES: dict[str, Callable[[], Study]] = {"H": _h_study, "T": _t_study, "M": _m_study,
                                           "K": _k_study, "P": _p_study}
