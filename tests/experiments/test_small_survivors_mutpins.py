"""Small behaviours that survivors of the sampled experiments mutation run changed: Table 1's
paper reading, a walk's summary (lost flag, lateral end offset) and the static pan policy."""

from __future__ import annotations

import types

import numpy as np


def test_paper_reason_needs_the_right_to_win_scenario_2_without_eccentricity():
    from repro.experiments.humanoid.items_perception import _paper_reason

    w = {"s1_best": "middle", "s2_best": "left", "s2_best_no_e": "right"}
    assert _paper_reason(w) is True
    assert _paper_reason({**w, "s2_best_no_e": "left"}) is False
    assert _paper_reason({**w, "s2_best": "middle"}) is False


def _run(outcome, thetas, xy):
    steps = [{"x": x, "y": y, "theta": th, "n_visible": 4} for (x, y), th in zip(xy, thetas,
                                                                                   strict=True)]
    return types.SimpleNamespace(outcome=outcome, t=2.0, distance=3.0, lost_distance=np.nan,
                                 steps=steps)


def test_walk_summary_flags_lost_runs_and_measures_the_lateral_offset_in_the_start_frame():
    from repro.experiments.humanoid.walking import _summary

    cfg = types.SimpleNamespace(task="straight")
    # facing +y (heading pi/2): 2 m forward along y, 0.5 m to the right (-x is left)
    r = _run("lost", [np.pi / 2, np.pi / 2], [(1.0, 1.0), (1.5, 3.0)])
    out = _summary(r, cfg)
    assert out["lost"] is True and out["steps"] == 2
    assert np.isclose(out["lateral_end_m"], -0.5)  # left is +: -sin(h) dx + cos(h) dy
    assert np.isclose(out["net_m"], np.hypot(0.5, 2.0))
    assert _summary(_run("reached", [0.0, 0.0], [(0, 0), (1, 0)]), cfg)["lost"] is False


def test_static_policy_keeps_the_camera_where_it_is():
    from repro.experiments.porta.config import PortaConfig
    from repro.experiments.porta.episode import _choose

    cfg = PortaConfig(policy="static")
    assert cfg.fixed_stride != 0
    assert _choose(cfg, None, None, 3, np.random.default_rng(0)) == (3, None)


def test_approach_summary_takes_the_last_pose_when_the_population_never_falls():
    import pandas as pd

    from repro.experiments.humanoid.perception import approach_summary

    df = pd.DataFrame({"e": [0.1, 0.5, 0.2], "d": [0.3, 0.2, 0.9], "e_n": [0.1, 0.9, 0.2],
                       "d_n": [0.3, 0.2, 0.9], "p": [2.0, 3.0, 4.0],
                       "distance_m": [3.0, 2.0, 1.0]})
    out = approach_summary(df)
    assert out["dist_p_falls"] == 1.0  # the population peaks at the last pose: no fall
    falls = approach_summary(df.assign(p=[2.0, 4.0, 3.0]))
    assert falls["dist_p_falls"] == 1.0 and falls["p_max"] == 4.0


def test_h_f4_uses_the_plain_dispersion_unless_asked_for_the_covariance(monkeypatch):
    from dataclasses import replace

    from repro.experiments.humanoid import items_perception as HP
    from repro.experiments.humanoid.perception import HumanoidConfig

    C = np.array([[0.0, 3.0, 2.0], [0.0, 1.5, 0.5]])
    monkeypatch.setattr(HP, "evaluate_scenarios",
                        lambda cfg, where: {1: types.SimpleNamespace(C=C)})
    monkeypatch.setattr(HP, "f4_summary", lambda d: {"d": d[1].tolist()})
    cfg = HumanoidConfig()
    assert cfg.dispersion != "covariance"
    assert HP.h_f4(cfg)["d"] == [3.0, 1.5]
    assert HP.h_f4(replace(cfg, dispersion="covariance"))["d"] == [1.5, 1.5]
