"""Kluge's scene bookkeeping on hand-made states (a scene run is slow; the methods are called
on a stand-in ``self``): the guide's re-acquisition and give-up, the wall contact records, and
which fields T-F4's station run and its numbers are keyed and named by."""

from __future__ import annotations

import types

import numpy as np

from repro.experiments.kluge import items as KI
from repro.experiments.kluge import runs as KR
from repro.experiments.kluge.config import KlugeConfig
from repro.experiments.kluge.scene import Scene


def _track(t0):
    return types.SimpleNamespace(t=[t0])


def test_reacquire_guide_extrapolates_the_estimate_with_its_velocity():
    me = types.SimpleNamespace(guide_est=(np.array([0.0, 0.0]), np.array([1.0, 0.0]), 1.0),
                               cfg=types.SimpleNamespace(reacquire_radius=0.6))
    tracker = types.SimpleNamespace(tracks={7: _track(1.5), 8: _track(1.5)})
    objects = types.SimpleNamespace(cog=np.array([[2.0, 0.0], [0.5, 0.0]]),
                                    extent=np.array([0.4, 0.4]))
    # predicted at t = 3: (0, 0) + (1, 0) * 2 s = (2, 0), where track 7 is
    assert Scene._reacquire_guide(me, np.array([7, 8]), objects, tracker, 3.0) == 7


def test_update_guide_records_the_cycle_at_which_it_gave_up():
    me = types.SimpleNamespace(guide_track=5, guide_events=[], cycle=12,
                               guide_est=(np.zeros(2), np.zeros(2), 0.0),
                               cfg=types.SimpleNamespace(guide_reacquire=False,
                                                         reacquire_timeout=5.0))
    Scene._update_guide(me, np.array([1]), None, None, 1.0)
    assert me.guide_events == [{"cycle": 12, "kind": "lost", "track": 5},
                               {"cycle": 12, "kind": "given_up", "track": -1}]
    assert me.guide_track == -1


def test_record_contacts_gives_a_wall_contact_its_clearance():
    circles = types.SimpleNamespace(center=np.zeros((0, 2)), radius=np.zeros(0), name=[],
                                    kind=[])
    me = types.SimpleNamespace(
        pose=np.array([0.0, 0.0, 0.0]), vel=np.array([0.3, 0.4]), _prev_centres=None,
        world=types.SimpleNamespace(circles=lambda: circles, time=2.0, dt=0.1),
        cfg=types.SimpleNamespace(robot_radius=0.5), contacts=[],
        _walls=(np.array([[-1.0, 0.3]]), np.array([[1.0, 0.3]]), ["north"]))
    Scene._record_contacts(me)
    assert len(me.contacts) == 1
    c = me.contacts[0]
    assert c["name"] == "north" and c["kind"] == "wall"
    assert np.isclose(c["clearance"], -0.2) and np.isclose(c["toward"], 0.5)


def test_station_run_is_keyed_by_its_cycles_and_seed(monkeypatch):
    monkeypatch.setattr(KR, "_station_run", lambda cfg: cfg)
    cfg = KR.station_run(KlugeConfig(station_cycles=7, f4_seed=3, f4_method="greedy"))
    assert (cfg.station_cycles, cfg.f4_seed) == (7, 3)
    assert cfg.f4_method == KlugeConfig().f4_method


def test_t_f4_names_the_person_sized_track_count(monkeypatch):
    monkeypatch.setattr(KI, "station_run", lambda cfg: None)
    monkeypatch.setattr(KI, "t_f4_setup", lambda cfg, n: {"cycles": 3})
    monkeypatch.setattr(KI, "person_tracks", lambda sc, m: {"flow": 4, "greedy": 6}[m])
    monkeypatch.setattr(KI, "pedestrian_coverage", lambda sc, m: {"seen": 2})
    out = KI.t_f4(KlugeConfig(f4_method="flow"), 1)
    assert out["person_tracks"] == 4 and out["greedy_person_tracks"] == 6
    assert out["cycles"] == 3 and "greedy_cycles" not in out


def test_pedestrian_coverage_leaves_the_guide_out():
    from repro.experiments.kluge.analysis import pedestrian_coverage

    ns = types.SimpleNamespace
    circles = ns(name=["guide", "p1"], kind=["person", "person"])
    log = [ns(extent=np.array([0.5]), gt_names=["guide", "p1"], gt_visible=[True, True],
              gt_pos=np.array([[0.0, 1.0], [float(k), 2.0]]), cog=np.array([[float(k), 2.0]]),
              ids={"flow": np.array([7])}, pose=np.array([float(k), 0.0, 0.0]))
           for k in range(5)]
    sc = ns(cfg=ns(hyp_max_extent=1.0, mot_max_dist=0.5), world=ns(circles=lambda: circles),
            log=log, trackers={"flow": ns(tracks={})})
    out = pedestrian_coverage(sc)
    assert out["pedestrians_seen"] == 1 and out["pedestrians_tracked"] == 1
    assert out["pedestrian_classes"] == ["parallel"]  # p1 walks 4 m along the robot's travel
