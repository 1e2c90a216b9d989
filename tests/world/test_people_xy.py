"""World.people_xy: the people's body positions read in one pymunk.batch call, the
same doubles as one ``body.position`` each, whatever else the space holds."""

import numpy as np
import pymunk
import pytest

from repro.benchmarks.crowd import crowd_world
from repro.world import load_world


def _one_by_one(world):
    return np.array([tuple(p.body.position) for p in world.people], float).reshape(-1, 2)


def test_batch_read_equals_one_read_per_body_through_changes_of_the_space():
    w = crowd_world(12, seed=5)
    w.step(3)
    assert np.array_equal(w.people_xy(), _one_by_one(w))
    # another dynamic body (a robot) and a kinematic one join the space: the rows move
    robot = pymunk.Body(mass=80.0, moment=float("inf"))
    robot.position = (3.25, 4.5)
    kin = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    w.space.add(robot, pymunk.Circle(robot, 0.4), kin)
    w.step(2)
    assert np.array_equal(w.people_xy(), _one_by_one(w))
    # people added and removed, and a body moved by hand
    w.add_person((2.0, 2.0), [(3.0, 3.0)], name="late")
    w.remove_person(w.people[0].name)
    w.people[3].body.position = (1.0 / 3.0, 7.0 / 9.0)
    got = w.people_xy()
    assert np.array_equal(got, _one_by_one(w)) and got.shape == (12, 2)
    w.space.remove(robot, *robot.shapes)
    w.step(1)
    assert np.array_equal(w.people_xy(), _one_by_one(w))


def test_a_copy_that_later_reads_do_not_overwrite():
    w = crowd_world(6, seed=1)
    first = w.people_xy()
    kept = first.copy()
    w.step(5)
    w.people_xy()
    assert np.array_equal(first, kept) and not np.array_equal(first, w.people_xy())


def test_before_the_space_is_built_and_without_people(worlds_dir):
    w = load_world(worlds_dir / "station.json", seed=2)
    assert w._pending is not None  # additions still queued: read one by one
    assert np.array_equal(w.people_xy(), _one_by_one(w))
    w.step(1)
    assert w._pending is None and np.array_equal(w.people_xy(), _one_by_one(w))
    empty = crowd_world(1, seed=0)
    empty.remove_person(empty.people[0].name)
    assert empty.people_xy().shape == (0, 2)


def test_a_person_whose_body_left_the_space_is_read_alone():
    w = crowd_world(5, seed=3)
    w.step(1)
    gone = w.people[2]
    w.space.remove(gone.body, gone.shape)  # behind the world's back
    assert np.array_equal(w.people_xy(), _one_by_one(w))


def test_circles_and_steering_read_the_same_positions_as_before(worlds_dir):
    """circles() and World.step with the batch read against the same world read body by
    body (people_xy replaced by the one-by-one read): the same bits after 60 steps."""
    a = load_world(worlds_dir / "kluge_station.json", seed=4)
    b = load_world(worlds_dir / "kluge_station.json", seed=4)
    b.people_xy = lambda: _one_by_one(b)
    for _ in range(60):
        a.step(1)
        b.step(1)
    assert np.array_equal(a.circles().center, b.circles().center)
    assert np.array_equal(_one_by_one(a), _one_by_one(b))
    assert [p.goal_index for p in a.people] == [p.goal_index for p in b.people]


def test_positions_of_the_wrong_shape_are_refused():
    from repro.world.crowd import crowd_velocities
    w = crowd_world(3, seed=0)
    with pytest.raises(ValueError, match=r"positions: \(3, 2\) expected"):
        crowd_velocities(w.people, w.segments(), w.rng, w.dt, positions=np.zeros((2, 2)))
