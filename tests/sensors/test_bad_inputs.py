"""Sensors on bad and degenerate inputs: one clear error line, or a decided, tested answer.

Decision for rays that start on a surface (shared by the laser, the infrared, the camera and
the visibility test, see :func:`repro.sensors.raycast.intersect_all`): an origin on a surface,
or within ``EPS`` = 1e-9 m of it, reads 0 on that surface in every direction, as pymunk's
segment query does for an origin on a segment. So a robot on a wall, at a corner or 1e-12 m
beside a wall never sees through it, and a laser touching a person reads 0, not the far side
of the person. From strictly inside a person (a circle) a ray reads the distance to where it
leaves the circle, as before (pymunk reads 0): the office walk of notebook 01 lets people pass
through the robot, and its results depend on what the sensors read there.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors import (
    Camera,
    Infrared,
    Laser,
    camera_extrinsics,
    camera_matrix,
    cast_rays,
    cast_rays_pymunk,
    intersect_all,
    project_points,
)
from repro.sensors.camera_reference import render_reference
from repro.sensors.projection import occluded
from repro.sensors.raycast import EPS
from repro.world import build_world

NAN, INF = float("nan"), float("inf")
CORNERS = [[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]]
BOX = {"polylines": [{"points": CORNERS, "closed": True}], "ceiling_height": 2.5}
PERSON = {"name": "p", "shape": "circle", "center": [5.0, 3.0], "radius": 0.5,
          "color": [200, 0, 0]}
W = None  # the box with a person, built per module (a World left at exit upsets pymunk's gc)
K = camera_matrix(64, 48, 90)
PTS = np.array([[5.0, 1.0, 1.0], [6.0, 2.0, 0.5]])
UNIT = [[1.0, 0.0]]

BAD = [
    # Laser: construction
    (lambda: Laser(n_beams=True), TypeError, "n_beams"),
    (lambda: Laser(n_beams=2.5), TypeError, "n_beams"),
    (lambda: Laser(n_beams="361"), TypeError, "n_beams"),
    (lambda: Laser(n_beams=0), ValueError, "n_beams"),
    (lambda: Laser(n_beams=-3), ValueError, "n_beams"),
    (lambda: Laser(n_beams=10**9), ValueError, "n_beams"),
    (lambda: Laser(fov_deg=0), ValueError, "fov_deg"),
    (lambda: Laser(fov_deg=360.5), ValueError, "fov_deg"),
    (lambda: Laser(fov_deg=NAN), ValueError, "fov_deg"),
    (lambda: Laser(fov_deg=INF), ValueError, "fov_deg"),
    (lambda: Laser(fov_deg="180"), TypeError, "fov_deg"),
    (lambda: Laser(fov_deg=True), TypeError, "fov_deg"),
    (lambda: Laser(max_range=0), ValueError, "max_range"),
    (lambda: Laser(max_range=-1), ValueError, "max_range"),
    (lambda: Laser(max_range=NAN), ValueError, "max_range"),
    (lambda: Laser(max_range=INF), ValueError, "max_range"),
    (lambda: Laser(sigma=-0.1), ValueError, "sigma"),
    (lambda: Laser(sigma=NAN), ValueError, "sigma"),
    (lambda: Laser(sigma=INF), ValueError, "sigma"),
    (lambda: Laser(height=NAN), ValueError, "height"),
    (lambda: Laser(height=-1.0), ValueError, "height"),
    (lambda: Laser(height=INF), ValueError, "height"),
    (lambda: Laser(height=None), TypeError, "height"),
    # Laser: scan and points
    (lambda: Laser().scan(W, (1, 1)), ValueError, "pose"),
    (lambda: Laser().scan(W, (NAN, 1, 0)), ValueError, "pose"),
    (lambda: Laser().scan(W, (1, INF, 0)), ValueError, "pose"),
    (lambda: Laser().scan(W, (1, 1, NAN)), ValueError, "pose"),
    (lambda: Laser().scan(W, "abc"), TypeError, "pose"),
    (lambda: Laser().scan(W, (True, 1, 0)), TypeError, "pose"),
    (lambda: Laser().scan(W, None), TypeError, "pose"),
    (lambda: Laser().scan(W, [[1, 1, 0]]), ValueError, "pose"),
    (lambda: Laser().scan(W, (1, 1, 1j)), TypeError, "pose"),
    (lambda: Laser().scan(W, (1e10, 1, 0)), ValueError, "pose"),
    (lambda: Laser().scan(W, (1, -1e300, 0)), ValueError, "pose"),
    (lambda: Laser().scan(W, (1, 1, 0), rng=0), TypeError, "rng"),
    (lambda: Laser().scan(W, (1, 1, 0), rng=np.random.RandomState(0)), TypeError, "rng"),
    (lambda: Laser().scan(W, (1, 1, 0), return_hits=1), TypeError, "return_hits"),
    (lambda: Laser().scan(None, (1, 1, 0)), TypeError, "world"),
    (lambda: Laser(max_range=5).points([1.0, 2.0], [0.0], (0, 0, 0)), ValueError, "length"),
    (lambda: Laser(max_range=5).points([NAN], [0.0], (0, 0, 0)), ValueError, "ranges"),
    (lambda: Laser(max_range=5).points([-1.0], [0.0], (0, 0, 0)), ValueError, "ranges"),
    (lambda: Laser(max_range=5).points([6.0], [0.0], (0, 0, 0)), ValueError, "ranges"),
    (lambda: Laser(max_range=5).points([1.0], [INF], (0, 0, 0)), ValueError, "angles"),
    (lambda: Laser(max_range=5).points([1.0], [0.0], (0, NAN, 0)), ValueError, "pose"),
    # Infrared
    (lambda: Infrared(sigma=-1), ValueError, "sigma"),
    (lambda: Infrared(sigma=NAN), ValueError, "sigma"),
    (lambda: Infrared(max_range=0), ValueError, "max_range"),
    (lambda: Infrared(max_range=INF), ValueError, "max_range"),
    (lambda: Infrared(angles_deg=()), ValueError, "angles_deg"),
    (lambda: Infrared(angles_deg=(NAN,)), ValueError, "angles_deg"),
    (lambda: Infrared(angles_deg=(True, 0.0)), TypeError, "angles_deg"),
    (lambda: Infrared(angles_deg="0"), TypeError, "angles_deg"),
    (lambda: Infrared(height=NAN), ValueError, "height"),
    (lambda: Infrared().read(W, (1, 1, NAN)), ValueError, "pose"),
    (lambda: Infrared().read(W, (1, 1, 0), rng="seed"), TypeError, "rng"),
    # cast_rays, intersect_all, cast_rays_pymunk
    (lambda: cast_rays(W, (1, 1), [[0.0, 0.0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays(W, (1, 1), [[NAN, 1.0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays(W, (1, 1), [[INF, 0.0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays(W, (1, 1), [[1.0, 0.0, 0.0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays(W, (1, 1), [[1.0, 0.0], [1.0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays(W, (1, 1), [[True, False]], 8.0), TypeError, "directions"),
    (lambda: cast_rays(W, (1, 1, 0), UNIT, 8.0), ValueError, "origins"),
    (lambda: cast_rays(W, (NAN, 1), UNIT, 8.0), ValueError, "origins"),
    (lambda: cast_rays(W, (1e300, 1), UNIT, 8.0), ValueError, "origins"),
    (lambda: cast_rays(W, np.ones((2, 2)), np.ones((3, 2)), 8.0), ValueError, "origins"),
    (lambda: cast_rays(W, (1, 1), UNIT, 0.0), ValueError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, -1.0), ValueError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, NAN), ValueError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, INF), ValueError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, "8"), TypeError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, True), TypeError, "max_range"),
    (lambda: cast_rays(W, (1, 1), UNIT, 8.0, z=NAN), ValueError, "z"),
    (lambda: cast_rays(W, (1, 1), UNIT, 8.0, z="0.4"), TypeError, "z"),
    (lambda: cast_rays(W, (1, 1), UNIT, 8.0, include_circles="yes"), TypeError,
     "include_circles"),
    (lambda: cast_rays(W, (1, 1), UNIT, 8.0, ignore_kinds="poster"), TypeError, "ignore_kinds"),
    (lambda: cast_rays(None, (1, 1), UNIT, 8.0), TypeError, "world"),
    (lambda: cast_rays("room", (1, 1), UNIT, 8.0), TypeError, "world"),
    (lambda: intersect_all(W, (1, 1), [[0, 0]]), ValueError, "directions"),
    (lambda: intersect_all(W, (1, 1), UNIT, include_circles=1), TypeError, "include_circles"),
    (lambda: cast_rays_pymunk(W, (1, 1), [[0, 0]], 8.0), ValueError, "directions"),
    (lambda: cast_rays_pymunk(W, (1, 1), UNIT, NAN), ValueError, "max_range"),
    # Camera
    (lambda: Camera(width=True), TypeError, "width"),
    (lambda: Camera(width=64.0), TypeError, "width"),
    (lambda: Camera(width=1), ValueError, "width"),
    (lambda: Camera(height=0), ValueError, "height"),
    (lambda: Camera(width=10**6), ValueError, "width"),
    (lambda: Camera(fov_deg=0), ValueError, "fov_deg"),
    (lambda: Camera(fov_deg=180), ValueError, "fov_deg"),
    (lambda: Camera(fov_deg=NAN), ValueError, "fov_deg"),
    (lambda: Camera(fov_deg=INF), ValueError, "fov_deg"),
    (lambda: Camera(panoramic="yes"), TypeError, "panoramic"),
    (lambda: Camera(panoramic=1), TypeError, "panoramic"),
    (lambda: Camera(panoramic=True, vfov_deg=0), ValueError, "vfov_deg"),
    (lambda: Camera(panoramic=True, vfov_deg=NAN), ValueError, "vfov_deg"),
    (lambda: Camera(panoramic=True, vfov_deg=180), ValueError, "vfov_deg"),
    (lambda: Camera(vfov_deg=NAN), ValueError, "vfov_deg"),
    (lambda: Camera(panoramic=True, fov_deg=NAN), ValueError, "fov_deg"),
    (lambda: Camera().render(W, (1, 1, 0), pan=NAN), ValueError, "pan"),
    (lambda: Camera().render(W, (1, 1, 0), pan=INF), ValueError, "pan"),
    (lambda: Camera().render(W, (1, 1, 0), pan="0"), TypeError, "pan"),
    (lambda: Camera().render(W, (1, 1, 0), eye_height=0.0), ValueError, "eye_height"),
    (lambda: Camera().render(W, (1, 1, 0), eye_height=NAN), ValueError, "eye_height"),
    (lambda: Camera().render(W, (1, 1, 0), eye_height=2.5), ValueError, "eye_height"),
    (lambda: Camera().render(W, (1, 1, 0), eye_height=-1.0), ValueError, "eye_height"),
    (lambda: Camera().render(W, (1, 1, 0), eye_height=True), TypeError, "eye_height"),
    (lambda: Camera().render(W, (1, NAN, 0)), ValueError, "pose"),
    (lambda: Camera().render(W, (1, 1)), ValueError, "pose"),
    (lambda: Camera().render(W, (1, 1, 0), depth="no"), TypeError, "depth"),
    (lambda: Camera().render(None, (1, 1, 0)), TypeError, "world"),
    # camera_matrix
    (lambda: camera_matrix(0, 0, 90), ValueError, "width"),
    (lambda: camera_matrix(64, 0, 90), ValueError, "height"),
    (lambda: camera_matrix(-1, 48, 90), ValueError, "width"),
    (lambda: camera_matrix(64, 48, 0), ValueError, "fov_deg"),
    (lambda: camera_matrix(64, 48, 180), ValueError, "fov_deg"),
    (lambda: camera_matrix(64, 48, NAN), ValueError, "fov_deg"),
    (lambda: camera_matrix(True, 48, 90), TypeError, "width"),
    (lambda: camera_matrix(64.0, 48, 90), TypeError, "width"),
    # project_points, camera_extrinsics, occluded
    (lambda: project_points(W, np.zeros((6, 2)), (1, 1, 0), K, (64, 48), 0.5), ValueError,
     "points"),
    (lambda: project_points(W, [1.0, 2.0, 0.5], (1, 1, 0), K, (64, 48), 0.5), ValueError,
     "points"),
    (lambda: project_points(W, [[NAN, 0, 0]], (1, 1, 0), K, (64, 48), 0.5), ValueError,
     "NaN"),
    (lambda: project_points(W, [[INF, 0, 0]], (1, 1, 0), K, (64, 48), 0.5), ValueError,
     "points"),
    (lambda: project_points(W, [[1e308, 0, 0]], (1, 1, 0), K, (64, 48), 0.5), ValueError,
     "points"),
    (lambda: project_points(W, [["a", "b", "c"]], (1, 1, 0), K, (64, 48), 0.5), TypeError,
     "points"),
    (lambda: project_points(W, PTS, (1, 1, 0), np.eye(2), (64, 48), 0.5), ValueError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), K * NAN, (64, 48), 0.5), ValueError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), np.diag([0.0, 32.0, 1.0]), (64, 48), 0.5),
     ValueError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), K * 2, (64, 48), 0.5), ValueError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), K + [[0, 1, 0], [0, 0, 0], [0, 0, 0]],
                            (64, 48), 0.5), ValueError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), None, (64, 48), 0.5), TypeError, "K"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64,), 0.5), ValueError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48, 3), 0.5), ValueError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (0, 48), 0.5), ValueError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64.5, 48), 0.5), TypeError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, "64x48", 0.5), ValueError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (True, 48), 0.5), TypeError, "image_size"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48), NAN), ValueError, "eye_height"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48), 0.0), ValueError, "eye_height"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48), 3.0), ValueError, "eye_height"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48), 0.5, pan=NAN), ValueError, "pan"),
    (lambda: project_points(W, PTS, (1, NAN, 0), K, (64, 48), 0.5), ValueError, "pose"),
    (lambda: project_points(W, PTS, (1, 1, 0), K, (64, 48), 0.5, occlusion="yes"), TypeError,
     "occlusion"),
    (lambda: project_points(None, PTS, (1, 1, 0), K, (64, 48), 0.5), ValueError, "occlusion"),
    (lambda: project_points("room", PTS, (1, 1, 0), K, (64, 48), 0.5), TypeError, "world"),
    (lambda: camera_extrinsics((1, NAN, 0), 0.5), ValueError, "pose"),
    (lambda: camera_extrinsics((1, 1, 0), NAN), ValueError, "eye_height"),
    (lambda: camera_extrinsics((1, 1, 0), 0.5, pan=INF), ValueError, "pan"),
    (lambda: occluded(W, np.zeros((6, 2)), (1, 1, 0), 0.5), ValueError, "points"),
]


@pytest.fixture(autouse=True, scope="module")
def _world():
    global W
    W = build_world(dict(BOX, objects=[PERSON]))
    yield
    W = None


@pytest.mark.parametrize("call,exc,match", BAD, ids=range(len(BAD)))
def test_bad_argument_gives_one_clear_line(refuses, call, exc, match):
    refuses(call, exc, match)


# ---------------------------------------------------------------- on the surface


def _all_directions(n=72):
    a = np.linspace(-np.pi, np.pi, n, endpoint=False)
    return np.column_stack([np.cos(a), np.sin(a)])


EDGE_POINTS = [(5.0, 0.0), (10.0, 3.0), (5.0, 6.0), (0.0, 3.0)] + [tuple(c) for c in CORNERS]


@pytest.mark.parametrize("origin", EDGE_POINTS)
@pytest.mark.parametrize("offset", [0.0, 1e-12, -1e-12, 0.5 * EPS])
def test_on_a_wall_or_corner_or_a_hair_beside_it_reads_zero(origin, offset):
    # nudge along the outward diagonal (outside for +offset, inside for -offset)
    o = np.asarray(origin) + offset * np.sign(np.asarray(origin) - [5.0, 3.0])
    d, hit = cast_rays(W, o, _all_directions(), 20.0)
    assert np.all(d == 0.0) and np.all(hit >= 0)
    assert np.all(hit < len(W.segments()))  # a wall, not the person behind it


@pytest.mark.parametrize("origin", EDGE_POINTS)
def test_exactly_on_a_wall_matches_pymunk(origin):
    dirs = _all_directions(16)
    assert np.all(cast_rays_pymunk(W, origin, dirs, 20.0) == 0.0)
    d, _ = cast_rays(W, origin, dirs, 20.0, ignore_kinds=("poster", "door_frame"))
    assert np.all(d == 0.0)


def test_just_beyond_the_tolerance_the_wall_is_seen_at_its_distance():
    d, _ = cast_rays(W, (5.0, -2e-9), [[0.0, 1.0], [0.0, -1.0]], 20.0)
    assert d[0] == pytest.approx(2e-9, abs=1e-15)  # towards the box: the wall right there
    assert d[1] == 20.0  # away from it: nothing


@pytest.mark.parametrize("origin,exact", [((5.5, 3.0), True), ((4.5, 3.0), True),
                                          ((5.0, 3.5 - 1e-12), False),
                                          ((5.0, 3.5 + 1e-12), False)])
def test_touching_a_person_reads_zero_not_the_far_side(origin, exact):
    d, hit = cast_rays(W, origin, _all_directions(), 20.0)
    assert np.all(d == 0.0) and np.all(hit == len(W.segments()))
    r, _ = Laser(fov_deg=360, n_beams=90, sigma=0.0).scan(W, (*origin, 0.3))
    assert np.all(r == 0.0)
    if exact:  # pymunk agrees on the circle (1e-12 outside it reads 1e-12 or more)
        assert np.all(cast_rays_pymunk(W, origin, _all_directions(8), 20.0) == 0.0)


def test_from_inside_a_person_rays_read_where_they_leave_it():
    d, hit = cast_rays(W, (5.0, 3.0), _all_directions(), 20.0)  # the centre: radius 0.5
    np.testing.assert_allclose(d, 0.5, rtol=0, atol=1e-12)
    assert np.all(hit == len(W.segments()))
    d, _ = cast_rays(W, (5.2, 3.0), [[1.0, 0.0], [-1.0, 0.0]], 20.0)
    np.testing.assert_allclose(d, [0.3, 0.7], rtol=0, atol=1e-12)


def test_rays_aimed_at_corners_never_slip_through():
    rng = np.random.default_rng(0)
    o = rng.uniform([0.0, 0.0], [10.0, 6.0], (4000, 2))
    target = np.asarray(CORNERS)[np.arange(4000) % 4]
    d, hit = cast_rays(W, o, target - o, 50.0, include_circles=False)
    assert np.all(hit >= 0)
    assert np.allclose(d, np.linalg.norm(target - o, axis=1), rtol=0, atol=1e-9)


def test_rays_through_a_corner_see_the_wall_even_past_an_ignored_poster():
    # a poster ending exactly at the corner (10, 0): the laser ignores posters, and the ray
    # aimed at the corner must still stop at the walls' shared end
    spec = dict(BOX, posters=[{"a": [10.0, 0.0], "b": [10.0, 2.0], "name": "poster"}])
    w = build_world(spec)
    rng = np.random.default_rng(1)
    o = rng.uniform([0.5, 0.5], [9.5, 5.5], (500, 2))
    d, hit = cast_rays(w, o, [10.0, 0.0] - o, 50.0)
    assert np.all(hit >= 0) and np.all(np.asarray(w.segments().kind)[hit] != "poster")
    np.testing.assert_allclose(d, np.linalg.norm([10.0, 0.0] - o, axis=1), rtol=0, atol=1e-9)


def test_a_ray_through_a_wall_and_door_frame_joint_sees_the_frame_as_before(worlds_dir):
    # notebook 01's view from the crossing: column 52 passes exactly through the point where
    # a wall ends and a door frame begins; it meets the frame there (the wall's end is not
    # added where another surface is met), as it did before the corner rule
    from repro.world import load_world

    w = load_world(worlds_dir / "martin_office.json", seed=0)
    w.set_door("dN1", True)
    cam = Camera(120, 90, fov_deg=90)
    pose = np.array([29.0, 1.0, np.pi / 2])
    az = pose[2] + cam.column_angles()
    d, hit = cast_rays(w, pose[:2], np.column_stack([np.cos(az), np.sin(az)]), 100.0)
    assert w.segments().kind[hit[52]] == "door_frame"
    assert d[52] == pytest.approx(np.hypot(*(w.segments().a[hit[52]] - pose[:2])), abs=1e-9)
    fast = cam.render(w, pose, eye_height=0.3)
    assert np.array_equal(fast[:, 50:55], render_reference(cam, w, pose, eye_height=0.3)[:, 50:55])


@pytest.mark.parametrize("pose,on", [((5.0, 0.0, 1.2), True), ((0.0, 0.0, 0.7), True),
                                     ((5.0, 1e-12, 0.3), True), ((5.5, 3.0, 2.0), True),
                                     ((5.0, 3.0, 0.0), False)])
def test_camera_on_a_surface_sees_it_and_equals_the_literal_renderer(pose, on):
    for cam in (Camera(24, 18, fov_deg=80), Camera(32, 12, panoramic=True)):
        fast = cam.render(W, pose, eye_height=0.5, pan=0.2)
        slow = render_reference(cam, W, np.array(pose), eye_height=0.5, pan=0.2)
        assert np.array_equal(fast, slow)
        _, depth = cam.render(W, pose, eye_height=0.5, depth=True)
        if on:  # the surface fills the whole view at distance 0
            assert np.all(depth == 0.0)
        else:  # inside the person: its inner wall, 0.5 m away, all round the horizon
            row = cam.height // 2
            assert np.all((depth[row] > 0) & (depth[row] <= 0.5 + 1e-12))
            assert np.all(fast[row, :, 0] > 2 * fast[row, :, 1])  # the person's red


def test_full_circle_laser_does_not_repeat_its_first_beam():
    ang = Laser(fov_deg=360, n_beams=8).angles
    assert len(np.unique(np.round(np.mod(ang, 2 * np.pi), 12))) == 8
    assert np.allclose(np.diff(ang), 2 * np.pi / 8)
    ang = Laser(fov_deg=180, n_beams=361).angles  # other fields of view keep both ends
    assert ang[0] == -np.pi / 2 and ang[-1] == np.pi / 2 and len(ang) == 361


def test_empty_and_single_ray_inputs():
    d, hit = cast_rays(W, (1, 1), np.zeros((0, 2)), 8.0)
    assert d.shape == (0,) and hit.shape == (0,)
    d, _ = cast_rays(W, (1.0, 1.0), [1.0, 0.0], 20.0)  # one (2,) direction
    assert d.tolist() == [9.0]
    uv, vis = project_points(None, [], (0, 0, 0), K, (64, 48), 0.5)
    assert uv.shape == (0, 2) and vis.shape == (0,)


# ---------------------------------------------------------------- properties


@settings(max_examples=150, deadline=None)
@given(x=st.floats(0.0, 10.0), y=st.floats(0.0, 6.0), a=st.floats(-np.pi, np.pi),
       scale=st.floats(1e-300, 1e300))
def test_inside_a_closed_box_a_ray_never_leaves_it(x, y, a, scale):
    """Any finite origin inside or on the box, any direction of any length: the range is in
    [0, max_range], a wall is hit, and the hit point lies in the box."""
    w = build_world(BOX)
    dvec = [[np.cos(a) * scale, np.sin(a) * scale]]
    d, hit = cast_rays(w, (x, y), dvec, 100.0)
    assert 0.0 <= d[0] <= np.hypot(10, 6) + 1e-9 and hit[0] >= 0
    end = np.array([x, y]) + d[0] * np.array([np.cos(a), np.sin(a)])
    assert np.all(end >= [-1e-9, -1e-9]) and np.all(end <= [10 + 1e-9, 6 + 1e-9])
    ref, _ = cast_rays(w, (x, y), [[np.cos(a), np.sin(a)]], 100.0)
    assert d[0] == pytest.approx(ref[0], rel=1e-12, abs=1e-12)  # the length does not matter


COORD = st.floats(-1e9, 1e9)  # positions the sensors accept (MAX_COORD)


@settings(max_examples=60, deadline=None)
@given(x=COORD, y=COORD, th=st.floats(-1e300, 1e300))
def test_any_accepted_pose_gives_ranges_within_zero_and_max_range(x, y, th):
    with np.errstate(over="raise", invalid="raise"):  # no unhandled overflow or NaN on the way
        r, ang = Laser(fov_deg=360, n_beams=16, max_range=8.0, sigma=0.0).scan(W, (x, y, th))
    assert np.all(np.isfinite(r)) and np.all((r >= 0) & (r <= 8.0))
    assert len(ang) == 16


@settings(max_examples=40, deadline=None)
@given(x=COORD, y=COORD, th=st.floats(-1e300, 1e300), pan=st.floats(-1e300, 1e300))
def test_render_and_projection_are_defined_for_any_accepted_pose_and_pan(x, y, th, pan):
    img = Camera(16, 12, fov_deg=70).render(W, (x, y, th), eye_height=0.5, pan=pan)
    assert img.dtype == np.uint8 and img.shape == (12, 16, 3)
    uv, vis = project_points(W, PTS, (x, y, th), K, (64, 48), 0.5, pan=pan)
    assert uv.shape == (2, 2) and vis.dtype == bool
    assert np.all(np.isfinite(uv[vis]))


@pytest.mark.parametrize("scale", [1.0143769170480022e-158, 1e-200, 1e-305, 1e200, 1e300])
def test_a_tiny_or_huge_direction_is_normalised_without_losing_digits(scale):
    """Found by the property above: at a length of 1e-158 the squared length was a subnormal
    with few digits left, so the unit direction, and the range, came out wrong in the 9th
    digit (2.402997962853926 for 2.402997961722381)."""
    w = build_world(BOX)
    a = 2.0
    d, hit = cast_rays(w, (1.0, 1.0), [[np.cos(a) * scale, np.sin(a) * scale]], 100.0)
    ref, ref_hit = cast_rays(w, (1.0, 1.0), [[np.cos(a), np.sin(a)]], 100.0)
    assert d[0] == pytest.approx(ref[0], rel=1e-12, abs=1e-12) and hit[0] == ref_hit[0]
