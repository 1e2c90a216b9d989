"""Porta et al. (2003) experiment: configs, episodes, determinism, same seeds across policies."""

import numpy as np
import pytest

from repro.experiments import porta


def test_config_validation():
    with pytest.raises(ValueError, match="policy"):
        porta.PortaConfig(policy="greedy")
    with pytest.raises(ValueError, match="variant"):
        porta.PortaConfig(variant="fast")
    with pytest.raises(ValueError, match="n_particles"):
        porta.PortaConfig(n_particles=0)
    with pytest.raises(ValueError, match="test_index"):
        porta.run_episode(porta.PortaConfig(test_index=7), 0)


def test_training_set_matches_the_paper_layout():
    cfg = porta.default_config()
    imgs, poses = porta.training_set(cfg)
    assert imgs.shape == (352, 48, 64)
    assert len(np.unique(poses[:, :2], axis=0)) == 16
    np.testing.assert_allclose(np.diff(np.unique(poses[:, 0])), 0.75)
    app = porta.appearance(cfg)
    assert app.pca.n_features == 5 and app.sensor.n_neighbours == 10
    assert app.entropy.is_grid and app.entropy._uniform is not None
    # the moved desk objects change some test views but not all of them
    changed = porta.test_images(cfg)
    same = porta.test_images(porta.PortaConfig(desk_changed=False))
    diff = np.abs(changed - same).mean(axis=(1, 2))
    assert 0 < (diff > 0.5).sum() < 22


def test_trial_rows_deterministic_and_policies_share_seeds():
    cfg = porta.PortaConfig(n_particles=40, n_images=3)
    rows = porta.trial(cfg, 123)
    assert [r["image"] for r in rows] == [1, 2, 3]
    assert rows == porta.trial(cfg, 123)
    assert all(np.isfinite(r["error_cm"]) and r["error_cm"] >= 0 for r in rows)
    # same seed: same initial particles and first image, whatever the policy
    first = {p: porta.trial(porta.PortaConfig(n_particles=40, n_images=3, policy=p), 5)[0]
             for p in porta.POLICIES}
    assert len({(r["error_cm"], r["spread_m2"]) for r in first.values()}) == 1


def test_episode_records_particles_and_the_trigger_stops_updates():
    cfg = porta.PortaConfig(n_particles=30, n_images=4, trigger_var=1e9)  # never triggered
    ep = porta.run_episode(cfg, 0, keep_particles=True)
    assert ep["triggered"] == [False] * 4
    assert len(set(ep["pan_deg"])) == 1  # the camera never moved
    np.testing.assert_array_equal(ep["particles"][0], ep["particles"][-1])
    assert sum(ep["weights"][0]) == pytest.approx(1.0)


def test_desk_view_differences_use_the_closest_training_point():
    cfg = porta.default_config()
    d = porta.desk_view_differences(cfg)
    imgs, poses = porta.training_set(cfg)
    robot = porta.test_robot_pose(cfg)
    p = porta.pans(cfg)
    assert d["k_desk"] == int(np.argmin(np.abs(np.rad2deg(p) - cfg.initial_pan_deg[0])))
    # closest training point of each camera pose by brute force over the training set
    for k in (0, d["k_desk"], len(p) - 1):
        cam = np.array([robot[0], robot[1], robot[2] + p[k]])
        diff = poses - cam
        diff[:, 2] = (diff[:, 2] + np.pi) % (2 * np.pi) - np.pi
        n = int(np.argmin(((diff / [0.75, 0.75, p[1] - p[0]]) ** 2).sum(1)))
        assert d["closest"][k] == n
        assert d["to_train"][k] == pytest.approx(
            np.abs(porta.test_images(cfg)[k] - imgs[n]).mean())
    others = np.delete(d["to_train"], d["k_desk"])
    assert d["train_ratio"] == pytest.approx(d["to_train_desk"] / np.median(others))
    assert d["same_pose_ratio"] > 1 and d["change"].min() == 0.0


def test_final_states_and_median_run():
    import pandas as pd

    rows = []
    # three runs: (final spread, final success, final error)
    for trial, (spread, ok, err) in enumerate([(0.01, True, 10.0), (0.01, False, 80.0),
                                               (0.5, False, 150.0)]):
        for image in (1, 2):
            rows.append({"policy": "entropy", "test": 0, "trial": trial, "seed": 100 + trial,
                         "image": image, "error_cm": err if image == 2 else 200.0,
                         "spread_m2": spread if image == 2 else 2.0,
                         "success": ok if image == 2 else False})
    runs = porta.final_states(pd.DataFrame(rows[::-1]), trigger_var=0.02)
    assert list(runs["collapsed"]) == [True, True, False]
    assert list(runs["collapsed_correct"]) == [True, False, False]
    assert runs["several_at_start"].all() and list(runs["final_error_cm"]) == [10, 80, 150]
    assert porta.median_run(runs)["trial"] == 1
    assert porta.median_run(runs.iloc[:2])["trial"] == 0  # lower middle of an even count
    assert porta.median_run(runs.iloc[:0]) is None


def test_merged_choices_and_the_merging_policy():
    cfg = porta.PortaConfig(n_particles=40, n_images=3)
    ch = porta.merged_choices(cfg, 2, tests=(0,))
    assert len(ch) and set(ch["image"]) <= {1, 2}
    assert (ch["n_distinct"] <= 40).all() and (ch["offset_range"] >= 0).all()
    assert ch["same_choice"].dtype == bool
    # the literal choices are the ones the entropy policy made
    from repro.runner import trial_seeds

    seed = trial_seeds(2)[0]
    ep = porta.run_episode(cfg, seed)
    first = ch[(ch["trial"] == 0) & (ch["image"] == 1)].iloc[0]
    assert first["chosen_literal"] == int(np.argmin(ep["entropies"][0]))
    # the merging policy runs, and shares the first image with the literal one
    rows_m = porta.trial(porta.PortaConfig(n_particles=40, n_images=3, merge_duplicates=True),
                         seed)
    assert rows_m[0] == porta.trial(cfg, seed)[0]


def test_sensor_proposal_draws_the_first_particles_from_the_mixture():
    cfg = porta.PortaConfig(n_particles=60, n_images=2, proposal="sensor")
    ep = porta.run_episode(cfg, 4, keep_particles=True)
    x1 = ep["particles"][0]
    assert len(np.unique(x1, axis=0)) == 60  # all new, all distinct
    low, high = porta.config_space(cfg)
    assert np.all((x1 >= low) & (x1 <= high))
    # every particle lies near one of the J training points of the first image
    app = porta.appearance(cfg)
    poses = app.sensor.poses
    d = x1[:, None, :] - poses[None]
    d[..., 2] = (d[..., 2] + np.pi) % (2 * np.pi) - np.pi
    z = np.sqrt(((d / app.sensor.pose_sigma) ** 2).sum(-1)).min(axis=1)
    assert np.all(z < 6)
    # the action-model filter keeps copies of its uniform initial particles instead
    ep_a = porta.run_episode(porta.PortaConfig(n_particles=60, n_images=2, proposal="action"),
                             4, keep_particles=True)
    assert len(np.unique(ep_a["particles"][0], axis=0)) < 60


def test_offset_scale_moves_the_test_pose_to_its_training_point():
    cfg = porta.default_config()
    pose = porta.test_robot_pose(cfg)
    on = porta.test_robot_pose(porta.PortaConfig(test_offset_scale=0.0))
    np.testing.assert_allclose(on, [3.375, 1.6, 0.0])
    half = porta.test_robot_pose(porta.PortaConfig(test_offset_scale=0.5))
    np.testing.assert_allclose(half, (pose + on) / 2)
    assert porta.offset_of(cfg) == pytest.approx(100 * np.hypot(0.175, 0.15))
    # on the training point with the desk unchanged, the test views are the training views
    imgs, _ = porta.training_set(cfg)
    same = porta.test_images(porta.PortaConfig(test_offset_scale=0.0, desk_changed=False))
    k0 = porta.closest_grid_position(cfg, on) * len(porta.pans(cfg))
    np.testing.assert_array_equal(same, imgs[k0:k0 + len(porta.pans(cfg))])


def test_swapped_images_are_the_paired_test_poses_views():
    cfg = porta.PortaConfig(n_particles=30, n_images=2)
    np.testing.assert_array_equal(porta.test_images(cfg, 1),
                                  porta.test_images(porta.PortaConfig(test_index=1)))
    a = porta.trial(cfg, 3)
    b = porta.trial(porta.PortaConfig(n_particles=30, n_images=2, swap_images=True), 3)
    assert a[0]["error_cm"] != b[0]["error_cm"]


def _frame(errors):
    """Runs x images of errors (cm) for one policy as tidy rows."""
    import pandas as pd

    return pd.DataFrame([{"policy": "entropy", "test": 0, "trial": r, "seed": r, "image": k + 1,
                          "error_cm": float(e), "spread_m2": 0.01, "success": True}
                         for r, row in enumerate(errors) for k, e in enumerate(row)])


def test_image_medians_shape_and_paired_difference():
    errs = np.array([[80, 40, 30, 20, 20, 21, 21, 21],
                     [60, 50, 10, 10, 12, 12, 12, 12],
                     [90, 30, 35, 30, 30, 30, 30, 30]], float)
    m = porta.image_medians(_frame(errs), "entropy")
    assert m["median_cm"] == list(np.median(errs, axis=0))
    assert m["median_img4_cm"] == 20.0
    assert porta.shape_holds(m)  # rises of 1-2 cm are within the tolerance, 20 <= 40
    worse = errs.copy()
    worse[:, 5] += 3  # a rise of 3 cm after image 6
    assert not porta.shape_holds(porta.image_medians(_frame(worse), "entropy"))
    slow = errs.copy()
    slow[:, 3] = 50  # after 4 images not half the first
    assert not porta.shape_holds(porta.image_medians(_frame(slow), "entropy"))
    df = _frame(errs)
    other = _frame(errs + [[0, 0, 0, 5, 0, 0, 0, 0]] * 3).assign(policy="random")
    import pandas as pd

    mean, se, d = porta.paired_difference(pd.concat([df, other]), "entropy", "random", 4)
    np.testing.assert_array_equal(d, [-5, -5, -5])
    assert mean == -5 and se == 0.0


def test_collapse_summary_counts_near_collapses():
    import pandas as pd

    rows = []
    for trial, (spread, ok, err) in enumerate([(0.01, True, 10.0), (0.01, False, 70.0),
                                               (0.01, False, 200.0), (0.5, True, 20.0)]):
        rows.append({"policy": "entropy", "test": 0, "trial": trial, "seed": trial, "image": 1,
                     "error_cm": err, "spread_m2": spread, "success": ok})
    s = porta.collapse_summary(pd.DataFrame(rows), "entropy", 0.02, "_x")
    assert s["frac_collapsed_x"] == 0.75 and s["frac_collapsed_correct_x"] == 0.25
    assert s["frac_collapsed_near_x"] == 0.5 and s["frac_correct_x"] == 0.5


def test_offset_sweep_crossing(monkeypatch):
    from repro.experiments.porta import analysis

    ratio = {0.0: 2.0, 10.0: 1.4, 20.0: 1.0, 30.0: 0.8}
    base = porta.offset_of(porta.default_config())
    monkeypatch.setattr(analysis, "desk_view_differences", lambda c: {
        "train_ratio": ratio[round(c.test_offset_scale * base, 6)]})
    out = porta.offset_sweep(porta.default_config(), [0.0, 10.0, 20.0, 30.0])
    assert out["crossing_offset_cm"] == pytest.approx(15.0)  # 1.4 -> 1.0 crosses 1.2 midway
    assert out["sweep_ratio"] == [2.0, 1.4, 1.0, 0.8]
    assert porta.offset_sweep(porta.default_config(), [0.0, 10.0],
                              threshold=0.5)["crossing_offset_cm"] == 10.0  # never below
    assert porta.offset_sweep(porta.default_config(), [20.0, 30.0])["crossing_offset_cm"] == 0.0
