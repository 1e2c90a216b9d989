"""T-A1: the three counters, thresholds, forgetting and escalation."""

import numpy as np
import pytest

from repro.tracking.obstruction import ObstructionMonitor, ObstructionParams

POSE = (0.0, 0.0, 0.0)
AHEAD = np.array([[1.0, 0.0]])
ASIDE = np.array([[1.0, 3.0]])
STILL = np.zeros((1, 2))


def run(monitor, seq, dt=1 / 3):
    events = []
    for k, (pos, vel) in enumerate(seq):
        events += monitor.update(k * dt, POSE, [1, 0], [7], pos, vel)
    return events


def test_standing_blocker_detected_by_current_duration_and_escalates():
    m = ObstructionMonitor(ObstructionParams(max_current=4.0, max_overall=100, max_entries=99))
    ev = run(m, [(AHEAD, STILL)] * 40)  # 13.3 s of blocking
    assert [e.response for e in ev] == ["inform", "stop_and_ask", "give_up"]
    assert all(e.counter == "current" for e in ev)
    assert ev[0].t == pytest.approx(4.0)


def test_repeated_entries_detected():
    m = ObstructionMonitor(ObstructionParams(max_entries=3, max_current=100, max_overall=100))
    seq = ([(AHEAD, STILL)] * 2 + [(ASIDE, STILL)] * 2) * 3
    ev = run(m, seq)
    assert len(ev) == 1 and ev[0].counter == "entries"


def test_passing_people_are_not_blocking():
    m = ObstructionMonitor()
    # moving along the desired direction fast enough: never blocking
    ev = run(m, [(AHEAD, np.array([[1.0, 0.0]]))] * 60)
    assert ev == []
    # a crossing pedestrian is inside for a short time only
    m2 = ObstructionMonitor()
    seq = [(np.array([[1.0, -1.5 + 0.4 * k]]), np.array([[0.0, 1.2]])) for k in range(10)]
    assert run(m2, seq) == []


def test_forgetting_window():
    p = ObstructionParams(max_entries=3, max_current=100, max_overall=100, window=5.0)
    m = ObstructionMonitor(p)
    # entries every 4 s: never three inside a 5 s window
    seq = ([(AHEAD, STILL)] + [(ASIDE, STILL)] * 11) * 6
    assert run(m, seq) == []
    n, cur, tot = m.counters(7, 100.0)
    assert n == 0 and cur == 0 and tot == 0


def test_counters_values_and_empty_update():
    m = ObstructionMonitor()
    m.update(0.0, POSE, [1, 0], [1], AHEAD, STILL)
    m.update(1.0, POSE, [1, 0], [1], AHEAD, STILL)
    assert m.counters(1, 1.0) == (1, 1.0, 1.0)
    assert m.update(2.0, POSE, [1, 0], [], np.zeros((0, 2)), np.zeros((0, 2))) == []
    assert m.counters(1, 2.0) == (1, 0.0, 2.0)
    assert m.in_area((0, 0, np.pi / 2), [[0.0, 1.0], [1.0, 0.0]]).tolist() == [True, False]
