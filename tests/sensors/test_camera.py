"""Rendering: geometry of walls in the image, door colours, lights, determinism."""

import numpy as np
import pytest

from repro.sensors import Camera, camera_matrix
from repro.world import build_world, load_world


def test_wall_straight_ahead_fills_expected_columns():
    # a 2 m wide wall 4 m ahead, centred: it spans x/z = +-1/4 -> columns cx +- f/4
    w = build_world({"walls": [{"a": [4, -1], "b": [4, 1], "color": [255, 0, 0], "height": 2.0}],
                     "ceiling_height": 3.0})
    cam = Camera(101, 61, fov_deg=90)
    img = cam.render(w, (0, 0, 0), eye_height=1.0)
    f = cam.K[0, 0]
    cx = (101 - 1) / 2
    red = (img[30, :, 0] > 100) & (img[30, :, 1] < 50)
    cols = np.flatnonzero(red)
    assert cols.min() == pytest.approx(cx - f / 4, abs=1.0)
    assert cols.max() == pytest.approx(cx + f / 4, abs=1.0)
    # vertical extent: top at height 2 (1 m above the eye), bottom at the floor (1 m below)
    rows = np.flatnonzero((img[:, 50, 0] > 100) & (img[:, 50, 1] < 50))
    cy = (61 - 1) / 2
    assert rows.min() == pytest.approx(cy - f * 1 / 4, abs=1.0)
    assert rows.max() == pytest.approx(cy + f * 1 / 4, abs=1.0)


def test_door_shows_in_its_colour_and_open_door_shows_room_behind():
    spec = {"walls": [{"a": [3, -2], "b": [3, -0.5]}, {"a": [3, 0.5], "b": [3, 2]},
                      {"a": [6, -2], "b": [6, 2], "color": [0, 0, 255]}],
            "doors": [{"name": "d", "a": [3, -0.5], "b": [3, 0.5], "color": [0, 200, 0]}]}
    w = build_world(spec)
    cam = Camera(64, 48, fov_deg=60)
    img = cam.render(w, (0, 0, 0), eye_height=0.5)
    px = img[24, 32].astype(int)
    assert px[1] > 2 * px[0] and px[1] > 2 * px[2]  # green door ahead
    w.set_door("d", True)
    img = cam.render(w, (0, 0, 0), eye_height=0.5)
    px = img[24, 32].astype(int)
    assert px[2] > 2 * px[0] and px[2] > 2 * px[1]  # the blue wall behind the open door


def test_ceiling_light_appears_above_horizon():
    w = build_world({"walls": [{"a": [8, -3], "b": [8, 3]}], "lights": [[3, 0]],
                     "ceiling_height": 2.5, "light_radius": 0.3})
    img = Camera(64, 48, fov_deg=90).render(w, (0, 0, 0), eye_height=0.5)
    bright = np.argwhere(img.min(axis=2) > 230)
    assert len(bright) > 0
    assert np.all(bright[:, 0] < 24)  # above the horizon
    assert abs(bright[:, 1].mean() - 31.5) < 2  # straight ahead


def test_render_is_deterministic_uint8_and_pan_rotates(worlds_dir):
    w = load_world(worlds_dir / "room.json")
    cam = Camera(64, 48, fov_deg=90)
    a = cam.render(w, (1, 1, 0.3), pan=0.5)
    b = cam.render(w, (1, 1, 0.3), pan=0.5)
    c = cam.render(w, (1, 1, 0.8), pan=0.0)
    assert a.dtype == np.uint8 and a.shape == (48, 64, 3)
    assert np.array_equal(a, b) and np.array_equal(a, c)


def test_panorama_covers_all_directions():
    w = build_world({"polylines": [{"points": [[-2, -2], [2, -2], [2, 2], [-2, 2]],
                                    "closed": True}],
                     "walls": [{"a": [-1.9, -0.5], "b": [-1.9, 0.5], "color": [255, 0, 0]}]})
    img = Camera(128, 32, panoramic=True).render(w, (0, 0, 0), eye_height=0.5)
    red_cols = np.flatnonzero((img[16, :, 0] > 120) & (img[16, :, 1] < 60))
    # behind the robot (azimuth pi) is at the image edges of the cylinder
    assert len(red_cols) and (red_cols.min() < 10 or red_cols.max() > 118)


def test_bad_camera_arguments():
    with pytest.raises(ValueError, match="fov_deg"):
        Camera(fov_deg=180)
    with pytest.raises(ValueError, match="width"):
        Camera(width=1)
    with pytest.raises(ValueError, match="eye_height"):
        Camera().render(build_world({}), (0, 0, 0), eye_height=5.0)
    assert camera_matrix(64, 48, 90)[0, 0] == pytest.approx(32.0)


@pytest.mark.parametrize("world_name,pose,cam", [
    ("corridor", (0.8, 1.0, 0.05), Camera(40, 30, fov_deg=90)),
    ("room", (1.0, 1.2, 0.4), Camera(40, 30, fov_deg=70)),
    ("station", (3.0, 8.0, 0.0), Camera(48, 16, panoramic=True, vfov_deg=70)),
])
def test_vectorised_render_equals_literal_per_pixel_renderer(worlds_dir, world_name, pose, cam):
    from repro.sensors.camera_reference import render_reference

    w = load_world(worlds_dir / f"{world_name}.json", seed=0)
    w.step(5)
    fast = cam.render(w, pose, eye_height=0.5, pan=0.1).astype(int)
    slow = render_reference(cam, w, np.array(pose), eye_height=0.5, pan=0.1).astype(int)
    diff = np.abs(fast - slow).max(axis=2)
    # identical but for rare rounding at .5 or a pixel exactly on a surface's edge
    assert np.mean(diff > 0) < 0.005, f"{np.sum(diff > 0)} pixels differ"


def test_to_grey_is_the_bt601_luma_of_each_pixel():
    from repro.sensors import to_grey

    img = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [10, 20, 30]]], dtype=np.uint8)
    grey = to_grey(img)
    assert grey.shape == (2, 2) and grey.dtype == np.float64
    expect = [[0.299 * 255, 0.587 * 255], [0.114 * 255, 0.299 * 10 + 0.587 * 20 + 0.114 * 30]]
    np.testing.assert_allclose(grey, expect, rtol=0, atol=1e-12)
