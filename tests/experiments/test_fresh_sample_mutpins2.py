"""More pins for survivors of the fresh mutation sample of repro/experiments (see
test_fresh_sample_mutpins.py)."""

from __future__ import annotations

import types
from dataclasses import replace

import numpy as np
import pytest


def test_the_model_key_tells_random_seeds_apart():
    """Models trained with another random seed are other models (krose.study
    model_key_22): the key keeps random_seed and drops what models do not read."""
    from repro.experiments.krose.config import KroseConfig
    from repro.experiments.krose.study import model_key

    cfg = KroseConfig()
    assert model_key(cfg) != model_key(replace(cfg, random_seed=cfg.random_seed + 1))
    assert model_key(cfg).random_seed == cfg.random_seed
    assert model_key(cfg) == model_key(replace(cfg, markov_q=cfg.markov_q + 2))


def test_doors_open_at_the_rate_that_keeps_p_door_open_in_the_long_run():
    """Closed doors open at close_rate p / (1 - p) (martin.scene OfficeSim __init___93)."""
    from repro.experiments.martin.scene import OfficeSim
    from repro.experiments.martin.trials import MartinConfig

    cfg = replace(MartinConfig(), n_people=0, p_door_open=0.25)
    sim = OfficeSim(cfg, np.random.default_rng(0), (1.0, 1.0, 0.0))
    assert sim.door_rate_open == pytest.approx(cfg.door_close_rate * 0.25 / 0.75, rel=1e-12)


def test_a_straight_walks_lateral_end_is_the_last_step_across_the_start_heading():
    """lateral_end_m: the last position's offset across the first heading (left positive),
    yaw_end_deg the turn since the start (humanoid.walking _summary_69)."""
    from repro.experiments.humanoid.walking import WalkConfig, _summary

    h0 = 0.3
    pts = [(0.0, 0.0), (0.5, 0.1), (1.0, 0.6)]
    steps = [{"x": x, "y": y, "theta": h0 + 0.05 * k, "n_visible": 30}
             for k, (x, y) in enumerate(pts)]
    r = types.SimpleNamespace(steps=steps, outcome="done", t=3.0, distance=1.2,
                              lost_distance=float("nan"))
    out = _summary(r, replace(WalkConfig(), task="straight"))
    assert out["lateral_end_m"] == pytest.approx(-np.sin(h0) * 1.0 + np.cos(h0) * 0.6)
    assert out["yaw_end_deg"] == pytest.approx(np.degrees(0.1))
    assert out["net_m"] == pytest.approx(np.hypot(1.0, 0.6))


def test_the_guide_is_indicated_only_strictly_within_the_radius():
    """A track exactly at guide_indicate_radius is not indicated, one inside it is
    (kluge.scene _indicate_guide_18)."""
    from repro.experiments.kluge.scene import Scene

    me = types.SimpleNamespace(guide=types.SimpleNamespace(position=np.array([1.0, 2.0])),
                               cfg=types.SimpleNamespace(guide_indicate_radius=0.5))
    at = np.array([[1.5, 2.0], [3.0, 2.0]])
    assert Scene._indicate_guide(me, np.array([7, 9]), at) == -1
    inside = np.array([[1.4999, 2.0], [3.0, 2.0]])
    assert Scene._indicate_guide(me, np.array([7, 9]), inside) == 7
    assert Scene._indicate_guide(me, np.array([], dtype=int), np.zeros((0, 2))) == -1


def test_features_for_variance_is_the_first_count_reaching_the_fraction():
    """The number of PCA features whose cumulative variance first reaches ``fraction``
    (porta.analysis features_for_variance_8)."""
    from repro.experiments.porta import PortaConfig
    from repro.experiments.porta.analysis import features_for_variance
    from repro.experiments.porta.scene import appearance

    cfg = PortaConfig(n_particles=30, n_images=2)
    curve = np.asarray(appearance(cfg).pca.variance_curve())
    for f in (0.5, 0.7, 0.9):
        k = features_for_variance(cfg, f)
        assert curve[k - 1] >= f and (k == 1 or curve[k - 2] < f)


def test_correspondence_summary_rates_and_paired_counts_by_hand():
    """The per-method error rate per due link, and the paired counts (kluge.analysis
    _correspondence_summary_14)."""
    import pandas as pd

    from repro.experiments.kluge.analysis import _correspondence_summary

    sub = pd.DataFrame({"method": ["flow", "flow", "greedy", "greedy"], "seed": [0, 1, 0, 1],
                        "corr_errors": [1, 3, 4, 4], "corr_wrong": [0, 1, 2, 2],
                        "corr_due": [100, 100, 80, 120]})
    g = pd.DataFrame({"corr_errors": [-3.0, -1.0]})
    out = _correspondence_summary(sub, g, "3hz", "flow")
    assert out["corr_error_rate_flow_3hz"] == pytest.approx(4 / 200)
    assert out["corr_error_rate_greedy_3hz"] == pytest.approx(8 / 200)
    assert out["corr_errors_flow_3hz"] == 2.0 and out["corr_wrong_greedy_3hz"] == 2.0
    assert out["seeds_flow_fewer_corr_3hz"] == 2 and out["seeds_flow_more_corr_3hz"] == 0
    assert out["corr_error_reduction_3hz"] == pytest.approx(0.5)
    assert "corr_errors_greedy_global_3hz" not in out


def test_heading_keeps_track_zero_as_the_guide_in_view():
    """keep_guide_in_view turns towards a guide whose track id is 0 as towards any other
    (kluge.scene _heading_update_17): the guide 90 deg to the left, at most 60 deg off."""
    from repro.experiments.kluge.scene import Scene

    def scene(track):
        tracks = {track: types.SimpleNamespace(position=np.array([0.0, 5.0]))}
        return types.SimpleNamespace(
            vel=np.array([0.5, 0.0]), pose=np.array([0.0, 0.0, 0.0]), guide=object(),
            guide_track=track, lead_method="flow",
            trackers={"flow": types.SimpleNamespace(tracks=tracks)},
            cfg=types.SimpleNamespace(keep_guide_in_view=True))

    for track in (0, 3):
        me = scene(track)
        Scene._heading_update(me, 1.0)
        assert me.pose[2] == pytest.approx(np.radians(30.0))
    me = scene(-1)
    Scene._heading_update(me, 1.0)
    assert me.pose[2] == 0.0


def test_walkers_start_at_least_1_5_m_from_the_point_to_avoid():
    """Every walker's start lies >= 1.5 m from ``avoid`` (the robot's start), its goals
    anywhere free (krose.scene _add_people_24)."""
    from repro.experiments.krose.config import KroseConfig
    from repro.experiments.krose.scene import _add_people, make_world

    cfg = replace(KroseConfig(), n_people=25)
    world = make_world(cfg)
    world.people.clear()
    lo, hi = np.array(world.bounds()[:2]), np.array(world.bounds()[2:])
    avoid = (lo + hi) / 2
    _add_people(world, cfg, np.random.default_rng(3), avoid)
    starts = world.people_xy()
    assert len(starts) == 25
    assert np.linalg.norm(starts - avoid, axis=1).min() >= 1.5


def test_best_h_passes_its_tolerance_to_the_holdout_selection(monkeypatch):
    """With model_selection = "holdout" the explicit tolerance reaches selected_h (krose.study
    best_h_5)."""
    from repro.experiments.krose import selection
    from repro.experiments.krose.config import KroseConfig
    from repro.experiments.krose.study import best_h

    seen = []
    monkeypatch.setattr(selection, "selected_h", lambda cfg, tol=None: seen.append(tol) or {})
    best_h(replace(KroseConfig(), model_selection="holdout"), 0.0)
    best_h(replace(KroseConfig(), model_selection="holdout"))
    assert seen == [0.0, None]


def test_scenario_2_points_fill_the_box_asked_for():
    """With box "near" / "far" the added points lie in that box's x and y ranges
    (humanoid.perception scenario_points_26)."""
    from repro.experiments.humanoid.perception import S2_BOXES, room, scenario_points

    w = room()
    n0 = len(scenario_points(w, 1))
    for box in ("near", "far"):
        extra = scenario_points(w, 2, box=box)[n0:]
        (x0, x1), (y0, y1) = S2_BOXES[box]
        assert len(extra) == w.spec["meta"]["scenario2"]["count"]
        assert extra[:, 0].min() >= x0 and extra[:, 0].max() <= x1
        assert extra[:, 1].min() >= y0 and extra[:, 1].max() <= y1


def _coverage_scene(robot_step, pillar_track):
    """One pedestrian walking 4 m along x, one pillar tracked by ``pillar_track``, the robot
    moving ``robot_step`` m per cycle along x; five cycles."""
    ns = types.SimpleNamespace
    circles = ns(name=["guide", "p1", "pillar0"], kind=["person", "person", "pillar"])
    log = [ns(extent=np.array([0.5, 0.5]), gt_names=["guide", "p1", "pillar0"],
              gt_visible=[True, True, True],
              gt_pos=np.array([[0.0, 1.0], [float(k), 2.0], [5.0, 5.0]]),
              cog=np.array([[float(k), 2.0], [5.0, 5.0 + 0.01 * k]]),
              ids={"flow": np.array([7, pillar_track])},
              pose=np.array([robot_step * k, 0.0, 0.0]))
           for k in range(5)]
    tracks = {pillar_track: ns(cog=[[5.0, 5.0 + 0.01 * k] for k in range(5)])}
    return ns(cfg=ns(hyp_max_extent=1.0, mot_max_dist=0.5), world=ns(circles=lambda: circles),
              log=log, trackers={"flow": ns(tracks=tracks)})


def test_coverage_classifies_against_the_unit_direction_of_a_short_travel():
    """The robot travels 0.4 m: its direction is still a unit vector, so a pedestrian walking
    along it is parallel (kluge.analysis pedestrian_coverage_79)."""
    from repro.experiments.kluge.analysis import pedestrian_coverage

    out = pedestrian_coverage(_coverage_scene(0.1, 3))
    assert out["pedestrian_classes"] == ["parallel"]


def test_coverage_counts_the_drift_of_a_pillar_track_with_id_zero():
    """Track ids start at 0: a pillar tracked by track 0 has its drift counted
    (kluge.analysis pedestrian_coverage_165)."""
    from repro.experiments.kluge.analysis import pedestrian_coverage

    for tid in (0, 4):
        out = pedestrian_coverage(_coverage_scene(1.0, tid))
        assert out["pillar_tracks"] == 1
        assert out["pillar_drift_m"] == [pytest.approx(0.04)]


def test_p_f3_reports_every_policys_median_curve(monkeypatch):
    """median_cm_<policy>: the per-image medians of that policy's runs (porta.items
    p_f3_19), from fake runs."""
    import pandas as pd

    from repro.experiments.porta import items as PI
    from repro.experiments.porta.config import POLICIES, PortaConfig

    rows = [{"policy": p, "test": 0, "trial": s, "seed": s, "image": k,
             "error_cm": 10.0 * (j + 1) / k + s}
            for j, p in enumerate(POLICIES) for s in range(3) for k in range(1, 5)]
    monkeypatch.setattr(PI, "main_runs", lambda cfg, n, *a, **k: pd.DataFrame(rows))
    out = PI.p_f3(PortaConfig(deciding=False), 3)
    for j, p in enumerate(POLICIES):
        assert out[f"median_cm_{p}"] == pytest.approx([10.0 * (j + 1) / k + 1 for k in range(1, 5)])
        assert out[f"mean_img4_cm_{p}"] == pytest.approx(10.0 * (j + 1) / 4 + 1)


def test_m_f9_f10_names_the_ablations_first_step_within_one_node(monkeypatch):
    """abl_first_below1: the first step at which the landmarks-only filter's mean error over
    seeds is <= 1 node, under its name (martin.analysis m_f9_f10_80); fake walks."""
    import pandas as pd

    from repro.experiments.martin import analysis as MA
    from repro.experiments.martin import metrics as MM

    stats = {"convergence_median": 2.0, "exp_entropy_step2": 3.0, "conv": None}
    walks = pd.DataFrame({"step": [0, 1, 2, 3] * 2, "error": [3, 2, 1, 0, 3, 2, 2, 0],
                          "n_states_90": [9, 8, 7, 6] * 2})
    monkeypatch.setattr(MA, "localization_walks", lambda c, n: walks)
    monkeypatch.setattr(MA, "slip_walks", lambda c, n: walks)
    monkeypatch.setattr(MA, "variant", lambda df, name: df)
    monkeypatch.setattr(MA, "n_states", lambda c: 120)
    monkeypatch.setattr(MM, "unknown_start_stats", lambda df, ns: dict(stats))
    c = MA.NotebookConfig()
    assert c.ablations and c.filter == "markov"
    out = MA.m_f9_f10(c, 2)
    assert out["abl_first_below1"] == MM.first_below(pd.Series([3.0, 2.0, 1.5, 0.0]), 1.0) == 3
    assert out["abl_convergence_median"] == 2.0 and out["n_states_90_step2"] == 7


def test_desk_view_ratios_by_hand_when_the_other_views_do_not_change(monkeypatch):
    """same_pose_ratio = change at the desk / max(median change elsewhere, 1e-9): with the
    other views unchanged (median 0) the floor is 1e-9 (porta.analysis
    desk_view_differences_112); fake images, four pans."""
    from repro.experiments.porta import analysis as PA
    from repro.experiments.porta.config import PortaConfig

    cfg = replace(PortaConfig(), initial_pan_deg=(0.0,) * len(PortaConfig().initial_pan_deg))
    p = np.deg2rad([-30.0, 0.0, 30.0, 60.0])
    train = np.zeros((4, 2, 2))
    test = np.zeros((4, 2, 2)) + np.array([4.0, 2.0, 2.0, 6.0])[:, None, None]
    same = test.copy()
    same[1] -= 0.25  # the moved items change the desk view (pan 0) only
    monkeypatch.setattr(PA, "training_set", lambda c: (train, None))
    monkeypatch.setattr(PA, "appearance", lambda c: types.SimpleNamespace(
        entropy=types.SimpleNamespace(snap=lambda cams: np.arange(len(cams)))))
    monkeypatch.setattr(PA, "pans", lambda c: p)
    monkeypatch.setattr(PA, "test_robot_pose", lambda c: np.array([1.0, 2.0, 0.0]))
    monkeypatch.setattr(PA, "test_images", lambda c: test if c.desk_changed else same)
    out = PA.desk_view_differences(cfg)
    assert out["k_desk"] == 1 and out["change_other_median"] == 0.0
    assert out["same_pose_ratio"] == pytest.approx(0.25 / 1e-9)
    assert out["train_ratio"] == pytest.approx(2.0 / 4.0) and out["pans_changed"] == 0


def test_lateral_error_ignores_a_reading_at_the_infrared_range():
    """A right reading at ir_range - 1e-6 (no return) is not a wall (martin.scene
    _lateral_error_24); just inside it is."""
    from repro.experiments.martin.scene import OfficeSim

    cfg = types.SimpleNamespace(ir_range=1.5, corridor_width=2.0)
    far = cfg.ir_range - 1e-6
    me = types.SimpleNamespace(cfg=cfg, ir_side={+1: cfg.ir_range, -1: far})
    assert OfficeSim._lateral_error(me) == 0.0
    me.ir_side[-1] = 0.75
    assert OfficeSim._lateral_error(me) == pytest.approx(1.0 - 0.75)
    me.ir_side = {+1: 0.5, -1: far}
    assert OfficeSim._lateral_error(me) == pytest.approx(0.5 - 1.0)


def test_scenario_2_box_replaces_the_specs_x_range_too():
    """In a world whose scenario2 x range is not the box's, the box's x range is used
    (humanoid.perception scenario_points_26)."""
    from repro.experiments.humanoid.perception import S2_BOXES, scenario_points

    s2 = {"count": 50, "x": [0.0, 1.0], "y": [0.0, 1.0], "z": [0.1, 1.0], "seed": 4}
    w = types.SimpleNamespace(spec={"meta": {"scenario2": s2}}, map_points=np.zeros((3, 3)))
    extra = scenario_points(w, 2, box="near")[3:]
    (x0, x1), (y0, y1) = S2_BOXES["near"]
    assert extra[:, 0].min() >= x0 and extra[:, 0].max() <= x1
    assert extra[:, 1].min() >= y0 and extra[:, 1].max() <= y1


def test_the_localization_trial_builds_its_action_model_from_the_configs_tables(monkeypatch):
    """The filter's p(s' | s, a) comes from cfg.turn_probs and cfg.forward_probs, whatever
    they are (martin.trials trial_localization_107): the call is caught before any walk."""
    from repro.experiments.martin import trials as MT

    class Built(Exception):
        pass

    def build(neighbors, turn, forward=None):
        raise Built(turn, forward)

    monkeypatch.setattr(MT, "build_action_model", build)
    fwd, turn = (0.1, 0.5, 0.3, 0.1), (0.2, 0.6, 0.2, 0.0)
    cfg = replace(MT.MartinConfig(), forward_probs=fwd, turn_probs=turn, n_people=0,
                  sensor_tables=((np.ones((2, 2)) / 2,) * 3))
    with pytest.raises(Built) as got:
        MT.trial_localization(cfg, 0)
    assert got.value.args == (turn, fwd)


def test_correspondence_errors_count_every_person_seen_in_both_scans(monkeypatch):
    """A person missing from the first scan is skipped, the others after it still count
    (kluge.analysis correspondence_errors_19); fake scans."""
    from repro.experiments.kluge import analysis as KA

    ns = types.SimpleNamespace
    log = [ns(ids={"flow": np.array([5, 6])}), ns(ids={"flow": np.array([5, 9, 6])}),
           ns(ids={"flow": np.array([6, 5])})]
    seen = [{"b": 0, "c": 1}, {"a": 1, "b": 0, "c": 2}, {"b": 1, "c": 0}]
    at = {id(c): k for k, c in enumerate(log)}
    monkeypatch.setattr(KA, "_unambiguous_objects", lambda c, names, cfg: seen[at[id(c)]])
    sc = ns(world=ns(people=[ns(name=n) for n in "abc"]), log=log, cfg=None)
    out = KA.correspondence_errors(sc)
    # scan 1 -> 2: a is new (skipped), b 5 -> 5, c 6 -> 6; scan 2 -> 3: a gone, b 5 -> 5,
    # c 6 -> 6 (ids swapped in position, not in track): 4 links, no error
    assert out == {"corr_due": 4, "corr_errors": 0, "corr_wrong": 0, "corr_broken": 0}


def test_the_passers_scene_has_one_person_standing_in_the_robots_lane(monkeypatch):
    """T-A1's passers: ten crossers and two walkers move, the stander at (14, -3.2) stands
    (kluge.trials run_obstruction_163); the scene is caught as it is built."""
    from repro.experiments.kluge import trials as KT

    class Built(Exception):
        pass

    def scene(cfg, spec, seed, pose):
        raise Built(spec)

    monkeypatch.setattr(KT, "Scene", scene)
    with pytest.raises(Built) as got:
        KT.run_obstruction("passers", 0)
    people = got.value.args[0]["people"]
    standing = [p["name"] for p in people if p["standing"]]
    assert standing == ["stander"] and len(people) == 13
    stander = next(p for p in people if p["name"] == "stander")
    assert stander["start"] == [14.0, -3.2] and stander["goals"] == []


def test_reappearances_count_people_who_come_back_into_view():
    """A person visible, hidden, then visible again reappears once; one seen for the first
    time does not (kluge.trials scale_summary_27); a fake log."""
    from repro.experiments.kluge import trials as KT

    ns = types.SimpleNamespace
    vis = [[True, False], [False, False], [True, True], [True, True]]
    cost = {k: 0.001 for k in (*KT.COST_PARTS, "total")}
    log = [ns(cost=cost, gt_visible=np.array(v), cog=np.zeros((0, 2))) for v in vis]
    sc = ns(log=log, cfg=ns(n_people=2, gate=1.0),
            trackers={"flow": ns(tracks={})}, mot=lambda method: {})
    out = KT.scale_summary(sc)
    assert out["reappearances"] == 1 and out["n_cycles"] == 4
    assert out["total_ms"] == pytest.approx(1.0)


def test_doors_before_are_counted_with_the_old_wide_aspect_rule(monkeypatch):
    """doors_before counts the doors ahead with min_aspect = WIDE_ASPECT, the rule before
    issue 27 (martin.sensor labelled_observations_89); caught at the first count."""
    from repro.experiments.martin import sensor as MSe

    class Counted(Exception):
        pass

    def count(img, **kw):
        raise Counted(kw)

    monkeypatch.setattr(MSe, "detect_doors", count)
    with pytest.raises(Counted) as got:
        MSe.labelled_observations(MSe.MartinConfig(), 1, 0)
    assert got.value.args[0] == {"min_aspect": MSe.WIDE_ASPECT} and MSe.WIDE_ASPECT == 0.4
