"""Pins of the world model on hand-worked cases: the odometry model's defaults and
refusals, the box corners, the bounds, the world's arrays, the crowd law at the exact ends
of its cut-offs (both implementations), and the spec reader's line/column and type names."""

import cmath
import types

import numpy as np
import pytest

from repro.world import build_world, crowd
from repro.world.crowd import _discs, crowd_velocities, crowd_velocities_reference
from repro.world.robot import DiscreteOutcomeModel, OdometryNoise, Robot
from repro.world.spec import WorldSpecError, validate_object
from repro.world.spec.checks import _jtype, describe
from repro.world.spec.reading import _line_col

# ------------------------------------------------------------------------------ robot


def test_discrete_outcome_refusals_word_for_word():
    with pytest.raises(ValueError) as e:
        DiscreteOutcomeModel({})
    assert str(e.value) == "DiscreteOutcomeModel needs at least one outcome"
    with pytest.raises(ValueError) as e:
        DiscreteOutcomeModel({0: -0.5, 1: 1.5})
    assert str(e.value) == "outcome probabilities must be finite and >= 0, got {0: -0.5, 1: 1.5}"
    with pytest.raises(ValueError) as e:
        DiscreteOutcomeModel({0: 0.5, 1: 0.25})
    assert str(e.value) == "outcome probabilities must sum to 1, got 0.75"


def test_an_outcome_of_probability_zero_is_allowed_and_never_drawn():
    m = DiscreteOutcomeModel({3: 0.0, 1: 0.7, 0: 0.3})
    assert m.as_dict() == {0: 0.3, 1: 0.7, 3: 0.0}
    assert m.outcomes.dtype.kind == "i"
    rng = np.random.default_rng(0)
    assert {m.sample(rng) for _ in range(200)} == {0, 1}


def test_as_dict_gives_plain_ints_and_floats_in_outcome_order():
    d = DiscreteOutcomeModel({2: 0.15, 0: 0.15, 1: 0.7}).as_dict()
    assert list(d) == [0, 1, 2] and list(d.values()) == [0.15, 0.7, 0.15]
    assert all(type(k) is int and type(v) is float for k, v in d.items())


def test_an_integer_pose_is_stored_as_floats():
    r = Robot([1, 2, 0])
    assert r.pose.dtype == float and r.pose.tolist() == [1.0, 2.0, 0.0]


def test_without_a_generator_the_random_terms_are_zero():
    """rng=None: n1 = n2 = 0, so only the commanded motion and the slip act."""
    r = Robot([0.0, 0.0, 0.0], OdometryNoise(sigma_d=0.5, sigma_theta=0.5))
    np.testing.assert_allclose(r.move(2.0, 0.0), [2.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(r.move(0.0, 1.0), [2.0, 0.0, 1.0], atol=1e-15)


# ------------------------------------------------------------------------------ build

def test_box_faces_are_the_rotated_corners():
    angle = 0.3
    w = build_world({"objects": [{"name": "b", "shape": "box", "center": [1, 2],
                                  "size": [2, 1], "angle": angle}]})
    seg = w.segments()
    rot = cmath.exp(1j * angle)
    want = [complex(1, 2) + complex(x, y) * rot for x, y in
            ((-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5))]
    got = [complex(*p) for p in seg.a]
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert seg.name == ["b.0", "b.1", "b.2", "b.3"]


def test_bounds():
    w = build_world({"walls": [{"a": [-1, 2], "b": [5, 7]}, {"a": [3, 9], "b": [4, 3]}]})
    assert w.bounds() == (-1.0, 2.0, 5.0, 9.0)
    assert build_world({}).bounds() == (0.0, 0.0, 0.0, 0.0)


def test_build_world_errors_name_the_source():
    with pytest.raises(WorldSpecError) as e:
        build_world({"dt": -1})
    assert str(e.value) == "<spec>: dt: must be > 0, got -1"
    with pytest.raises(WorldSpecError) as e:
        build_world({"dt": -1}, source="my.json")
    assert str(e.value) == "my.json: dt: must be > 0, got -1"


def test_build_world_seed_overrides_the_spec_seed():
    w = build_world({"seed": 3}, seed=11)
    assert w.rng.random() == np.random.default_rng(11).random()
    assert build_world({"seed": 3}).rng.random() == np.random.default_rng(3).random()


def test_a_box_has_four_face_names_only():
    w = build_world({"objects": [{"name": "b", "shape": "box", "center": [1, 1],
                                  "size": [1, 1]}]})
    w.add_object({"name": "b.4", "shape": "circle", "center": [3, 3], "radius": 0.1})
    with pytest.raises(WorldSpecError, match="duplicate name"):
        w.add_object({"name": "b.3", "shape": "circle", "center": [3, 3], "radius": 0.1})


def test_lookup_errors_word_for_word():
    w = build_world({"objects": [{"name": "b", "shape": "box", "center": [1, 1],
                                  "size": [1, 1], "movable": True}]})
    with pytest.raises(KeyError) as e:
        w.person("zz")
    assert e.value.args == ("no person named 'zz'",)
    with pytest.raises(KeyError) as e:
        w.move_object("zz", [1, 1])
    assert e.value.args == ("no object named 'zz'; objects: ['b']",)


def test_move_object_hands_a_non_array_centre_to_the_validator_unchanged():
    w = build_world({"objects": [{"name": "b", "shape": "box", "center": [1, 1],
                                  "size": [1, 1], "movable": True}]})
    with pytest.raises(WorldSpecError) as e:
        w.move_object("b", 5)
    assert str(e.value).startswith("move_object: objects[0].center: ")
    w.move_object("b", (2, 3))
    assert w.objects["b"]["center"] == [2.0, 3.0]
    w.move_object("b", np.array([4.0, 5.0]))
    assert w.objects["b"]["center"] == [4.0, 5.0]


def test_people_positions_and_removal():
    w = build_world({})
    w.add_person([1, 2], name="a")
    w.add_person([3, 4], name="b")
    got = w.people_positions()
    assert list(got) == ["a", "b"] and got["b"].tolist() == [3.0, 4.0]
    w.remove_person("a")
    assert [p.name for p in w.people] == ["b"]
    assert w.people_positions()["b"].tolist() == [3.0, 4.0]
    w.step()  # the removed person's body is out of the space too
    assert len(w.space.bodies) == 1
    with pytest.raises(KeyError):
        w.remove_person("a")


def test_circles_are_float_arrays_also_for_integer_person_arguments():
    w = build_world({})
    w.add_person([1, 2], radius=1, height=2)
    c = w.circles()
    assert c.radius.dtype == float and c.height.dtype == float
    assert c.radius.tolist() == [1.0] and c.height.tolist() == [2.0]


def test_validate_object_messages():
    raw = {"name": "x", "shape": "box", "center": [1, 1], "size": [1, 1]}
    with pytest.raises(WorldSpecError) as e:
        validate_object(raw, taken=["x"])
    assert str(e.value) == ('<object>: objects[0].name: duplicate name "x" (already used by '
                            'another item of the world)')


# ------------------------------------------------------------------------------ crowd

def _walls(*segs):
    a = np.array([s[0] for s in segs], float).reshape(-1, 2)
    b = np.array([s[1] for s in segs], float).reshape(-1, 2)
    return types.SimpleNamespace(a=a, b=b, kind=["wall"] * len(segs))


def _people(*specs):
    w = build_world({})
    for i, (start, goals) in enumerate(specs):
        w.add_person(start, goals, name=f"p{i}")
    return w.people


def _free(people, seed):
    """Speed towards the goal plus the jitter: the velocity with no force acting."""
    jit = np.random.default_rng(seed).normal(0.0, crowd.JITTER, (len(people), 2))
    out = []
    for p, j in zip(people, jit, strict=True):
        to = p.goal - p.position
        out.append(p.speed * to / np.linalg.norm(to) + j)
    return np.array(out)


@pytest.mark.parametrize("fn", [crowd_velocities, crowd_velocities_reference])
def test_people_exactly_at_the_cut_off_do_not_repel(fn):
    people = _people(([0, 0], [[0, 5]]), ([2, 0], [[2, 5]]))
    got = fn(people, _walls(), np.random.default_rng(1), 0.1)
    np.testing.assert_allclose(got, _free(people, 1), rtol=0, atol=1e-12)


@pytest.mark.parametrize("fn", [crowd_velocities, crowd_velocities_reference])
def test_a_wall_exactly_at_the_cut_off_does_not_repel(fn):
    people = _people(([5, 5], [[5, 8]]))
    got = fn(people, _walls(([6, 0], [6, 10])), np.random.default_rng(2), 0.1)
    np.testing.assert_allclose(got, _free(people, 2), rtol=0, atol=1e-12)
    near = fn(_people(([5.01, 5], [[5.01, 8]])), _walls(([6, 0], [6, 10])),
              np.random.default_rng(2), 0.1)
    assert near[0, 0] < got[0, 0] - 0.05  # just inside the cut-off the wall pushes west


@pytest.mark.parametrize("fn", [crowd_velocities, crowd_velocities_reference])
def test_a_disc_exactly_at_the_cut_off_does_not_repel(fn):
    people = _people(([0, 0], [[0, 5]]))
    got = fn(people, _walls(), np.random.default_rng(3), 0.1, discs=([[2.0, 0.0]], [0.3]))
    np.testing.assert_allclose(got, _free(people, 3), rtol=0, atol=1e-12)


@pytest.mark.parametrize("fn", [crowd_velocities, crowd_velocities_reference])
def test_a_goal_exactly_at_the_tolerance_is_not_reached(fn):
    people = _people(([0, 0], [[0.3, 0], [5, 5]]))
    fn(people, _walls(), np.random.default_rng(0), 0.1)
    assert people[0].goal_index == 0
    people = _people(([0, 0], [[0.299, 0], [5, 5]]))
    fn(people, _walls(), np.random.default_rng(0), 0.1)
    assert people[0].goal_index == 1


def test_people_just_inside_the_cut_off_repel_in_both_implementations():
    """2 - 1.5e-9 m apart: inside the strict cut-off; the k-d tree's search radius must not
    be smaller than the cut-off."""
    specs = (([0, 0], [[0, 5]]), ([2 - 1.5e-9, 0], [[2, 5]]))
    fast = crowd_velocities(_people(*specs), _walls(), np.random.default_rng(4), 0.1)
    ref = crowd_velocities_reference(_people(*specs), _walls(), np.random.default_rng(4), 0.1)
    free = _free(_people(*specs), 4)
    np.testing.assert_array_equal(fast, ref)
    assert fast[0, 0] < free[0, 0] - 0.05 and fast[1, 0] > free[1, 0] + 0.05


def test_an_override_does_not_stop_the_people_after_it():
    people = _people(([0, 0], [[0, 5]]), ([10, 0], [[10, 5]]))
    people[0].override = np.array([0.1, 0.0])
    for fn in (crowd_velocities, crowd_velocities_reference):
        got = fn(people, _walls(), np.random.default_rng(5), 0.1)
        assert got[0].tolist() == [0.1, 0.0]
        np.testing.assert_allclose(got[1], _free(people, 5)[1], rtol=0, atol=1e-12)


def test_discs_shapes():
    c, r = _discs(None)
    assert c.shape == (0, 2) and r.shape == (0,)
    c, r = _discs(([1, 2], 0.5))
    assert c.dtype == float and r.dtype == float
    assert c.tolist() == [[1.0, 2.0]] and r.tolist() == [0.5]
    c, r = _discs(([[1, 2], [3, 4]], [1, 2]))  # integer radii become floats too
    assert r.dtype == float and r.tolist() == [1.0, 2.0]
    with pytest.raises(ValueError) as e:
        _discs(([[0, 0], [1, 1]], [0.1]))
    assert str(e.value) == "discs: 2 centres but 1 radii"


# ------------------------------------------------------------------------------ spec

@pytest.mark.parametrize("data", ["ab\ncd\nef", b"ab\ncd\nef"])
def test_line_col_counts_lines_and_columns_from_one(data):
    assert _line_col(data, 0) == "line 1 column 1"
    assert _line_col(data, 1) == "line 1 column 2"
    assert _line_col(data, 3) == "line 2 column 1"
    assert _line_col(data, 7) == "line 3 column 2"


@pytest.mark.parametrize("data", ["\nab\ncd", b"\nab\ncd"])
def test_line_col_after_a_leading_newline(data):
    assert _line_col(data, 0) == "line 1 column 1"
    assert _line_col(data, 2) == "line 2 column 2"
    assert _line_col(data, 5) == "line 3 column 2"


def test_type_names():
    assert _jtype(None) == "null" and _jtype(True) == "boolean" and _jtype({1}) == "set"
    assert describe(None) == "null" and describe(2.5) == "number 2.5"
