"""Pinhole projection and visibility (repro.sensors.projection) pinned: every argument check's
exact message, the pixel edges of the image (u in [-1/2, W - 1/2], v in [-1/2, H - 1/2]), the
camera frame of a camera away from the origin with pan, and the sight line over a wall."""

import math
import re

import numpy as np
import pytest

from repro.sensors import Laser, camera_extrinsics, camera_matrix, cast_rays, project_points
from repro.sensors.projection import occluded
from repro.sensors.raycast import cast_rays_pymunk
from repro.world import build_world

K = camera_matrix(64, 48, 90)
P = np.array([[5.0, 0.0, 0.5]])


@pytest.fixture(scope="module")
def w():
    return build_world({"walls": [{"a": [3, -1], "b": [3, 1], "height": 1.0}],
                        "ceiling_height": 2.5})


MESSAGES = [
    (lambda w: Laser(fov_deg=0), ValueError,
     "Laser.fov_deg must be a finite number in (0, 360], got 0"),
    (lambda w: Laser(n_beams=0), ValueError,
     "Laser.n_beams must be an integer in [1, 100000], got 0"),
    (lambda w: Laser(max_range=0), ValueError,
     "Laser.max_range must be a finite number > 0, got 0"),
    (lambda w: Laser(sigma=-1), ValueError, "Laser.sigma must be a finite number >= 0, got -1"),
    (lambda w: Laser(height=-1), ValueError,
     "Laser.height must be a finite number >= 0, got -1"),
    (lambda w: Laser().scan(w, (0, 0, 0), rng="x"), TypeError,
     "rng must be a numpy.random.Generator or None, got 'x'"),
    (lambda w: Laser().scan(w, (0, 0, 0), return_hits="y"), TypeError,
     "return_hits must be True or False, got 'y'"),
    (lambda w: Laser().scan(w, (0, 0)), ValueError,
     "pose must be three finite numbers (x, y, theta), got (0, 0)"),
    (lambda w: project_points(w, P, (0, 0, 0), np.eye(2), (64, 48), 0.5), ValueError,
     "K must have shape (3, 3), got (2, 2)"),
    (lambda w: project_points(w, P, (0, 0, 0), [[1, 0, 1], [0, 0, 1], [0, 0, 1]], (64, 48),
                              0.5), ValueError,
     "K must be an OpenCV intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, "
     "fy > 0, got [[1.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]"),
    (lambda w: project_points(w, P, (0, 0, 0), K, [[1, 2], [3, 4]], 0.5), ValueError,
     "image_size must be (width, height), got [[1, 2], [3, 4]]"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (10001, 48), 0.5), ValueError,
     "image_size width must be an integer in [1, 10000], got 10001"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (64, 0), 0.5), ValueError,
     "image_size height must be an integer in [1, 10000], got 0"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (64, 10001), 0.5), ValueError,
     "image_size height must be an integer in [1, 10000], got 10001"),
    (lambda w: project_points(w, [[1.0, 2.0]], (0, 0, 0), K, (64, 48), 0.5), ValueError,
     "points must have shape (n, 3), got (1, 2)"),
    (lambda w: project_points(w, P, (0, 0), K, (64, 48), 0.5), ValueError,
     "pose must be three finite numbers (x, y, theta), got (0, 0)"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (64, 48), 2.5), ValueError,
     "eye_height must be a finite number in (0, 2.5), got 2.5"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (64, 48), 0.5, pan="a"), TypeError,
     "pan must be a real number, got 'a'"),
    (lambda w: project_points(w, P, (0, 0, 0), K, (64, 48), 0.5, occlusion="no"), TypeError,
     "occlusion must be True or False, got 'no'"),
    (lambda w: project_points(None, P, (0, 0, 0), K, (64, 48), 0.5), ValueError,
     "project_points: occlusion=True needs a world (or pass occlusion=False)"),
    (lambda w: camera_extrinsics((0, 0), 0.5), ValueError,
     "pose must be three finite numbers (x, y, theta), got (0, 0)"),
    (lambda w: camera_extrinsics((0, 0, 0), "a"), TypeError,
     "eye_height must be a real number, got 'a'"),
    (lambda w: camera_extrinsics((0, 0, 0), 0.5, pan=None), TypeError,
     "pan must be a real number, got None"),
    (lambda w: occluded(w, P, (0, 0, 0), "a"), TypeError,
     "eye_height must be a real number, got 'a'"),
    (lambda w: occluded(w, P, (0, 0), 0.5), ValueError,
     "pose must be three finite numbers (x, y, theta), got (0, 0)"),
    (lambda w: occluded(w, [[1.0]], (0, 0, 0), 0.5), ValueError,
     "points must have shape (n, 3), got (1, 1)"),
    (lambda w: cast_rays_pymunk(w, (0, 0), [[1, 0]], 0.0), ValueError,
     "max_range must be a finite number > 0, got 0.0"),
]


@pytest.mark.parametrize("call,exc,msg", MESSAGES)
def test_argument_messages_word_for_word(w, call, exc, msg):
    with pytest.raises(exc, match="^" + re.escape(msg) + "$"):
        call(w)


def test_accepted_boundaries(w):
    assert Laser(max_range=0.5).max_range == 0.5
    assert cast_rays_pymunk(w, (0, 0), [[1, 0]], 0.5)[0] == 0.5
    uv, vis = project_points(None, P, (0, 0, 0), K, (1, 1), 0.5, occlusion=False)
    assert uv.shape == (1, 2) and vis.shape == (1,)
    for k in ([[0.5, 0, 0.5], [0, 0.5, 0.5], [0, 0, 1]], [[2.0, 0, 0.0], [0, 2.0, 0.0], [0, 0, 1]]):
        project_points(None, P, (0, 0, 0), k, (64, 48), 0.5, occlusion=False)  # accepted
    for k in ([[1.0, 0, 1], [0, 0.0, 1], [0, 0, 1]], [[1.0, 0, 1], [1.0, 1.0, 1], [0, 0, 1]],
              [[1.0, 0, 1], [0, -1.0, 1], [0, 0, 1]]):
        with pytest.raises(ValueError, match="^K must be an OpenCV intrinsic matrix"):
            project_points(None, P, (0, 0, 0), k, (64, 48), 0.5, occlusion=False)
    uv, vis = project_points(w, [], (0, 0, 0), K, (64, 48), 0.5)
    assert uv.shape == (0, 2) and vis.shape == (0,) and vis.dtype == bool


def _cam_point(u, v, z, pose=(0.0, 0.0, 0.0), eye=0.5, f=10.0, cx=4.5, cy=3.5):
    """World point that a camera with fx = fy = f, (cx, cy) sees at pixel (u, v), depth z."""
    x, y, th = pose
    xc, yc = (u - cx) * z / f, (v - cy) * z / f
    right = np.array([math.sin(th), -math.cos(th), 0.0])
    fwd = np.array([math.cos(th), math.sin(th), 0.0])
    return np.array([x, y, eye]) + xc * right + yc * np.array([0, 0, -1.0]) + z * fwd


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (5.0, -2.0, 2.0)])
def test_image_edges_are_half_a_pixel_outside_the_centres(pose):
    k = [[10.0, 0, 4.5], [0, 10.0, 3.5], [0, 0, 1]]
    w_, h_ = 10, 8
    cases = [((-0.49, 3.0), True), ((-0.51, 3.0), False), ((9.49, 3.0), True),
             ((9.51, 3.0), False), ((4.0, -0.49), True), ((4.0, -0.51), False),
             ((4.0, 7.49), True), ((4.0, 7.51), False), ((7.6, 7.4), True),
             ((8.5, 1.0), True)]
    pts = np.array([_cam_point(u, v, 2.0, pose) for (u, v), _ in cases])
    uv, vis = project_points(None, pts, pose, k, (w_, h_), 0.5, occlusion=False)
    np.testing.assert_allclose(uv, [c for c, _ in cases], atol=1e-9)
    np.testing.assert_array_equal(vis, [v for _, v in cases])
    behind = _cam_point(4.0, 3.0, -2.0, pose)
    uv, vis = project_points(None, behind[None], pose, k, (w_, h_), 0.5, occlusion=False)
    assert np.all(np.isnan(uv)) and not vis[0]


def test_pan_adds_to_the_heading():
    np.testing.assert_allclose(camera_extrinsics((1.0, 2.0, 0.3), 0.5, pan=0.2)[0],
                               camera_extrinsics((1.0, 2.0, 0.5), 0.5)[0], atol=1e-15)
    p = _cam_point(2.0, 5.0, 3.0, (1.0, 2.0, 0.5))
    k = [[10.0, 0, 4.5], [0, 10.0, 3.5], [0, 0, 1]]
    uv, _ = project_points(None, p[None], (1.0, 2.0, 0.3), k, (10, 8), 0.5, pan=0.2,
                           occlusion=False)
    np.testing.assert_allclose(uv, [[2.0, 5.0]], atol=1e-9)


def test_occlusion_from_a_camera_away_from_the_origin(w):
    # the wall x = 3, y in [-1, 1], 1 m tall; camera at (1, 0.5) looking east, eye 0.5 m
    pose = (1.0, 0.5, 0.0)
    pts = np.array([[5.0, 0.5, 0.5],  # behind the wall: hidden
                    [2.5, 0.5, 0.5],  # in front of it
                    [5.0, 0.5, 3.0],  # sight line passes over the wall (1.75 m there)
                    [5.0, 0.5, 0.0],  # sight line 0.25 m high at the wall: hidden
                    [5.0, 0.5, -1.5],  # sight line below the wall's bottom (-0.5 m there)
                    [3.5, 0.5, 1.5],  # sight line at the wall: 0.5 + 1.0 * 2 / 2.5 = 1.3 m
                    [1.5, 0.5, 0.5]])  # 0.5 m away, nothing between
    np.testing.assert_array_equal(occluded(w, pts, pose, 0.5),
                                  [True, False, False, True, False, False, False])
    # a sight line exactly at the top of the wall is blocked (inclusive)
    assert occluded(w, [[5.0, 0.5, 1.0]], pose, 1.0)[0]
    # the eye itself is never occluded
    assert not occluded(w, [[1.0, 0.5, 0.5]], pose, 0.5)[0]
    # two metres behind a wall 0.3 m away
    near = build_world({"walls": [{"a": [1.3, -1], "b": [1.3, 2]}]})
    assert occluded(near, [[3.0, 0.5, 0.5], [1.2, 0.5, 0.5]], pose, 0.5).tolist() == [True,
                                                                                     False]


def test_ray_tangent_to_a_person_touches_it():
    person = build_world({"objects": [{"name": "p", "shape": "circle", "center": [5.0, 0.0],
                                       "radius": 1.0}]})
    d, hit = cast_rays(person, (0.0, 1.0), [[1.0, 0.0]], 8.0)
    assert d[0] == 5.0 and hit[0] == 0
    d, hit = cast_rays(person, (0.0, 1.0 + 1e-6), [[1.0, 0.0]], 8.0)
    assert d[0] == 8.0 and hit[0] == -1


def test_arc_position_of_circle_hits():
    """Hits.s on a circle of radius r is the arc length (angle of the hit point about the
    centre + pi) r; a miss has s = 0; an origin on the circle uses its own angle."""
    from repro.sensors import intersect_all

    r = 2.0
    wld = build_world({"objects": [{"name": "p", "shape": "circle", "center": [5.0, 1.0],
                                    "radius": r}]})
    dirs = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    origins = np.array([[0.0, 1.0], [0.0, 2.0], [0.0, 0.0]])
    h = intersect_all(wld, origins, dirs)
    k = h.n_segments  # the circle's column
    hx = 5.0 - math.sqrt(r * r - 1.0)
    np.testing.assert_allclose(h.t[:, k], [3.0, hx, np.inf])
    expect = [(math.pi + math.pi) * r, (math.atan2(1.0, hx - 5.0) + math.pi) * r, 0.0]
    np.testing.assert_allclose(h.s[:, k], expect, rtol=1e-12, atol=0)
    on = intersect_all(wld, [5.0, 3.0], [[0.0, 1.0]])  # on top of the circle, looking away
    assert on.t[0, k] == 0.0
    assert on.s[0, k] == pytest.approx((math.pi / 2 + math.pi) * r, rel=1e-12)
    inside = intersect_all(wld, [5.0, 1.0], [[0.0, -1.0]])  # from the centre: the exit point
    assert inside.t[0, k] == pytest.approx(r)
    assert inside.s[0, k] == pytest.approx((-math.pi / 2 + math.pi) * r, rel=1e-12)


@pytest.mark.parametrize("pose", [(0.3, 0.2, 0.4), (2.0, 1.5, -2.0)])
def test_oblique_walls_render_like_the_literal_reference(pose):
    """Orientation shading |cos| of the angle between the ray and the wall normal, on walls
    that are not axis-aligned (where a sign slip in the normal would show)."""
    from repro.sensors import Camera
    from repro.sensors.camera_reference import render_reference

    wld = build_world({"walls": [{"a": [3.0, -1.0], "b": [4.0, 2.5], "color": [200, 120, 60]},
                                 {"a": [4.0, 2.5], "b": [0.5, 4.0], "color": [90, 160, 220]},
                                 {"a": [-1.0, 3.0], "b": [-2.0, -1.0],
                                  "color": [180, 180, 180]}],
                       "ceiling_height": 2.5})
    for cam in (Camera(24, 12, fov_deg=100), Camera(24, 10, panoramic=True)):
        fast = cam.render(wld, pose, eye_height=0.6).astype(int)
        slow = render_reference(cam, wld, np.array(pose), eye_height=0.6).astype(int)
        assert np.abs(fast - slow).max() <= 1
        assert np.mean(np.any(fast != slow, axis=2)) < 0.01


@pytest.mark.parametrize("pose", [(2.0, 1.5, math.atan2(1.5, 2.0) + math.pi),  # at a corner
                                  (2.0, 1.5, math.atan2(1.5, 2.0)),  # the opposite corner
                                  (0.5, 0.5, 0.3), (3.5, 0.5, 2.0)])
def test_textured_room_renders_exactly_like_the_literal_reference(pose):
    """A closed striped room, an oblique brick wall, a person and a light, with rays aimed at
    the corners where two walls meet: the vectorised and the per-pixel renderer agree on
    every pixel."""
    from repro.sensors import Camera
    from repro.sensors.camera_reference import render_reference

    wld = build_world({"polylines": [{"points": [[0, 0], [4, 0], [4, 3], [0, 3]],
                                      "closed": True, "texture": "stripes"}],
                       "walls": [{"a": [1, 1], "b": [2, 2], "color": [200, 50, 50],
                                  "texture": "bricks"}],
                       "objects": [{"name": "p", "shape": "circle", "center": [3.0, 2.0],
                                    "radius": 0.3}],
                       "lights": [[2, 1.5]], "ceiling_height": 2.5})
    for cam in (Camera(32, 16, fov_deg=90), Camera(32, 12, panoramic=True)):
        fast = cam.render(wld, pose, eye_height=0.7)
        slow = render_reference(cam, wld, np.array(pose), eye_height=0.7)
        np.testing.assert_array_equal(fast, slow)
