"""The world-loading benchmark's generated worlds are what their names say."""

import json

from repro.benchmarks.world import check, corridor_spec, rooms_spec
from repro.world.spec import validate_spec


def test_generated_worlds_have_the_stated_walls():
    rooms = validate_spec(rooms_spec(400))
    assert len(rooms["walls"]) == 400
    corridor = validate_spec(corridor_spec(300))
    ys = {w["a"][1] for w in corridor["walls"]} | {w["b"][1] for w in corridor["walls"]}
    assert len(corridor["walls"]) == 300 and ys == {0.0}


def test_check_defers_the_pymunk_space_unless_asked():
    data = json.dumps(rooms_spec(40)).encode()
    assert len(check(data)._space.shapes) == 0
    assert len(check(data, fill_space=True)._space.shapes) == 40
