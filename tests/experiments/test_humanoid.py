"""Humanoid experiments: scenes, the Table 1 recomputation, the approach of Fig. 3."""

import numpy as np
import pytest

from repro.experiments import humanoid as H
from repro.humanoid.criteria import WEIGHTS, goodness


@pytest.fixture(scope="module")
def cfg():
    return H.default_config()


def test_room_matches_the_fig6_setting(cfg):
    w = H.room(cfg.world)
    pose = H.start_pose(w)
    src = H.point_sources(w)
    assert len(src) == len(w.map_points)
    assert abs(6.0 - pose[1]) == pytest.approx(4.0)  # 4 m from the wall
    bear = H.cluster_bearings(w, pose, cfg.camera.eye_height)
    assert bear["left"][0] > np.pi / 2 > bear["right"][1]  # one cluster each side of ahead


def test_scenario2_adds_100_points_to_the_right_deterministically(cfg):
    w = H.room(cfg.world)
    s1, s2 = H.scenario_points(w, 1), H.scenario_points(w, 2)
    assert len(s2) == len(s1) + 100
    np.testing.assert_array_equal(s2, H.scenario_points(w, 2))
    assert np.all(s2[len(s1):, 0] > H.start_pose(w)[0])  # right of a robot facing +y
    with pytest.raises(ValueError, match="scenario"):
        H.scenario_points(w, 3)


def test_table1_recomputation():
    t = H.recompute_table1()
    assert len(t) == 6
    # scenario 1 by hand (test_criteria): 0.5068, 0.7627, 0.3847
    s1 = t[t["scenario"] == 1]
    np.testing.assert_allclose(s1["f_recomputed"], [0.5068, 0.7627, 0.3847], atol=2e-4)
    assert (t["f_min"] <= t["f_recomputed"]).all() and (t["f_recomputed"] <= t["f_max"]).all()
    # a table built to follow exactly does follow
    ok = {1: {s: (*H.PAPER_TABLE1[1][s][:3], round(float(f), 2)) for s, f in
              zip(H.SIDES, s1["f_recomputed"], strict=True)}}
    assert H.recompute_table1(table=ok)["follows_rounded"].all()


def test_goodness_bounds_contain_random_inputs_within_rounding():
    rng = np.random.default_rng(0)
    t = H.recompute_table1()
    for sc in (1, 2):
        C = np.array([H.PAPER_TABLE1[sc][s][:3] for s in H.SIDES], float)
        rows = t[t["scenario"] == sc]
        for _ in range(200):
            Cj = C + rng.uniform(-1, 1, C.shape) * H.ROUNDING
            f = goodness(Cj, WEIGHTS)
            assert np.all(f >= rows["f_min"].to_numpy() - 1e-12)
            assert np.all(f <= rows["f_max"].to_numpy() + 1e-12)


def test_single_entry_fix_finds_a_planted_misprint():
    C = {1: {"left": (100, 1.0, 30), "middle": (200, 2.0, 40), "right": (150, 1.5, 35)}}
    f = goodness(np.array([C[1][s] for s in H.SIDES], float), WEIGHTS)
    table = {1: {s: (*C[1][s], round(float(v), 2)) for s, v in zip(H.SIDES, f, strict=True)}}
    table[1]["middle"] = (260, 2.0, 40, table[1]["middle"][3])  # misprint e_m
    fixes = H.single_entry_fixes(1, table=table)
    hit = [x for x in fixes if x["direction"] == "middle" and x["criterion"] == "e"]
    assert hit and hit[0]["works_from"] <= 200 <= hit[0]["works_to"]


def test_approach_has_180_poses_from_2_m_in_1_cm_steps(cfg):
    df, pts, views = H.approach(cfg)
    assert len(df) == 180 == len(views)
    assert df["distance_m"].iloc[0] == pytest.approx(2.0)
    np.testing.assert_allclose(np.diff(df["distance_m"]), -0.01)
    np.testing.assert_allclose(np.sqrt((df[["e_n", "d_n", "p_n"]] ** 2).sum()), 1.0)
    s = H.approach_summary(df)
    assert 0 <= s["i_crossing"] < 180 and s["p_max"] == len(pts)


def test_trial_rows(cfg):
    rows = H.trial(cfg, seed=1)
    assert [r["sigma_px"] for r in rows] == list(cfg.sigmas)
    assert rows[0]["pos_err_m"] < 1e-6
