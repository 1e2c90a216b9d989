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
