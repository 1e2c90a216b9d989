"""Track management and CLEAR-MOT scoring."""

import math

import numpy as np
import pytest

from repro.tracking.scoring import clear_mot
from repro.tracking.segmentation import ScanObjects
from repro.tracking.tracker import Tracker


def objs(cogs):
    cogs = np.asarray(cogs, dtype=float).reshape(-1, 2)
    m = cogs.shape[0]
    return ScanObjects(cogs.copy(), np.arange(m), cogs, np.zeros(m), np.ones(m, int),
                       np.arange(m), np.arange(m))


@pytest.mark.parametrize("method", ["flow", "greedy", "greedy_global"])
def test_tracks_persist_and_end(method):
    tr = Tracker(method, gate=0.5)
    a = tr.update(objs([[0, 0], [2, 0]]), 0.0)
    b = tr.update(objs([[2.1, 0], [0.1, 0]]), 0.3)
    assert b.tolist() == [a[1], a[0]]
    c = tr.update(objs(np.zeros((0, 2))), 0.6)  # everything vanishes
    assert c.size == 0 and not any(t.alive for t in tr.tracks.values())
    d = tr.update(objs([[0.1, 0]]), 0.9)  # reappears: a new track (no coasting)
    assert d[0] not in a
    assert tr.tracks[int(a[0])].velocity().tolist() == pytest.approx([1 / 3, 0.0])


def test_flow_beats_greedy_on_crossing():
    old = [[0.0, 0.0], [0.6, 0.0]]
    new = [[0.4, 0.0], [-0.5, 0.0]]
    f, g = Tracker("flow", 0.7), Tracker("greedy", 0.7)
    for t in (f, g):
        t.update(objs(old), 0)
    assert len(set(f.update(objs(new), 1).tolist()) & {0, 1}) == 2
    assert len(set(g.update(objs(new), 1).tolist()) & {0, 1}) == 1


def test_bad_tracker_args():
    with pytest.raises(ValueError):
        Tracker("bogus")
    with pytest.raises(ValueError):
        Tracker("flow", gate=0)


def test_clear_mot_perfect_and_switch():
    frames = [([1, 2], [[0, 0], [3, 0]], [5, 6], [[0.1, 0], [3, 0]])] * 5
    s = clear_mot(frames)
    assert s["mota"] == 1.0 and s["num_switches"] == 0
    assert s["motp"] == pytest.approx(0.05)
    frames2 = frames + [([1, 2], [[0, 0], [3, 0]], [7, 6], [[0.1, 0], [3, 0]])]
    s2 = clear_mot(frames2)
    assert s2["num_switches"] == 1 and s2["mota"] == pytest.approx(1 - 1 / 12)
    s3 = clear_mot([([], np.zeros((0, 2)), [1], [[0, 0]])])
    assert math.isnan(s3["mota"]) and s3["num_false_positives"] == 1
