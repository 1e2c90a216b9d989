"""Pins for survivors of a fresh mutation sample of repro/experiments (seed 0 over the
population after a30af99): each fails on the mutant it names and passes on the code."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest

from repro.experiments.humanoid import items_walking as HW
from repro.experiments.humanoid.walking import WalkConfig
from repro.experiments.kluge.scene import Scene
from repro.experiments.porta import items as PI
from repro.experiments.porta.config import PortaConfig


def test_silverman_factor_is_the_rule_of_thumb():
    """(4 / (d + 2))^(1/(d+4)) I^(-1/(d+4)), by hand (porta.items silverman_factor_16)."""
    assert PI.silverman_factor(150) == pytest.approx((4 / 5) ** (1 / 7) * 150 ** (-1 / 7),
                                                     rel=1e-15)
    assert PI.silverman_factor(64, dim=2) == pytest.approx(1.0 * 64 ** (-1 / 6), rel=1e-15)


def test_p_f4_reports_whether_the_median_run_collapsed_and_was_correct(monkeypatch):
    """median_collapsed / median_correct under their names (porta.items p_f4_59, _60)."""
    monkeypatch.setattr(PI, "main_runs", lambda cfg, n, proposal=None, policies=None: "main")
    monkeypatch.setattr(PI, "final_states", lambda df, tv: [0, 1, 2])
    med = {"test": 0, "seed": 1, "final_error_cm": 3.0, "first_spread_m2": 0.5,
           "final_spread_m2": 0.02, "collapsed": True, "correct": False}
    monkeypatch.setattr(PI, "median_run", lambda runs: med)
    monkeypatch.setattr(PI, "collapse_summary", lambda df, t, tv, suffix="": {})
    cfg = PortaConfig(deciding=False)
    out = PI.p_f4(cfg, 3)
    assert out["median_collapsed"] == 1 and out["median_correct"] == 0
    assert out["median_final_error_cm"] == 3.0 and out["collapse_var_m2"] == cfg.trigger_var


def test_an_episode_keeps_no_particles_unless_asked():
    """run_episode's default keeps no particle sets (porta.episode run_episode_1)."""
    from repro.experiments.porta import run_episode

    ep = run_episode(PortaConfig(n_particles=30, n_images=2), 0)
    assert not ep.get("particles") and not ep.get("weights")
    kept = run_episode(PortaConfig(n_particles=30, n_images=2), 0, keep_particles=True)
    assert len(kept["particles"]) == len(kept["error_cm"]) > 0


def _c1_frame():
    """Fake H-C1 runs: two tasks x two controllers x two initialisations."""
    rows = []
    for task in HW.TASKS:
        for ctl, lost, net in (("persistent", [False, True], [0.4, 0.9]),
                               ("centroid", [True, True], [1.5, 2.5])):
            for init, lo, nm in zip(HW.INITS, lost, net, strict=True):
                rows.append({"task": task, "controller": ctl, "init": init,
                             "success": not lo, "lost": lo, "net_m": nm,
                             "switch_before_loss": True, "loss": "winner change",
                             "iso_at_jump": 0.5, "iso_frac": 0.1})
    return pd.DataFrame(rows)


def test_h_c1_takes_the_loss_distance_from_the_baselines_lost_runs(monkeypatch):
    """cent_lost_dist_m: the median net distance of the baseline's lost runs, under its name
    (items_walking h_c1_22, h_c1_71)."""
    monkeypatch.setattr(HW, "c1_runs", lambda cfg, n: _c1_frame())
    cfg = WalkConfig()
    test, base = cfg.compare
    assert (test, base) == ("persistent", "centroid")
    out = HW.h_c1(cfg, 2)
    assert out["cent_lost_dist_m"] == 2.0  # median of 1.5, 2.5, 1.5, 2.5 (not the tested 0.9s)
    assert out["n_pers_lost"] == 2 and out["pers_reach"] == 0.5


def test_c1_runs_numbers_the_rows_of_all_runs_in_one_index(monkeypatch):
    """pd.concat(..., ignore_index=True): one index 0..n-1 over the task/controller frames
    (items_walking c1_runs_27, _29)."""
    monkeypatch.setattr(HW, "controller_runs",
                        lambda cfg, n: pd.DataFrame({"seed": list(range(n))}))
    df = HW.c1_runs(WalkConfig(), 3)
    assert list(df.index) == list(range(len(df))) and len(df) == 3 * 2 * 2


def _contact_scene(centre):
    circles = types.SimpleNamespace(center=np.array([centre]), radius=np.array([0.25]),
                                    name=["p0"], kind=["person"])
    return types.SimpleNamespace(
        pose=np.array([0.0, 0.0, 0.0]), vel=np.array([0.3, 0.4]), _prev_centres=None,
        world=types.SimpleNamespace(circles=lambda: circles, time=2.0, dt=0.1),
        cfg=types.SimpleNamespace(robot_radius=0.5), contacts=[],
        _walls=(np.array([[-1.0, 0.3]]), np.array([[1.0, 0.3]]), ["north"]))


def test_contact_records_have_the_same_fields_for_people_and_walls():
    """Every contact record has t, name, kind, clearance, toward, speed and obj_toward: the
    fields contact_events reads (kluge.scene _record_contacts_61, _85)."""
    me = _contact_scene([0.6, 0.0])
    Scene._record_contacts(me)
    assert [c["kind"] for c in me.contacts] == ["person", "wall"]
    keys = {"t", "name", "kind", "clearance", "toward", "speed", "obj_toward"}
    for c in me.contacts:
        assert set(c) == keys
        assert c["speed"] == pytest.approx(0.5)
    assert me.contacts[1]["obj_toward"] == 0.0


def test_summarise_f1_names_the_mean_end_yaw():
    """yaw_end_mean_deg, and the other means of H-F1's walks, by hand (walking
    summarise_f1_89)."""
    from repro.experiments.humanoid.walking import summarise_f1

    df = pd.DataFrame({"localized": [True, False, False, True],
                       "lost_distance_m": [np.nan, 0.5, 0.7, np.nan],
                       "path_m": [1.0, 1.0, 1.0, 1.0],
                       "lateral_end_m": [0.1, -0.2, -0.3, 0.05],
                       "yaw_end_deg": [-4.0, -8.0, -12.0, 2.0],
                       "n_visible_start": [30, 32, 31, 33]})
    out = summarise_f1(df, n_group=2)
    assert out["yaw_end_mean_deg"] == pytest.approx(-5.5)
    assert out["lateral_end_mean_m"] == pytest.approx(-0.0875)
    assert out["lost_mean_m"] == pytest.approx(0.6) and out["frac_right"] == 0.5
    assert out["n_groups"] == 2 and out["localized_first"] == 1


def test_krose_config_accepts_no_people_and_the_first_component_alone():
    """n_people = 0 and selection_components = (1,) are valid (krose.config __post_init___24,
    _105), and n_people = -1 is not."""
    from repro.experiments.krose.config import KroseConfig

    assert KroseConfig(n_people=0).n_people == 0
    assert KroseConfig(selection_components=(1,)).selection_components == (1,)
    with pytest.raises(ValueError):
        KroseConfig(n_people=-1)
    with pytest.raises(ValueError):
        KroseConfig(selection_components=(0,))


def test_krose_data_key_sets_every_other_field_to_its_default_and_markov_q_to_one():
    """data_key keeps the rendering fields only; the rest, markov_q among them, is the
    default with markov_q = 1 (krose.config data_key_12)."""
    from repro.experiments.krose.config import KroseConfig

    key = KroseConfig(markov_q=3).data_key()
    assert key.markov_q == 1
    assert key == KroseConfig(markov_q=5).data_key()


def test_corridor_hops_leave_out_every_edge_into_or_out_of_a_room():
    """A chain corridor - corridor - room: the room is unreachable along corridors from
    either side (martin.trials corridor_hops_17)."""
    from repro.experiments.martin.trials import corridor_hops

    kinds = ["corridor", "corridor", "room"]
    nb = np.full((3, 4), -1)
    nb[0, 0], nb[1, 2], nb[1, 0], nb[2, 2] = 1, 0, 2, 1  # east / west links
    tm = types.SimpleNamespace(neighbors=nb, n_nodes=3,
                               nodes=[types.SimpleNamespace(kind=k) for k in kinds])
    hops = corridor_hops(tm)
    assert hops[0, 1] == 1 and hops[1, 0] == 1
    assert np.isinf(hops[0, 2]) and np.isinf(hops[1, 2]) and np.isinf(hops[2, 1])


def test_merged_choices_shows_no_progress_unless_asked(capsys):
    """merged_choices is quiet by default (porta.trials merged_choices_2)."""
    from repro.experiments.porta.trials import merged_choices

    merged_choices(PortaConfig(n_particles=30, n_images=2), 1, tests=(0,))
    assert capsys.readouterr().err == ""


def test_k_c1_relative_training_change_by_hand():
    """(R_sup - R_pca) / R_pca of the training LOO risk, per q (krose.analysis
    c1_summary_40)."""
    from repro.experiments.krose.analysis import c1_summary

    rows = []
    for seed in (0, 1):
        for q, sup, pca in ((2, 0.8, 1.0), (5, 0.5, 0.4)):
            rows += [{"seed": seed, "q": q, "method": "supervised", "test_risk": sup + seed,
                      "train_loo": sup},
                     {"seed": seed, "q": q, "method": "pca", "test_risk": pca + seed,
                      "train_loo": pca}]
    out = c1_summary(pd.DataFrame(rows))
    assert out["rel_change_train_by_q"] == pytest.approx([-0.2, 0.25])
    assert out["median_rel_change_train"] == pytest.approx(0.025)
    assert out["n_q_better_train"] == 1


def test_parking_passers_by_walk_at_0_9_to_1_4_m_s():
    """The parking place's people walk at the speeds its spec gives (kluge.worlds
    parking_spec_82)."""
    from repro.experiments.kluge.worlds import parking_spec

    speeds = [p["speed"] for s in range(4) for p in parking_spec(s, n_people=12)["people"]]
    assert len(speeds) == 48 and min(speeds) >= 0.9 and max(speeds) <= 1.4
    assert max(speeds) - min(speeds) > 0.2  # drawn, not one value
