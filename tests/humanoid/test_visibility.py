"""The control cycle's visibility test (repro.humanoid.visibility) equals project_points."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.visibility import MapView, extrinsics
from repro.paths import DATA
from repro.sensors import camera_extrinsics, project_points
from repro.world import load_world


@pytest.fixture(scope="module")
def world():
    return load_world(DATA / "worlds" / "humanoid_room.json")


def _points(world, n=400, seed=1):
    rng = np.random.default_rng(seed)
    extra = np.column_stack([rng.uniform(0, 8, n), rng.uniform(0, 6, n), rng.uniform(0, 2.5, n)])
    return np.vstack([world.map_points, extra])


def _same(world, view, pose, cam=NAO):
    uv, vis = project_points(world, view.points, pose, cam.K, cam.image_size, cam.eye_height)
    idx, px = view.visible(pose)
    np.testing.assert_array_equal(idx, np.flatnonzero(vis))
    np.testing.assert_allclose(px, uv[idx], rtol=0, atol=1e-8)
    return idx


def test_extrinsics_equal_the_checked_version():
    for pose in [(1.5, -2.0, 0.4), (4.0, 2.0, np.pi / 2), (0.0, 0.0, -3.1)]:
        R, t = extrinsics(np.array(pose), 0.5)
        R0, t0 = camera_extrinsics(pose, 0.5)
        np.testing.assert_array_equal(R, R0)
        np.testing.assert_array_equal(t, t0)


@settings(max_examples=60, deadline=None)
@given(x=st.floats(0.05, 7.95), y=st.floats(0.05, 5.95), theta=st.floats(-np.pi, np.pi))
def test_visible_set_equals_project_points(world, x, y, theta):
    view = MapView(world, _points(world), NAO)
    _same(world, view, np.array([x, y, theta]))


def test_hidden_points_behind_the_cabinet(world):
    view = MapView(world, world.map_points, NAO)
    idx = _same(world, view, (1.8, 3.5, np.pi / 2))
    hidden = [i for i, p in enumerate(world.map_points)
              if p[1] == 6.0 and 1.45 < p[0] < 2.15 and p[2] < 0.8]
    assert hidden and not set(hidden) & set(idx.tolist())


def test_rays_through_corners_and_an_eye_on_a_wall(world):
    # eye exactly on the cabinet's front face, and lines of sight through the cabinet's and
    # the room's corners (the end hits of raycast._join_ends)
    pts = np.array([[2.2, 5.4, 0.5], [1.4, 5.4, 0.2], [2.2, 5.8, 0.4], [0.0, 0.0, 1.0],
                    [8.0, 6.0, 1.0], [1.8, 6.0, 0.5], [2.6, 6.0, 0.3]])
    view = MapView(world, np.vstack([world.map_points, pts]), NAO)
    for pose in [(1.8, 5.4, np.pi / 2), (2.6, 5.0, 2.4), (1.0, 5.0, 0.9), (4.0, 3.0, 0.64),
                 (3.0, 4.2, np.arctan2(1.2, -0.8))]:
        _same(world, view, pose)
    for eye in (0.3, 0.9, 1.5):  # below, at and above the cabinet's top
        cam = HumanoidCamera(eye_height=eye)
        _same(world, MapView(world, view.points, cam), (1.8, 4.0, np.pi / 2), cam)


def test_segments_recomputed_after_an_object_moves():
    w = load_world(DATA / "worlds" / "humanoid_room.json")
    w.add_object({"name": "crate", "shape": "box", "center": [6.0, 2.0], "size": [0.4, 0.4],
                  "height": 1.5, "color": [100, 100, 100], "movable": True})
    view = MapView(w, np.array([[4.0, 2.0, 1.0]] + [[x, 6.0, 1.0] for x in (1, 2, 3, 5, 6, 7)]
                               + [[4.0, 5.0, 0.5]]), NAO)
    pose = (7.0, 2.0, np.pi)  # looking at the first point over x = 6
    seen = []
    for centre in ([6.0, 2.0], [6.0, 1.0], [6.0, 2.0]):
        w.move_object("crate", centre)
        seen.append(0 in _same(w, view, pose))
    assert seen == [False, True, False]  # hidden by the crate, then not, then again


def test_round_objects_and_people_use_the_foundation_test():
    w = load_world(DATA / "worlds" / "room.json")
    assert len(w.circles()) > 0
    view = MapView(w, _points(w, 200), NAO)
    rng = np.random.default_rng(4)
    for _ in range(20):
        _same(w, view, (rng.uniform(0.3, 5.5), rng.uniform(0.3, 3.5), rng.uniform(-np.pi, np.pi)))


def test_bad_input(world):
    with pytest.raises(ValueError, match="points"):
        MapView(world, np.full((3, 3), np.nan), NAO)
    with pytest.raises(ValueError, match="points"):
        MapView(world, np.zeros((3, 2)), NAO)
    with pytest.raises(TypeError, match="camera"):
        MapView(world, world.map_points, "nao")
    with pytest.raises(TypeError, match="world"):
        MapView(None, world.map_points, NAO)
    with pytest.raises(ValueError, match="ceiling"):
        MapView(world, world.map_points, HumanoidCamera(eye_height=3.0))
    with pytest.raises(ValueError, match="pose"):
        MapView(world, world.map_points, NAO).visible((1.0, np.nan, 0.0))
