"""Warnings for valid but suspicious worlds (repro.world.lint)."""

import numpy as np
import pytest

from repro.world.lint import escapes, first_crossing, suspicious
from repro.world.spec import load_spec, validate_spec

BOX = [[0, 0], [10, 0], [10, 4], [0, 4]]


def _warn(raw):
    return suspicious(validate_spec(raw))


def _fields(raw):
    return [f for f, _ in _warn(raw)]


def test_shipped_worlds_have_no_warnings(worlds_dir):
    for f in sorted(worlds_dir.glob("*.json")):
        assert suspicious(load_spec(f)) == [], f.name


def test_no_walls():
    assert _fields({}) == ["walls"]
    assert _fields({"polylines": [{"points": BOX, "closed": True}]}) == []


def test_robot_start_outside_every_room():
    room = {"polylines": [{"points": BOX, "closed": True}]}
    assert _fields(dict(room, meta={"robot_start": [2, 2, 0.3]})) == []
    w = _warn(dict(room, meta={"robot_start": [12, 2, 0.0]}))
    assert w == [("meta.robot_start",
                  "the robot start (12, 2) is outside every room (a ray from it meets no wall "
                  "or door)")]
    assert _fields(dict(room, meta={"robot_start": "home"})) == ["meta.robot_start"]
    assert _fields(dict(room, meta={"start_pose": [-1, 2, 0.0]})) == ["meta.start_pose"]


def test_a_gap_in_the_walls_is_no_room():
    open_box = {"polylines": [{"points": BOX}]}  # not closed: the west side is open
    assert _fields(dict(open_box, meta={"robot_start": [5, 2]})) == ["meta.robot_start"]
    door = {"polylines": [{"points": BOX}], "doors": [{"a": [0, 4], "b": [0, 0], "open": True}]}
    assert _fields(dict(door, meta={"robot_start": [5, 2]})) == []  # a door bounds a room


def test_goal_behind_a_wall_or_closed_door_is_unreachable():
    base = {"polylines": [{"points": BOX, "closed": True}],
            "walls": [{"a": [5, 0], "b": [5, 3], "name": "partition"}]}
    around = dict(base, people=[{"name": "p", "start": [1, 1], "goals": [[9, 1]]}])
    w = _warn(around)
    assert [f for f, _ in w] == ["people[0].goals[0]"]  # one goal: walk there and stay
    assert "crosses wall 'partition'" in w[0][1]
    over = dict(base, people=[{"name": "p", "start": [1, 3.5], "goals": [[9, 3.5]]}])
    assert _fields(over) == []
    standing = dict(base, people=[{"name": "p", "start": [1, 1], "goals": [[9, 1]],
                                   "standing": True}])
    assert _fields(standing) == []
    door = {"polylines": [{"points": BOX, "closed": True}],
            "doors": [{"name": "d", "a": [5, 0], "b": [5, 4], "open": False}],
            "people": [{"name": "p", "start": [1, 1], "goals": [[9, 1]]}]}
    assert "crosses door 'd'" in _warn(door)[0][1]
    door["doors"][0]["open"] = True
    assert _fields(door) == []


def test_goal_loop_includes_the_way_back():
    raw = {"polylines": [{"points": BOX, "closed": True}],
           "walls": [{"a": [5, 2.5], "b": [5, 4], "name": "half"}],
           # start -> 0 -> 1 -> 2 pass the half wall; the way back 2 -> 0 crosses it
           "people": [{"name": "p", "start": [1, 3.5], "goals": [[1, 1], [9, 1], [6, 3.5]]}]}
    w = _warn(raw)
    assert [f for f, _ in w] == ["people[0].goals[0]"]
    assert "(6, 3.5) -> (1, 1) crosses wall 'half'" in w[0][1]


def test_goal_outside_or_inside_an_object():
    raw = {"polylines": [{"points": BOX, "closed": True}],
           "objects": [{"name": "pillar", "shape": "circle", "center": [5, 2], "radius": 0.5},
                       {"name": "desk", "center": [8, 2], "size": [1, 2], "angle": 0.5}],
           "people": [{"name": "p", "start": [1, 1], "goals": [[5.1, 2.1], [8, 2.5], [20, 2]]},
                      {"name": "q", "start": [4.9, 1.9], "standing": True}]}
    w = _warn(raw)
    assert ("people[1].start", "the start (4.9, 1.9) is inside object 'pillar'") in w
    assert ("people[0].goals[0]", "the goal (5.1, 2.1) is inside object 'pillar'") in w
    assert ("people[0].goals[1]", "the goal (8, 2.5) is inside object 'desk'") in w
    assert any(f == "people[0].goals[2]" and "outside every room" in m for f, m in w)


def test_poster_off_the_walls():
    room = {"polylines": [{"points": BOX, "closed": True}]}
    on = dict(room, posters=[{"a": [1, 3.99], "b": [2, 3.99]}])
    off = dict(room, posters=[{"a": [1, 2], "b": [2, 2]}])
    assert _fields(on) == []
    assert _fields(off) == ["posters[0]"]


def test_escapes_and_crossing_against_a_literal_check():
    rng = np.random.default_rng(3)
    a = rng.uniform(-5, 5, (30, 2))
    b = a + rng.uniform(-2, 2, (30, 2))
    for _ in range(20):
        p, q = rng.uniform(-6, 6, 2), rng.uniform(-6, 6, 2)
        # literal: walk p -> q in 2000 small steps and look for a sign change of the side
        hits = []
        for k in range(len(a)):
            e = b[k] - a[k]
            r = np.linspace(p, q, 2001) - a[k]
            side = e[0] * r[:, 1] - e[1] * r[:, 0]
            cross = np.flatnonzero(np.sign(side[:-1]) != np.sign(side[1:]))
            for c in cross:
                x = p + (q - p) * (c + 0.5) / 2000
                s = np.dot(x - a[k], e) / np.dot(e, e)
                if -1e-3 <= s <= 1 + 1e-3:
                    hits.append((c, k))
        k = first_crossing(p, q, a, b)
        assert (k >= 0) == bool(hits)
        if hits:
            assert k == min(hits)[1]
    assert escapes(np.array([[0.0, 0.0]]), np.zeros((0, 2)), np.zeros((0, 2)))[0]


@pytest.mark.parametrize("n", [1, 7])
def test_escapes_in_chunks_matches_one_by_one(n):
    rng = np.random.default_rng(n)
    a = rng.uniform(-5, 5, (50, 2))
    b = a + rng.uniform(-3, 3, (50, 2))
    pts = rng.uniform(-6, 6, (25, 2))
    together = escapes(pts, a, b)
    alone = np.array([escapes(p[None], a, b)[0] for p in pts])
    assert np.array_equal(together, alone)
