"""Pins of the world linter (repro.world.lint) on hand-worked cases: the ray directions of
the enclosure test, the strict and inclusive ends of every intersection test, the object
and poster geometry, and the warnings of :func:`suspicious` word for word."""

import math
import warnings

import numpy as np
import pytest

from repro.world.lint import (
    N_RAYS,
    _inside_object,
    _segment_distance,
    escapes,
    first_crossing,
    suspicious,
)
from repro.world.spec import validate_spec

BOX = [[0, 0], [10, 0], [10, 4], [0, 4]]
ROOM = {"polylines": [{"points": BOX, "closed": True}]}
#: the enclosure test's ray directions, written out: (k + 1/2) 2 pi / 16 + 0.1234
ANGLES = [(k + 0.5) * 2 * math.pi / N_RAYS + 0.1234 for k in range(N_RAYS)]


def _warn(raw):
    return suspicious(validate_spec(raw))


def _ring(gap_at: float, half_width: float = 0.03, radius: float = 1.0, n: int = 720):
    """Short segments on a circle around the origin, leaving out the arc within
    ``half_width`` of the angle ``gap_at``."""
    th = np.linspace(0.0, 2 * math.pi, n + 1)
    keep = [k for k in range(n)
            if abs(math.remainder(0.5 * (th[k] + th[k + 1]) - gap_at, 2 * math.pi))
            > half_width]
    pts = radius * np.column_stack([np.cos(th), np.sin(th)])
    return pts[keep], pts[[k + 1 for k in keep]]


@pytest.mark.parametrize("k", [0, 5, 15])
def test_a_point_escapes_through_a_gap_on_one_of_its_rays(k):
    a, b = _ring(ANGLES[k])
    out = escapes([[0.0, 0.0]], a, b)
    assert out.dtype == bool and out.tolist() == [True]


@pytest.mark.parametrize("gap_at", [0.0, ANGLES[3] + math.pi / N_RAYS, ANGLES[0] - 0.1234])
def test_a_gap_between_the_rays_encloses_the_point(gap_at):
    a, b = _ring(gap_at)
    out = escapes([[0.0, 0.0]], a, b)
    assert out.dtype == bool and out.tolist() == [False]


def test_escapes_without_segments_is_a_boolean_true_per_point():
    out = escapes([[0, 0], [3, 4]], np.zeros((0, 2)), np.zeros((0, 2)))
    assert out.dtype == bool and out.tolist() == [True, True]


def test_a_point_on_a_wall_of_a_closed_box_is_not_enclosed_by_it():
    """t > 0: the wall the point stands on does not stop the rays leaving through it."""
    a = np.array(BOX, float)
    b = np.roll(a, -1, axis=0)
    assert escapes([[5.0, 0.0]], a, b).tolist() == [True]
    assert escapes([[5.0, 2.0]], a, b).tolist() == [False]


def test_a_ray_through_a_segment_end_is_stopped():
    """u >= 0 and u <= 1: a ray meeting a segment exactly at its end a (or b) is stopped.
    The segments are chosen so that the end lies on ray k in floating point too."""
    for k, end in ((4, "a"), (1, "b")):
        a, b = _ring(ANGLES[k])
        d = np.array([math.cos(ANGLES[k]), math.sin(ANGLES[k])])
        tip = 2 * d
        if end == "a":
            seg = (tip, tip + 0.5 * np.array([-d[1], d[0]]))
        else:
            seg = (tip + np.array([0.5, 0.0]), tip)
        a, b = np.vstack([a, seg[0]]), np.vstack([b, seg[1]])
        assert escapes([[0.0, 0.0]], a, b).tolist() == [False], end
        assert escapes([[0.0, 0.0]], a[:-1], b[:-1]).tolist() == [True], end


def test_a_ray_past_a_segment_end_escapes():
    """u <= 1: the segment's extension (up to twice its length) does not stop a ray."""
    a, b = _ring(ANGLES[2])
    d = np.array([math.cos(ANGLES[2]), math.sin(ANGLES[2])])
    n = np.array([-d[1], d[0]])
    # a segment beside ray 2 whose extension by 1.6 times its length would cross it
    a = np.vstack([a, 2 * d + 0.5 * n])
    b = np.vstack([b, 2 * d + 0.2 * n])
    assert escapes([[0.0, 0.0]], a, b).tolist() == [True]


def test_parallel_and_collinear_segments_raise_no_floating_point_warning():
    """A segment along ray 0 (e = 2 d exactly, so cross(d, e) = 0): from the origin 0 / 0,
    from a point beside the ray x / 0; both are skipped without a warning."""
    d = np.array([math.cos(ANGLES[0]), math.sin(ANGLES[0])])
    a, b = (2 * d)[None], (4 * d)[None]
    e = b[0] - a[0]
    assert d[0] * e[1] - d[1] * e[0] == 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert escapes([[0.0, 0.0], [0.0, 0.5]], a, b).tolist() == [True, True]
        # a walk along a wall (0 / 0) and beside one (x / 0)
        walls_a, walls_b = np.array([[1.0, 0.0], [1.0, 1.0]]), np.array([[3.0, 0.0], [3.0, 1.0]])
        assert first_crossing([0, 0], [4, 0], walls_a, walls_b) == -1
        assert first_crossing([0, 0], [4, 0], walls_a[1:], walls_b[1:]) == -1


def test_first_crossing_of_one_segment_and_of_none():
    a, b = np.array([[5.0, -1.0]]), np.array([[5.0, 1.0]])
    assert first_crossing([0, 0], [10, 0], a, b) == 0
    assert first_crossing([0, 0], [4, 0], a, b) == -1
    assert first_crossing([0, 0], [10, 0], np.zeros((0, 2)), np.zeros((0, 2))) == -1


def test_first_crossing_of_a_short_walk_over_a_short_segment():
    """|cross(d, e)| = 0.1 here: only an exactly parallel pair is skipped."""
    a, b = np.array([[0.25, -0.1]]), np.array([[0.25, 0.1]])
    assert first_crossing([0, 0], [0.5, 0], a, b) == 0


def test_first_crossing_ends_of_the_walk():
    a, b = np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]])
    assert first_crossing([5, 0], [5, 1], a, b) == -1  # starts on the wall: t = 0 not counted
    assert first_crossing([5, 1], [5, 0], a, b) == 0  # ends on the wall: t = 1 counted


def test_first_crossing_through_a_segment_end():
    assert first_crossing([0, -1], [0, 1], np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])) == 0
    assert first_crossing([0, -1], [0, 1], np.array([[-1.0, 0.0]]), np.array([[0.0, 0.0]])) == 0


def test_inside_a_circle_is_strict():
    o = {"shape": "circle", "center": [1, 2], "radius": 1.0}
    assert _inside_object([1.5, 2.0], o)
    assert not _inside_object([2.0, 2.0], o)  # on the rim
    assert not _inside_object([1.0, 3.0], o)


def test_inside_a_box_is_strict_on_both_axes():
    o = {"shape": "box", "center": [1.0, 2.0], "size": [4.0, 1.0], "angle": 0.0}
    assert _inside_object([2.9, 2.4], o)
    assert not _inside_object([3.0, 2.0], o)  # on the east face
    assert not _inside_object([1.0, 2.5], o)  # on the north face
    assert not _inside_object([1.0, 3.5], o)
    assert not _inside_object([3.5, 2.0], o)


def test_inside_a_rotated_box_against_the_box_frame_by_complex_numbers():
    rng = np.random.default_rng(0)
    for angle in (0.5, 2.0, -1.1):
        o = {"shape": "box", "center": [1.0, -2.0], "size": [3.0, 1.2], "angle": angle}
        for pt in rng.uniform(-3.5, 3.5, (400, 2)) + [1.0, -2.0]:
            z = complex(pt[0] - 1.0, pt[1] + 2.0) * complex(math.cos(-angle), math.sin(-angle))
            want = abs(z.real) < 1.5 and abs(z.imag) < 0.6
            assert _inside_object(pt, o) == want, (angle, pt)


def test_segment_distance_against_the_nearest_of_many_points_on_the_segment():
    rng = np.random.default_rng(1)
    a = rng.uniform(-1, 1, (50, 2))
    b = a + rng.uniform(-0.6, 0.6, (50, 2))  # short segments: |e|^2 < 1
    s = np.linspace(0.0, 1.0, 20001)
    for p in rng.uniform(-2, 2, (10, 2)):
        got = _segment_distance(p, a, b)
        want = [np.hypot(*(a[k] + s[:, None] * (b[k] - a[k]) - p).T).min() for k in range(50)]
        np.testing.assert_allclose(got, want, atol=1e-4)
    # beyond either end the distance is to that end
    a1, b1 = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])
    assert _segment_distance(np.array([3.0, 0.0]), a1, b1)[0] == 2.0
    assert _segment_distance(np.array([-2.0, 0.0]), a1, b1)[0] == 2.0


def test_messages_word_for_word():
    assert _warn({}) == [("walls", "no walls: nothing bounds the world, people and rays "
                                   "leave it")]
    assert _warn(dict(ROOM, meta={"robot_start": "home"})) == [
        ("meta.robot_start", "not a pose [x, y] or [x, y, theta]")]
    w = _warn(dict(ROOM, people=[{"start": [12, 2], "goals": [[-1, 2]]}]))
    assert w[:2] == [
        ("people[0].start", "the start (12, 2) is outside every room (a ray from it meets no "
                            "wall or door)"),
        ("people[0].goals[0]", "the goal (-1, 2) is outside every room (a ray from it meets "
                               "no wall or door)")]
    assert _warn({"posters": [{"a": [1, 2], "b": [2, 2]}, {"a": [3, 2], "b": [4, 2]}]}) == [
        ("walls", "no walls: nothing bounds the world, people and rays leave it"),
        ("posters[0]", "not on a wall (there are no walls or doors)"),
        ("posters[1]", "not on a wall (there are no walls or doors)")]
    assert _warn(dict(ROOM, posters=[{"a": [2, 2], "b": [3, 2]}])) == [
        ("posters[0]", "not on a wall: an end is 2.00 m from every wall and door (posters "
                       "are drawn on walls)")]


def test_a_poster_end_exactly_the_gap_from_a_wall_is_on_it():
    assert _warn(dict(ROOM, posters=[{"a": [1, 0.1], "b": [2, 0.1]}])) == []


@pytest.mark.parametrize("start", [[2, 2, 0, 0], ["a", 2], [True, 2], [2, float("nan")],
                                   [2, float("inf"), 0]])
def test_a_robot_start_that_is_no_pose(start):
    spec = validate_spec(ROOM)  # the validator refuses non-finite numbers; the linter too
    spec["meta"] = {"robot_start": start}
    assert suspicious(spec) == [("meta.robot_start", "not a pose [x, y] or [x, y, theta]")]


def test_without_walls_only_the_walls_are_reported_not_every_point():
    assert [f for f, _ in _warn({"meta": {"robot_start": [2, 2]},
                                 "people": [{"start": [1, 1], "goals": [[3, 3]]}]})] == ["walls"]


def test_the_goals_of_a_person_do_not_replace_the_robot_start():
    w = _warn(dict(ROOM, meta={"robot_start": [12, 2]},
                   people=[{"start": [2, 2], "goals": [[3, 3]]}]))
    assert [f for f, _ in w] == ["meta.robot_start"]


def test_a_standing_person_does_not_stop_the_checks_of_the_people_after_it():
    raw = dict(ROOM, objects=[{"name": "pillar", "shape": "circle", "center": [5, 2],
                               "radius": 0.5}],
               people=[{"start": [1, 1], "standing": True},
                       {"start": [2, 2], "goals": [[5.1, 2.1]]}])
    assert _warn(raw) == [("people[1].goals[0]",
                           "the goal (5.1, 2.1) is inside object 'pillar'")]


def test_every_leg_of_a_loop_of_two_goals_is_walked():
    """start -> g0, g0 -> g1 and back g1 -> g0; a partition between the goals blocks the
    last two legs."""
    raw = dict(ROOM, walls=[{"a": [5, 0], "b": [5, 3], "name": "partition"}],
               people=[{"start": [2, 1], "goals": [[3, 1], [8, 1]]}])
    assert _warn(raw) == [
        ("people[0].goals[1]", "unreachable: the straight walk (3, 1) -> (8, 1) crosses wall "
                               "'partition' (people steer straight at their goals)"),
        ("people[0].goals[0]", "unreachable: the straight walk (8, 1) -> (3, 1) crosses wall "
                               "'partition' (people steer straight at their goals)")]
