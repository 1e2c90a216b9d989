"""World details pinned where mutation testing found them loose: removing a person takes
its shape out of the physics space; the attributes a spec builds (names, colours, lights,
a person's height, map points after a points entry); add_person's defaults, body and
inclusive bounds, and its refusals word for word; dump_spec's text and its refusal of NaN."""

from __future__ import annotations

import numpy as np
import pytest

from repro.world import build_world
from repro.world.spec import dump_spec
from repro.world.spec.checks import COORD_MAX, HEIGHT_MAX, RADIUS_MAX, SPEED_MAX


def test_removing_a_person_takes_its_shape_out_of_the_space():
    w = build_world({})
    w.add_person([1, 2], name="a")
    w.add_person([3, 4], name="b")
    gone = w.person("a").shape
    kept = w.person("b").shape
    assert gone in w.space.shapes
    w.remove_person("a")
    assert list(w.space.shapes) == [kept]
    w.step()  # a stepped space holds no shape without its body
    assert list(w.space.shapes) == [kept] and len(w.space.bodies) == 1


# ------------------------------------------------------------------ what a spec builds
SPEC = {"name": "room", "ceiling_height": 3.0, "light_radius": 0.3,
        "floor_color": [1, 2, 3], "ceiling_color": [250, 251, 252], "lights": [[1, 2], [3, 4]],
        "walls": [{"name": "w0", "a": [0, 0], "b": [4, 0], "height": 2.5}],
        "people": [{"name": "p", "start": [1, 1], "height": 1.5}],
        "map_points": [{"points": [[0.5, 0.0, 1.0]]}, {"wall": "w0", "count": 3, "z": [0.5, 1.0]}]}


def test_a_spec_builds_its_attributes():
    w = build_world(SPEC)
    assert w.name == "room" and w.ceiling_height == 3.0 and w.light_radius == 0.3
    assert w.floor_color.dtype == np.uint8 and w.floor_color.tolist() == [1, 2, 3]
    assert w.ceiling_color.dtype == np.uint8 and w.ceiling_color.tolist() == [250, 251, 252]
    assert w.lights.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert w.time == 0.0 and type(w.time) is float
    assert w.person("p").height == 1.5  # a spec person's height is kept
    w.step()
    assert w.time == pytest.approx(w.dt)


def test_map_points_of_every_entry_after_a_points_entry():
    w = build_world(SPEC)
    assert w.map_points.shape == (4, 3)
    assert w.map_points[0].tolist() == [0.5, 0.0, 1.0]
    rest = w.map_points[1:]
    assert np.all(rest[:, 1] == 0.0) and np.all((rest[:, 0] > 0.0) & (rest[:, 0] < 4.0))
    assert np.all((rest[:, 2] >= 0.5) & (rest[:, 2] <= 1.0))


# ----------------------------------------------------------------------- add_person
def test_add_person_defaults_and_body():
    w = build_world({})
    p = w.add_person([1, 2], goals=[[3, 4]])
    assert (p.radius, p.speed, p.height, p.standing) == (0.25, 1.2, 1.75, False)
    assert p.shape.radius == 0.25
    assert p.body.mass == 70.0 and p.body.moment == float("inf")
    assert p.shape.friction == 0.0 and p.shape.elasticity == 0.0  # no sliding, no bouncing
    assert p.goals[0].dtype == float and p.goals[0].tolist() == [3.0, 4.0]


def test_add_person_bounds_are_inclusive():
    w = build_world({})
    w.add_person([COORD_MAX, -COORD_MAX], radius=RADIUS_MAX, speed=SPEED_MAX,
                 height=HEIGHT_MAX, name="edge")
    w.add_person([0, 0], speed=0, name="still")  # a speed of 0 is allowed, a size of 0 not


@pytest.mark.parametrize("kw, msg", [
    ({"start": [None, 1]}, "add_person: start: expected (x, y), finite, |v| <= 10000 m, got "
                           "[None, 1]"),
    ({"start": [[1, 2], [3]]}, "add_person: start: expected (x, y), finite, |v| <= 10000 m, "
                               "got [[1, 2], [3]]"),
    ({"start": [0, 1e4 + 1]}, "add_person: start: expected (x, y), finite, |v| <= 10000 m, "
                              "got [0, 10001.0]"),
    ({"speed": -1}, "add_person: speed: expected a number in [0, 10], got -1"),
    ({"radius": 0}, "add_person: radius: expected a number in (0, 50], got 0"),
    ({"height": 101}, "add_person: height: expected a number in (0, 100], got 101"),
])
def test_add_person_refusals_word_for_word(kw, msg):
    w = build_world({})
    kw = {"start": [0, 0], **kw}
    with pytest.raises(ValueError) as e:
        w.add_person(kw.pop("start"), **kw)
    assert str(e.value) == msg


# ------------------------------------------------------------------------ dump_spec
def test_dump_spec_text_and_its_refusal_of_nan():
    assert dump_spec({"a": [1, 2], "b": {"c": 1.5}}) == \
        '{\n "a": [\n  1,\n  2\n ],\n "b": {\n  "c": 1.5\n }\n}\n'
    with pytest.raises(ValueError):
        dump_spec({"a": float("nan")})
