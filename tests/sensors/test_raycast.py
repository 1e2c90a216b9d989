"""Ray casting: analytic distances, agreement with pymunk's per-ray query, properties."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors import Infrared, Laser, cast_rays, cast_rays_pymunk
from repro.world import build_world

BOX = {"polylines": [{"points": [[0, 0], [10, 0], [10, 6], [0, 6]], "closed": True}]}


@pytest.mark.parametrize("angle_deg", [0, 15, 30, 45, 60])
def test_distance_to_wall_at_known_angle(angle_deg):
    w = build_world(BOX)
    a = np.radians(angle_deg)
    dist, hit = cast_rays(w, (2.0, 3.0), [[np.cos(a), np.sin(a)]], 50.0)
    # the wall x = 10 is 8 m ahead; at angle a the ray meets it after 8 / cos(a), unless the
    # ceiling wall y = 6 (3 m up) comes first
    expected = min(8 / np.cos(a), 3 / np.sin(a) if a > 0 else np.inf)
    assert dist[0] == pytest.approx(expected, rel=1e-12)
    assert hit[0] >= 0


def test_circle_distance():
    w = build_world({"objects": [{"name": "p", "shape": "circle", "center": [5, 0],
                                  "radius": 0.5}]})
    dist, hit = cast_rays(w, (0, 0), [[1, 0], [0, 1]], 20.0)
    assert dist[0] == pytest.approx(4.5)
    assert dist[1] == 20.0 and hit[1] == -1


def test_laser_passes_over_low_objects():
    spec = dict(BOX, objects=[{"name": "box", "center": [5, 3], "size": [0.4, 0.4],
                               "height": 0.2}])
    w = build_world(spec)
    r, _ = Laser(fov_deg=1, n_beams=1, height=0.4, sigma=0).scan(w, (2, 3, 0))
    assert r[0] == pytest.approx(8.0)
    r, _ = Laser(fov_deg=1, n_beams=1, height=0.1, sigma=0).scan(w, (2, 3, 0))
    assert r[0] == pytest.approx(2.8)


def test_laser_matches_pymunk_reference(worlds_dir):
    from repro.world import load_world

    w = load_world(worlds_dir / "station.json", seed=0)
    w.step(10)
    pose = np.array([2.0, 8.0, 0.2])
    laser = Laser(sigma=0.0, max_range=8.0, height=0.4)
    r, ang = laser.scan(w, pose)
    dirs = np.column_stack([np.cos(pose[2] + ang), np.sin(pose[2] + ang)])
    ref = cast_rays_pymunk(w, pose[:2], dirs, 8.0)
    assert np.allclose(r, ref, atol=1e-9)


def test_laser_noise_is_seeded_and_clipped():
    w = build_world(BOX)
    laser = Laser(sigma=0.05, max_range=5.0)
    a, _ = laser.scan(w, (2, 3, 0), np.random.default_rng(1))
    b, _ = laser.scan(w, (2, 3, 0), np.random.default_rng(1))
    assert np.array_equal(a, b)
    assert a.max() <= 5.0 and a.min() >= 0.0


def test_laser_points_drop_max_range():
    w = build_world({"walls": [{"a": [3, -1], "b": [3, 1]}]})
    laser = Laser(fov_deg=180, n_beams=181, max_range=5.0, sigma=0.0)
    r, ang = laser.scan(w, (0, 0, 0))
    pts = laser.points(r, ang, (0, 0, 0))
    assert len(pts) == np.sum(r < 5.0) and np.allclose(pts[:, 0], 3.0)


def test_empty_world_and_bad_arguments():
    w = build_world({})
    dist, hit = cast_rays(w, (0, 0), [[1, 0]], 3.0)
    assert dist[0] == 3.0 and hit[0] == -1
    with pytest.raises(ValueError, match="max_range"):
        cast_rays(w, (0, 0), [[1, 0]], 0.0)
    with pytest.raises(ValueError, match="n_beams"):
        Laser(n_beams=0)
    with pytest.raises(ValueError, match="pose"):
        Laser().scan(w, (0, 0))


def test_infrared_reads_near_wall():
    w = build_world(BOX)
    ir = Infrared(angles_deg=(0.0,), max_range=0.8, sigma=0.0)
    assert ir.read(w, (9.5, 3, 0))[0] == pytest.approx(0.5)
    assert ir.read(w, (5, 3, 0))[0] == pytest.approx(0.8)


@settings(max_examples=40, deadline=None)
@given(x=st.floats(0.5, 9.5), y=st.floats(0.5, 5.5), th=st.floats(-np.pi, np.pi))
def test_inside_a_closed_box_every_ray_hits_within_the_diagonal(x, y, th):
    w = build_world(BOX)
    ang = th + np.linspace(-np.pi, np.pi, 37)
    d, hit = cast_rays(w, (x, y), np.column_stack([np.cos(ang), np.sin(ang)]), 100.0)
    assert np.all(hit >= 0)
    assert np.all(d <= np.hypot(10, 6) + 1e-9) and np.all(d > 0)
    end = np.array([x, y]) + d[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    on_wall = (np.isclose(end[:, 0], 0) | np.isclose(end[:, 0], 10) | np.isclose(end[:, 1], 0)
               | np.isclose(end[:, 1], 6))
    assert np.all(on_wall)


def test_laser_returns_hit_indices_and_noise_stream_is_level_independent():
    w = build_world(dict(BOX, objects=[{"name": "c", "shape": "circle", "center": [5, 3],
                                        "radius": 0.3}]))
    laser = Laser(fov_deg=2, n_beams=3, sigma=0.0, max_range=20.0)
    r, ang, hit = laser.scan(w, (2, 3, 0), return_hits=True)
    assert np.all(hit == len(w.segments()))  # the circle comes after the segments
    assert r[1] == pytest.approx(2.7)
    # with sigma = 0 the generator is still advanced by one draw per beam
    rng = np.random.default_rng(4)
    laser.scan(w, (2, 3, 0), rng)
    assert rng.random() == pytest.approx(_after_draws(4, 3))


def _after_draws(seed, n):
    g = np.random.default_rng(seed)
    g.normal(0.0, 1.0, n)
    return g.random()
