"""The spec reader's and checker's messages pinned word for word where mutation testing found
them loose: how show() renders true, false, null, big integers (also beyond the int-string
limit), lists and objects of 8 and 9 items, non-JSON values and strings at the cut; key_text;
an angle beyond 2 pi; meta, wall and texture refusals and the inclusive limits; the
duplicate key named; a too deeply nested file; a FIFO and a file over the size limit (a
sparse file, never read); the default map heights of a wall exactly as high as their
lower end."""

from __future__ import annotations

import os
import sys

import pytest

from repro.world import build_world
from repro.world.spec import WorldSpecError, validate_object, validate_spec
from repro.world.spec.checks import DEFAULT_MAP_Z, FILE_BYTES_MAX, key_text, show
from repro.world.spec.reading import parse_json, read_spec_file
from repro.world.spec.sections import default_map_z


def _refused_word_for_word(raw, msg):
    with pytest.raises(WorldSpecError) as e:
        build_world(raw)
    assert str(e.value) == msg


def test_show_renders_json_words_big_integers_and_long_strings():
    assert (show(True), show(False), show(None)) == ("true", "false", "null")
    assert show(2 ** 199) == str(2 ** 199)  # 200 bits: still written out
    assert show(2 ** 200) == "an integer of 61 digits"
    long = show("x" * 100)
    assert len(long) == 60 and long == '"' + "x" * 56 + "..."


def _error(data):
    with pytest.raises(WorldSpecError) as e:
        parse_json(data, "s")
    return str(e.value)


def test_parse_json_messages():
    assert _error(b'{"a": 1, "b": 2, "b": 3}') == 's: <json>: duplicate key "b" in one object'
    assert _error(b"[" * 200000) == "s: <json>: nested too deeply for the JSON parser"
    assert _error(b"[" + b"1" * 5000 + b"]") == \
        "s: <json>: a number literal at line 1 column 2 has too many digits"


def test_read_spec_file_refuses_a_fifo_and_a_file_over_the_limit(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(WorldSpecError) as e:
        read_spec_file(fifo)
    assert str(e.value) == f"{fifo}: <file>: cannot read (not a regular file)"
    big = tmp_path / "big.json"
    big.touch()
    os.truncate(big, FILE_BYTES_MAX + 1)  # sparse: takes no space, and is never read
    with pytest.raises(WorldSpecError) as e:
        read_spec_file(big)
    assert str(e.value) == (f"{big}: <file>: {FILE_BYTES_MAX + 1} bytes, more than the "
                            "256 MB limit")


def test_default_map_heights_of_a_wall_as_high_as_their_lower_end():
    z0, z1 = DEFAULT_MAP_Z
    assert default_map_z(0.0, z0) == [z0, z0]
    assert default_map_z(0.0, 10.0) == [z0, z1]
    assert default_map_z(5.0, 10.0) == [5.0, 10.0]  # above the default range: the wall's own


def test_show_by_size_and_kind():
    assert show(list(range(8))) == "[0, 1, 2, 3, 4, 5, 6, 7]"
    assert show(list(range(9))) == "a list of 9 items"
    assert show({str(i): i for i in range(8)}).startswith('{"0": 0, "1": 1,')
    assert show({str(i): i for i in range(9)}) == "an object with 9 fields"
    assert show({1j}) == '"{1j}"'  # not JSON: its repr, quoted
    loop = []
    loop.append(loop)
    assert show(loop) == "a list"  # not even that: its type
    assert show("x" * 58) == '"' + "x" * 58 + '"'  # 60 characters: not cut


def test_show_an_integer_beyond_the_int_string_limit():
    old = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(1000)
    try:
        assert show(10 ** 1500) == "an integer of about 1501 digits"  # 4983 bits * 0.30103 + 1
    finally:
        sys.set_int_max_str_digits(old)


def test_key_text():
    assert key_text("Abc_9") == "Abc_9" and key_text("a" * 40) == "a" * 40
    assert key_text("a b" * 20) == '"' + "a b" * 12 + '...'  # cut to 40 characters
    assert len(key_text("a b" * 20)) == 40


@pytest.mark.parametrize("angle, shown", [(7.0, "7.0"), (7, "7"), (-7.0, "-7.0")])
def test_an_angle_beyond_two_pi_is_refused_as_degrees(angle, shown):
    raw = {"name": "x", "shape": "box", "center": [1, 1], "size": [1, 1], "angle": angle}
    with pytest.raises(WorldSpecError) as e:
        validate_object(raw)
    assert str(e.value) == ("<object>: objects[0].angle: an angle in radians with |angle| <= "
                            f"2 pi, got {shown} (degrees?)")


# ------------------------------------------------------------- sections, word for word
def _nest_list(n):
    v = 0
    for _ in range(n):
        v = [v]
    return v


def _nest_dict(n):
    v = 0
    for _ in range(n):
        v = {"k": v}
    return v


def _wall(**kw):
    return {"walls": [{"name": "w", "a": [0, 0], "b": [1, 0], **kw}]}


@pytest.mark.parametrize("raw, msg", [
    ({"meta": [1]}, "<spec>: meta: expected an object, got list [1]"),
    ({"meta": {1: 2}}, "<spec>: meta: keys must be strings, got number 1"),
    ({"meta": {"x": float("nan")}}, "<spec>: meta.x: expected a finite number, got nan"),
    ({"meta": {"x": 2 ** 63}}, "<spec>: meta.x: integer out of range, got 9223372036854775808"),
    ({"meta": {"x": _nest_list(63)}},
     "<spec>: meta: nested more than 64 levels deep (at " + ("meta.x" + "[0]" * 18) + "...)"),
    ({"meta": _nest_dict(64)},
     "<spec>: meta: nested more than 64 levels deep (at meta" + ".k" * 28 + "...)"),
    (_wall(bottom=2.0, height=2.0), "<spec>: walls[0].bottom: bottom 2 must be below height 2"),
    (_wall(bottom=101.0, height=100.0), "<spec>: walls[0].bottom: must be <= 100, got 101.0"),
    (_wall(kind="poster"), '<spec>: walls[0].kind: a wall cannot be kind "poster": posters are '
                           "drawn on walls and do not collide, so list it under posters"),
    (_wall(texture="zzz"), "<spec>: walls[0].texture: must be one of plain, stripes, checker, "
                           'noise, bricks, got string "zzz"'),
])
def test_spec_refusals_word_for_word(raw, msg):
    _refused_word_for_word(raw, msg)


def test_spec_limits_are_inclusive():
    build_world({"meta": {"x": 2 ** 63 - 1, "t": True, "l": _nest_list(62)}})
    build_world({"meta": _nest_dict(63)})
    build_world({"walls": [{"name": "w", "a": [0, 0], "b": [1e-6, 0]}]})  # MIN_LENGTH exactly


@pytest.mark.parametrize("raw, msg", [
    ({"meta": {"x": {1, 2}}}, '<spec>: meta.x: expected plain JSON, got set "{1, 2}"'),
    ({"people": [{"name": "a", "start": [1, 1]}, {"name": "a", "start": [2, 2]}]},
     '<spec>: people[1].name: duplicate name "a" (already used by people[0])'),
    ({"people": [{"name": "person1", "start": [1, 1]}, {"start": [2, 2]}]},
     '<spec>: people[1].name: duplicate name "person1" (already used by people[0]); this '
     "entry has it by default, name it"),
    ({"people": [{"start": [1, 1], "radius": 0}]}, "<spec>: people[0].radius: must be > 0, got 0"),
    ({"walls": [{"name": "a", "a": [0, 0], "b": [1, 0]}, {"name": "a", "a": [0, 1], "b": [1, 1]}]},
     '<spec>: walls[1].name: duplicate name "a" (already used by walls[0])'),
    ({"walls": [{"name": "object0", "a": [0, 0], "b": [1, 0]}], "objects": [{"center": [2, 2]}]},
     '<spec>: objects[0].name: duplicate name "object0" (already used by walls[0]); this '
     "entry has it by default, name it"),
    ({"walls": [{"name": "poly0", "a": [0, 0], "b": [1, 0]}],
      "polylines": [{"points": [[0, 2], [1, 2]]}]},
     '<spec>: polylines[0].name: duplicate name "poly0" (already used by walls[0]); this '
     "entry has it by default, name it"),
    ({"polylines": [{"points": [[0, 0]]}]},
     "<spec>: polylines[0].points: need at least 2 points for a polyline, got 1"),
    ({"polylines": [{"points": [[0, 0], [1, 0]], "closed": True}]},
     "<spec>: polylines[0].points: need at least 3 points for a closed polyline, got 2"),
])
def test_people_and_meta_refusals_word_for_word(raw, msg):
    _refused_word_for_word(raw, msg)


def test_a_spec_person_takes_the_default_speed_and_radius():
    (p,) = build_world({"people": [{"start": [1, 1]}]}).people
    assert (p.name, p.speed, p.radius) == ("person0", 1.2, 0.25)


@pytest.mark.parametrize("key, value", [("wall", "w"), ("count", 3), ("z", [0, 1])])
def test_map_points_with_points_and_a_wall_key_are_refused(key, value):
    raw = {"walls": [{"name": "w", "a": [0, 0], "b": [1, 0]}],
           "map_points": [{"points": [[0, 0, 0]], key: value}]}
    with pytest.raises(WorldSpecError) as e:
        build_world(raw)
    assert str(e.value) == (f"<spec>: map_points[0].{key}: give either points or wall (with "
                            "count and z), not both")


def test_polyline_points_limit_is_inclusive(monkeypatch):
    from repro.world.spec import sections

    monkeypatch.setattr(sections, "WALLS_MAX", 4)  # the limit, made small enough to reach
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    spec = validate_spec({"polylines": [{"points": square[:2]}, {"points": square[2:]}]})
    assert len(spec["walls"]) == 2  # 4 polyline points in all: exactly the limit, accepted
    with pytest.raises(WorldSpecError) as e:
        validate_spec({"polylines": [{"points": square[:2]}, {"points": square[:3]}]})
    assert str(e.value) == ("<spec>: polylines[1].points: more than 4 walls and polyline "
                            "points in all")
    # the plain walls count too: 3 walls and a 2-point polyline are 5
    walls = [{"a": [0, k], "b": [1, k]} for k in range(3)]
    validate_spec({"walls": walls[:2], "polylines": [{"points": square[:2]}]})
    with pytest.raises(WorldSpecError) as e:
        validate_spec({"walls": walls, "polylines": [{"points": square[:2]}]})
    assert str(e.value) == ("<spec>: polylines[0].points: more than 4 walls and polyline "
                            "points in all")


def test_doors_and_posters_take_their_default_colours():
    spec = validate_spec({"doors": [{"a": [0, 0], "b": [1, 0]}],
                          "posters": [{"a": [0, 1], "b": [1, 1]}]})
    # the door brown is the colour the Martin door detector looks for
    # (repro/sensors/detectors_martin.py, repro/experiments/martin/map.py DOOR_COLOR)
    assert spec["doors"][0]["color"] == [150, 75, 30]
    assert spec["posters"][0]["color"] == [40, 90, 160]


def test_a_numpy_integer_out_of_range_is_refused_like_the_same_python_int():
    import numpy as np

    for big in (2 ** 60, 2 ** 53 + 1):
        msgs = []
        for value in (big, np.int64(big)):
            with pytest.raises(WorldSpecError) as e:
                validate_spec({"walls": [{"a": [0, 0], "b": [1, 0], "height": value}]})
            msgs.append(str(e.value))
        assert msgs[1] == msgs[0] == f"<spec>: walls[0].height: must be in [0, 100], got {big}"


def test_a_spec_without_a_name_is_named_after_its_file():
    assert validate_spec({}, "data/worlds/corridor.json")["name"] == "corridor"
    assert validate_spec({"name": "x"}, "data/worlds/corridor.json")["name"] == "x"
