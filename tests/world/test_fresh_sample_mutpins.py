"""Pins for survivors of a fresh mutation sample of repro/world (seed 0 over the population
after 45dfeb3): each fails on the mutant it names and passes on the code."""

from __future__ import annotations

import pytest

from repro.world import build_world
from repro.world.spec import WorldSpecError, validate_spec

WALL = {"a": [0, 0], "b": [4, 0], "name": "w0"}


def _refused(raw, msg):
    with pytest.raises(WorldSpecError) as e:
        build_world(raw)
    assert str(e.value) == msg


def test_a_colour_channel_of_256_is_refused_and_255_accepted():
    """Checker.color's fast path ends at 255 (spec.checks Checker.color_18)."""
    _refused({"walls": [dict(WALL, color=[256, 0, 0])]},
             "<spec>: walls[0].color[0]: colour channel must be a whole number in 0..255, got "
             "number 256")
    assert validate_spec({"walls": [dict(WALL, color=[255, 0, 0])]})["walls"][0]["color"] == \
        [255, 0, 0]


def test_negative_coordinates_are_points_like_any_other():
    """A wall from (-3, -2.5) to (4, -10000) is valid and kept exactly."""
    spec = validate_spec({"walls": [{"a": [-3, -2.5], "b": [4.0, -1e4]}]})
    assert spec["walls"][0]["a"] == [-3.0, -2.5] and spec["walls"][0]["b"] == [4.0, -1e4]


def test_an_object_without_a_colour_is_brown():
    """The default object colour (spec.sections objects_161)."""
    spec = validate_spec({"objects": [{"shape": "circle", "center": [1, 1], "radius": 0.3,
                                       "name": "o"}]})
    assert spec["objects"][0]["color"] == [90, 60, 40]


def test_an_object_of_kind_poster_is_refused_word_for_word():
    """The message names "an object" (spec.sections objects_181, _196)."""
    _refused({"objects": [{"shape": "circle", "center": [1, 1], "radius": 0.3, "name": "o",
                           "kind": "poster"}]},
             '<spec>: objects[0].kind: an object cannot be kind "poster": posters are drawn on '
             "walls and do not collide, so list it under posters")


def test_map_points_on_a_polyline_name_the_polyline_and_one_of_its_pieces():
    """The hint shows the name asked for (spec.sections map_points_129)."""
    raw = {"polylines": [{"points": [[0, 1], [1, 1], [1, 2]], "name": "r"}],
           "map_points": [{"wall": "r", "count": 3}]}
    with pytest.raises(WorldSpecError) as e:
        build_world(raw)
    assert '("r" is polylines[0]: name one of its pieces, e.g. "r.0")' in str(e.value)
