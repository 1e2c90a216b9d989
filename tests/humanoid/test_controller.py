import numpy as np

from repro.experiments.humanoid import room, start_pose
from repro.humanoid.camera import NAO
from repro.humanoid.controller import ControlParams, Task, run
from repro.humanoid.localization import Localization
from repro.humanoid.walk import NO_SLIP


def _perfect(pose, lost_after=None, clock=[0]):  # noqa: B006
    clock[0] += 1
    lost = lost_after is not None and clock[0] > lost_after
    return Localization(lost, "test" if lost else "", 50, 50 if not lost else 0,
                        np.asarray(pose, float), 0.5, 0.0)


def test_stops_when_target_reached():
    w = room()
    p = start_pose(w)
    target = (p[0], p[1] + 0.4)
    r = run(Task("reach", target=target), "persistent", w, w.map_points, p, NAO,
            np.random.default_rng(0), slippage=NO_SLIP,
            localizer=lambda pose: _perfect(pose, clock=[0]))
    assert r.outcome == "reached"
    last = r.steps[-1]
    assert np.hypot(last["x"] - target[0], last["y"] - target[1]) <= ControlParams().reach_tol
    assert r.t < ControlParams().max_time


def test_stops_when_lost():
    w = room()
    p = start_pose(w)
    clock = [0]
    r = run(Task("reach", target=(p[0], p[1] + 2.0)), "centroid", w, w.map_points, p, NAO,
            np.random.default_rng(0), slippage=NO_SLIP,
            localizer=lambda pose: _perfect(pose, lost_after=3, clock=clock))
    assert r.outcome == "lost"
    assert len(r.steps) == 4 and r.steps[-1]["lost"]
    assert r.distance < 0.5
