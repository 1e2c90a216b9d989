"""Kröse et al. (2002) scene and study: training grid, test runs, kernel width, trials."""

import numpy as np
import pytest

from repro.experiments.krose import KroseConfig, scene, study
from repro.world import load_world

CFG = KroseConfig()
# the small study of test_risk_trial_rows (q <= 2); test_supervised_projection... fits its
# q = 2 projection, which is the defaults' one (same width), so the trial reuses it
CFG2 = KroseConfig(q_max=2, markov_q=2)


def test_world_file_is_valid_and_names_its_moves():
    world = load_world(scene.ROOT / CFG.world)
    meta = world.spec["meta"]
    for name in meta["test_moves"]:
        assert world.objects[name]["movable"]
    assert set(meta["rooms"]) == {"lab", "office", "corridor"}


def test_training_grid_a_few_hundred_points_with_clearance():
    pos = scene.training_positions(CFG)
    spacing = scene.spec(CFG)["meta"]["training_grid"]["spacing"]
    assert 200 <= len(pos) <= 400
    np.testing.assert_allclose((pos - 0.5) / spacing, np.round((pos - 0.5) / spacing),
                               atol=1e-9)
    world = scene.make_world(CFG)
    assert scene._clearance(world, pos).min() >= 0.35 - 1e-9
    imgs, pos2 = scene.training_set(CFG)
    assert imgs.shape == (len(pos), CFG.height, CFG.width)
    assert 1000 <= imgs[0].size <= 4000
    z = scene.normalise(imgs)
    np.testing.assert_allclose(np.linalg.norm(z, axis=1), 1.0)


def test_test_run_is_deterministic_off_grid_and_sees_people_and_moves():
    a = scene.test_run(CFG, 3)
    b = scene._test_run.__wrapped__(CFG.data_key(), 3)  # recomputed, not cached
    for k in ("positions", "images", "odometry", "people"):
        np.testing.assert_array_equal(a[k], b[k])
    c = scene.test_run(CFG, 4)
    assert not np.array_equal(a["images"], c["images"])
    pos = scene.training_positions(CFG)
    d = np.sqrt(((a["positions"][:, None] - pos[None]) ** 2).sum(-1)).min(1)
    assert np.median(d) > 0.1  # off the grid
    assert a["people_change"].max() > 0.01 and a["moves_change"].max() > 0.01
    # odometry is the displacement between consecutive images up to the noise
    step = np.diff(a["positions"], axis=0)
    err = np.linalg.norm(step - a["odometry"][1:], axis=1)
    assert np.median(err) < 0.1 and np.all(a["odometry"][0] == 0)


def test_kernel_width_choice_uses_the_training_scan():
    df = study.h_scan(CFG)
    hs = study.best_h(CFG)
    exact = study.best_h(CFG, tolerance=0.0)
    for q in range(1, CFG.q_max + 1):
        d = df[df["q"] == q].set_index("h")["loo_risk"]
        assert d[exact[q]] == d.min()
        assert hs[q] >= exact[q]
        assert d[hs[q]] <= (1 + CFG.h_tolerance) * d.min()


def test_supervised_projection_is_at_most_the_pca_risk_and_orthonormal():
    # the width scan of each q does not depend on q_max: the defaults' q = 2 fit
    assert study.best_h(CFG2)[2] == study.best_h(CFG)[2]
    fit = study.supervised(CFG2, 2)
    assert fit.risk <= fit.risk_start
    np.testing.assert_allclose(fit.components.T @ fit.components, np.eye(2), atol=1e-9)


def test_risk_trial_rows():
    rows = study.risk_trial(CFG2, 3)  # the run of seed 3 is rendered by a test above
    assert {(r["q"], r["method"]) for r in rows} == {(q, m) for q in (1, 2)
                                                     for m in study.METHODS}
    assert all(r["test_risk"] > 0 and np.isfinite(r["test_risk"]) for r in rows)
    assert all(r["h"] == study.best_h(CFG2)[r["q"]] for r in rows)


@pytest.mark.parametrize("kw, match", [({"q_max": 40}, "n_components"),
                                       ({"markov_q": 0}, "markov_q"),
                                       ({"width": 0}, "width"),
                                       ({"step_m": -1.0}, "step_m"),
                                       ({"h_grid": (0.1,)}, "h_grid")])
def test_bad_config_is_one_clear_error(kw, match):
    with pytest.raises(ValueError, match=match):
        KroseConfig(**kw)


def test_features_reject_unknown_method():
    z, _ = study.training_data(CFG)
    with pytest.raises(ValueError, match="method"):
        study.features(CFG, "ica", 2, z[:3])


def test_noisy_loo_risk_equals_a_literal_loop():
    rng = np.random.default_rng(3)
    y, x = rng.normal(size=(9, 2)), rng.uniform(0, 3, (9, 2))
    yn = y + 0.2 * rng.normal(size=y.shape)
    h = 0.4
    total = 0.0
    for n in range(9):
        w = np.array([np.exp(-((yn[n] - y[m]) ** 2).sum() / (2 * h * h)) if m != n else 0.0
                      for m in range(9)])
        w /= w.sum()
        total += (w * ((x - x[n]) ** 2).sum(1)).sum() + 2 * h * h
    assert study.noisy_loo_risk(y, yn, x, h) == pytest.approx(total / 9, rel=1e-12)


def test_bracket_counts_interior_minima_with_both_ends_higher():
    import pandas as pd

    from repro.experiments.krose.records import bracket

    hs = [0.01, 0.1, 1.0]
    curves = {1: [2.0, 1.0, 3.0], 2: [1.05, 1.0, 3.0], 3: [0.9, 1.0, 3.0]}
    df = pd.DataFrame([{"q": q, "h": h, "r": v} for q, vs in curves.items()
                       for h, v in zip(hs, vs, strict=True)])
    b = bracket(df, "r")
    assert (b["n_bracket"], b["n_interior"]) == (1, 2)
    assert b["low_end_ratio"] == pytest.approx(1.0) and b["h_argmin"] == [0.1, 0.1, 0.01]


def test_uninformative_features_and_the_random_projection():
    none = KroseConfig(observation="none")
    z, _ = study.training_data(none)
    assert not study.features(none, "pca", 3, z[:4]).any()
    assert study.features(none, "supervised", 2, z[0]).shape == (2,)
    rnd = KroseConfig(projection="random")
    assert study.methods(rnd) == ("pca", "random")
    w = study.compared(rnd, 3).components
    np.testing.assert_allclose(w.T @ w, np.eye(3), atol=1e-9)
    assert study.compared(rnd, 3) is study.random_proj(rnd, 3)  # cached, seeded


def test_disturbed_training_tour_keeps_the_grid_and_changes_the_images():
    clean, pos = scene.training_set(CFG)
    sensor, pos_s = scene.training_set(KroseConfig(train_disturbance="sensor"))
    full, pos_f = scene.training_set(KroseConfig(train_disturbance="test"))
    np.testing.assert_array_equal(pos, pos_s)
    np.testing.assert_array_equal(pos, pos_f)
    noise = np.abs(sensor - clean)
    assert 0.5 < np.median(noise) < 10  # pixel noise and a small compass error
    changed = (np.abs(full - clean) > 8).mean(axis=(1, 2))
    assert changed.max() > (np.abs(sensor - clean) > 8).mean(axis=(1, 2)).max()
    again = scene._training_set.__wrapped__(KroseConfig(train_disturbance="test").data_key())
    np.testing.assert_array_equal(full, again[0])
    # the test runs do not depend on how the training set was rendered
    a = scene.test_run(KroseConfig(train_disturbance="test"), 3)
    assert a is scene.test_run(CFG, 3)


def test_holdout_selection_chooses_among_the_candidates_and_refits_on_the_grid():
    from repro.experiments.krose import selection

    cfg = KroseConfig(model_selection="holdout", maxiter=4, selection_components=(4, 30))
    fit, held = selection.holdout_split(cfg)
    n = len(scene.training_positions(cfg))
    assert len(held) == round(0.25 * n) and not set(fit) & set(held)
    assert set(fit) | set(held) == set(range(n))
    sel = selection.selection(cfg, 3)
    assert sel["k"] in (4, 30) and 0 <= sel["n_iter"] <= 4
    assert sel["heldout_risk"] == min(min(v) for v in sel["paths"].values())
    assert sel["heldout_risk_pca"] == sel["paths"][sel["k"]][0]
    proj = study.supervised(cfg, 3)
    assert proj.n_iter <= sel["n_iter"] and proj.coefficients.shape == (sel["k"], 3)
    assert study.best_h(cfg)[3] == sel["h"] in cfg.h_grid


@pytest.mark.parametrize("kw, match", [({"projection": "ica"}, "projection"),
                                       ({"train_disturbance": "rain"}, "train_disturbance"),
                                       ({"holdout_fraction": 1.0}, "holdout_fraction"),
                                       ({"selection_components": (40,)}, "selection_comp"),
                                       ({"qs": (11,)}, "qs")])
def test_bad_deciding_settings_are_one_clear_error(kw, match):
    with pytest.raises(ValueError, match=match):
        KroseConfig(**kw)
