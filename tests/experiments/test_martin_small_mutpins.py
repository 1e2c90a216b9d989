"""Martin: M-F5/F6's shares from fake band units (the renders are slow), which head position
each image of a sweep is taken at (on a stand-in simulator), and the single filter's variant
name."""

from __future__ import annotations

import types

import numpy as np

from repro.experiments.martin import analysis as MA
from repro.experiments.martin import scene as MS


def test_m_f5_f6_reports_the_share_of_counts_in_the_band(monkeypatch):
    ns = types.SimpleNamespace
    view = {"lights": ns(count=2), "doors": ns(count=1), "image": None,
            "lights_geo": ns(in_view=3, resolved=2), "doors_geo": ns(in_view=1, resolved=1)}
    monkeypatch.setattr(MA, "fig5_views", lambda c: {"A west end, facing E": view})
    monkeypatch.setattr(MA, "detect_doors", lambda img, min_aspect: ns(count=1))
    monkeypatch.setattr(MA, "labelled", lambda m, n, s: {"doors_before": np.array([1, 2, 3, 4]),
                                                         "det": np.array([[0, 1]] * 4)})
    monkeypatch.setattr(MA, "corridor_renders", lambda data: np.array([True] * 4))
    u = {"det": np.array([1, 2, 3, 4]), "lo": np.array([1, 1, 1, 1]),
         "hi": np.array([2, 2, 3, 3]), "in_band": np.array([True, True, True, False]),
         "in_band1": np.array([True, True, True, True])}
    monkeypatch.setattr(MA, "band_units", lambda c, data: {"light": u, "door": u})
    out = MA.m_f5_f6(ns(martin=None, sensor_seed=0), 1)
    assert out["light_in_band"] == 0.75 and out["door_in_band"] == 0.75
    assert out["light_in_band1"] == 1.0 and out["light_over"] == 0.25
    assert out["n_doors_changed"] == 3 and out["n_renders"] == 4


def test_observe_takes_the_left_image_at_plus_and_the_right_at_minus_90_degrees(monkeypatch):
    monkeypatch.setattr(MS, "sensations", lambda cfg, ahead, left, right: (ahead, left, right))
    me = types.SimpleNamespace(side_image=lambda side: f"side{side:+d}",
                               ahead_image=lambda: "ahead", advance=lambda dt: None,
                               cfg=types.SimpleNamespace(sweep_hz=1.0))
    assert MS.OfficeSim.observe(me) == ("ahead", "side+1", "side-1")


def test_a_trial_without_variants_labels_its_rows_main():
    from dataclasses import replace

    from repro.experiments.martin import MartinConfig, trial_localization
    from repro.experiments.martin.map import topomap_from_spec
    from repro.experiments.martin.trials import load_spec

    cfg = MartinConfig()
    n = topomap_from_spec(load_spec(cfg.world)).n_states
    tables = tuple(np.full((9, n), 1 / 9) for _ in range(3))  # uninformative sensations
    rows = trial_localization(replace(cfg, sensor_tables=tables, n_steps=0), 0)
    assert [(r["variant"], r["step"]) for r in rows] == [("main", 0)]
