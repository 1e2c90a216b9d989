"""Experiments of Kluge 2002 (notebook 04): determinism, the failure cases, T-A1 scenarios."""

import numpy as np
import pytest

from repro.experiments import kluge as K

SMALL = K.SceneConfig(n_people=10, n_cycles=12)


def _signature(sc):
    return [(c.pose.round(9).tolist(), c.cog.round(9).tolist(),
             {m: v.tolist() for m, v in c.ids.items()}) for c in sc.log]


def test_station_run_is_deterministic():
    a = K.run_station(SMALL, seed=3)
    b = K.run_station(SMALL, seed=3)
    c = K.run_station(SMALL, seed=4)
    assert _signature(a) == _signature(b)
    assert _signature(a) != _signature(c)
    assert len(a.log) == SMALL.n_cycles


def test_trial_tc1_records():
    rows = K.trial_tc1(SMALL, seed=1)
    assert [r["method"] for r in rows] == ["flow", "greedy"]
    for r in rows:
        assert 0 < r["num_objects"]
        assert r["mota"] <= 1.0
        assert 0 <= r["motp"] <= SMALL.mot_max_dist
        assert r["objects_per_scan"] > 0


def test_scan_rate_must_fit_world_step():
    with pytest.raises(ValueError, match="scan_hz"):
        K.run_station(K.SceneConfig(n_people=2, n_cycles=1, scan_hz=7.0), seed=0)


def test_gate_follows_scan_rate():
    assert K.SceneConfig(scan_hz=3.0).gate == pytest.approx(2.0 / 3.0 + 0.3)
    assert K.SceneConfig(scan_hz=10.0).gate == pytest.approx(0.5)


def test_failure_occlusion_loses_track():
    r = K.failure_occlusion()
    assert r["hidden_cycles"] == 1
    assert r["n_track_ids"] == 2


def test_failure_shift_depends_on_radius():
    wide = K.failure_shift()
    tight = K.failure_shift(gate=0.5)
    assert wide["gate"] > wide["spacing"] > tight["gate"]
    assert wide["wrong_assignments"]["flow"] > 0
    assert tight["wrong_assignments"]["flow"] == 0


def test_failure_merge_loses_one_track():
    r = K.failure_merge(n_cycles=14)
    assert len(r["rows"][0]["tracks"]) == 2  # apart: two objects, two tracks
    assert min(len(x["tracks"]) for x in r["rows"][8:]) == 1  # merged: one survives
    first = next(x["cycle"] for x in r["rows"] if x["objects_near"] == 1)
    assert [x["cycle"] for x in r["rows"] if x["merge_hint"]] == [first]


def test_obstruction_scenarios():
    blk = K.run_obstruction("blocker", seed=0, n_cycles=70)
    assert blk["detections"] >= 1 and blk["false_alarms"] == 0
    assert [e["response"] for e in blk["events"]][:2] == ["inform", "stop_and_ask"]
    pas = K.run_obstruction("passers", seed=0, n_cycles=60)
    assert pas["false_alarms"] == 0
    with pytest.raises(ValueError):
        K.run_obstruction("bogus", seed=0)


def test_guide_trial_short():
    r = K.trial_guide(K.SceneConfig(methods=("flow",), n_people=2), seed=0, max_cycles=20)
    assert 0 < r["cycles_tracked"] <= 20
    st = K.following_stats(r["scene"])
    assert 0 <= st["guide_tracked_frac"] <= 1
    assert np.isfinite(st["median_guide_dist_m"])
