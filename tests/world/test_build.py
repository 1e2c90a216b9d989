"""World building and stepping: doors, objects, crowd, determinism."""

import numpy as np
import pytest

from repro.world import build_world, load_world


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
