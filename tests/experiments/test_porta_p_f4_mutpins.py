"""P-F4's numbers from fake runs (the runs are slow; what is pinned is how the item names
them) and policy_runs' frame, from fake sweeps: one row index over all the sweeps."""

from __future__ import annotations

import pandas as pd

from repro.experiments.porta import items as PI
from repro.experiments.porta import trials as PT
from repro.experiments.porta.config import PortaConfig


def test_p_f4_names_the_median_run_and_the_ablation_fractions(monkeypatch):
    monkeypatch.setattr(PI, "main_runs", lambda cfg, n, proposal=None, policies=None:
                        "other" if proposal else "main")
    monkeypatch.setattr(PI, "ablation_runs", lambda cfg, n, name, policies: "ablated")
    monkeypatch.setattr(PI, "final_states", lambda df, tv: [0, 1, 2])
    med = {"test": 1, "seed": 4, "final_error_cm": 12.5, "first_spread_m2": 0.75,
           "final_spread_m2": 0.01, "collapsed": True, "correct": False}
    monkeypatch.setattr(PI, "median_run", lambda runs: med)
    monkeypatch.setattr(PI, "collapse_summary",
                        lambda df, t, tv, suffix="": {f"frac_collapsed{suffix}": df})
    out = PI.p_f4(PortaConfig(deciding=True), 3)
    assert out["median_test"] == 2 and out["median_seed"] == 4
    assert out["median_first_spread_m2"] == 0.75 and out["median_final_spread_m2"] == 0.01
    assert out["frac_collapsed"] == "main" and out["frac_collapsed_other"] == "other"
    assert out["frac_collapsed_ablated"] == "ablated"
    assert out["n_runs"] == 3


def test_policy_runs_numbers_the_rows_of_all_sweeps_in_one_index(monkeypatch):
    def sweep(cfg, n, root):
        return pd.DataFrame({"policy": [cfg.policy] * 2, "test": [cfg.test_index] * 2})

    monkeypatch.setattr(PT, "sweep", sweep)
    df = PT.policy_runs(PortaConfig(), 1, policies=("entropy", "random"))
    assert list(df.index) == list(range(8))
    assert list(df["policy"]) == ["entropy"] * 4 + ["random"] * 4
    assert list(df["test"]) == [0, 0, 1, 1, 0, 0, 1, 1]


def test_episode_records_the_camera_at_the_robots_position_turned_by_the_pan():
    import numpy as np

    from repro.experiments.porta import run_episode, test_robot_pose
    from repro.geometry import wrap_angle

    cfg = PortaConfig(n_particles=30, n_images=2)
    robot = test_robot_pose(cfg)
    assert robot[0] != robot[1]
    ep = run_episode(cfg, 0)
    for cam, pan in zip(ep["camera"], ep["pan_deg"], strict=True):
        np.testing.assert_allclose(cam[:2], robot[:2])
        assert np.isclose(cam[2], wrap_angle(robot[2] + np.deg2rad(pan)))
