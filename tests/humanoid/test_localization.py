"""PnP localization: exact from noise-free projections, graceful with noise, the lost rule."""

import numpy as np
import pytest

from repro.humanoid.camera import NAO
from repro.humanoid.localization import (
    Tracker,
    camera_pose,
    degeneracy,
    localize,
    observe,
    pose_error,
    solve_pnp,
    track_pnp,
)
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


# ------------------------------------------------------------------ degenerate configurations
def _pixels(obj, pose=(4.0, 2.0, np.pi / 2)):
    R, t = camera_extrinsics(pose, NAO.eye_height)
    cam = obj @ R.T + t
    return (cam @ NAO.K.T)[:, :2] / cam[:, 2:3]


def test_degenerate_configurations_are_reported_not_solved():
    rng = np.random.default_rng(0)
    line = np.column_stack([rng.uniform(2, 6, 30), np.full(30, 6.0), np.full(30, 1.0)])
    tilted = np.column_stack([np.linspace(2, 6, 30), np.linspace(5, 6, 30),
                              np.linspace(0.2, 1.8, 30)])
    good = np.column_stack([rng.uniform(2, 6, 30), np.full(30, 6.0), rng.uniform(0.2, 1.8, 30)])
    three = np.repeat(good[:3], 10, axis=0)  # 30 correspondences, 3 distinct points
    five = np.vstack([good[:5]] * 6)
    # a plane through the camera centre (eye height 0.5 m): the image is one line
    level = np.column_stack([rng.uniform(2, 6, 30), rng.uniform(4, 6, 30), np.full(30, 0.5)])
    cases = {"line": (line, "object points on one line"),
             "tilted line": (tilted, "object points on one line"),
             "three": (three, "3 distinct points < 6"), "five": (five, "5 distinct points < 6"),
             "level": (level, "image points on one line")}
    for name, (obj, why) in cases.items():
        sol = solve_pnp(obj, _pixels(obj), NAO.K)
        assert not sol.ok and sol.reason == why, name
        assert np.all(np.isnan(sol.R)) and np.all(np.isnan(sol.t)), name
        assert degeneracy(obj, _pixels(obj)) == why, name
    assert degeneracy(good, _pixels(good)) == ""
    sol = solve_pnp(good, _pixels(good), NAO.K)
    assert sol.ok and pose_error(camera_pose(sol.R, sol.t)[0], (4.0, 2.0, np.pi / 2))[0] < 1e-6
    assert not solve_pnp(good[:5], _pixels(good[:5]), NAO.K).ok


def test_degenerate_map_makes_the_robot_lost(world):
    # a map whose visible points lie on one horizontal line at eye height: lost, with the reason
    xs = np.linspace(2.5, 5.5, 40)
    flat = np.column_stack([xs, np.full(40, 6.0), np.full(40, 0.8)])
    for loc in (localize(world, flat, (4.0, 2.0, np.pi / 2), NAO, np.random.default_rng(0)),
                Tracker(world, flat, NAO, np.random.default_rng(0))((4.0, 2.0, np.pi / 2))):
        assert loc.lost and "one line" in loc.reason and np.all(np.isnan(loc.pose))
    copies = np.vstack([world.map_points[:3]] * 20)  # 60 points, 3 distinct
    loc = Tracker(world, copies, NAO, None, sigma_px=0.0)((4.0, 2.0, np.pi / 2))
    assert loc.lost and "distinct" in loc.reason


# ------------------------------------------------------------------ tracking along a walk
def _walk(n=30):
    return [np.array([4.0 + 0.01 * k, 2.0 + 0.03 * k, np.pi / 2 + 0.01 * np.sin(k)])
            for k in range(n)]


def test_tracker_equals_localize_without_noise(world):
    tr = Tracker(world, world.map_points, NAO, None, sigma_px=0.0)
    for pose in _walk():
        a = tr(pose)
        b = localize(world, world.map_points, pose, NAO, None, sigma_px=0.0)
        assert not a.lost and a.n_visible == b.n_visible == a.n_inliers
        assert pose_error(a.pose, pose)[0] < 1e-6 and pose_error(a.pose, pose)[1] < 1e-6
    assert tr.n_ransac == 1 and tr.n_tracked == len(_walk()) - 1


def test_tracker_is_as_accurate_as_ransac_and_uses_the_same_draws(world):
    errs = {"tracked": [], "ransac": []}
    for seed in range(5):
        tr = Tracker(world, world.map_points, NAO, np.random.default_rng(seed))
        rng = np.random.default_rng(seed)
        for pose in _walk(20):
            a = tr(pose)
            b = localize(world, world.map_points, pose, NAO, rng)
            assert a.lost == b.lost == False  # noqa: E712
            errs["tracked"].append(pose_error(a.pose, pose)[0])
            errs["ransac"].append(pose_error(b.pose, pose)[0])
        # same pixel noise and the same one draw for RANSAC's seed per call: same stream
        assert tr.rng.integers(2 ** 31) == rng.integers(2 ** 31)
    med_t, med_r = np.median(errs["tracked"]), np.median(errs["ransac"])
    assert med_t < 0.03 and 0.8 < med_t / med_r < 1.25


def test_tracker_falls_back_to_ransac(world):
    pose = (4.0, 2.0, np.pi / 2)
    tr = Tracker(world, world.map_points, NAO, np.random.default_rng(1))
    tr(pose)
    tr._guess = (np.array([[3.0], [0.0], [0.0]]), np.array([[0.0], [0.0], [-5.0]]))  # far off
    loc = tr(pose)
    assert tr.n_ransac == 2 and not loc.lost and pose_error(loc.pose, pose)[0] < 0.05
    lost = tr((4.0, 2.0, -np.pi / 2))  # facing away: lost, then RANSAC again
    assert lost.lost and tr._guess is None
    tr(pose)
    assert tr.n_ransac == 3


def test_tracker_keeps_the_inliers_of_its_own_pose(world):
    pose = np.array([4.0, 2.0, np.pi / 2])
    tr = Tracker(world, world.map_points, NAO, None, sigma_px=0.0)
    tr(pose)
    idx, obs = tr.view.visible(pose)
    obs = obs.copy()
    obs[:1] += 40.0  # a wrong match among the visible points: refined without it
    sol = track_pnp(world.map_points[idx], obs, NAO.K, *tr._guess)
    assert sol.ok and 0 not in sol.inliers and len(sol.inliers) == len(idx) - 1
    assert pose_error(camera_pose(sol.R, sol.t)[0], pose)[0] < 1e-6
    bad = obs.copy()
    bad[: len(idx) // 2] += 40.0  # half of them wrong: the guess is not trusted
    assert track_pnp(world.map_points[idx], bad, NAO.K, *tr._guess) is None


def test_tracker_bad_input(world):
    with pytest.raises(ValueError, match="min_points"):
        Tracker(world, world.map_points, NAO, None, sigma_px=0.0, min_points=3)
    with pytest.raises(ValueError, match="sigma_px"):
        Tracker(world, world.map_points, NAO, None, sigma_px=-1.0)
    with pytest.raises(TypeError, match="rng"):
        Tracker(world, world.map_points, NAO, None)
    with pytest.raises(ValueError, match="points"):
        Tracker(world, np.zeros((4, 2)), NAO, None, sigma_px=0.0)
