"""World specs: the shipped worlds load; each kind of malformed spec gets its own one-line error."""

import json

import numpy as np
import pytest

from repro.world import WorldSpecError, build_world, load_world
from repro.world.spec import (
    COORD_MAX,
    OBJECT_KINDS,
    default_map_z,
    dump_spec,
    load_spec,
    validate_spec,
)

WALL = {"a": [0, 0], "b": [4, 0]}
DOOR = {"a": [0, 0], "b": [1, 0]}
BOX = {"center": [1, 1], "size": [0.5, 0.5]}
PERSON = {"start": [1, 1]}


def test_every_shipped_world_loads(worlds_dir):
    files = sorted(worlds_dir.glob("*.json"))
    assert len(files) >= 6
    for f in files:
        w = load_world(f)
        assert len(w.segments()) > 0
        assert w.dt > 0


def _case(label, raw, field, problem):
    return pytest.param(raw, field, problem, id=label)


# (raw spec, field named in the error, words of the problem)
MALFORMED = [
    # --- structure and types
    _case("top not an object", [1, 2, 3], "<top>", "expected a JSON object"),
    _case("top null", None, "<top>", "expected a JSON object, got null"),
    _case("unknown top field", {"wals": []}, "wals", "unknown top-level field"),
    _case("walls not a list", {"walls": {"a": [0, 0]}}, "walls", "expected a list"),
    _case("wall not an object", {"walls": [[0, 0, 1, 0]]}, "walls[0]", "expected an object"),
    _case("wall unknown field", {"walls": [dict(WALL, colour=[1, 2, 3])]}, "walls[0].colour",
          "unknown field"),
    _case("wall missing b", {"walls": [{"a": [0, 0]}]}, "walls[0].b", "missing required field"),
    _case("wall point 3 numbers", {"walls": [{"a": [0, 0, 0], "b": [1, 0]}]}, "walls[0].a",
          "list of 2 numbers"),
    _case("wall point a string", {"walls": [{"a": "0,0", "b": [1, 0]}]}, "walls[0].a",
          "list of 2 numbers"),
    _case("coordinate a string", {"walls": [{"a": ["0", 0], "b": [1, 0]}]}, "walls[0].a[0]",
          "expected a number, got string"),
    _case("coordinate a boolean", {"lights": [[True, 1.0]]}, "lights[0][0]",
          "expected a number, got boolean true"),
    _case("coordinate null", {"people": [{"start": [None, 1]}]}, "people[0].start[0]",
          "expected a number, got null"),
    _case("dt text", {"dt": "fast"}, "dt", "expected a number"),
    _case("meta not an object", {"meta": [1]}, "meta", "expected an object"),
    _case("meta not JSON", {"meta": {"s": {1, 2}}}, "meta.s", "expected plain JSON"),
    _case("meta non-string key", {"meta": {1: "x"}}, "meta", "keys must be strings"),
    _case("meta too deep", {"meta": json.loads('{"a": ' * 70 + "1" + "}" * 70)}, "meta",
          "nested more than 64 levels"),
    # --- booleans must be JSON booleans
    _case("door open a string", {"doors": [dict(DOOR, open="yes")]}, "doors[0].open",
          "expected true or false, got string"),
    _case("door open 0", {"doors": [dict(DOOR, open=0)]}, "doors[0].open", "true or false"),
    _case("closed no", {"polylines": [{"points": [[0, 0], [1, 0], [1, 1]], "closed": "no"}]},
          "polylines[0].closed", "true or false"),
    _case("standing false string", {"people": [dict(PERSON, standing="false")]},
          "people[0].standing", "true or false"),
    _case("movable 1", {"objects": [dict(BOX, movable=1)]}, "objects[0].movable",
          "true or false"),
    _case("movable null", {"objects": [dict(BOX, movable=None)]}, "objects[0].movable",
          "true or false"),
    # --- names
    _case("name an object", {"walls": [dict(WALL, name={"x": 1})]}, "walls[0].name",
          "expected a name (a string), got object"),
    _case("name a list", {"doors": [dict(DOOR, name=["d"])]}, "doors[0].name",
          "expected a name (a string), got list"),
    _case("name a number", {"people": [dict(PERSON, name=7)]}, "people[0].name",
          "expected a name"),
    _case("name empty", {"posters": [dict(WALL, name="")]}, "posters[0].name",
          "1 to 100 printable"),
    _case("name with newline", {"objects": [dict(BOX, name="a\nb")]}, "objects[0].name",
          "printable"),
    _case("name too long", {"walls": [dict(WALL, name="x" * 101)]}, "walls[0].name",
          "1 to 100"),
    _case("world name a list", {"name": ["w"]}, "name", "expected a name"),
    # --- names unique across walls, doors, posters, objects, people
    _case("duplicate walls", {"walls": [dict(WALL, name="w"), dict(WALL, name="w")]},
          "walls[1].name", "duplicate name \"w\" (already used by walls[0])"),
    _case("duplicate door and wall", {"walls": [dict(WALL, name="x")],
                                      "doors": [dict(DOOR, name="x")]},
          "doors[0].name", "already used by walls[0]"),
    _case("duplicate doors", {"doors": [dict(DOOR, name="d"), dict(DOOR, name="d")]},
          "doors[1].name", "duplicate"),
    _case("duplicate poster and wall", {"walls": [dict(WALL, name="x")],
                                        "posters": [dict(WALL, name="x")]},
          "posters[0].name", "duplicate"),
    _case("duplicate object and poster", {"posters": [dict(WALL, name="x")],
                                          "objects": [dict(BOX, name="x")]},
          "objects[0].name", "already used by posters[0]"),
    _case("duplicate person and object", {"objects": [dict(BOX, name="x")],
                                          "people": [dict(PERSON, name="x")]},
          "people[0].name", "already used by objects[0]"),
    _case("duplicate person", {"people": [{"name": "a", "start": [0, 0]},
                                          {"name": "a", "start": [1, 1]}]},
          "people[1].name", "duplicate"),
    _case("name equals a default name", {"walls": [WALL, dict(WALL, name="wall0")]},
          "walls[1].name", "already used by walls[0]"),
    _case("default name clashes", {"walls": [dict(WALL, name="wall1"), WALL]},
          "walls[1].name", "has it by default"),
    _case("polyline pieces clash with a wall",
          {"walls": [dict(WALL, name="r.0")], "polylines": [{"points": [[0, 1], [1, 1]],
                                                              "name": "r"}]},
          "polylines[0].name", "duplicate name \"r.0\" of a piece of the polyline"),
    _case("two polylines same name", {"polylines": [{"points": [[0, 1], [1, 1]], "name": "r"},
                                                    {"points": [[0, 2], [1, 2]], "name": "r"}]},
          "polylines[1].name", "duplicate"),
    _case("wall named like a box face", {"walls": [dict(WALL, name="desk.2")],
                                         "objects": [dict(BOX, name="desk")]},
          "objects[0].name", "\"desk.2\" of a face of the box (already used by walls[0])"),
    _case("wall named like a door frame", {"doors": [dict(DOOR, name="d")],
                                           "posters": [dict(WALL, name="d.frame")]},
          "posters[0].name", "already used by doors[0] (its frame d.frame)"),
    # --- kinds from a fixed list
    _case("wall kind poster", {"walls": [dict(WALL, kind="poster")]}, "walls[0].kind",
          "posters are drawn on walls and do not collide"),
    _case("polyline kind poster", {"polylines": [{"points": [[0, 0], [1, 0]], "kind": "poster"}]},
          "polylines[0].kind", "cannot be kind \"poster\""),
    _case("wall kind unknown", {"walls": [dict(WALL, kind="window")]}, "walls[0].kind",
          "must be one of wall"),
    _case("wall kind a number", {"walls": [dict(WALL, kind=3)]}, "walls[0].kind",
          "must be one of"),
    _case("poster kind wall", {"posters": [dict(WALL, kind="wall")]}, "posters[0].kind",
          "must be one of poster"),
    _case("object kind person", {"objects": [dict(BOX, kind="person")]}, "objects[0].kind",
          "must be one of object"),
    _case("object kind poster", {"objects": [dict(BOX, kind="poster")]}, "objects[0].kind",
          "cannot be kind \"poster\""),
    _case("object kind list", {"objects": [dict(BOX, kind=["box"])]}, "objects[0].kind",
          "must be one of"),
    _case("unknown shape", {"objects": [{"center": [1, 1], "shape": "star"}]},
          "objects[0].shape", "must be one of"),
    _case("bad texture", {"walls": [dict(WALL, texture="marble")]}, "walls[0].texture",
          "must be one of"),
    # --- bounds
    _case("dt negative", {"dt": -0.1}, "dt", "must be > 0"),
    _case("dt zero", {"dt": 0}, "dt", "must be > 0"),
    _case("dt too large", {"dt": 2.0}, "dt", "must be <= 1"),
    _case("coordinate 1e308", {"walls": [{"a": [1e308, 0], "b": [0, 0]}]}, "walls[0].a[0]",
          "must be <= 10000"),
    _case("coordinate just outside", {"lights": [[0, -COORD_MAX * (1 + 1e-12)]]},
          "lights[0][1]", "must be >= -10000"),
    _case("coordinate 400 digits", {"people": [{"start": [10**400, 0]}]},
          "people[0].start[0]", "integer of 401 digits"),
    _case("goal out of bounds", {"people": [dict(PERSON, goals=[[0, 2e4]])]},
          "people[0].goals[0][1]", "must be <= 10000"),
    _case("radius 1e308", {"people": [dict(PERSON, radius=1e308)]}, "people[0].radius",
          "must be <= 50"),
    _case("radius zero", {"objects": [{"center": [1, 1], "shape": "circle", "radius": 0}]},
          "objects[0].radius", "must be > 0"),
    _case("speed 1e300", {"people": [dict(PERSON, speed=1e300)]}, "people[0].speed",
          "must be <= 10"),
    _case("speed negative", {"people": [dict(PERSON, speed=-1)]}, "people[0].speed",
          "must be >= 0"),
    _case("height negative", {"walls": [dict(WALL, height=-1)]}, "walls[0].height",
          "must be > 0"),
    _case("height 1e9", {"objects": [dict(BOX, height=1e9)]}, "objects[0].height",
          "must be <= 100"),
    _case("ceiling zero", {"ceiling_height": 0}, "ceiling_height", "must be > 0"),
    _case("bottom negative", {"walls": [dict(WALL, bottom=-0.5)]}, "walls[0].bottom",
          "must be >= 0"),
    _case("bottom above top", {"walls": [dict(WALL, bottom=3.0, height=2.0)]},
          "walls[0].bottom", "must be below"),
    _case("poster bottom above top", {"posters": [dict(WALL, bottom=1.5, top=1.0)]},
          "posters[0].bottom", "must be below top"),
    _case("poster top and height", {"posters": [dict(WALL, top=1.5, height=1.5)]},
          "posters[0].top", "not both"),
    _case("box size zero", {"objects": [dict(BOX, size=[0, 1])]}, "objects[0].size[0]",
          "must be > 0"),
    _case("box size huge", {"objects": [dict(BOX, size=[1, 1e5])]}, "objects[0].size[1]",
          "must be <= 100"),
    _case("box size 3 numbers", {"objects": [dict(BOX, size=[1, 1, 1])]}, "objects[0].size",
          "expected [width, depth]"),
    _case("angle in degrees", {"objects": [dict(BOX, angle=90)]}, "objects[0].angle",
          "radians"),
    _case("light radius huge", {"light_radius": 1e6}, "light_radius", "must be <= 50"),
    _case("seed negative", {"seed": -1}, "seed", "whole number in [0,"),
    _case("seed fractional", {"seed": 1.5}, "seed", "expected a whole number"),
    _case("seed 2**64", {"seed": 2**64}, "seed", "whole number in"),
    _case("colour out of range", {"walls": [dict(WALL, color=[0, 300, 0])]},
          "walls[0].color[1]", "0..255"),
    _case("colour fractional", {"walls": [dict(WALL, color=[0, 0.5, 0])]}, "walls[0].color[1]",
          "whole number in 0..255"),
    _case("colour a string", {"doors": [dict(DOOR, color="red")]}, "doors[0].color",
          "expected [r, g, b]"),
    _case("colour a boolean", {"floor_color": [True, 0, 0]}, "floor_color[0]", "0..255"),
    _case("zero-length wall", {"walls": [{"a": [1, 1], "b": [1, 1]}]}, "walls[0]",
          "zero length"),
    _case("sub-micron wall", {"walls": [{"a": [1, 1], "b": [1, 1 + 1e-9]}]}, "walls[0]",
          "zero length"),
    _case("zero-length door", {"doors": [{"a": [1, 1], "b": [1, 1]}]}, "doors[0]",
          "zero length"),
    _case("zero-length polyline piece", {"polylines": [{"points": [[0, 0], [1, 0], [1, 0]]}]},
          "polylines[0].points[2]", "zero length"),
    _case("polyline one point", {"polylines": [{"points": [[0, 0]]}]}, "polylines[0].points",
          "at least 2"),
    _case("closed polyline two points", {"polylines": [{"points": [[0, 0], [1, 0]],
                                                        "closed": True}]},
          "polylines[0].points", "at least 3"),
    _case("too many goals", {"people": [dict(PERSON, goals=[[0, 0]] * 1001)]},
          "people[0].goals", "at most 1000"),
    _case("box without size", {"objects": [{"center": [1, 1]}]}, "objects[0].size",
          "needs size"),
    _case("box with radius", {"objects": [dict(BOX, radius=1)]}, "objects[0].radius",
          "not a radius"),
    _case("circle without radius", {"objects": [{"center": [1, 1], "shape": "circle"}]},
          "objects[0].radius", "needs a radius"),
    _case("person without start", {"people": [{"name": "a"}]}, "people[0].start",
          "missing required field"),
    # --- non-finite numbers
    _case("NaN coordinate", {"lights": [[float("nan"), 1.0]]}, "lights[0][0]", "finite"),
    _case("inf height", {"walls": [dict(WALL, height=float("inf"))]}, "walls[0].height",
          "finite"),
    _case("-inf speed", {"people": [dict(PERSON, speed=float("-inf"))]}, "people[0].speed",
          "finite"),
    _case("NaN colour", {"ceiling_color": [float("nan"), 0, 0]}, "ceiling_color[0]", "0..255"),
    _case("NaN in meta", {"meta": {"a": [1, float("nan")]}}, "meta.a[1]", "finite"),
    _case("NaN angle", {"objects": [dict(BOX, angle=float("nan"))]}, "objects[0].angle",
          "finite"),
    _case("inf count", {"walls": [WALL], "map_points": [{"wall": "wall0",
                                                         "count": float("inf")}]},
          "map_points[0].count", "whole number"),
    # --- map points: on a wall (not a poster), within the wall's span
    _case("map points unknown wall", {"walls": [WALL], "map_points": [{"wall": "nope"}]},
          "map_points[0].wall", "no wall named"),
    _case("map points on a poster", {"walls": [WALL], "posters": [dict(WALL, name="p")],
                                     "map_points": [{"wall": "p"}]},
          "map_points[0].wall", "\"p\" is posters[0]"),
    _case("map points on a polyline", {"polylines": [{"points": [[0, 0], [1, 0]], "name": "r"}],
                                       "map_points": [{"wall": "r"}]},
          "map_points[0].wall", "name one of its pieces, e.g. \"r.0\""),
    _case("map points on a door", {"doors": [dict(DOOR, name="d")],
                                   "map_points": [{"wall": "d"}]},
          "map_points[0].wall", "no wall named"),
    _case("map points wall a list", {"walls": [WALL], "map_points": [{"wall": ["wall0"]}]},
          "map_points[0].wall", "expected a wall name"),
    _case("map points below the floor", {"walls": [WALL],
                                         "map_points": [{"wall": "wall0", "z": [-1, 1]}]},
          "map_points[0].z[0]", "must be >= 0"),
    _case("map points below the wall", {"walls": [dict(WALL, bottom=1.0)],
                                        "map_points": [{"wall": "wall0", "z": [0.5, 2]}]},
          "map_points[0].z", "not within the span [1, 2.5]"),
    _case("map points above the wall", {"walls": [dict(WALL, height=0.15)],
                                        "map_points": [{"wall": "wall0", "z": [0.0, 0.3]}]},
          "map_points[0].z", "not within the span"),
    _case("map points +-1e308", {"walls": [WALL],
                                 "map_points": [{"wall": "wall0", "z": [-1e308, 1e308]}]},
          "map_points[0].z[0]", "must be >= 0"),
    _case("map points z reversed", {"walls": [WALL],
                                    "map_points": [{"wall": "wall0", "z": [2, 1]}]},
          "map_points[0].z", "[low, high]"),
    _case("map points count float", {"walls": [WALL],
                                     "map_points": [{"wall": "wall0", "count": 2.5}]},
          "map_points[0].count", "whole number"),
    _case("map points count huge", {"walls": [WALL],
                                    "map_points": [{"wall": "wall0", "count": 10**12}]},
          "map_points[0].count", "[0, 100000]"),
    _case("map points z not a pair", {"walls": [WALL],
                                      "map_points": [{"wall": "wall0", "z": [1.0]}]},
          "map_points[0].z", "expected [low, high], got"),
    _case("map points z a number", {"walls": [WALL],
                                    "map_points": [{"wall": "wall0", "z": 1.0}]},
          "map_points[0].z", "expected [low, high], got"),
    # the cap is on the map points of all entries together (explicit points count too)
    _case("map points over the total on walls", {
        "walls": [WALL], "map_points": [{"wall": "wall0", "count": 100_000}] * 11},
          "map_points[10].count", "more than 1000000 map points in all"),
    _case("map points over the total with explicit points", {
        "walls": [WALL], "map_points": [{"points": [[0, 0, 1.0]]}]
        + [{"wall": "wall0", "count": 100_000}] * 10},
          "map_points[10].count", "more than 1000000 map points in all"),
    _case("map points count boolean", {"walls": [WALL],
                                       "map_points": [{"wall": "wall0", "count": True}]},
          "map_points[0].count", "whole number"),
    _case("explicit map point below floor", {"map_points": [{"points": [[0, 0, -0.1]]}]},
          "map_points[0].points[0][2]", "ceiling_height"),
    _case("explicit map point above ceiling", {"map_points": [{"points": [[0, 0, 3.0]]}]},
          "map_points[0].points[0][2]", "ceiling_height 2.5"),
    _case("points and wall", {"walls": [WALL], "map_points": [{"points": [], "wall": "wall0"}]},
          "map_points[0].wall", "not both"),
    _case("neither points nor wall", {"map_points": [{"count": 3}]}, "map_points[0]",
          "needs either"),
]


@pytest.mark.parametrize("raw,field,problem", MALFORMED)
def test_malformed_spec_names_field_and_problem(raw, field, problem):
    with pytest.raises(WorldSpecError) as exc:
        validate_spec(raw, "bad.json")
    msg = str(exc.value)
    assert msg.startswith(f"bad.json: {field}: "), msg
    assert problem in msg, msg
    assert "\n" not in msg and msg.isprintable()


def test_messages_stay_one_short_line_for_hostile_values():
    hostile = {"walls": [dict(WALL, name="x"), dict(WALL, name="x")],
               "x\ny\u2028z\ud800": 1}
    with pytest.raises(WorldSpecError) as exc:
        validate_spec(hostile, "dir/with\nnewline.json")
    msg = str(exc.value)
    assert msg.isprintable() and "\\n" in msg
    big = {"walls": [{"a": list(range(10**5)), "b": [0, 0]}]}
    with pytest.raises(WorldSpecError, match="a list of 100000 items") as exc:
        validate_spec(big, "big.json")
    assert len(str(exc.value)) < 200


def test_kind_lists_are_closed():
    assert "poster" not in OBJECT_KINDS and "person" not in OBJECT_KINDS
    assert "wall" not in OBJECT_KINDS and "door" not in OBJECT_KINDS
    spec = validate_spec({"objects": [dict(BOX, kind=k, name=f"o{i}")
                                      for i, k in enumerate(OBJECT_KINDS)]})
    assert [o["kind"] for o in spec["objects"]] == list(OBJECT_KINDS)


def test_booleans_are_kept_as_given():
    spec = validate_spec({"doors": [dict(DOOR, open=True)],
                          "people": [dict(PERSON, standing=False)],
                          "objects": [dict(BOX, movable=True)]})
    assert spec["doors"][0]["open"] is True
    assert spec["people"][0]["standing"] is False
    assert spec["objects"][0]["movable"] is True


def test_bounds_are_inclusive_where_stated():
    spec = validate_spec({"dt": 1.0, "walls": [{"a": [-COORD_MAX, 0], "b": [COORD_MAX, 0],
                                                "height": 100}],
                          "people": [dict(PERSON, speed=10, radius=50)], "seed": 2**63 - 1,
                          "objects": [dict(BOX, angle=-2 * np.pi)]})
    assert spec["walls"][0]["a"] == [-COORD_MAX, 0.0]
    assert spec["seed"] == 2**63 - 1


def test_integral_floats_count_as_whole_numbers():
    spec = validate_spec({"seed": 3.0, "walls": [dict(WALL, color=[1.0, 2, 3])],
                          "map_points": [{"wall": "wall0", "count": 4.0}]})
    assert spec["seed"] == 3 and spec["walls"][0]["color"] == [1, 2, 3]
    assert spec["map_points"][0]["count"] == 4


def test_default_map_point_heights_fit_the_wall():
    assert default_map_z(0.0, 2.5) == [0.2, 2.0]
    assert default_map_z(0.0, 1.0) == [0.2, 1.0]
    assert default_map_z(0.9, 2.5) == [0.9, 2.0]
    assert default_map_z(0.0, 0.15) == [0.0, 0.15]  # a 0.15 m wall: the whole span
    assert default_map_z(2.2, 2.5) == [2.2, 2.5]


def test_default_map_points_on_a_low_wall_build():
    w = build_world({"walls": [dict(WALL, height=0.15, name="kerb"),
                               dict(WALL, a=[0, 1], b=[4, 1], bottom=1.0, name="high")],
                     "map_points": [{"wall": "kerb", "count": 50},
                                    {"wall": "high", "count": 50}]})
    low, high = w.map_points[:50], w.map_points[50:]
    assert np.all((low[:, 2] >= 0.0) & (low[:, 2] <= 0.15)) and np.allclose(low[:, 1], 0.0)
    assert np.all((high[:, 2] >= 1.0) & (high[:, 2] <= 2.0)) and np.allclose(high[:, 1], 1.0)


def test_validated_spec_revalidates_unchanged(worlds_dir):
    for f in sorted(worlds_dir.glob("*.json")):
        spec = load_spec(f)
        assert validate_spec(json.loads(dump_spec(spec)), "again") == spec
        assert validate_spec(spec, "again") == spec


def test_python_numbers_accepted():
    spec = validate_spec({"walls": [{"a": (np.float64(0), np.int64(1)), "b": [2, 1]}],
                          "seed": np.int64(4)})
    assert spec["walls"][0]["a"] == [0.0, 1.0] and spec["seed"] == 4
