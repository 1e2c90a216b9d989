"""Wall textures of the renderer (repro.sensors.camera._texture), pinned to their definitions
(the literal reference renderer reuses ``_texture``, so only these tests guard it):

* plain: 1;
* stripes: vertical bands 0.12 m wide along the wall, 1 and 0.45 alternating (band 0 bright);
* checker: 0.2 m squares in (s, z), 1 where floor(s/0.2) + floor(z/0.2) is even, else 0.5;
* bricks: mortar lines 0.02 m thick (0.55) at the bottom of each 0.15 m course and every
  0.3 m along it, shifted by 0.15 m on odd courses, brick 1;
* noise: 0.08 m cells, 0.55 + 0.45 (hash mod 1000) / 999, hash = (floor(s/0.08) 73856093)
  xor (floor(z/0.08) 19349663)."""

import math

import numpy as np
import pytest

from repro.sensors.camera import _texture


def _one(name, s, z):
    return float(_texture([name], np.zeros(1, int), np.array([s]), np.array([z]))[0])


def _stripes(s, z):
    return 1.0 if math.floor(s / 0.12) % 2 == 0 else 0.45


def _checker(s, z):
    return 1.0 if (math.floor(s / 0.2) + math.floor(z / 0.2)) % 2 == 0 else 0.5


def _bricks(s, z):
    row = math.floor(z / 0.15)
    mortar = (z % 0.15 < 0.02) or ((s + 0.15 * (row % 2)) % 0.3 < 0.02)
    return 0.55 if mortar else 1.0


def _noise(s, z):
    cell = (math.floor(s / 0.08) * 73856093) ^ (math.floor(z / 0.08) * 19349663)
    return 0.55 + 0.45 * ((cell % 1000) / 999.0)


REF = {"stripes": _stripes, "checker": _checker, "bricks": _bricks, "noise": _noise,
       "plain": lambda s, z: 1.0}


@pytest.mark.parametrize("name", sorted(REF))
def test_texture_matches_its_definition_on_a_grid(name):
    s = np.linspace(-0.7, 1.9, 131)
    z = np.linspace(0.0, 2.4, 97)
    ss, zz = (a.ravel() for a in np.meshgrid(s, z))
    got = _texture([name], np.zeros(len(ss), int), ss, zz)
    np.testing.assert_array_equal(got, [REF[name](a, b) for a, b in zip(ss, zz, strict=True)])


def test_texture_values_at_chosen_points():
    assert _one("stripes", 0.05, 1.0) == 1.0
    assert _one("stripes", 0.13, 1.0) == 0.45
    assert _one("stripes", 0.25, 1.0) == 1.0
    assert _one("stripes", -0.05, 1.0) == 0.45  # floor, not truncation
    assert _one("checker", 0.1, 0.1) == 1.0
    assert _one("checker", 0.3, 0.1) == 0.5
    assert _one("checker", 0.3, 0.3) == 1.0
    assert _one("checker", 0.1, 0.3) == 0.5
    assert _one("bricks", 0.1, 0.16) == 0.55  # just above a course line
    assert _one("bricks", 0.1, 0.2) == 1.0  # inside a brick of course 1
    assert _one("bricks", 0.16, 0.2) == 0.55  # course 1: joint at s = 0.15
    assert _one("bricks", 0.16, 0.05) == 1.0  # course 0: no joint at s = 0.15
    assert _one("bricks", 0.31, 0.05) == 0.55  # course 0: joint at s = 0.3
    assert _one("noise", 0.01, 0.01) == 0.55  # cell (0, 0): hash 0
    assert _one("noise", 0.09, 0.01) == pytest.approx(0.55 + 0.45 * 93 / 999)
    assert _one("noise", 0.01, 0.09) == pytest.approx(0.55 + 0.45 * 663 / 999)
    assert _one("plain", 0.3, 0.3) == 1.0


def test_texture_of_several_surfaces_and_none():
    names = ["plain", "stripes", "checker"]
    idx = np.array([[0, 1, 2], [2, 1, 0]])
    s = np.full(idx.shape, 0.13)
    z = np.full(idx.shape, 0.25)
    np.testing.assert_array_equal(_texture(names, idx, s, z), [[1.0, 0.45, 0.5],
                                                               [0.5, 0.45, 1.0]])
    np.testing.assert_array_equal(_texture([], np.zeros((2, 2), int), s[:, :2], z[:, :2]), 1.0)


def test_ceiling_lights_render_in_their_colour_and_shading_constants():
    """LIGHT_COLOR is shared with the literal reference renderer, so it is pinned here: a lit
    ceiling pixel is (255, 255, 235), and a plain wall pixel facing the camera is the wall
    colour times 1 / (1 + 0.06 d)."""
    from repro.sensors import Camera
    from repro.sensors.camera import LIGHT_COLOR
    from repro.world import build_world

    np.testing.assert_array_equal(LIGHT_COLOR, [255, 255, 235])
    wld = build_world({"walls": [{"a": [4.0, -5.0], "b": [4.0, 5.0], "color": [200, 100, 50],
                                  "height": 2.5}],
                       "lights": [[2.0, 0.0]], "ceiling_height": 2.5, "light_radius": 0.5})
    cam = Camera(33, 33, fov_deg=90)
    img, depth = cam.render(wld, (0.0, 0.0, 0.0), eye_height=1.0, depth=True)
    f, cy = cam._focal_v(), 16.0
    # the row looking at the ceiling 2 m ahead: (2.5 - 1) f / (cy - v) = 2
    v = int(round(cy - 1.5 * f / 2.0))
    assert tuple(img[v, 16]) == (255, 255, 235)
    # wall straight ahead at the horizon, 4 m away, facing the camera: shade 1 / (1 + 0.24)
    np.testing.assert_array_equal(img[16, 16], np.rint(np.array([200, 100, 50]) / 1.24))
    assert depth[16, 16] == pytest.approx(4.0)
