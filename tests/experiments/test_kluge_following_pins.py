"""following_stats (T-A2's summary) pinned on a scripted run: the contact events, the guide
track per cycle and each contact's context are given, so every count, fraction and distance
of the summary is worked out by hand below."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

from repro.experiments.kluge import analysis as KA

EVENTS = [
    {"kind": "person", "name": "p1", "max_toward": 0.5, "into": "wheelchair", "steps": 3,
     "min_clearance": 0.05},
    {"kind": "person", "name": "guide", "max_toward": 0.1, "into": "object", "steps": 2,
     "min_clearance": 0.02},  # exactly the toward speed: not "toward"
    {"kind": "pillar", "name": "pil", "max_toward": 0.05, "into": "neither", "steps": 1,
     "min_clearance": 0.1},
    {"kind": "wall", "name": "w", "max_toward": 0.3, "into": "wheelchair", "steps": 4,
     "min_clearance": 0.08},
    {"kind": "person", "name": "p2", "max_toward": 0.2, "into": "wheelchair", "steps": 5,
     "min_clearance": 0.04},
]


def _cycle(names, pos, track, vo):
    return types.SimpleNamespace(gt_names=names, gt_pos=np.array(pos, float).reshape(-1, 2),
                                 pose=np.array([1.0, 1.0, 0.3]), guide_track=track, vo=vo)


@pytest.fixture
def scripted(monkeypatch):
    calls = {}
    sc = types.SimpleNamespace(
        contacts="the contacts", world=types.SimpleNamespace(dt=0.05),
        log=[_cycle(["guide", "p1"], [[2, 1], [5, 5]], 2, {"rav_empty": True}),
             _cycle(["p1"], [[5, 5]], -1, None),
             _cycle(["guide"], [[1, 4]], 0, {"rav_empty": False})],
        guide_events=[{"kind": "lost"}, {"kind": "reacquired", "cycle": 2, "gap_s": 1.5},
                      {"kind": "reacquired", "cycle": 1, "gap_s": 0.5},
                      {"kind": "given_up"}, {"kind": "lost"}],
        guide=types.SimpleNamespace(position=np.array([4.0, 5.0])),
        pose=np.array([1.0, 1.0, 0.3]))

    def contact_events(contacts, dt):
        calls["events"] = (contacts, dt)
        return [dict(e) for e in EVENTS]

    def context(s, e):
        assert s is sc
        calls.setdefault("context", []).append(e["name"])
        return {"p1": "rav_empty", "w": "out_of_view"}.get(e["name"], "other")  # p2: other

    monkeypatch.setattr(KA, "contact_events", contact_events)
    monkeypatch.setattr(KA, "guide_on_track", lambda s: np.array([True, False, True]))
    monkeypatch.setattr(KA, "_contact_context", context)
    return sc, calls


def test_following_stats_by_hand(scripted):
    sc, calls = scripted
    st = KA.following_stats(sc)
    assert calls == {"events": ("the contacts", 0.05), "context": ["p1", "w", "p2"]}
    assert st == {
        "n_cycles": 3, "contact_events": 5, "contact_events_people": 2,
        "contact_events_guide": 1, "contact_events_static": 2,
        "contact_events_robot_toward": 3, "contact_events_toward_rav_empty": 1,
        "contact_events_toward_out_of_view": 1, "contact_events_by_wheelchair": 3,
        "contact_events_by_object": 1, "contact_events_by_neither": 1, "contact_steps": 15,
        "min_clearance_m": 0.02, "guide_tracked_frac": 2 / 3, "guide_on_true_frac": 2 / 3,
        "median_guide_dist_m": 2.0, "end_guide_dist_m": 5.0, "guide_losses": 2,
        "reacquisitions": 2, "reacquisitions_correct": 1, "reacquisitions_wrong": 1,
        "reacquire_max_gap_s": 1.5, "guide_given_up": 1, "rav_empty_cycles": 1}
    assert KA.following_stats(sc, toward_speed=0.09)["contact_events_robot_toward"] == 4


def test_a_one_cycle_run_on_the_guide(scripted, monkeypatch):
    sc, _ = scripted
    sc.log, sc.guide_events = sc.log[:1], []
    monkeypatch.setattr(KA, "guide_on_track", lambda s: np.array([True]))
    st = KA.following_stats(sc)
    assert st["guide_on_true_frac"] == 1.0 and st["guide_tracked_frac"] == 1.0


def test_following_stats_of_an_empty_run(scripted, monkeypatch):
    sc, _ = scripted
    sc.log, sc.guide_events, sc.guide = [], [], None
    monkeypatch.setattr(KA, "contact_events", lambda contacts, dt: [])
    monkeypatch.setattr(KA, "guide_on_track", lambda s: np.zeros(0, bool))
    st = KA.following_stats(sc)
    assert st["n_cycles"] == 0 and st["contact_events"] == 0 and st["min_clearance_m"] == 0.0
    assert st["guide_tracked_frac"] == 0.0 and st["guide_on_true_frac"] == 0.0
    assert math.isnan(st["median_guide_dist_m"]) and math.isnan(st["end_guide_dist_m"])
    assert st["reacquire_max_gap_s"] == 0.0 and st["rav_empty_cycles"] == 0
