"""The compiled first-hit loop (:func:`repro.sensors.raycast.cast_rays`) against the array
form :func:`repro.sensors.raycast.cast_rays_numpy`, bit for bit: the distances and the surfaces
hit, on every shipped world (with its people), from random points, from points on walls and
at their ends, along rays aimed at corners, inside and on circles, with every choice of height,
ignored kinds and circles."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors.raycast import EPS, cast_rays, cast_rays_numpy
from repro.world import World, load_world
from repro.world.build import build_world

WORLDS = sorted((Path(__file__).resolve().parents[2] / "data" / "worlds").glob("*.json"))
_LOADED: dict[str, World] = {}


def _world(path: Path) -> World:
    if path.name not in _LOADED:
        w = load_world(path)
        w.step(10)  # the people off their start points
        _LOADED[path.name] = w
    return _LOADED[path.name]


def _same(world, o, d, max_range, **kw):
    fast = cast_rays(world, o, d, max_range, **kw)
    ref = cast_rays_numpy(world, o, d, max_range, **kw)
    assert fast[0].dtype == ref[0].dtype and fast[1].dtype == ref[1].dtype
    assert fast[0].tobytes() == ref[0].tobytes(), np.max(np.abs(fast[0] - ref[0]))
    assert fast[1].tobytes() == ref[1].tobytes()
    return fast


def _rays(rng, world, placement, n):
    seg = world.segments()
    lo, hi = seg.a.min(axis=0) - 1, seg.a.max(axis=0) + 1
    if placement == "per_ray":
        o = rng.uniform(lo, hi, (n, 2))
    elif placement == "on_wall":  # on a wall, at either end or along it
        i = rng.integers(len(seg.a))
        o = seg.a[i] + rng.choice([0.0, 1.0, rng.uniform()]) * (seg.b[i] - seg.a[i])
    elif placement == "circle" and len(world.circles()):  # inside or on a circle
        cir = world.circles()
        k = rng.integers(len(cir))
        ang = rng.uniform(-np.pi, np.pi)
        o = cir.center[k] + rng.choice([0.5, 1.0]) * cir.radius[k] * np.array(
            [np.cos(ang), np.sin(ang)])
    else:
        o = rng.uniform(lo, hi)
    if placement == "corners":  # aimed at wall ends: the rounding that _join_ends closes
        d = seg.a[rng.integers(len(seg.a), size=n)] - np.broadcast_to(o, (n, 2))
        d[~np.any(d != 0, axis=1)] = (1.0, 0.0)
    else:
        ang = rng.uniform(-np.pi, np.pi, n)
        d = np.column_stack([np.cos(ang), np.sin(ang)])
    return o, d


@pytest.mark.parametrize("path", WORLDS, ids=lambda p: p.stem)
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 30),
       placement=st.sampled_from(["one", "per_ray", "on_wall", "circle", "corners"]),
       z=st.sampled_from([None, 0.15, 0.4, 1.0]), include_circles=st.booleans(),
       ignore=st.sampled_from([("poster",), ("poster", "door_frame"), ()]),
       max_range=st.floats(0.3, 30.0))
def test_the_compiled_loop_gives_the_bits_of_the_array_form(path, seed, n, placement, z,
                                                            include_circles, ignore,
                                                            max_range):
    world = _world(path)
    o, d = _rays(np.random.default_rng(seed), world, placement, n)
    _same(world, o, d, max_range, z=z, include_circles=include_circles, ignore_kinds=ignore)


def _box_world(circles=()):
    spec = {"name": "box", "walls": [{"a": [0, 0], "b": [4, 0]}, {"a": [4, 0], "b": [4, 3]},
                                     {"a": [4, 3], "b": [0, 3]}, {"a": [0, 3], "b": [0, 0]}],
            "objects": [{"name": f"c{i}", "shape": "circle", "center": list(c), "radius": r,
                         "height": 1.0, "color": [90, 90, 90]}
                        for i, (c, r) in enumerate(circles)]}
    return build_world(spec)


def test_hand_worked_cases_and_the_corner():
    w = _box_world([((2.0, 1.5), 0.5)])
    d = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    dist, hit = _same(w, (1.0, 1.5), d, 10.0)
    # east: the circle's near side at x = 1.5; west: the wall x = 0; north: y = 3;
    # towards (2.5, 3): the wall y = 3 at distance 1.5 sqrt 2
    np.testing.assert_allclose(dist, [0.5, 1.0, 1.5, 1.5 * np.sqrt(2)], rtol=1e-12)
    assert hit.tolist() == [4, 3, 2, 2]
    # from the circle's centre (inside): where the ray leaves it; on its rim: 0
    dist, hit = _same(w, (2.0, 1.5), d[:2], 10.0)
    np.testing.assert_allclose(dist, [0.5, 0.5], rtol=1e-12)
    dist, _ = _same(w, (2.5, 1.5), d, 10.0)
    assert dist.tolist() == [0.0] * 4
    # a ray into the corner (4, 3) meets a wall there, not the gap between the two
    dist, hit = _same(_box_world(), (1.0, 1e-3), np.array([[3.0, 3.0 - 1e-3]]), 10.0)
    assert hit[0] in (1, 2) and dist[0] == pytest.approx(np.hypot(3.0, 3.0 - 1e-3))
    # past the range: max_range and -1; no surface at all (circles only, none given)
    dist, hit = _same(w, (1.0, 1.5), d[1:2], 0.5)
    assert dist.tolist() == [0.5] and hit.tolist() == [-1]


def test_origin_within_eps_of_a_wall_reads_zero_every_way():
    w = _box_world()
    ang = np.linspace(-np.pi, np.pi, 17)
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    for o in ((2.0, 0.0), (2.0, 0.5 * EPS), (0.0, 0.0), (4.0, 3.0)):
        dist, _ = _same(w, o, d, 10.0)
        assert np.all(dist == 0.0), o


def test_a_world_without_surfaces_reads_max_range():
    w = build_world({"name": "empty"})
    dist, hit = _same(w, (0.0, 0.0), np.array([[1.0, 0.0], [0.0, -1.0]]), 2.5)
    assert dist.tolist() == [2.5, 2.5] and hit.tolist() == [-1, -1]


def test_a_changed_segment_set_is_read_again():
    # the per-set constants are kept on the set; a door that closes makes a new set
    w = load_world(WORLDS[[p.stem for p in WORLDS].index("martin_office")])
    door = w.doors[0]
    mid = (np.asarray(door.a) + np.asarray(door.b)) / 2
    normal = np.array([-(door.b[1] - door.a[1]), door.b[0] - door.a[0]], float)
    normal /= np.linalg.norm(normal)
    o = mid + 0.3 * normal
    for is_open in (True, False, True):
        w.set_door(door.name, is_open)
        dist, _ = _same(w, o, -normal[None, :], 5.0, include_circles=False)
        assert bool(dist[0] == pytest.approx(0.3)) == (not is_open)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), world_i=st.integers(0, len(WORLDS) - 1),
       on_wall=st.booleans())
def test_range_sensors_read_what_cast_rays_reads(seed, world_i, on_wall):
    """The laser and the infrared beams skip cast_rays' checks (cast_beams): the same bits as
    cast_rays with the sensor's origin, directions, range and height, also from on a wall."""
    from repro.sensors import Infrared, Laser

    world = _world(WORLDS[world_i])
    rng = np.random.default_rng(seed)
    seg = world.segments()
    if on_wall:
        i = rng.integers(len(seg.a))
        xy = seg.a[i] + rng.choice([0.0, 1.0, rng.uniform()]) * (seg.b[i] - seg.a[i])
    else:
        xy = rng.uniform(seg.a.min(axis=0), seg.a.max(axis=0))
    pose = np.array([xy[0], xy[1], rng.uniform(-40.0, 40.0)])
    for sensor in (Laser(), Laser(fov_deg=360, n_beams=90, max_range=3, height=0.1),
                   Infrared(), Infrared(angles_deg=(10.0,), max_range=2)):
        if isinstance(sensor, Laser):
            got, ang, hit = sensor.scan(world, pose, return_hits=True)
            a = pose[2] + ang
        else:
            got, hit = sensor.read(world, pose), None
            a = pose[2] + np.radians(np.asarray(sensor.angles_deg, float))
        d = np.column_stack([np.cos(a), np.sin(a)])
        ref, ref_hit = cast_rays(world, pose[:2], d, sensor.max_range, z=sensor.height)
        assert got.tobytes() == ref.tobytes()
        if hit is not None:
            assert hit.tobytes() == ref_hit.tobytes()


def test_range_sensors_still_refuse_a_wrong_world_in_one_line():
    from repro.sensors import Infrared, Laser

    for read in (Laser().scan, Infrared().read):
        with pytest.raises(TypeError, match="world must be a repro.world.World"):
            read(object(), (0.0, 0.0, 0.0))
