"""The runs behind notebook 04's items, each computed once per process (:func:`shared`).

Every function takes the items' :class:`~repro.experiments.kluge.config.KlugeConfig` (and a
seed count) and returns the raw runs: the scenes, the sweeps' DataFrames.  The item functions
(:mod:`repro.experiments.kluge.items`) summarise them into the recorded results; the notebook
plots from the same objects, so a figure and its row come from one run.  A run is keyed by
the fields it reads only (:func:`_view`), so an item's negative control that changes only how
the runs are scored (T-C1, T-F4) reuses them.  The objects are shared between callers: read
them, do not change them.
"""

from __future__ import annotations

import json
from dataclasses import fields, replace

import numpy as np
import pandas as pd

from repro.experiments.kluge.config import KlugeConfig, scene_config
from repro.experiments.kluge.failures import failure_merge, failure_occlusion, failure_shift
from repro.experiments.kluge.scene import Scene
from repro.experiments.kluge.trials import (
    GuideConfig,
    run_guide,
    run_obstruction,
    run_scale,
    run_station,
    trial_following,
    trial_guide,
    trial_tc1,
)
from repro.registry import shared
from repro.runner import run_trials
from repro.tracking.association import flow_assign
from repro.tracking.segmentation import segment_scan

__all__ = ["tc1_sweeps", "station_run", "following_runs", "following_detail", "guide_runs",
           "guide_config", "guide_replay", "obstruction_runs", "failure_runs", "scale_runs",
           "cost_runs", "tc1_counts", "median_run", "study_record"]

OBSTRUCTION_MODES = ("blocker", "passers")


def _view(cfg: KlugeConfig, *names: str) -> KlugeConfig:
    """``cfg`` with every field but ``scene`` and ``names`` at its default: the key of a run
    that reads only those."""
    keep = {"scene", *names}
    return replace(KlugeConfig(), **{f.name: getattr(cfg, f.name) for f in fields(cfg)
                                     if f.name in keep})


def tc1_counts(n_seeds: int) -> dict[float, int]:
    """Seeds per scan rate of T-C1: ``n_seeds`` at the paper's 3 Hz, half of them at 1 Hz and
    three in ten at 15 Hz (the notebook's 20, 10 and 6)."""
    if n_seeds < 1:
        raise ValueError(f"T-C1: n_seeds must be at least 1, got {n_seeds}")
    return {3.0: n_seeds, 1.0: max(1, n_seeds // 2), 15.0: max(1, 3 * n_seeds // 10)}


def tc1_sweeps(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    """T-C1: the station with every method of ``cfg.tc1_methods`` tracking the same scans, at
    each rate of ``cfg.tc1_rates`` (``cfg.tc1_seconds`` per trial, ``cfg.tc1_seconds_15hz``
    at 15 Hz) with the seed counts of :func:`tc1_counts`; one row per trial and method
    (:func:`~repro.experiments.kluge.trials.trial_tc1`)."""
    return _tc1_sweeps(_view(cfg, "tc1_methods", "tc1_rates", "tc1_seconds",
                             "tc1_seconds_15hz", "tc1_root_seed_3hz", "tc1_root_seed_1hz",
                             "tc1_root_seed_15hz"), n_seeds)


@shared
def _tc1_sweeps(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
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
        frames.append(run_trials(trial_tc1, sc, n_seeds=counts[hz], root_seed=roots[hz]))
    return pd.concat(frames, ignore_index=True)


def station_run(cfg: KlugeConfig) -> Scene:
    """T-F4: the station for ``cfg.station_cycles`` cycles, seed ``cfg.f4_seed``, with scan
    points kept for the animation; the flow and the greedy tracker on the same scans, the
    wheelchair driven by the flow's tracks; the pedestrians do not see the wheelchair."""
    return _station_run(_view(cfg, "station_cycles", "f4_seed"))


@shared
def _station_run(cfg: KlugeConfig) -> Scene:
    return run_station(scene_config(cfg, n_cycles=cfg.station_cycles, record_points=True),
                       seed=cfg.f4_seed)


def _following_config(cfg: KlugeConfig):
    return scene_config(cfg, n_cycles=cfg.station_cycles, methods=("flow",),
                        crowd_sees_robot=cfg.a2_crowd_sees_robot)


def following_runs(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    """T-A2: ``n_seeds`` station runs of ``cfg.station_cycles`` cycles following the guide
    (flow tracker; the pedestrians see the wheelchair if ``cfg.a2_crowd_sees_robot``), one row
    each (:func:`~repro.experiments.kluge.analysis.following_stats`) plus ``followed``: the
    guide track on the true guide in >= 90 % of the cycles and the wheelchair within 3 m of
    the guide at the end."""
    return _following_runs(_view(cfg, "station_cycles", "a2_root_seed",
                                 "a2_crowd_sees_robot"), n_seeds)


@shared
def _following_runs(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    df = run_trials(trial_following, _following_config(cfg), n_seeds=n_seeds,
                    root_seed=cfg.a2_root_seed)
    df["followed"] = (df.guide_on_true_frac >= 0.9) & (df.end_guide_dist_m <= 3.0)
    return df


def following_detail(cfg: KlugeConfig) -> Scene:
    """T-A2 in detail: one run of :func:`following_runs`'s setting with seed ``cfg.f4_seed``
    and scan points kept (the contacts of one run, one controller cycle)."""
    return _following_detail(_view(cfg, "station_cycles", "f4_seed", "a2_crowd_sees_robot"))


@shared
def _following_detail(cfg: KlugeConfig) -> Scene:
    return run_station(replace(_following_config(cfg), record_points=True), seed=cfg.f4_seed)


def guide_config(cfg: KlugeConfig) -> GuideConfig:
    """The config of T-F3's guide runs: ``cfg.scene`` on the parking place with
    ``cfg.parking_people`` passers-by, the flow tracker, ``cfg.guide_max_cycles``."""
    sc = scene_config(cfg, methods=("flow",), n_people=cfg.parking_people)
    return GuideConfig(**{f.name: getattr(sc, f.name) for f in fields(sc)},
                       max_cycles=cfg.guide_max_cycles)


def guide_runs(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    """T-F3: ``n_seeds`` guide runs on the parking place (:func:`guide_config`), each until the
    guide's track is lost (or ``cfg.guide_max_cycles``), root seed ``cfg.f3_root_seed``: one
    row per run (:func:`~repro.experiments.kluge.trials.trial_guide`).  ``python -m repro run
    kluge --trial guide --seeds N --root-seed R --set max_cycles=M`` runs the same."""
    return _guide_runs(_view(cfg, "parking_people", "guide_max_cycles", "f3_root_seed"),
                       n_seeds)


@shared
def _guide_runs(cfg: KlugeConfig, n_seeds: int) -> pd.DataFrame:
    return run_trials(trial_guide, guide_config(cfg), n_seeds=n_seeds,
                      root_seed=cfg.f3_root_seed)


def guide_replay(cfg: KlugeConfig, seed: int) -> dict:
    """One of :func:`guide_runs`' runs again, in this process, with its scene (the figure)."""
    gc = guide_config(cfg)
    return run_guide(gc, int(seed), max_cycles=gc.max_cycles)


def obstruction_runs(cfg: KlugeConfig, n_seeds: int) -> dict[str, list[dict]]:
    """T-A1: ``n_seeds`` runs (seeds 0 ..) of each scenario, blocker and passers-by, of
    ``cfg.a1_cycles`` cycles with the obstruction parameters ``cfg.obstruction``."""
    return _obstruction_runs(_view(cfg, "a1_cycles", "obstruction"), n_seeds)


@shared
def _obstruction_runs(cfg: KlugeConfig, n_seeds: int) -> dict[str, list[dict]]:
    return {m: [run_obstruction(m, seed=k, n_cycles=cfg.a1_cycles, params=cfg.obstruction,
                                cfg=cfg.scene) for k in range(n_seeds)]
            for m in OBSTRUCTION_MODES}


def failure_runs(cfg: KlugeConfig) -> dict:
    """T-C3: the scripted scenes of section 6 (occlusion, the shift at the edge of the view
    with the default and a 0.5 m local search, the merge); they set their own scenes and read
    nothing of ``cfg``."""
    return _failure_runs(KlugeConfig())


@shared
def _failure_runs(cfg: KlugeConfig) -> dict:
    return {"occlusion": failure_occlusion(), "shift": failure_shift(),
            "shift_tight": failure_shift(gate=0.5), "merge": failure_merge()}


def scale_runs(cfg: KlugeConfig) -> dict[int, Scene]:
    """T-C2 at scale: the station with each crowd of ``cfg.scale_people``, the wheelchair
    standing, ``cfg.scale_cycles`` cycles, seed ``cfg.scale_seed``."""
    return _scale_runs(_view(cfg, "scale_people", "scale_cycles", "scale_seed"))


@shared
def _scale_runs(cfg: KlugeConfig) -> dict[int, Scene]:
    return {int(n): run_scale(scene_config(cfg, n_people=int(n), n_cycles=cfg.scale_cycles,
                                           methods=("flow",), guide=False),
                              seed=cfg.scale_seed) for n in cfg.scale_people}


def cost_runs(cfg: KlugeConfig) -> dict:
    """T-C2: seconds per association for ``cfg.c2_sizes`` objects at a constant density, the
    flow and networkx's literal network in the same run
    (:func:`repro.benchmarks.tracking.cost_growth`), and one cycle: segmentation of a
    synthetic 361-beam scan with ``cfg.c2_scan_objects`` people plus the association with the
    previous scan's objects (``cycle_s``, ``cycle_objects``).  Times are this machine's."""
    return _cost_runs(_view(cfg, "c2_sizes", "c2_scan_objects"))


@shared
def _cost_runs(cfg: KlugeConfig) -> dict:
    from repro.bench import per_call
    from repro.benchmarks.tracking import cost_growth, synthetic_scan

    r0, a0 = synthetic_scan(cfg.c2_scan_objects, seed=1)
    r1, a1 = synthetic_scan(cfg.c2_scan_objects, seed=2)
    prev = segment_scan(r0, a0, max_range=10.0).cog
    n_obj = len(segment_scan(r1, a1, max_range=10.0))
    t_cycle = per_call(lambda: flow_assign(prev, segment_scan(r1, a1, max_range=10.0).cog, 1.0))
    growth = cost_growth(sizes=tuple(cfg.c2_sizes), networkx_up_to=max(cfg.c2_sizes))
    return {"growth": growth, "cycle_s": t_cycle, "cycle_objects": n_obj}


def median_run(cycles, items=None):
    """The index (or the element of ``items``) of the run of median length: the upper of the
    two middle ones for an even count, ties in their order."""
    order = np.argsort(np.asarray(cycles), kind="stable")
    k = int(order[len(order) // 2])
    return k if items is None else items[k]


def study_record(letter: str = "T") -> dict:
    """The stored robustness study of ``letter`` (``results/robustness/<L>.json``, written by
    ``make robustness``), from the first results directory that has it."""
    from repro.paths import results_search_path

    for d in results_search_path():
        p = d / "robustness" / f"{letter}.json"
        if p.exists():
            return json.loads(p.read_text())
    raise FileNotFoundError(f"results/robustness/{letter}.json: not found; run "
                            f"python -m repro.robustness {letter} (make robustness)")
