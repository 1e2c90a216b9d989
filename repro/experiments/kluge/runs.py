"""The runs behind notebook 04's items, each computed once per process (:func:`shared`).

Every function takes the items' :class:`~repro.experiments.kluge.config.KlugeConfig` (and a
seed count) and returns the raw runs: the scenes, the sweeps' DataFrames.  The item functions
(:mod:`repro.experiments.kluge.items`) summarise them into the recorded results; the notebook
plots from the same objects, so a figure and its row come from one run.  The objects are
shared between callers: read them, do not change them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from repro.experiments.kluge.config import KlugeConfig, scene_config
from repro.experiments.kluge.failures import failure_merge, failure_occlusion, failure_shift
from repro.experiments.kluge.scene import Scene
from repro.experiments.kluge.trials import (
    run_guide,
    run_obstruction,
    run_scale,
    run_station,
    trial_following,
    trial_tc1,
)
from repro.registry import shared
from repro.runner import run_trials
from repro.tracking.association import flow_assign
from repro.tracking.segmentation import segment_scan

__all__ = ["tc1_sweeps", "station_run", "following_runs", "guide_runs", "obstruction_runs",
           "failure_runs", "scale_runs", "cost_runs", "tc1_counts", "median_run"]

OBSTRUCTION_MODES = ("blocker", "passers")


def tc1_counts(n_seeds: int) -> dict[float, int]:
    """Seeds per scan rate of T-C1: ``n_seeds`` at the paper's 3 Hz, half of them at 1 Hz and
    three in ten at 15 Hz (the notebook's 20, 10 and 6)."""
    if n_seeds < 1:
        raise ValueError(f"T-C1: n_seeds must be at least 1, got {n_seeds}")
    return {3.0: n_seeds, 1.0: max(1, n_seeds // 2), 15.0: max(1, 3 * n_seeds // 10)}


@shared
def tc1_sweeps(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    """T-C1: the station with every method of ``cfg.tc1_methods`` tracking the same scans, at
    each rate of ``cfg.tc1_rates`` (``cfg.tc1_seconds`` per trial, ``cfg.tc1_seconds_15hz``
    at 15 Hz) with the seed counts of :func:`tc1_counts`; one row per trial and method
    (:func:`~repro.experiments.kluge.trials.trial_tc1`)."""
    roots = {3.0: cfg.tc1_root_seed_3hz, 1.0: cfg.tc1_root_seed_1hz,
             15.0: cfg.tc1_root_seed_15hz}
    counts = tc1_counts(n_seeds)
    unknown = sorted(set(map(float, cfg.tc1_rates)) - set(roots))
    if unknown:
        raise ValueError(f"tc1_rates: {unknown} Hz is not one of the swept rates 1, 3, 15 Hz")
    frames = []
    for hz in sorted(float(h) for h in cfg.tc1_rates):  # 1, 3, 15 Hz: the notebook's order
        secs = cfg.tc1_seconds_15hz if hz == 15.0 else cfg.tc1_seconds
        sc = scene_config(cfg, n_cycles=int(round(secs * hz)), scan_hz=hz,
                          methods=tuple(cfg.tc1_methods))
        frames.append(run_trials(trial_tc1, sc, n_seeds=counts[hz], root_seed=roots[hz],
                                 workers=None))
    return pd.concat(frames, ignore_index=True)


@shared
def station_run(cfg: KlugeConfig) -> Scene:
    """T-F4 (and the detailed run of T-A2): the station for ``cfg.station_cycles`` cycles,
    seed ``cfg.f4_seed``, with scan points kept for the animation; the flow and the greedy
    tracker on the same scans, the wheelchair driven by the flow's tracks."""
    return run_station(scene_config(cfg, n_cycles=cfg.station_cycles, record_points=True),
                       seed=cfg.f4_seed)


@shared
def following_runs(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    """T-A2: ``n_seeds`` station runs of ``cfg.station_cycles`` cycles following the guide
    (flow tracker), one row each (:func:`~repro.experiments.kluge.analysis.following_stats`)
    plus ``followed``: the guide track on the true guide in >= 90 % of the cycles and the
    wheelchair within 3 m of the guide at the end."""
    sc = scene_config(cfg, n_cycles=cfg.station_cycles, methods=("flow",))
    df = run_trials(trial_following, sc, n_seeds=n_seeds, root_seed=cfg.a2_root_seed)
    df["followed"] = (df.guide_on_true_frac >= 0.9) & (df.end_guide_dist_m <= 3.0)
    return df


@shared
def guide_runs(cfg: KlugeConfig, n_seeds: int) -> list[dict]:
    """T-F3: guide runs on the parking place (``cfg.parking_people`` passers-by, flow
    tracker), seeds 0 .. n_seeds - 1, each until the guide's track is lost or for
    ``cfg.guide_max_cycles`` cycles (:func:`~repro.experiments.kluge.trials.run_guide`, with
    its scene)."""
    sc = scene_config(cfg, methods=("flow",), n_people=cfg.parking_people)
    return [run_guide(sc, seed, max_cycles=cfg.guide_max_cycles) for seed in range(n_seeds)]


@shared
def obstruction_runs(cfg: KlugeConfig, n_seeds: int) -> dict[str, list[dict]]:
    """T-A1: ``n_seeds`` runs (seeds 0 ..) of each scenario, blocker and passers-by, with the
    obstruction parameters ``cfg.obstruction``."""
    return {m: [run_obstruction(m, seed=k, n_cycles=cfg.a1_cycles, params=cfg.obstruction,
                                cfg=cfg.scene) for k in range(n_seeds)]
            for m in OBSTRUCTION_MODES}


@shared
def failure_runs(cfg: KlugeConfig) -> dict:
    """T-C3: the scripted scenes of section 6 (occlusion, the shift at the edge of the view
    with the default and a 0.5 m local search, the merge)."""
    return {"occlusion": failure_occlusion(), "shift": failure_shift(),
            "shift_tight": failure_shift(gate=0.5), "merge": failure_merge()}


@shared
def scale_runs(cfg: KlugeConfig) -> dict[int, Scene]:
    """T-C2 at scale: the station with each crowd of ``cfg.scale_people``, the wheelchair
    standing, ``cfg.scale_cycles`` cycles, seed ``cfg.scale_seed``."""
    return {int(n): run_scale(scene_config(cfg, n_people=int(n), n_cycles=cfg.scale_cycles,
                                           methods=("flow",), guide=False),
                              seed=cfg.scale_seed) for n in cfg.scale_people}


@shared
def cost_runs(cfg: KlugeConfig) -> dict:
    """T-C2: seconds per association for ``cfg.c2_sizes`` objects at a constant density, the
    flow and networkx's literal network in the same run
    (:func:`repro.benchmarks.tracking.cost_growth`), and one cycle: segmentation of a
    synthetic 361-beam scan with ``cfg.c2_scan_objects`` people plus the association with the
    previous scan's objects (``cycle_s``, ``cycle_objects``).  Times are this machine's."""
    from repro.bench import per_call
    from repro.benchmarks.tracking import cost_growth, synthetic_scan

    r0, a0 = synthetic_scan(cfg.c2_scan_objects, seed=1)
    r1, a1 = synthetic_scan(cfg.c2_scan_objects, seed=2)
    prev = segment_scan(r0, a0, max_range=10.0).cog
    n_obj = len(segment_scan(r1, a1, max_range=10.0))
    t_cycle = per_call(lambda: flow_assign(prev, segment_scan(r1, a1, max_range=10.0).cog, 1.0))
    growth = cost_growth(sizes=tuple(cfg.c2_sizes), networkx_up_to=max(cfg.c2_sizes))
    return {"growth": growth, "cycle_s": t_cycle, "cycle_objects": n_obj}


def median_run(runs: list[dict]) -> dict:
    """The run of median length (the lower middle one for an even count; stable order)."""
    order = np.argsort([r["cycles_tracked"] for r in runs], kind="stable")
    return runs[int(order[len(order) // 2])]
