"""World building and stepping: doors, objects, crowd, determinism."""

import hashlib

import numpy as np
import pymunk
import pytest

from repro.world import WorldSpecError, build_world, load_world


def test_same_seed_same_crowd_bit_for_bit(worlds_dir):
    runs = []
    for _ in range(2):
        w = load_world(worlds_dir / "station.json", seed=3)
        w.step(60)
        runs.append(np.array([p.body.position for p in w.people]))
    assert np.array_equal(runs[0], runs[1])


def test_different_seed_differs(worlds_dir):
    a = load_world(worlds_dir / "station.json", seed=1)
    b = load_world(worlds_dir / "station.json", seed=2)
    a.step(40)
    b.step(40)
    pa = np.array([p.body.position for p in a.people])
    pb = np.array([p.body.position for p in b.people])
    assert not np.array_equal(pa, pb)


def test_people_walk_toward_goals_and_stay_inside():
    w = build_world({"polylines": [{"points": [[0, 0], [10, 0], [10, 4], [0, 4]],
                                    "closed": True}],
                     "people": [{"name": "p", "start": [1, 2], "goals": [[9, 2]], "speed": 1.0}]})
    w.step(100)  # 5 s at 1 m/s
    x, y = w.person("p").body.position
    assert 4.5 < x < 9.5 and 0 < y < 4
    assert w.time == pytest.approx(5.0)


def test_people_do_not_cross_walls():
    w = build_world({"walls": [{"a": [5, -5], "b": [5, 5]}],
                     "people": [{"name": "p", "start": [3, 0], "goals": [[8, 0]]}]})
    w.step(200)
    assert w.person("p").body.position.x < 5.0


def test_standing_person_stays():
    w = build_world({"people": [{"name": "s", "start": [1, 1], "goals": [[5, 5]],
                                 "standing": True}]})
    w.step(20)
    assert np.allclose(w.person("s").body.position, (1, 1))


def test_door_open_close_changes_geometry():
    w = build_world({"doors": [{"name": "d", "a": [0, 0], "b": [1, 0]}]})
    kinds = w.segments().kind
    assert kinds.count("door") == 1
    w.set_door("d", True)
    assert w.segments().kind.count("door") == 0
    assert w.segments().kind.count("door_frame") == 2
    with pytest.raises(KeyError, match="no door named"):
        w.set_door("x", True)


def test_move_object_only_when_movable():
    w = build_world({"objects": [
        {"name": "mug", "center": [1, 1], "size": [0.1, 0.1], "movable": True},
        {"name": "desk", "center": [2, 2], "size": [1, 1]}]})
    w.move_object("mug", (1.5, 1.0))
    assert np.isclose(w.segments().a[[n.startswith("mug") for n in w.segments().name]][:, 0]
                      .mean(), 1.5)
    with pytest.raises(ValueError, match="not movable"):
        w.move_object("desk", (0, 0))


def test_map_points_lie_on_their_wall(worlds_dir):
    w = load_world(worlds_dir / "corridor.json")
    assert len(w.map_points) == 60
    on_north = np.isclose(w.map_points[:, 1], 2.0)
    on_south = np.isclose(w.map_points[:, 1], 0.0)
    assert np.all(on_north | on_south)
    assert np.all((w.map_points[:, 2] >= 0.3) & (w.map_points[:, 2] <= 2.2))


# ---------------------------------------------------------------- numbers pinned across changes
def _world_digest(w) -> str:
    """sha256 over segments(), circles(), map points, lights and people after 100 steps."""
    h = hashlib.sha256()

    def arr(x):
        x = np.ascontiguousarray(x)
        h.update(str(x.dtype).encode())
        h.update(str(x.shape).encode())
        h.update(x.tobytes())

    def strs(xs):
        h.update("\x1f".join(xs).encode())
        h.update(b"\x1e")

    s = w.segments()
    for f in ("a", "b", "color", "height", "bottom"):
        arr(getattr(s, f))
    for f in ("texture", "kind", "name"):
        strs(getattr(s, f))
    c = w.circles()
    for f in ("center", "radius", "color", "height", "bottom"):
        arr(getattr(c, f))
    for f in ("kind", "name"):
        strs(getattr(c, f))
    arr(w.map_points)
    arr(w.lights)
    w.step(100)
    arr(np.array([p.body.position for p in w.people], float).reshape(-1, 2))
    arr(w.circles().center)
    return h.hexdigest()


# computed with the loader and builder before the spec validation was tightened and the pymunk
# space was made lazy: the shipped worlds must give bit-identical geometry and crowds
PINNED = {
    "corridor": "ee447e602a4381010808722c0eed1b6c50cce0c411e2bebc8f30e1ed37829564",
    "humanoid_object": "0cb1a18c21f76bac00fdf31b619f0c16c7ada5022e5a7744598546692b72394e",
    "humanoid_room": "5b49ee1e23b635148fa002fdc927f6930f5462b647fb7bf4e77b8cc2d046c028",
    "kluge_station": "e967e22fc2b84c3a16c97b60a69d9770799d997d1c22966e57aa3f3336d5b9f8",
    "martin_office": "12b62d341ab74acd5993e0ec5a6db673ebff1f47897e98f60ee5922d35a5c174",
    "porta_room": "63e9234a2e177185588734e3022baf60dc271734c64ba0782d359b608b081792",
    "room": "a98ea99282f9218690cb9fbb3e31cfc69d22053a037f3f70cd4e0b9a38b0f5eb",
    "station": "dc8714c1337354fcbac736c99de639eacf901b5e3996d8bbd744750b525b3855",
}


def test_shipped_worlds_are_bit_identical_to_the_pinned_digests(worlds_dir):
    got = {name: _world_digest(load_world(worlds_dir / f"{name}.json")) for name in PINNED}
    assert got == PINNED


# ---------------------------------------------------------------- the lazy pymunk space
def _eager_shapes(w):
    return len(w._space.shapes), len(w._space.bodies)


def test_space_is_filled_on_first_use_in_call_order():
    spec = {"walls": [{"a": [0, 0], "b": [10, 0]}, {"a": [0, 4], "b": [10, 4]}],
            "doors": [{"name": "d", "a": [10, 0], "b": [10, 4]}],
            "objects": [{"name": "box", "center": [5, 2], "size": [0.5, 0.5],
                         "movable": True}],
            "people": [{"name": "p", "start": [1, 2], "goals": [[9, 2]]}]}
    w = build_world(spec)
    assert _eager_shapes(w) == (0, 0)  # nothing added yet
    w.set_door("d", True)
    w.move_object("box", (6, 2))
    w.add_person((2, 1), [(8, 1)], name="q")
    assert _eager_shapes(w) == (0, 0)
    space = w.space
    # 2 walls + box (door opened again) + 2 people; the moved box replaces the old one
    assert len(space.shapes) == 5 and len(space.bodies) == 2
    assert w.objects["box"]["body_shape"] in space.shapes
    w.set_door("d", False)  # after the first use, changes go straight to the space
    assert len(w.space.shapes) == 6


def test_lazy_space_steps_like_an_eager_one():
    spec = {"polylines": [{"points": [[0, 0], [10, 0], [10, 4], [0, 4]], "closed": True}],
            "doors": [{"name": "d", "a": [5, 0], "b": [5, 4]}],
            "people": [{"name": f"p{i}", "start": [1 + i, 1 + i % 3], "goals": [[9, 2]]}
                       for i in range(4)]}
    lazy = build_world(spec, seed=1)
    eager = build_world(spec, seed=1)
    _ = eager.space  # fill at once
    for w in (lazy, eager):
        w.set_door("d", True)
        w.step(50)
    assert np.array_equal(np.array([p.body.position for p in lazy.people]),
                          np.array([p.body.position for p in eager.people]))


# ---------------------------------------------------------------- posters: drawn, never physical
def test_posters_are_seen_by_the_camera_only():
    from repro.sensors import cast_rays, cast_rays_pymunk

    w = build_world({"walls": [{"a": [3, -2], "b": [3, 2], "name": "w"}],
                     "posters": [{"a": [2.99, -0.5], "b": [2.99, 0.5], "name": "p"}],
                     "people": [{"name": "x", "start": [1, 0], "goals": [[2.95, 0]]}]})
    seg = w.segments()
    assert seg.kind[seg.name.index("p")] == "poster"
    assert len(w.space.shapes) == 2  # the wall and the person: no shape for the poster
    d, hit = cast_rays(w, (2.0, 0.0), [[1.0, 0.0]], 10.0, include_circles=False)
    assert d[0] == pytest.approx(1.0) and seg.name[hit[0]] == "w"  # the ray passes the poster
    assert cast_rays_pymunk(w, (2.0, 0.0), [[1.0, 0.0]], 10.0)[0] == pytest.approx(1.0)
    with pytest.raises(WorldSpecError, match="cannot be kind \"poster\""):
        build_world({"walls": [{"a": [3, -2], "b": [3, 2], "kind": "poster"}]})


def test_every_laser_visible_surface_is_physical_except_door_frames(worlds_dir):
    """cast_rays (ignoring posters) and pymunk agree on every shipped world, door frames aside."""
    from repro.sensors import cast_rays, cast_rays_pymunk

    for f in sorted(worlds_dir.glob("*.json")):
        w = load_world(f)
        x0, y0, x1, y1 = w.bounds()
        rng = np.random.default_rng(0)
        origins = rng.uniform([x0, y0], [x1, y1], (40, 2))
        ang = rng.uniform(-np.pi, np.pi, 40)
        dirs = np.column_stack([np.cos(ang), np.sin(ang)])
        for o, d in zip(origins, dirs, strict=True):
            if w.space.point_query(tuple(o), 0.05, pymunk.ShapeFilter()):
                continue  # starting inside or on a shape is the sensors' own case
            ours, _ = cast_rays(w, o, d[None], 30.0, ignore_kinds=("poster", "door_frame"))
            ref = cast_rays_pymunk(w, o, d[None], 30.0)
            assert ours[0] == pytest.approx(ref[0], abs=1e-6), (f.name, o, d)


# ---------------------------------------------------------------- map points and names
def test_map_points_use_the_named_wall_only():
    w = build_world({"walls": [{"a": [0, 0], "b": [4, 0], "name": "south"},
                               {"a": [0, 3], "b": [4, 3], "name": "north"}],
                     "posters": [{"a": [0, 2.99], "b": [1, 2.99], "name": "sign"}],
                     "map_points": [{"wall": "north", "count": 30}]})
    assert np.allclose(w.map_points[:, 1], 3.0)
    with pytest.raises(WorldSpecError, match="is posters\\[0\\]"):
        build_world({"walls": [{"a": [0, 0], "b": [4, 0]}],
                     "posters": [{"a": [0, 0.01], "b": [1, 0.01], "name": "sign"}],
                     "map_points": [{"wall": "sign"}]})


def test_duplicate_door_names_are_refused_so_set_door_is_unambiguous():
    with pytest.raises(WorldSpecError, match="doors\\[1\\].name: duplicate name"):
        build_world({"doors": [{"name": "d", "a": [0, 0], "b": [1, 0]},
                               {"name": "d", "a": [2, 0], "b": [3, 0]}]})


@pytest.mark.parametrize("kwargs,arg", [
    ({"start": (float("nan"), 0)}, "start"),
    ({"start": (1e308, 0)}, "start"),
    ({"start": (0, 0, 0)}, "start"),
    ({"start": "0,0"}, "start"),
    ({"goals": [(0, float("inf"))]}, "goals\\[0\\]"),
    ({"radius": 0.0}, "radius"),
    ({"radius": 1e308}, "radius"),
    ({"speed": -1.0}, "speed"),
    ({"speed": True}, "speed"),
    ({"height": float("nan")}, "height"),
    ({"standing": "no"}, "standing"),
    ({"name": ["a"]}, "name"),
    ({"name": "desk"}, "name"),
])
def test_add_person_refuses_bad_arguments(kwargs, arg):
    w = build_world({"objects": [{"name": "desk", "center": [5, 5], "size": [1, 1]}]})
    args = {"start": (1.0, 1.0), "goals": [(2.0, 2.0)], **kwargs}
    with pytest.raises(ValueError, match=f"^add_person: {arg}: "):
        w.add_person(args.pop("start"), args.pop("goals"), **args)
    assert w.people == []


@pytest.mark.parametrize("entry,match", [
    ({"name": "mug", "center": [1, 1], "size": [0.1, 0.1]}, "duplicate name \"mug\""),
    ({"name": "desk.0", "center": [1, 1], "size": [0.1, 0.1]}, "duplicate name \"desk.0\""),
    ({"name": "w", "center": [1, 1], "size": [0.1, 0.1]}, "duplicate name \"w\""),
    ({"name": "d.frame", "center": [1, 1], "size": [0.1, 0.1]}, "duplicate name"),
    ({"name": "p", "center": [1, 1], "size": [0.1, 0.1]}, "duplicate name \"p\""),
    ({"name": "new", "center": [1, 1]}, "needs size"),
    ({"name": "new", "center": [float("nan"), 1], "size": [1, 1]}, "finite"),
    ({"name": "new", "center": [1, 1], "size": [1, 1], "kind": "poster"}, "cannot be kind"),
    ({"name": "new", "center": [1, 1], "size": [1, 1], "movable": "yes"}, "true or false"),
])
def test_add_object_validates_like_a_spec(entry, match):
    w = build_world({"walls": [{"a": [0, 0], "b": [4, 0], "name": "w"}],
                     "doors": [{"a": [0, 4], "b": [1, 4], "name": "d"}],
                     "objects": [{"name": "mug", "center": [2, 2], "size": [0.1, 0.1],
                                  "movable": True},
                                 {"name": "desk", "center": [3, 3], "size": [1, 1]}],
                     "people": [{"name": "p", "start": [1, 1]}]})
    before = len(w.segments())
    with pytest.raises(WorldSpecError, match=f"^add_object: objects\\[0\\]\\..*{match}"):
        w.add_object(entry)
    assert len(w.segments()) == before
    w.add_object({"name": "new", "center": [1, 2], "shape": "circle", "radius": 0.1})
    assert "new" in w.circles().name


def test_move_object_validates_and_keeps_the_object_on_error():
    w = build_world({"objects": [{"name": "mug", "center": [1, 1], "size": [0.1, 0.1],
                                  "movable": True}]})
    for bad in [(float("nan"), 0), (1e9, 0), "ab", (1, 2, 3)]:
        with pytest.raises(WorldSpecError, match="^move_object: objects\\[0\\].center"):
            w.move_object("mug", bad)
        assert w.objects["mug"]["center"] == [1.0, 1.0]
    with pytest.raises(WorldSpecError, match="radians"):
        w.move_object("mug", (2, 2), angle=90)
    w.move_object("mug", np.array([2.0, 1.5]))
    assert w.objects["mug"]["center"] == [2.0, 1.5]
    assert len(w.space.shapes) == 1


def test_set_door_needs_a_boolean():
    w = build_world({"doors": [{"name": "d", "a": [0, 0], "b": [1, 0]}]})
    for bad in ("no", 1, None):
        with pytest.raises(ValueError, match="set_door: is_open: expected True or False"):
            w.set_door("d", bad)
    assert w.doors[0].is_open is False
    w.set_door("d", np.bool_(True))
    assert w.doors[0].is_open is True
