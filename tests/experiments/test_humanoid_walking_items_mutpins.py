"""H-C1's and H-F7's numbers from fake run tables (the runs are slow; what is pinned is how
the items name them), and run_config's sharing of runs that cannot differ."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd

from repro.experiments.humanoid import items_walking as HW
from repro.experiments.humanoid.walking import WalkConfig


def _table(seeds=(0, 1)):
    rows = []
    for task in HW.TASKS:
        for ctl in ("persistent", "centroid"):
            for init, seed in zip(HW.INITS, seeds, strict=True):
                ok = task == "reach" and ctl == "persistent" and init == "left"
                rows.append({"task": task, "controller": ctl, "init": init, "seed": seed,
                             "success": ok, "lost": not ok, "net_m": 1.0,
                             "outcome": "reached" if ok else "lost",
                             "switch_before_loss": False, "loss": "angle flip",
                             "iso_at_jump": 0.0, "iso_frac": 0.0})
    return pd.DataFrame(rows)


def test_h_c1_names_the_tested_controllers_success_rate_per_task(monkeypatch):
    monkeypatch.setattr(HW, "c1_runs", lambda cfg, n: _table())
    out = HW.h_c1(WalkConfig(), 2)
    assert out["tested"] == "persistent" and out["baseline"] == "centroid"
    assert out["pers_reach"] == 0.5 and out["pers_circle"] == 0.0
    assert out["pers_lost_reach"] == 0.5


def test_h_f7_names_the_tested_and_baseline_controllers(monkeypatch):
    seeds = HW.f7_seeds(2)
    monkeypatch.setattr(HW, "c1_runs",
                        lambda cfg, n: _table((seeds["left"], seeds["right"])))
    out = HW.h_f7(WalkConfig(), 2)
    assert out["tested"] == "persistent" and out["baseline"] == "centroid"
    assert out["pers_success"] == 1 and out["cent_lost"] == 4


def test_run_config_resets_the_eq7_weights_of_a_controller_that_does_not_read_them():
    d = WalkConfig()
    cfg = WalkConfig(task="reach", controller="centroid")
    cfg = replace(cfg, control=replace(cfg.control, weights=(0.2, 0.2, 0.6)))
    assert HW.run_config(cfg).control.weights == d.control.weights
    pers = replace(cfg, controller="persistent")
    assert HW.run_config(pers).control.weights == (0.2, 0.2, 0.6)
