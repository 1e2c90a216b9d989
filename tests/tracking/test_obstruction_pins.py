"""Obstruction detection (Kluge 2002, section 4.1) pinned to its definitions: the supervised
rectangle in the robot frame, the three counters with the forgetting window, the inclusive
thresholds and the escalating responses."""

import math

import numpy as np
import pytest

from repro.tracking.obstruction import RESPONSES, ObstructionMonitor, ObstructionParams


def test_supervised_area_is_the_rectangle_ahead_in_the_robot_frame():
    mon = ObstructionMonitor(ObstructionParams(area_length=1.5, area_width=1.2))
    # robot frame (forward f, left l); boundaries are inclusive (exact with theta = 0)
    pts = {(0.0, 0.0): True, (1.5, 0.0): True, (1.51, 0.0): False, (-0.01, 0.0): False,
           (0.75, 0.5): True, (0.75, -0.5): True, (0.7, 0.61): False, (0.7, -0.61): False}
    inside = list(pts.values())
    world = np.array([[2.0 + f, 1.0 + l] for f, l in pts])
    np.testing.assert_array_equal(mon.in_area((2.0, 1.0, 0.0), world), inside)
    # facing +y: (forward f, left l) -> world (x - l, y + f)
    world = np.array([[2.0 - l, 1.0 + f] for f, l in pts])
    got = mon.in_area((2.0, 1.0, math.pi / 2), world)
    np.testing.assert_array_equal(got[[0, 2, 3, 4, 5, 6, 7]], np.array(inside)[[0, 2, 3, 4, 5, 6,
                                                                                7]])


def _run(mon, times, blocking, oid=7):
    """Feed one object that is inside and still (blocking) or far away, at the given times."""
    out = []
    for t, b in zip(times, blocking, strict=True):
        pos = [[0.5, 0.0]] if b else [[5.0, 0.0]]
        out += mon.update(t, (0.0, 0.0, 0.0), (1.0, 0.0), [oid], pos, [[0.0, 0.0]])
    return out


def test_counters_entries_current_and_overall():
    p = ObstructionParams(max_entries=10, max_current=100.0, max_overall=100.0, window=30.0)
    mon = ObstructionMonitor(p)
    _run(mon, [0.0, 1.0, 2.0, 3.0, 5.0], [True, True, False, True, True])
    n, cur, tot = mon.counters(7, 5.0)
    assert n == 2  # two entrances (t = 0 and t = 3)
    assert cur == pytest.approx(2.0)  # blocking since t = 3
    assert tot == pytest.approx(2.0 + 2.0)  # [0, 2] closed, [3, 5] open
    assert mon.counters(99, 5.0) == (0, 0.0, 0.0)
    # the window forgets: at t = 33 the entrance at 0 and most of [0, 2] are older than 30 s
    n, cur, tot = mon.counters(7, 33.0)
    assert n == 1 and cur == pytest.approx(30.0) and tot == pytest.approx(30.0)
    # an entrance exactly at the window's edge still counts
    assert mon.counters(7, 30.0)[0] == 2


@pytest.mark.parametrize("which,params,times,blocking,t_event", [
    ("entries", dict(max_entries=2), [0, 1, 2, 3], [True, False, True, True], 2),
    ("current", dict(max_current=2.0), [0, 1, 2, 3], [True, True, True, True], 2),
    ("overall", dict(max_overall=2.0, max_current=100.0), [0, 1, 2, 3, 4],
     [True, True, False, True, True], 2),
])
def test_thresholds_are_inclusive_and_name_the_counter(which, params, times, blocking,
                                                       t_event):
    mon = ObstructionMonitor(ObstructionParams(**params))
    ev = _run(mon, times, blocking)
    assert ev and ev[0].counter == which and ev[0].t == t_event
    assert ev[0].level == 1 and ev[0].response == "inform" and ev[0].object_id == 7


def test_responses_escalate_and_moving_objects_do_not_block():
    mon = ObstructionMonitor(ObstructionParams(max_current=1.0))
    ev = _run(mon, [float(t) for t in range(8)], [True] * 8)
    assert [e.response for e in ev] == list(RESPONSES) + ["give_up"] * (len(ev) - 3)
    assert [e.level for e in ev] == list(range(1, len(ev) + 1))
    fast = ObstructionMonitor(ObstructionParams(max_current=1.0, v_pass=0.3))
    for t in range(5):  # inside, but passing at 0.3 m/s along the desired direction
        assert fast.update(float(t), (0, 0, 0), (1.0, 0.0), [1], [[0.5, 0.0]], [[0.3, 0.0]]) \
            == []
    assert fast.state == {}  # nothing kept for objects that never blocked
    slow = ObstructionMonitor(ObstructionParams(max_current=1.0, v_pass=0.3))
    ev = []
    for t in range(3):  # a zero desired direction means the heading (+x here)
        ev += slow.update(float(t), (0, 0, 0), (0.0, 0.0), [1], [[0.5, 0.0]], [[0.29, 0.0]])
    assert ev and ev[0].counter == "current"


def test_events_sorted_by_object():
    mon = ObstructionMonitor(ObstructionParams(max_current=1.0))
    ev = []
    for t in range(3):
        ev += mon.update(float(t), (0, 0, 0), (1, 0), [9, 2], [[0.5, 0.1], [0.6, -0.1]],
                         np.zeros((2, 2)))
    assert [e.object_id for e in ev] == [2, 9, 2, 9]  # sorted within each cycle
    assert mon.events == ev
