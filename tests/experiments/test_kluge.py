"""Experiments of Kluge 2002 (notebook 04): determinism, the guide's re-acquisition from the
tracker's own estimate, contacts, the failure cases, T-A1 scenarios and the run summaries."""

import numpy as np
import pandas as pd
import pytest

from repro.experiments import kluge as K
from repro.tracking.segmentation import ScanObjects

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
    assert a.contacts == b.contacts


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


# ----------------------------------------------------------------------- guide re-acquisition
def _objs(cogs):
    cogs = np.asarray(cogs, dtype=float).reshape(-1, 2)
    m = cogs.shape[0]
    return ScanObjects(cogs.copy(), np.arange(m), cogs, np.full(m, 0.4), np.ones(m, int),
                       np.arange(m), np.arange(m))


def _guide_scene(reacquire=True):
    cfg = K.SceneConfig(methods=("flow",), n_people=0, guide_reacquire=reacquire)
    spec = K.bare_spec([])
    return K.Scene(cfg, spec, 0, (0.0, 0.0, 0.0), guide_route=[(3.0, 0.0), (3.01, 0.0)])


def test_reacquire_uses_the_tracker_estimate_not_the_truth():
    sc = _guide_scene()
    tr = sc.trackers["flow"]
    ids0 = tr.update(_objs([[3.0, 0.0], [3.0, 2.0]]), 0.0)
    sc._update_guide(ids0, _objs([[3.0, 0.0], [3.0, 2.0]]), tr, 0.0)  # indicated: nearest
    assert sc.guide_track == ids0[0] and sc.guide_events[-1]["kind"] == "indicated"
    ids1 = tr.update(_objs([[3.2, 0.0], [3.0, 2.0]]), 1 / 3)
    sc._update_guide(ids1, _objs([[3.2, 0.0], [3.0, 2.0]]), tr, 1 / 3)
    assert sc.guide_track == ids0[0]  # same track continues: estimate moves with it
    np.testing.assert_allclose(sc.guide_est[0], [3.2, 0.0])
    # the true guide is moved far away: re-acquisition must not look at it
    sc.guide.body.position = (-20.0, -20.0)
    gone = tr.update(_objs([[3.0, 2.0]]), 2 / 3)  # guide hidden: its track ends
    sc._update_guide(gone, _objs([[3.0, 2.0]]), tr, 2 / 3)
    assert sc.guide_track == -1 and sc.guide_events[-1]["kind"] == "lost"
    # next scan: two new objects, the old neighbour continues; predicted (3.2 + 0.6 * 2/3)
    new = _objs([[3.0, 2.0], [3.55, 0.1], [5.5, 0.0]])
    ids3 = tr.update(new, 1.0)
    sc._update_guide(ids3, new, tr, 1.0)
    assert sc.guide_track == ids3[1]
    assert sc.guide_events[-1]["kind"] == "reacquired"
    assert sc.guide_events[-1]["gap_s"] == pytest.approx(2 / 3)


def test_reacquire_ignores_old_tracks_and_far_objects_then_gives_up():
    sc = _guide_scene()
    tr = sc.trackers["flow"]
    o = _objs([[3.0, 0.0], [3.4, 0.0]])
    ids = tr.update(o, 0.0)
    sc._update_guide(ids, o, tr, 0.0)
    g = sc.guide_track
    t = 0.0
    for k in range(1, 14):  # the guide's track is gone; only an old neighbour and far objects
        t = k / 3
        o = _objs([[3.4, 0.0], [3.0 + 1.5 + 0.1 * k, 0.0]])
        ids = tr.update(o, t)
        sc._update_guide(ids, o, tr, t)
        assert sc.guide_track != ids[0]  # an existing track is never taken for the guide
    assert g not in ids.tolist()
    assert sc.guide_track == -1
    kinds = [e["kind"] for e in sc.guide_events]
    assert kinds == ["indicated", "lost", "given_up"]


def test_no_reacquisition_when_disabled():
    sc = _guide_scene(reacquire=False)
    tr = sc.trackers["flow"]
    for t, pts in ((0.0, [[3.0, 0.0]]), (1 / 3, []), (2 / 3, [[3.1, 0.0]])):
        o = _objs(pts)
        ids = tr.update(o, t)
        sc._update_guide(ids, o, tr, t)
    assert sc.guide_track == -1
    assert [e["kind"] for e in sc.guide_events] == ["indicated", "lost", "given_up"]


def test_guide_hidden_one_scan_is_reacquired_on_the_right_person():
    """A pedestrian walks between the laser and the standing guide: the guide's track ends and
    the guide is re-acquired from the estimate, and the ground truth confirms the choice."""
    cfg = K.SceneConfig(methods=("flow",), n_people=0)
    spec = K.bare_spec([K.person_entry("crosser", (1.5, -6.0), [(1.5, 6.0)], speed=1.6)])
    sc = K.Scene(cfg, spec, 0, (0.0, 0.0, 0.0), guide_route=[(4.0, 0.0), (4.01, 0.0)])
    for _ in range(24):
        sc.step_cycle(drive=False)
    kinds = [e["kind"] for e in sc.guide_events]
    assert kinds[0] == "indicated" and "lost" in kinds and "reacquired" in kinds
    st = K.following_stats(sc)
    assert st["reacquisitions"] >= 1 and st["reacquisitions_wrong"] == 0
    assert st["guide_on_true_frac"] > 0.8


# ----------------------------------------------------------------------------- contacts
def _slow_events(records, dt):
    out = []
    for name in sorted({r["name"] for r in records}):
        ts = sorted(r["t"] for r in records if r["name"] == name)
        runs = [[ts[0]]]
        for t in ts[1:]:
            if t - runs[-1][-1] <= 1.5 * dt:
                runs[-1].append(t)
            else:
                runs.append([t])
        out += [(name, r[0], r[-1], len(r)) for r in runs]
    return sorted(out, key=lambda e: (e[1], e[0]))


def test_contact_events_merge_consecutive_steps():
    dt = 0.1
    rng = np.random.default_rng(0)
    recs = []
    for name in ("a", "b", "c"):
        steps = np.flatnonzero(rng.random(60) < 0.4)
        recs += [{"t": round(s * dt, 9), "name": name, "kind": "person",
                  "clearance": -float(rng.random()) * 0.1, "toward": float(rng.normal())}
                 for s in steps]
    ev = K.contact_events(recs, dt)
    got = sorted([(e["name"], e["t_start"], e["t_end"], e["steps"]) for e in ev],
                 key=lambda e: (e[1], e[0]))
    assert got == _slow_events(recs, dt)
    assert sum(e["steps"] for e in ev) == len(recs)
    for e in ev:
        mine = [r for r in recs if r["name"] == e["name"] and e["t_start"] <= r["t"] <= e["t_end"]]
        assert e["min_clearance"] == min(r["clearance"] for r in mine)
        assert e["max_toward"] == max(r["toward"] for r in mine)


def test_a_person_walking_into_the_standing_wheelchair_is_a_contact():
    cfg = K.SceneConfig(methods=("flow",), n_people=0, guide=False)
    spec = K.bare_spec([K.person_entry("walker", (3.0, 0.0), [(-3.0, 0.0)], speed=1.0)])
    sc = K.Scene(cfg, spec, 0, (0.0, 0.0, 0.0))
    for _ in range(12):
        sc.step_cycle(drive=False)
    ev = K.contact_events(sc.contacts, sc.world.dt)
    assert [e["name"] for e in ev] == ["walker"]
    assert ev[0]["min_clearance"] < 0 and ev[0]["max_toward"] <= 0.0  # the robot stood still
    st = K.following_stats(sc)
    assert st["contact_events"] == 1 and st["contact_events_robot_toward"] == 0


# ----------------------------------------------------------------------- T-C1 summaries
def _fake_tc1(rng):
    rows = []
    for hz in (1.0, 3.0):
        for seed in (11, 12, 13, 14):
            for m in ("flow", "greedy", "greedy_global"):
                rows.append({"scan_hz": hz, "seed": seed, "method": m,
                             "mota": float(rng.random()),
                             "num_switches": float(rng.integers(1, 30)),
                             "num_fragmentations": float(rng.integers(0, 5)),
                             "objects_per_scan": 12.0})
    return pd.DataFrame(rows).sample(frac=1.0, random_state=1)


def test_paired_differences_match_a_loop():
    df = _fake_tc1(np.random.default_rng(2))
    d = K.paired_differences(df)
    assert len(d) == 8
    for _, r in d.iterrows():
        sel = df[(df.scan_hz == r.scan_hz) & (df.seed == r.seed)]
        f = sel[sel.method == "flow"].iloc[0]
        g = sel[sel.method == "greedy"].iloc[0]
        for m in ("mota", "num_switches", "num_fragmentations"):
            assert r[m] == pytest.approx(f[m] - g[m])
            assert r[f"{m}_b"] == g[m]


def test_tc1_summary_counts_and_medians():
    df = _fake_tc1(np.random.default_rng(3))
    s = K.tc1_summary(df)
    d = K.paired_differences(df)
    d3 = d[d.scan_hz == 3.0].sort_values("seed")
    assert s["n_seeds_3hz"] == 4
    assert s["d_num_switches_3hz"] == d3.num_switches.tolist()
    assert s["median_d_num_switches_3hz"] == pytest.approx(np.median(d3.num_switches))
    assert s["seeds_flow_fewer_switches_3hz"] == int((d3.num_switches < 0).sum())
    rel = -d3.num_switches / d3.num_switches_b
    assert s["median_switch_reduction_3hz"] == pytest.approx(np.median(rel))
    flow3 = df[(df.scan_hz == 3.0) & (df.method == "flow")]
    assert s["mota_flow_3hz"] == pytest.approx(flow3.mota.mean())


def test_tc1_summary_a_tie_is_not_fewer_switches_and_objects_per_scan_is_the_mean():
    df = _fake_tc1(np.random.default_rng(3))
    hz3 = df.scan_hz == 3.0
    for seed in (11, 12):  # flow and greedy switch equally often: not fewer
        sel = hz3 & (df.seed == seed)
        df.loc[sel & (df.method == "flow"), "num_switches"] = 5.0
        df.loc[sel & (df.method == "greedy"), "num_switches"] = 5.0
    df.loc[hz3, "objects_per_scan"] = np.arange(hz3.sum(), dtype=float)
    s = K.tc1_summary(df)
    d3 = K.paired_differences(df)
    d3 = d3[d3.scan_hz == 3.0]
    assert (d3.num_switches == 0).sum() == 2
    assert s["seeds_flow_fewer_switches_3hz"] == int((d3.num_switches < 0).sum())
    assert s["objects_per_scan_3hz"] == pytest.approx(df[hz3].objects_per_scan.mean())


def test_tc1_summary_corr_errors_are_the_mean_per_method():
    df = _fake_tc1(np.random.default_rng(4))
    df["corr_errors"] = np.arange(len(df), dtype=float)
    df["corr_wrong"] = 1.0
    df["corr_due"] = 50.0
    s = K.tc1_summary(df)
    for meth in ("flow", "greedy", "greedy_global"):
        m = df[(df.scan_hz == 3.0) & (df.method == meth)]
        assert s[f"corr_errors_{meth}_3hz"] == pytest.approx(m.corr_errors.mean())


# ----------------------------------------------------------------------- failure cases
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
    with pytest.raises(ValueError, match="mode"):
        K.run_obstruction("bogus", seed=0)


def test_guide_trial_short():
    r = K.run_guide(K.SceneConfig(methods=("flow",), n_people=2), seed=0, max_cycles=20)
    assert 0 < r["cycles_tracked"] <= 20
    assert r["seconds"] == pytest.approx(r["cycles_tracked"] / r["scene"].cfg.scan_hz)
    assert not r["scene"].cfg.guide_reacquire  # Fig. 3: the run ends with the first loss
    st = K.following_stats(r["scene"])
    assert 0 <= st["guide_tracked_frac"] <= 1
    assert st["guide_on_true_frac"] <= st["guide_tracked_frac"]
    assert np.isfinite(st["median_guide_dist_m"])


def test_pedestrian_coverage_is_consistent():
    sc = K.run_station(K.SceneConfig(n_people=10, n_cycles=30), seed=1)
    cov = K.pedestrian_coverage(sc)
    assert 0 < cov["pedestrians_tracked"] <= cov["pedestrians_seen"] <= 10
    kinds = sum(cov[f"tracked_{k}"] for k in ("parallel", "crossing", "oblique", "standing"))
    assert kinds == cov["pedestrians_tracked"]
    assert cov["frac_pedestrians_tracked"] == pytest.approx(
        cov["pedestrians_tracked"] / cov["pedestrians_seen"])
    assert cov["pillar_tracks"] == 0 or cov["pillar_drift_median_m"] >= 0
    classes = cov["pedestrian_classes"]
    assert len(classes) == cov["pedestrians_seen"]
    assert sum(c != "untracked" for c in classes) == cov["pedestrians_tracked"]
    for k in ("parallel", "crossing", "oblique", "standing"):
        assert classes.count(k) == cov[f"tracked_{k}"]
    assert len(cov["pillar_drift_m"]) == cov["pillar_tracks"]


# ----------------------------------------------------------------------- the station at scale
SCALE_SMALL = K.scale_config(n_people=60, n_cycles=8)


def test_scale_trial_is_deterministic_for_a_seed():
    a = K.trial_scale(SCALE_SMALL, seed=2)
    b = K.trial_scale(SCALE_SMALL, seed=2)
    c = K.trial_scale(SCALE_SMALL, seed=3)
    quality = ("objects_per_scan", "visible_per_scan", "person_tracks", "tracks", "mota",
               "num_switches", "num_objects", "reappearances", "gate_candidates")
    assert [a[k] for k in quality] == [b[k] for k in quality]
    assert [a[k] for k in quality] != [c[k] for k in quality]


def test_scale_trial_counts_make_sense():
    sc = K.run_scale(SCALE_SMALL, seed=2)
    r = K.scale_summary(sc)
    assert r["n_people"] == 60 and r["n_cycles"] == len(sc.log) == SCALE_SMALL.n_cycles
    assert "guide" not in sc.log[0].gt_names  # no guide: the cycle is world + tracker only
    assert [c.pose.tolist() for c in sc.log] == [sc.log[0].pose.tolist()] * len(sc.log)
    # every track starts from an object, so there are at least as many as the largest scan
    # holds and at most as many as objects were extracted in all
    n_obj = [len(c.cog) for c in sc.log]
    assert max(n_obj) <= r["tracks"] <= sum(n_obj)
    assert r["person_tracks"] <= r["tracks"]
    assert r["max_objects_per_scan"] == max(n_obj)
    assert r["objects_per_scan"] == pytest.approx(np.mean(n_obj))
    # ground truth: the people and pillars seen by >= 2 beams, each matched at most once
    assert r["num_objects"] == sum(int(c.gt_visible.sum()) for c in sc.log)
    assert 0 < r["visible_per_scan"] <= 60 + sum(n.startswith("pillar") for n in
                                                 sc.log[0].gt_names)
    assert r["mota"] <= 1.0 and 0 <= r["motp"] <= SCALE_SMALL.mot_max_dist
    assert r["num_switches"] >= 0 and r["reappearances"] >= 0 and r["gate_candidates"] >= 0
    for part in (*K.COST_PARTS, "total"):
        assert r[f"{part}_ms"] > 0
    assert sum(r[f"{p}_ms"] for p in K.COST_PARTS) <= r["total_ms"] * 1.5  # medians


def test_scale_trial_with_more_people_sees_more_objects():
    few = K.trial_scale(K.scale_config(n_people=10, n_cycles=4), seed=1)
    many = K.trial_scale(K.scale_config(n_people=120, n_cycles=4), seed=1)
    assert many["visible_per_scan"] > few["visible_per_scan"]
    assert many["objects_per_scan"] > few["objects_per_scan"]


def test_scale_config_is_the_flow_tracker_without_guide():
    cfg = K.scale_config()
    assert (cfg.n_people, cfg.methods, cfg.guide, cfg.scan_hz) == (500, ("flow",), False, 3.0)


def test_station_placement_matches_a_loop_over_the_avoid_list():
    from repro.experiments.kluge import worlds

    def free_point_loop(rng, lo, hi, avoid):  # the rule written out, one avoid entry at a time
        for _ in range(1000):
            p = rng.uniform(lo, hi)
            if all(np.linalg.norm(p - np.asarray(c)) >= r for c, r in avoid):
                return [round(float(p[0]), 3), round(float(p[1]), 3)]
        raise RuntimeError("could not place a pedestrian: world too crowded")

    fast = K.station_spec(K.SceneConfig(n_people=80), seed=5)["people"]
    orig = worlds._free_point
    try:
        worlds._free_point = free_point_loop
        loop = K.station_spec(K.SceneConfig(n_people=80), seed=5)["people"]
    finally:
        worlds._free_point = orig
    assert fast == loop
    for i, p in enumerate(fast):  # starts at least 0.7 m apart
        for q in fast[:i]:
            assert np.hypot(p["start"][0] - q["start"][0], p["start"][1] - q["start"][1]) >= 0.7


def test_placement_fails_with_one_line_when_the_world_is_full():
    from repro.experiments.kluge.worlds import _free_point

    rng = np.random.default_rng(0)
    with pytest.raises(RuntimeError, match="world too crowded"):
        _free_point(rng, [0, 0], [1, 1], [((0.5, 0.5), 2.0)])


# ----------------------------------------------------------------------------- issue 27 metrics
def test_moved_into_takes_the_faster_approach_above_the_threshold():
    assert K.analysis.moved_into(0.5, 0.2) == "wheelchair"
    assert K.analysis.moved_into(0.5, 0.5) == "wheelchair"  # a tie: the wheelchair's
    assert K.analysis.moved_into(0.2, 0.5) == "object"
    assert K.analysis.moved_into(-0.3, 0.15) == "object"
    assert K.analysis.moved_into(0.05, 0.09) == "neither"
    assert K.analysis.moved_into(0.5, 0.2, speed=0.6) == "neither"


def test_contact_events_classify_the_onset():
    recs = [{"t": 0.0, "name": "p", "kind": "person", "clearance": -0.01, "toward": 0.05,
             "speed": 0.05, "obj_toward": 1.1},
            {"t": 1 / 15, "name": "p", "kind": "person", "clearance": -0.05, "toward": 0.6,
             "speed": 0.6, "obj_toward": 0.0},
            {"t": 2.0, "name": "w", "kind": "wall", "clearance": -0.02, "toward": 0.4,
             "speed": 0.4, "obj_toward": 0.0}]
    ev = K.contact_events(recs, 1 / 15)
    assert [(e["name"], e["into"], e["steps"]) for e in ev] == [("p", "object", 2),
                                                                ("w", "wheelchair", 1)]
    assert ev[0]["max_toward"] == 0.6 and ev[0]["onset_obj_toward"] == 1.1


def _fake_scene(frames, people=("a", "b")):
    from types import SimpleNamespace

    log = []
    for names, pos, vis, cog, ids in frames:
        log.append(SimpleNamespace(gt_names=list(names), gt_pos=np.asarray(pos, float),
                                   gt_visible=np.asarray(vis, bool),
                                   cog=np.asarray(cog, float).reshape(-1, 2),
                                   extent=np.full(len(cog), 0.4),
                                   ids={"flow": np.asarray(ids, int)}))
    world = SimpleNamespace(people=[SimpleNamespace(name=n) for n in people])
    return SimpleNamespace(log=log, world=world, cfg=K.SceneConfig())


def test_correspondence_errors_count_swaps_and_broken_links_of_people_in_view():
    names = ("a", "b", "pillar")
    f0 = (names, [[0, 0], [2, 0], [5, 5]], [1, 1, 1], [[0, 0], [2, 0], [5, 5]], [0, 1, 2])
    f1 = (names, [[0.3, 0], [2.3, 0], [5, 5]], [1, 1, 1], [[0.3, 0], [2.3, 0], [5, 5]],
          [1, 0, 2])  # a and b swapped their ids: two swaps (the pillar is not a person)
    f2 = (names, [[0.6, 0], [2.6, 0], [5, 5]], [1, 1, 1], [[0.6, 0], [2.6, 0], [5, 5]],
          [1, 7, 2])  # b gets a new track although it stayed in view: a broken link
    f3 = (names, [[0.9, 0], [2.9, 0], [5, 5]], [1, 0, 1], [[0.9, 0], [5, 5]], [1, 2])
    f4 = (names, [[1.2, 0], [3.2, 0], [5, 5]], [1, 1, 1], [[1.2, 0], [3.2, 0], [5, 5]],
          [1, 9, 2])  # b is back after being hidden: a re-birth, not counted
    r = K.analysis.correspondence_errors(_fake_scene([f0, f1, f2, f3, f4]))
    assert r == {"corr_due": 2 + 2 + 1 + 1, "corr_errors": 3, "corr_wrong": 2,
                 "corr_broken": 1}


def test_correspondence_errors_skip_ambiguous_objects():
    names = ("a", "b")
    # both people nearest to one merged object: b's nearest object is not b's alone
    f0 = (names, [[0, 0], [0.3, 0]], [1, 1], [[0.1, 0]], [4])
    f1 = (names, [[0, 0.1], [0.3, 0.1]], [1, 1], [[0.1, 0.1]], [5])
    r = K.analysis.correspondence_errors(_fake_scene([f0, f1]))
    assert r["corr_due"] == 1 and r["corr_errors"] == 1 and r["corr_broken"] == 1


def test_loss_hazard_interval_covers_the_true_hazard():
    from repro.experiments.kluge.items import loss_hazard

    rng = np.random.default_rng(0)
    h, covered, n_sets = 1 / 800, 0, 400
    for _ in range(n_sets):
        t = np.ceil(rng.exponential(1 / h, 20))
        r = loss_hazard(t, np.ones(20, bool))
        covered += r["hazard_ci_low"] <= h <= r["hazard_ci_high"]
        assert r["mean_ci_low"] <= r["mean_cycles_to_loss"] <= r["mean_ci_high"]
    assert 0.92 <= covered / n_sets <= 0.98
    # the numbers: 3 losses in 3141 cycles
    r = loss_hazard([1047, 1047, 1047], [True, True, True])
    assert round(r["mean_cycles_to_loss"]) == 1047
    assert (round(r["mean_ci_low"]), round(r["mean_ci_high"], -1)) == (435, 5080)
    # censored runs count their cycles; the interval then widens to 2k + 2 upper dof
    c = loss_hazard([1047, 1047, 1047, 500], [True, True, True, False])
    assert c["n_losses"] == 3 and c["exposure_cycles"] == 3641 and c["mean_ci_high"] > 5080


def test_a_plain_guide_run_stops_where_the_guide_trial_does():
    import inspect

    default = inspect.signature(K.run_guide).parameters["max_cycles"].default
    assert default == K.GuideConfig().max_cycles == 1500
