"""Track management (no prediction, no coasting: Kluge 2002, section 6) and the CLEAR-MOT
scoring pinned to their definitions on hand-made scans."""

import numpy as np
import pytest

from repro.tracking.scoring import clear_mot
from repro.tracking.segmentation import ScanObjects
from repro.tracking.tracker import Track, Tracker


def _objs(cogs, extent=0.3):
    cog = np.asarray(cogs, float).reshape(-1, 2)
    m = len(cog)
    zi = np.zeros(m, dtype=int)
    return ScanObjects(cog.copy(), np.arange(m), cog, np.full(m, extent), zi + 1, zi, zi)


def test_track_velocity_is_the_finite_difference_over_the_last_k_positions():
    tr = Track(0, t=[0.0, 1.0, 2.0, 3.0, 4.0],
               cog=[np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([3.0, 1.0]),
                    np.array([6.0, 1.0]), np.array([10.0, 2.0])])
    np.testing.assert_allclose(tr.velocity(), (np.array([10.0, 2.0]) - [1.0, 0.0]) / 3.0)
    np.testing.assert_allclose(tr.velocity(1), [4.0, 1.0])
    np.testing.assert_allclose(tr.velocity(10), [10.0 / 4, 2.0 / 4])  # k capped at len - 1
    assert Track(1, t=[0.0], cog=[np.zeros(2)]).velocity().tolist() == [0.0, 0.0]
    same_time = Track(2, t=[1.0, 1.0], cog=[np.zeros(2), np.ones(2)])
    assert same_time.velocity().tolist() == [0.0, 0.0]
    assert len(tr) == 5 and tr.position.tolist() == [10.0, 2.0]


@pytest.mark.parametrize("method", ["flow", "greedy", "greedy_global"])
def test_tracks_continue_start_and_end(method):
    trk = Tracker(method, gate=0.5)
    ids0 = trk.update(_objs([[0.0, 0.0], [5.0, 0.0]], extent=0.2), 0.0)
    assert ids0.tolist() == [0, 1] and trk.n_cycles == 1
    # object 0 moves 0.3 m (kept), object 1 jumps 2 m (ends; a new track starts)
    ids1 = trk.update(_objs([[0.3, 0.0], [7.0, 0.0]], extent=0.4), 1.0)
    assert ids1.tolist() == [0, 2] and trk.n_cycles == 2
    assert trk.tracks[0].alive and not trk.tracks[1].alive and trk.tracks[2].alive
    assert trk.tracks[0].t == [0.0, 1.0] and trk.tracks[0].extent == [0.2, 0.4]
    np.testing.assert_allclose(trk.tracks[0].velocity(), [0.3, 0.0])
    assert [t.id for t in trk.alive_tracks()] == [0, 2]
    # hidden for one scan: lost (no coasting)
    trk.update(_objs([[0.5, 0.0]]), 2.0)
    assert not trk.tracks[2].alive
    ids3 = trk.update(_objs([[0.6, 0.0], [7.0, 0.0]]), 3.0)
    assert ids3.tolist() == [0, 3] and trk.n_cycles == 4


def test_tracker_methods_differ_on_the_greedy_trap():
    old = [[0.0, 0.0], [1.0, 0.0]]
    new = [[0.55, 0.0], [-0.6, 0.0]]
    out = {}
    for method in ("flow", "greedy", "greedy_global"):
        trk = Tracker(method, gate=0.65)
        trk.update(_objs(old), 0.0)
        out[method] = trk.update(_objs(new), 1.0).tolist()
    assert out["flow"] == [1, 0] and out["greedy_global"] == [1, 0]
    assert out["greedy"] == [0, 2]


def test_tracker_bad_arguments():
    with pytest.raises(ValueError, match="method"):
        Tracker("nearest")
    with pytest.raises(ValueError, match="gate"):
        Tracker("flow", gate=0.0)
    assert Tracker().method == "flow" and Tracker().gate == 1.0


def test_clear_mot_distance_threshold_is_inclusive_and_defaults_to_half_a_metre():
    frames = [([0], [[0.0, 0.0]], [7], [[0.5, 0.0]]), ([0], [[1.0, 0.0]], [7], [[1.5, 0.0]])]
    r = clear_mot(frames)
    assert r["num_misses"] == 0 and r["num_false_positives"] == 0
    assert r["motp"] == pytest.approx(0.5) and r["mota"] == pytest.approx(1.0)
    far = [([0], [[0.0, 0.0]], [7], [[0.51, 0.0]])]
    r = clear_mot(far)
    assert r["num_misses"] == 1 and r["num_false_positives"] == 1
    assert r["mota"] == pytest.approx(1.0 - 2.0)
    assert clear_mot(far, max_dist=0.6)["num_misses"] == 0


def test_clear_mot_counts_a_switch_and_no_ground_truth_gives_nan():
    frames = [([0, 1], [[0.0, 0.0], [3.0, 0.0]], [5, 6], [[0.1, 0.0], [3.1, 0.0]]),
              ([0, 1], [[0.0, 0.0], [3.0, 0.0]], [6, 5], [[0.1, 0.0], [3.1, 0.0]])]
    r = clear_mot(frames)
    assert r["num_switches"] == 2 and r["num_objects"] == 4
    assert r["mota"] == pytest.approx(1 - 2 / 4)
    empty = clear_mot([([], np.zeros((0, 2)), [1], [[0.0, 0.0]])])
    assert np.isnan(empty["mota"]) and np.isnan(empty["motp"])
    assert empty["num_false_positives"] == 1
