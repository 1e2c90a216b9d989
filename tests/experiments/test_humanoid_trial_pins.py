"""The PnP trial's rows pinned with a scripted localize: one row per noise level with its
fields, every level drawn from a generator seeded with the trial's seed (common random
numbers), the pose error only when the pose was found, the height error against the eye
height."""

from __future__ import annotations

import math
import types
from dataclasses import replace

import numpy as np

from repro.experiments.humanoid import perception as H


def test_trial_rows_from_a_scripted_localize(monkeypatch):
    draws = []

    def localize(w, pts, pose, camera, rng, sigma_px):
        draws.append(rng.random())
        lost = sigma_px > 2.0
        return types.SimpleNamespace(pose=np.asarray(pose, float) + [0.3, 0.4, 0.0],
                                     lost=lost, n_visible=40, n_inliers=int(30 - sigma_px),
                                     height=camera.eye_height + 0.25, rms_px=1.5 * sigma_px)

    monkeypatch.setattr(H, "localize", localize)
    cfg = replace(H.HumanoidConfig(), sigmas=(0.5, 1.0, 3.0))
    rows = H.trial(cfg, seed=7)
    assert draws == [np.random.default_rng(7).random()] * 3
    assert [r["sigma_px"] for r in rows] == [0.5, 1.0, 3.0]
    for r in rows:
        assert list(r) == ["sigma_px", "lost", "n_visible", "n_inliers", "pos_err_m",
                           "head_err_deg", "height_err_m", "rms_px"]
        assert r["n_visible"] == 40 and r["n_inliers"] == int(30 - r["sigma_px"])
        assert r["height_err_m"] == 0.25 and r["rms_px"] == 1.5 * r["sigma_px"]
    assert [r["lost"] for r in rows] == [False, False, True]
    assert abs(rows[0]["pos_err_m"] - 0.5) < 1e-12 and rows[0]["head_err_deg"] == 0.0  # 3-4-5
    assert math.isnan(rows[2]["pos_err_m"]) and math.isnan(rows[2]["head_err_deg"])
