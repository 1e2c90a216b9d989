"""Paper T: its reference, its notebook and the registry entry of every item.

Each item function ``t_xx(config, n_seeds) -> dict`` returns exactly what notebook 04 records
as ``results/<ITEM>.json``; the runs behind it come from :mod:`repro.experiments.kluge.runs`
(computed once per process, so the notebook's figures and the item read the same runs).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from repro.experiments.kluge.analysis import pedestrian_coverage, person_tracks, tc1_summary
from repro.experiments.kluge.config import KlugeConfig
from repro.experiments.kluge.runs import (
    cost_runs,
    failure_runs,
    following_runs,
    guide_runs,
    obstruction_runs,
    scale_runs,
    station_run,
    tc1_sweeps,
)
from repro.experiments.kluge.trials import scale_summary
from repro.registry import Control, Item, Paper
from repro.tracking.association import (
    DENSE_LIMIT,
    assignment_cost,
    brute_force_assign,
    cost_matrix,
    flow_assign,
    flow_assign_networkx,
    greedy_assign,
)
from repro.tracking.obstruction import ObstructionParams

PAPER = Paper(
    letter="T",
    notebook="04_tracking_moving_objects",
    short="Kluge: tracking multiple moving objects in populated public environments",
    authors="Boris Kluge",
    title="Tracking Multiple Moving Objects in Populated, Public Environments",
    venue=("In G. D. Hager, H. I. Christensen, H. Bunke, R. Klein (eds.), Sensor Based Intelligent"
           " Robots, Lecture Notes in Computer Science 2238, Springer"),
    year=2002,
    from_text="author and title (the text is the same volume as the Kröse paper)",
)


# ------------------------------------------------------------------------------ T-M1

def t_m1(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-M1: on ``n_seeds`` small random cases (1 to ``cfg.m1_max_objects`` objects per scan,
    from ``default_rng(cfg.m1_case_seed)``), how often the fast flow, the sequential greedy
    search and networkx's literal network find the brute-force optimum (most pairs, then the
    least total distance)."""
    rng = np.random.default_rng(cfg.m1_case_seed)
    n_flow = n_greedy = n_nx = 0
    for _ in range(n_seeds):
        n, m = rng.integers(1, cfg.m1_max_objects + 1, 2)
        old = rng.uniform(0, 3, (n, 2))
        new = rng.uniform(0, 3, (m, 2))
        c = cost_matrix(old, new)
        best = assignment_cost(c, *brute_force_assign(old, new, cfg.m1_gate))
        f = assignment_cost(c, *flow_assign(old, new, cfg.m1_gate))
        g = assignment_cost(c, *greedy_assign(old, new, cfg.m1_gate))
        x = assignment_cost(c, *flow_assign_networkx(old, new, cfg.m1_gate))
        n_flow += f[0] == best[0] and abs(f[1] - best[1]) < 1e-9
        n_greedy += g[0] == best[0] and abs(g[1] - best[1]) < 1e-9
        n_nx += x[0] == best[0] and abs(x[1] - best[1]) < 1e-5  # networkx: integer costs
    return {"n_cases": n_seeds, "flow_optimal_frac": n_flow / n_seeds,
            "greedy_optimal_frac": n_greedy / n_seeds, "networkx_optimal_frac": n_nx / n_seeds}


# ------------------------------------------------------------------------------ T-C1, T-C2

def t_c1(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-C1: the method under test (``cfg.tc1_method_under_test``, the flow) against greedy on
    the same scans, paired per seed: CLEAR-MOT and the correspondence errors between
    consecutive scans (:func:`~repro.experiments.kluge.analysis.tc1_summary` of
    :func:`tc1_sweeps`)."""
    return tc1_summary(tc1_sweeps(cfg, n_seeds), under_test=cfg.tc1_method_under_test)


def t_c2(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-C2: growth exponents of the association's cost (flow and networkx, log-log fit over
    ``cfg.c2_sizes``), networkx's time over the flow's in the same run, whether the two
    assignments are identical at every size, and the time of one cycle (segmentation of a
    synthetic 361-beam scan + association).  Times are this machine's (context); ``n_seeds``
    is not used (one timing run)."""
    from repro.benchmarks.tracking import growth_exponent

    runs = cost_runs(cfg)
    g = pd.DataFrame(runs["growth"])
    small, large = g[g.n <= 100], g[g.n >= 200]
    by_n = g.set_index("n")

    def exponent(part):  # NaN when fewer than two sizes fall in the range
        return growth_exponent(part.n, part.flow_s) if len(part) >= 2 else float("nan")

    def ratio(n):  # networkx's time over the flow's at n objects (NaN if n was not timed)
        return float(by_n.networkx_s[n] / by_n.flow_s[n]) if n in by_n.index else float("nan")

    return {"exp_flow": growth_exponent(g.n, g.flow_s),
            "exp_networkx": growth_exponent(g.n, g.networkx_s),
            "exp_flow_small": exponent(small), "exp_flow_large": exponent(large),
            "networkx_ratio_500": ratio(500), "networkx_ratio_1000": ratio(1000),
            "identical_all": bool(g.identical.all()),
            "dense_limit": int(round(DENSE_LIMIT ** 0.5)),
            "cycle_ms": runs["cycle_s"] * 1e3, "cycle_objects": runs["cycle_objects"]}


def scale_results(cfg: KlugeConfig) -> dict:
    """T-C2 at scale (recorded as ``T-C2/scale``): :func:`scale_summary` of each crowd size,
    keys ``<name>_<people>``."""
    return {f"{k}_{n}": v for n, sc in scale_runs(cfg).items()
            for k, v in scale_summary(sc).items()}


# ------------------------------------------------------------------------------ T-F4, T-A2

def t_f4(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-F4: the station run's cycles, end point, person-sized tracks and the pedestrians'
    coverage (:func:`~repro.experiments.kluge.analysis.pedestrian_coverage`) by the tracks of
    ``cfg.f4_method``, and for the flow also greedy's tracks of the same scans (``greedy_*``,
    the comparison that shows the figure does not tell the two apart); one seeded run
    (``n_seeds`` is not used)."""
    sc = station_run(cfg)
    out = {**t_f4_setup(cfg, n_seeds), "person_tracks": person_tracks(sc, cfg.f4_method),
           **pedestrian_coverage(sc, cfg.f4_method)}
    if cfg.f4_method == "flow":
        out.update({f"greedy_{k}": v for k, v in
                    t_f4(replace(cfg, f4_method="greedy"), n_seeds).items()
                    if k not in ("cycles", "end_x", "end_y", "end_dist_to_30_m10")})
    return out


def t_f4_setup(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-F4/setup: the station run's cycle count and where the wheelchair ended, against the
    paper's (30, -10)."""
    sc = station_run(cfg)
    end = sc.log[-1].pose[:2]
    return {"cycles": len(sc.log), "end_x": float(end[0]), "end_y": float(end[1]),
            "end_dist_to_30_m10": float(np.hypot(end[0] - 30, end[1] + 10))}


#: per-run counts of T-A2 whose totals are recorded
A2_TOTALS = ("contact_events", "contact_events_people", "contact_events_guide",
             "contact_events_static", "contact_events_robot_toward",
             "contact_events_toward_rav_empty", "contact_events_toward_out_of_view",
             "contact_events_by_wheelchair", "contact_events_by_object",
             "contact_events_by_neither", "guide_losses", "reacquisitions",
             "reacquisitions_correct", "reacquisitions_wrong", "guide_given_up",
             "rav_empty_cycles")
#: per-run columns of T-A2 kept for the spread tolerances
A2_PER_RUN = ("followed", "median_guide_dist_m", "guide_on_true_frac", "end_guide_dist_m",
              *A2_TOTALS)


def t_a2(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-A2: ``n_seeds`` guide-following runs in the station (:func:`following_runs`): runs
    followed, the guide track on the true guide, distances, every contact (and who moved
    into whom), losses and re-acquisitions, totals and per run."""
    df = following_runs(cfg, n_seeds)
    out = {"n_seeds": len(df), "n_cycles_run": cfg.station_cycles,
           "crowd_sees_robot": bool(cfg.a2_crowd_sees_robot),
           "avoids_obstacles": bool(cfg.scene.vo.avoid),
           "runs_followed": int(df.followed.sum()),
           "median_guide_on_true_frac": float(df.guide_on_true_frac.median()),
           "median_guide_dist_m": float(df.median_guide_dist_m.median()),
           "runs_with_contact": int((df.contact_events > 0).sum()),
           "contacts_per_run": df.contact_events.astype(int).tolist(),
           "min_clearance_m": float(df.min_clearance_m.min()),
           "n_cycles_total": int(df.n_cycles.sum()),
           "max_end_guide_dist_m": float(df.end_guide_dist_m.max()),
           "max_rav_empty_cycles_run": int(df.rav_empty_cycles.max())}
    for k in A2_TOTALS:
        out[f"{k}_total"] = int(df[k].sum())
    out["per_run"] = {k: df[k].astype(float).tolist() for k in A2_PER_RUN}
    if cfg.a2_blind_too and cfg.a2_crowd_sees_robot:  # the deciding comparison, same seeds
        blind = replace(cfg, a2_crowd_sees_robot=False, a2_blind_too=False)
        out.update({f"blind_{k}": v for k, v in t_a2(blind, n_seeds).items()})
    return out


# ------------------------------------------------------------------------------ T-F3

#: the paper's run: the guide tracked for 1073 cycles until occluded (Fig. 3)
PAPER_CYCLES = 1073
LOSS_CAUSES = ("occluded", "left field of view", "merged with another object",
               "association error")


def loss_hazard(cycles, lost, level: float = 0.95) -> dict:
    """The per-cycle hazard of losing the guide, for runs that each end at the first loss
    (``lost``) or are stopped (censored) after ``cycles``.

    A constant hazard h (memoryless losses) has the maximum-likelihood estimate h = k / N
    (k losses in N tracked cycles, censored runs counting their cycles).  Its interval at
    ``level``: when every run ended by a loss, N is a sum of k exponential lifetimes and
    ``2 h N ~ chi2(2k)`` gives the exact ``chi2(a/2, 2k) / 2N .. chi2(1 - a/2, 2k) / 2N``;
    with censored runs, the Poisson (Garwood) interval, whose upper end has 2k + 2 degrees of
    freedom.  The mean time to loss is 1/h (interval inverted).  ``paper_run_survival``: the
    probability under h that a run lasts the paper's 1073 cycles."""
    from scipy.stats import chi2

    k, n = int(np.sum(lost)), float(np.sum(cycles))
    a = 1.0 - level
    censored = k < len(np.atleast_1d(lost))
    lo = float(chi2.ppf(a / 2, 2 * k) / (2 * n)) if k else 0.0
    hi = float(chi2.ppf(1 - a / 2, 2 * k + 2 * censored) / (2 * n))
    h = k / n
    return {"n_losses": k, "exposure_cycles": int(n), "hazard": h, "hazard_ci_low": lo,
            "hazard_ci_high": hi, "mean_cycles_to_loss": 1 / h if k else float("inf"),
            "mean_ci_low": 1 / hi, "mean_ci_high": 1 / lo if lo > 0 else float("inf"),
            "paper_hazard": 1 / PAPER_CYCLES,
            "paper_run_survival": float(np.exp(-PAPER_CYCLES * h))}


def t_f3(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-F3: ``n_seeds`` guide runs on the parking place (:func:`guide_runs`), each until the
    guide's track is lost: cycles tracked per run, why each ended, and the loss hazard per
    cycle with its interval (:func:`loss_hazard`) against the paper's one run of 1073
    cycles."""
    df = guide_runs(cfg, n_seeds)
    cycles = [int(c) for c in df.cycles_tracked]
    causes = list(df.cause)
    lost = [c != "not lost" for c in causes]
    out = {"n_runs": len(df), "max_cycles": cfg.guide_max_cycles, "seeds": [int(x) for x in
                                                                               df.seed],
           "cycles_tracked": cycles, "causes": causes,
           "max_cycles_tracked": max(cycles), "median_cycles_tracked": float(np.median(cycles)),
           "n_censored": len(cycles) - sum(lost), **loss_hazard(cycles, lost),
           "keeps_guide_in_view": bool(cfg.scene.keep_guide_in_view)}
    for c in LOSS_CAUSES:
        out[f"n_{c.split()[0]}"] = sum(x == c for x in causes)
    out["n_lost_other"] = sum(lost) - out["n_occluded"]
    out["frac_losses_occluded"] = out["n_occluded"] / sum(lost) if any(lost) else 0.0
    return out


# ------------------------------------------------------------------------------ T-A1

def obstruction_table(runs: dict[str, list[dict]]) -> pd.DataFrame:
    """One row per obstruction run: scenario, seed, detections, false alarms, whether the
    robot gave up, the people who entered the supervised area and the responses in order."""
    return pd.DataFrame([{"scenario": m, "seed": k, "detections": r["detections"],
                          "false_alarms": r["false_alarms"], "gave_up": r["gave_up"],
                          "people_in_area": len(r["people_in_area"]),
                          "responses": " > ".join(e["response"] for e in r["events"])}
                         for m, rs in runs.items() for k, r in enumerate(rs)])


def t_a1(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-A1: ``n_seeds`` runs of each obstruction scenario (:func:`obstruction_runs`):
    blocker runs detected and ended by the full escalation, false alarms, passers-by in the
    supervised area, totals and per run."""
    runs = obstruction_runs(cfg, n_seeds)
    tab = obstruction_table(runs)
    blk, pas = tab[tab.scenario == "blocker"], tab[tab.scenario == "passers"]
    return {"n_runs_blocker": len(runs["blocker"]), "n_runs_passers": len(runs["passers"]),
            "blocker_runs_detected": int((blk.detections > 0).sum()),
            "blocker_runs_gave_up": int(blk.gave_up.sum()),
            "false_alarms_total": int(tab.false_alarms.sum()),
            "passers_in_area_total": int(pas.people_in_area.sum()),
            "per_run": {"blocker_detected": (blk.detections > 0).astype(float).tolist(),
                        "blocker_gave_up": blk.gave_up.astype(float).tolist(),
                        "false_alarms": tab.false_alarms.astype(float).tolist(),
                        "passers_in_area": pas.people_in_area.astype(float).tolist()}}


# ------------------------------------------------------------------------------ T-C3

def t_c3(cfg: KlugeConfig, n_seeds: int) -> dict:
    """T-C3: what happens in each scripted failure scene of section 6 (:func:`failure_runs`;
    deterministic, ``n_seeds`` is not used)."""
    f = failure_runs(cfg)
    occ, shift, merge = f["occlusion"], f["shift"], f["merge"]
    return {"occlusion_hidden_cycles": occ["hidden_cycles"],
            "occlusion_track_ids": occ["n_track_ids"],
            "shift_gate": shift["gate"], "shift_spacing": shift["spacing"],
            "shift_wrong_flow": shift["wrong_assignments"]["flow"],
            "shift_wrong_greedy": shift["wrong_assignments"]["greedy"],
            "shift_wrong_flow_tight_gate": f["shift_tight"]["wrong_assignments"]["flow"],
            "merge_min_tracks": min(len(r["tracks"]) for r in merge["rows"][8:]),
            "merge_first_merged_cycle": next(r["cycle"] for r in merge["rows"]
                                             if r["objects_near"] == 1),
            "merge_hint_cycles": [r["cycle"] for r in merge["rows"] if r["merge_hint"]]}


# ------------------------------------------------------------------------------ controls

def _no_guide_turn(c: KlugeConfig) -> KlugeConfig:
    """T-F3's control: the wheelchair's heading follows its velocity only."""
    return replace(c, scene=replace(c.scene, keep_guide_in_view=False))


def _no_velocity_obstacles(c: KlugeConfig) -> KlugeConfig:
    """T-A2's control: the reachable velocity closest to v_g, CV ignored (its crowd sees the
    wheelchair, as in the judged runs; no blind-crowd comparison)."""
    return replace(c, scene=replace(c.scene, vo=replace(c.scene.vo, avoid=False)),
                   a2_blind_too=False)


#: T-A1's control: every blocking object is an obstruction at once (all thresholds 0)
NO_COUNTERS = ObstructionParams(max_entries=0, max_current=0.0, max_overall=0.0)


# ------------------------------------------------------------------------------ the registry

ITEMS = (
    Item(
        "T-F3", compute=t_f3, config=KlugeConfig, n_seeds=20, seconds=85,
        control=Control(config=_no_guide_turn),
        figure="T-F3_guide_trajectory",
        caption="Kluge, Fig. 3: outdoor trajectory of a guide tracked for 1073 cycles",
    ),
    Item(
        "T-F4", compute=t_f4, config=KlugeConfig, n_seeds=1, seconds=3,
        figure="T-F4_station_tracks",
        caption="Kluge, Fig. 4: trajectories of objects tracked in the railway station of Ulm",
        animation="T-F4_station.gif",
    ),
    Item("T-F4/setup", compute=t_f4_setup, config=KlugeConfig, n_seeds=1, seconds=3),
    Item(
        "T-A1", compute=t_a1, config=KlugeConfig, n_seeds=5, seconds=5,
        control=Control(config=lambda c: replace(c, obstruction=NO_COUNTERS)),
        figure="T-A1_obstruction",
        caption="Kluge, section 4: obstruction detection with counters and an escalating response",
    ),
    Item(
        "T-A2", compute=t_a2, config=KlugeConfig, n_seeds=10, seconds=40,
        control=Control(config=_no_velocity_obstacles),
        figure="T-A2_velocity_obstacles",
        caption="Kluge, section 4: motion coordination with a guide by velocity obstacles",
    ),
    Item("T-M1", compute=t_m1, config=KlugeConfig, n_seeds=300, seconds=1),
    Item(
        "T-C1", compute=t_c1, config=KlugeConfig, n_seeds=20, seconds=50,
        control=Control(config=lambda c: replace(c, tc1_method_under_test="greedy")),
        figure="T-C1_clear_mot",
        caption=("Kluge, text: flow-based correspondence is considerably more robust than greedy "
                 "nearest neighbour"),
    ),
    Item("T-C2", compute=t_c2, config=KlugeConfig, n_seeds=1, seconds=6),
    Item("T-C3", compute=t_c3, config=KlugeConfig, n_seeds=1, seconds=1),
)
