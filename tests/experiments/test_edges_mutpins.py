"""Edges of small experiment helpers pinned on hand-made inputs: Table 1's recomputation at
the ends of its rounding range and with the weights given, integer tables, a criterion of 0;
contact events at a gap of exactly 1.5 dt and without the object's speed; the guide on track
at exactly the CLEAR-MOT distance and for track 0; M-C1's setting labels from ``shown``; the
sensor model's defaults."""

from __future__ import annotations

from types import SimpleNamespace as NS

import numpy as np

import repro.experiments.humanoid as H
from repro.experiments.kluge import analysis as KA
from repro.experiments.martin import MartinConfig
from repro.experiments.martin import robustness as MR
from repro.experiments.martin import sensor as MS
from repro.humanoid.evaluate import SIDES

# with weights (0, 0, 1) only p counts, and p is printed exactly: f = p / |p| = 3/5, 4/5, 0
# for every input within the rounding (a d of 0 rounds down to below 0, clipped to 0)
C = {"left": (10, 1.0, 3), "middle": (20, 2.0, 4), "right": (30, 0.0, 0)}
F = [0.6, 0.8, 0.0]


def test_table1_recomputed_with_the_weights_given_and_at_the_rounding_range_ends():
    table = {1: {s: (*C[s], f - 0.005) for s, f in zip(SIDES, F, strict=True)},
             2: {s: (*C[s], f + 0.005) for s, f in zip(SIDES, F, strict=True)}}
    df = H.recompute_table1(weights=(0.0, 0.0, 1.0), table=table)
    assert list(df["f_recomputed"]) == F * 2
    assert list(df["f_min"]) == F * 2 and list(df["f_max"]) == F * 2
    # printed exactly F_ROUNDING below the minimum or above the maximum still follows
    assert df["follows_within_rounding"].all()
    assert not df["follows_rounded"].any()


def test_table1_of_integers_gives_float_columns():
    table = {1: {"left": (10, 1, 3, 1), "middle": (20, 2, 4, 1), "right": (30, 0, 0, 0)}}
    df = H.recompute_table1(weights=(0.0, 0.0, 1.0), table=table)
    for col in ("e", "d", "p", "f_printed"):
        assert df[col].dtype == np.float64, col
        assert all(type(v) is float for v in df[col].tolist())


# ---------------------------------------------------------------------- contact_events
def _contact(t, **kw):
    return {"t": t, "name": "p1", "kind": "person", "clearance": 0.1, "toward": 0.0, **kw}


def test_a_gap_of_exactly_one_and_a_half_steps_continues_the_event():
    ev = KA.contact_events([_contact(0.0), _contact(0.75)], dt=0.5)
    assert [(e["t_start"], e["t_end"], e["steps"]) for e in ev] == [(0.0, 0.75, 2)]
    ev = KA.contact_events([_contact(0.0), _contact(1.0)], dt=0.5)
    assert [(e["t_start"], e["steps"]) for e in ev] == [(0.0, 1), (1.0, 1)]


def test_an_event_without_the_objects_speed_takes_it_as_0():
    (ev,) = KA.contact_events([_contact(0.0, toward=0.05)], dt=0.1)
    assert ev["onset_robot_toward"] == 0.05 and ev["onset_obj_toward"] == 0.0
    assert ev["into"] == "neither"
    assert set(ev) == {"name", "kind", "t_start", "t_end", "steps", "min_clearance",
                       "max_toward", "onset_robot_toward", "onset_obj_toward", "into"}


# ---------------------------------------------------------------------- guide_on_track
def _cycle(guide_track, names, cog_x, ids=(0, 1)):
    return NS(guide_track=guide_track, gt_names=list(names),
              gt_pos=np.array([[0.0, 0.0]] * len(names)),
              ids={"flow": np.array(ids)}, cog=np.array([[cog_x, 0.0], [9.0, 9.0]]))


def test_guide_on_track_at_exactly_the_clear_mot_distance_and_for_track_0():
    sc = NS(lead_method="flow", cfg=NS(mot_max_dist=0.5), log=[
        _cycle(0, ["guide"], 0.5),       # track 0, exactly 0.5 m from the guide: on track
        _cycle(0, ["guide"], 0.5000001),  # just beyond
        _cycle(-1, ["guide"], 0.0),      # no guide track
        _cycle(1, ["p1"], 0.0),          # no true guide in the scene
    ])
    got = KA.guide_on_track(sc)
    assert got.dtype == np.bool_
    assert got.tolist() == [True, False, False, False]


# ------------------------------------------------------------------------- c1_range
def test_c1_range_labels_a_setting_by_what_it_shows():
    rec = {"parts": [{"name": "M-C1", "n_seeds": 4}], "settings": [
        {"changes": {"a": 1, "b": 2}, "shown": {"zz": "joint"},
         "verdicts": {"M-C1": {"values": {"accuracy_mean": 0.5}}}},
        {"changes": {"yy": 3}, "verdicts": {"M-C1": {"values": {"accuracy_mean": 0.7}}}}]}
    got = MR.c1_range(rec)
    assert got["acc_min_at"] == "zz joint" and got["acc_max_at"] == "yy 3"


# --------------------------------------------------------------- estimate_sensor_model
def test_estimate_sensor_model_defaults(monkeypatch):
    calls = []
    data = {"state": "S", "obs": "O", "topomap": NS(n_states=12)}
    monkeypatch.setattr(MS, "labelled_observations",
                        lambda cfg, n, seed: calls.append(("obs", n, seed)) or data)
    monkeypatch.setattr(MS, "fit_sensor_model",
                        lambda *a: calls.append(("fit", *a)) or "model")
    cfg = MartinConfig()
    assert MS.estimate_sensor_model(cfg) == ("model", data)
    assert calls == [("obs", 6, 12345), ("fit", "S", "O", 12, MS.n_values(cfg), 1.0)]
    calls.clear()
    MS.estimate_sensor_model(cfg, n_per_state=2, seed=7, alpha=0.5)
    assert calls == [("obs", 2, 7), ("fit", "S", "O", 12, MS.n_values(cfg), 0.5)]
