"""PnP localization: exact from noise-free projections, graceful with noise, the lost rule."""

import numpy as np
import pytest

from repro.humanoid.camera import NAO
from repro.humanoid.localization import camera_pose, localize, observe, pose_error, solve_pnp
from repro.paths import DATA
from repro.sensors import camera_extrinsics
from repro.world import load_world


@pytest.fixture(scope="module")
def world():
    return load_world(DATA / "worlds" / "humanoid_room.json")


@pytest.mark.parametrize("pose", [(4.0, 2.0, np.pi / 2), (3.1, 1.2, 1.3), (5.0, 2.7, 2.0)])
def test_noise_free_projections_give_the_pose_to_1e_6(world, pose):
    loc = localize(world, world.map_points, pose, NAO, None, sigma_px=0.0)
    assert not loc.lost
    pos, head = pose_error(loc.pose, pose)
    assert pos < 1e-6 and head < 1e-6
    assert loc.height == pytest.approx(NAO.eye_height, abs=1e-6)


def test_camera_pose_inverts_the_extrinsics():
    R, t = camera_extrinsics((1.5, -2.0, 0.4), 0.7)
    p, h = camera_pose(R, t)
    np.testing.assert_allclose(p, [1.5, -2.0, 0.4], atol=1e-12)
    assert h == pytest.approx(0.7)


def test_error_grows_gracefully_with_pixel_noise(world):
    pose = np.array([4.0, 2.0, np.pi / 2])
    med = []
    for sigma in (0.5, 1.0, 2.0):
        errs = []
        for seed in range(25):
            loc = localize(world, world.map_points, pose, NAO, np.random.default_rng(seed),
                           sigma_px=sigma)
            assert not loc.lost
            errs.append(pose_error(loc.pose, pose)[0])
        med.append(np.median(errs))
    assert med[0] < med[1] < med[2]
    assert 2.0 < med[2] / med[0] < 8.0  # about linear in sigma (ratio 4), no blow-up
    assert med[1] < 0.05  # 1 px: a few cm at 4 m


def test_same_seed_same_estimate(world):
    pose = (4.0, 2.0, np.pi / 2)
    a = localize(world, world.map_points, pose, NAO, np.random.default_rng(3))
    b = localize(world, world.map_points, pose, NAO, np.random.default_rng(3))
    np.testing.assert_array_equal(a.pose, b.pose)


def test_lost_when_too_few_points_are_visible(world):
    away = localize(world, world.map_points, (4.0, 2.0, -np.pi / 2), NAO,
                    np.random.default_rng(0))
    assert away.lost and away.n_visible == 0 and "visible" in away.reason
    assert np.all(np.isnan(away.pose))
    strict = localize(world, world.map_points, (4.0, 2.0, np.pi / 2), NAO,
                      np.random.default_rng(0), min_points=500)
    assert strict.lost


def test_occluded_points_are_not_observed(world):
    # wall points low behind the cabinet are hidden when seen from in front of it
    idx, _ = observe(world, world.map_points, (1.8, 3.5, np.pi / 2), NAO, None, 0.0)
    hidden = [i for i, p in enumerate(world.map_points)
              if p[1] == 6.0 and 1.45 < p[0] < 2.15 and p[2] < 0.8]
    assert hidden and not set(hidden) & set(idx.tolist())


def test_pnp_with_gross_outliers_keeps_the_inliers(world):
    pose = (4.0, 2.0, np.pi / 2)
    idx, obs = observe(world, world.map_points, pose, NAO, None, 0.0)
    obs = obs.copy()
    obs[:8] += 60.0  # eight wrong matches
    sol = solve_pnp(world.map_points[idx], obs, NAO.K)
    assert sol.ok and not set(range(8)) & set(sol.inliers.tolist())
    assert pose_error(camera_pose(sol.R, sol.t)[0], pose)[0] < 1e-6


def test_bad_input(world):
    with pytest.raises(ValueError, match="sigma_px"):
        observe(world, world.map_points, (4, 2, 1.57), NAO, None, -1.0)
    with pytest.raises(ValueError, match="rng"):
        observe(world, world.map_points, (4, 2, 1.57), NAO, None, 1.0)
    with pytest.raises(ValueError, match="image_points"):
        solve_pnp(np.zeros((6, 3)), np.zeros((5, 2)), NAO.K)
    with pytest.raises(ValueError, match="min_points"):
        localize(world, world.map_points, (4, 2, 1.57), NAO, None, sigma_px=0, min_points=3)
