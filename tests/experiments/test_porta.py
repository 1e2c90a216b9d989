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
