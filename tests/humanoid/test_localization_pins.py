"""Localization pinned: the noise and the generator draws of an observation, PnP's failure
branches, the camera pose and the error measure by hand, and every branch of the lost rule
(too few visible points, no PnP solution, too few inliers) with its reason text and counts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from repro.humanoid import localization as L
from repro.humanoid.camera import NAO
from repro.humanoid.localization import (
    PnPSolution,
    camera_pose,
    localize,
    observe,
    pose_error,
    solve_pnp,
)
from repro.paths import DATA
from repro.sensors import camera_extrinsics, project_points
from repro.world import load_world

POSE = (4.0, 2.0, math.pi / 2)


@pytest.fixture(scope="module")
def world():
    return load_world(DATA / "worlds" / "humanoid_room.json")


def test_constants():
    assert (L.LOST_MIN_POINTS, L.PIXEL_SIGMA, L.RANSAC_REPROJ_PX) == (20, 1.0, 4.0)


def test_observe_adds_the_generators_pixel_noise_to_the_visible_projections(world):
    uv, vis = project_points(world, world.map_points, POSE, NAO.K, NAO.image_size,
                             NAO.eye_height)
    idx, obs = observe(world, world.map_points, POSE, NAO, np.random.default_rng(4), 2.0)
    assert idx.tolist() == np.flatnonzero(vis).tolist() and len(idx) > 20
    noise = np.random.default_rng(4).normal(0.0, 2.0, (len(idx), 2))
    np.testing.assert_allclose(obs, uv[idx] + noise, atol=1e-12)
    idx0, obs0 = observe(world, world.map_points, POSE, NAO, None, 0.0)
    np.testing.assert_array_equal(obs0, uv[idx0])
    rng = np.random.default_rng(4)
    observe(world, world.map_points, POSE, NAO, rng, 0.0)  # sigma 0: no draw
    assert rng.normal() == np.random.default_rng(4).normal()


def test_camera_pose_by_hand():
    R, t = camera_extrinsics((1.0, -2.0, 2.5), 0.8)
    p, h = camera_pose(R, t)
    np.testing.assert_allclose(p, (1.0, -2.0, 2.5), atol=1e-12)
    assert h == pytest.approx(0.8) and type(h) is float
    # a camera looking along -y sits where -R^T t says
    R, t = camera_extrinsics((0.0, 3.0, -math.pi / 2), 0.5)
    np.testing.assert_allclose(camera_pose(R, t)[0], (0.0, 3.0, -math.pi / 2), atol=1e-12)


@pytest.mark.parametrize("est, truth, want", [
    ((0.0, 0.0, 0.0), (3.0, 4.0, 0.0), (5.0, 0.0)),
    ((1.0, 1.0, 3.1), (1.0, 1.0, -3.1), (0.0, 2 * math.pi - 6.2)),  # the short way round
    ((1.0, 1.0, -0.2), (1.0, 1.0, 0.3), (0.0, 0.5)),  # absolute
    ((0.0, 0.0, 0.0, 9.0), (0.0, 0.0, 0.0, -9.0), (0.0, 0.0)),  # heights are not compared
])
def test_pose_error_by_hand(est, truth, want):
    got = pose_error(est, truth)
    assert got == pytest.approx(want, abs=1e-12)
    assert all(type(g) is float for g in got)


def test_pnp_needs_six_points_and_equal_counts(world):
    idx, obs = observe(world, world.map_points, POSE, NAO, None, 0.0)
    obj = world.map_points[idx]
    fail = solve_pnp(obj[:5], obs[:5], NAO.K)
    assert not fail.ok and np.all(np.isnan(fail.R)) and np.all(np.isnan(fail.t))
    assert fail.inliers.dtype.kind == "i" and len(fail.inliers) == 0 and math.isnan(fail.rms_px)
    six = solve_pnp(obj[:6], obs[:6], NAO.K)
    assert six.ok
    with pytest.raises(ValueError, match="^image_points: 5 pixels for 6 object points$"):
        solve_pnp(obj[:6], obs[:5], NAO.K)


def test_pnp_reports_the_inlier_rms_and_is_seeded(world):
    idx, obs = observe(world, world.map_points, POSE, NAO, np.random.default_rng(1), 1.0)
    obj = world.map_points[idx]
    a = solve_pnp(obj, obs, NAO.K, seed=5)
    b = solve_pnp(obj, obs, NAO.K, seed=5)
    np.testing.assert_array_equal(a.R, b.R)
    np.testing.assert_array_equal(a.inliers, b.inliers)
    assert a.ok and len(a.inliers) >= 0.9 * len(obj)
    import cv2

    rvec, _ = cv2.Rodrigues(a.R)
    proj, _ = cv2.projectPoints(obj[a.inliers], rvec, a.t, NAO.K, None)
    rms = math.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - obs[a.inliers]) ** 2, axis=1)))
    assert a.rms_px == pytest.approx(rms, rel=1e-6) and 0.5 < a.rms_px < 2.0


def test_pnp_inlier_threshold_is_the_reprojection_argument(world):
    idx, obs = observe(world, world.map_points, POSE, NAO, None, 0.0)
    obs = obs.copy()
    obs[:6] += 20.0  # 28 px off: outliers at 4 px, inliers at 60 px
    obj = world.map_points[idx]
    tight = solve_pnp(obj, obs, NAO.K, reproj_px=4.0)
    loose = solve_pnp(obj, obs, NAO.K, reproj_px=60.0)
    assert not set(range(6)) & set(tight.inliers.tolist())
    assert set(range(6)) <= set(loose.inliers.tolist())


def _script(monkeypatch, n_visible, sol=None):
    """localize() with observe and solve_pnp replaced: n_visible points, PnP gives ``sol``."""
    calls = {}

    def fake_observe(world, points, pose, camera, rng, sigma_px):
        calls["observe"] = dict(rng=rng, sigma_px=sigma_px)
        return np.arange(n_visible), np.zeros((n_visible, 2))

    def fake_pnp(obj, img, K, *, reproj_px, seed):
        calls["pnp"] = dict(n=len(obj), reproj_px=reproj_px, seed=seed)
        return sol

    monkeypatch.setattr(L, "observe", fake_observe)
    monkeypatch.setattr(L, "solve_pnp", fake_pnp)
    return calls


def _sol(n_inliers, pose=(1.0, 2.0, 0.3), height=0.5):
    R, t = camera_extrinsics(pose, height)
    return PnPSolution(True, R, t, np.arange(n_inliers), 0.7)


def test_lost_when_fewer_points_are_visible_than_the_threshold(monkeypatch):
    calls = _script(monkeypatch, 19, _sol(19))
    loc = localize(None, np.zeros((30, 3)), POSE, NAO, np.random.default_rng(0))
    assert loc.lost and loc.reason == "19 visible points < 20"
    assert (loc.n_visible, loc.n_inliers) == (19, 0) and "pnp" not in calls
    assert np.all(np.isnan(loc.pose)) and math.isnan(loc.height) and math.isnan(loc.rms_px)


def test_exactly_the_threshold_is_enough(monkeypatch):
    calls = _script(monkeypatch, 20, _sol(20))
    loc = localize(None, np.zeros((30, 3)), POSE, NAO, np.random.default_rng(0))
    assert not loc.lost and loc.reason == "" and (loc.n_visible, loc.n_inliers) == (20, 20)
    np.testing.assert_allclose(loc.pose, (1.0, 2.0, 0.3), atol=1e-12)
    assert loc.height == pytest.approx(0.5) and loc.rms_px == 0.7
    assert calls["pnp"]["n"] == 20


def test_lost_when_pnp_finds_no_solution(monkeypatch):
    fail = PnPSolution(False, np.full((3, 3), np.nan), np.full(3, np.nan), np.zeros(0, int),
                       float("nan"))
    _script(monkeypatch, 40, fail)
    loc = localize(None, np.zeros((40, 3)), POSE, NAO, np.random.default_rng(0))
    assert loc.lost and loc.reason == "PnP found no solution"
    assert (loc.n_visible, loc.n_inliers) == (40, 0) and np.all(np.isnan(loc.pose))


def test_lost_when_too_few_observations_are_inliers(monkeypatch):
    _script(monkeypatch, 40, _sol(19))
    loc = localize(None, np.zeros((40, 3)), POSE, NAO, np.random.default_rng(0))
    assert loc.lost and loc.reason == "19 inliers < 20" and (loc.n_visible, loc.n_inliers) == (
        40, 19)
    np.testing.assert_allclose(loc.pose, (1.0, 2.0, 0.3), atol=1e-12)  # the estimate is kept
    _script(monkeypatch, 40, _sol(25))
    loc = localize(None, np.zeros((40, 3)), POSE, NAO, np.random.default_rng(0),
                   min_points=26)
    assert loc.lost and loc.reason == "25 inliers < 26"
    loc = localize(None, np.zeros((40, 3)), POSE, NAO, np.random.default_rng(0), min_points=25)
    assert not loc.lost


def test_localize_passes_its_noise_threshold_and_a_seed_from_the_generator(monkeypatch):
    calls = _script(monkeypatch, 30, _sol(30))
    rng = np.random.default_rng(9)
    localize(None, np.zeros((30, 3)), POSE, NAO, rng, sigma_px=0.5)
    assert calls["observe"] == {"rng": rng, "sigma_px": 0.5}
    assert calls["pnp"]["reproj_px"] == 4.0  # max(4 px, 4 sigma)
    assert calls["pnp"]["seed"] == int(np.random.default_rng(9).integers(2 ** 31))
    localize(None, np.zeros((30, 3)), POSE, NAO, np.random.default_rng(9), sigma_px=2.5)
    assert calls["pnp"]["reproj_px"] == 10.0
    localize(None, np.zeros((30, 3)), POSE, NAO, None, sigma_px=0.0)
    assert calls["pnp"]["seed"] == 0 and calls["observe"]["rng"] is None
    localize(None, np.zeros((30, 3)), POSE, NAO, np.random.default_rng(0))
    assert calls["observe"]["sigma_px"] == 1.0  # the default pixel noise


@pytest.mark.parametrize("m", [5, 0, -1])
def test_min_points_below_six_is_refused(m, refuses):
    refuses(lambda: localize(None, np.zeros((3, 3)), POSE, NAO, None, sigma_px=0.0,
                             min_points=m), ValueError, "^min_points: PnP needs at least 6")


def test_six_points_is_the_smallest_threshold(world):
    loc = localize(world, world.map_points, POSE, NAO, None, sigma_px=0.0, min_points=6)
    assert not loc.lost


def test_observe_refuses_bad_noise(world, refuses):
    refuses(lambda: observe(world, world.map_points, POSE, NAO, None, -0.1), ValueError,
            "^sigma_px: must be >= 0")
    refuses(lambda: observe(world, world.map_points, POSE, NAO, None, 0.1), ValueError,
            "^rng: a numpy Generator is needed")
