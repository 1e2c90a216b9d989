"""Algorithm 1 pinned: the control law of lines 3 and 9 over the whole range of heading errors,
the horizon of line 4, the centroid baseline, the tasks, and the loop's bookkeeping (when it
localizes, stops, records, and how it turns world references into the WPG's frame).

The loop is driven by a scripted walker and localizer (no QP, no PnP), so each decision is
checked against a hand-worked value; the geometry is checked for equivariance under a
rotation of the whole world.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from repro.humanoid import controller as C
from repro.humanoid.camera import NAO
from repro.humanoid.controller import (
    ControlParams,
    Task,
    centroid_heading,
    persistent_heading,
    reference_velocity,
    run,
    yaw_rate,
)
from repro.humanoid.evaluate import evaluate_pose
from repro.humanoid.localization import Localization

CP = ControlParams()
angles = st.floats(-3 * math.pi, 3 * math.pi, allow_nan=False)


def _wrap(a):
    """[-pi, pi), written out."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a < 0:
        a += 2 * math.pi
    a -= math.pi
    return -math.pi if a >= math.pi else a


def _rot(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


# --------------------------------------------------------------------------- parameters

def test_defaults():
    assert (CP.lam, CP.v_max, CP.lam_theta, CP.omega_max, CP.horizon_time, CP.reach_tol,
            CP.max_time, CP.sigma_px, CP.min_points) == (2.0, 0.1, 0.5, 0.3, 10.0, 0.05, 150.0,
                                                          1.0, 20)
    assert C.CONTROLLERS == ("persistent", "centroid", "target", "open-loop")


@pytest.mark.parametrize("name", ["lam", "v_max", "lam_theta", "omega_max", "horizon_time",
                                  "reach_tol", "max_time"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan")])
def test_every_gain_and_limit_must_be_positive(name, value, refuses):
    refuses(lambda: ControlParams(**{name: value}), ValueError, rf"^{name}: must be > 0")
    ControlParams(**{name: 1e-9})  # the smallest positive value is fine


# --------------------------------------------------------------------------- line 3

@pytest.mark.parametrize("est, target, want", [
    ((0.0, 0.0), (0.01, 0.0), (0.02, 0.0)),  # -lambda (x - x_t), unclipped
    ((1.0, 2.0), (1.0, 1.98), (0.0, -0.04)),
    ((0.0, 0.0), (0.03, 0.04), (0.06, 0.08)),  # norm exactly v_max: unchanged
    ((0.0, 0.0), (3.0, 4.0), (0.06, 0.08)),  # clipped to v_max along the same direction
    ((5.0, 5.0), (2.0, 1.0), (-0.06, -0.08)),
    ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)),
])
def test_reference_velocity_by_hand(est, target, want):
    np.testing.assert_allclose(reference_velocity(est, target, CP), want, atol=1e-15)


def test_reference_velocity_uses_its_own_gain_and_limit():
    cp = ControlParams(lam=0.5, v_max=1.0)
    np.testing.assert_allclose(reference_velocity((0, 0), (1.0, 0.0), cp), (0.5, 0.0))
    np.testing.assert_allclose(reference_velocity((0, 0), (4.0, 0.0), cp), (1.0, 0.0))


@settings(max_examples=200, deadline=None)
@given(x=st.floats(-5, 5), y=st.floats(-5, 5), tx=st.floats(-5, 5), ty=st.floats(-5, 5),
       alpha=angles)
def test_reference_velocity_is_the_clipped_proportional_law_and_rotates_with_the_world(
        x, y, tx, ty, alpha):
    v = reference_velocity((x, y), (tx, ty), CP)
    raw = -2.0 * np.array([x - tx, y - ty])
    n = math.hypot(*raw)
    want = raw * (0.1 / n) if n > 0.1 else raw
    np.testing.assert_allclose(v, want, atol=1e-12)
    assert math.hypot(*v) <= 0.1 + 1e-12
    R = _rot(alpha)
    vr = reference_velocity(R @ (x, y), R @ (tx, ty), CP)
    np.testing.assert_allclose(vr, R @ v, atol=1e-9)


# --------------------------------------------------------------------------- line 9

@pytest.mark.parametrize("desired, est, want", [
    (0.0, 0.0, 0.0),
    (0.2, 0.0, 0.1),  # desired to the left (counter-clockwise): turn left, omega > 0
    (-0.2, 0.0, -0.1),
    (0.0, 0.2, -0.1),
    (0.6, 0.0, 0.3),  # |error| = omega_max / lambda: exactly at the limit
    (1.0, 0.0, 0.3),  # saturated
    (-1.0, 0.0, -0.3),
    (3.0, -3.0, -0.5 * (2 * math.pi - 6)),  # -6 rad wraps to +0.28: the short way, via pi
    (-3.0, 3.0, 0.5 * (2 * math.pi - 6)),
    (-3.0, 3.1, 0.5 * (2 * math.pi - 6.1)),  # 6.1 wraps to -0.1832: a small left turn
    (0.1 + 2 * math.pi, 0.0, 0.05),  # full turns do not count
    (math.pi, 0.0, 0.3), (-math.pi, 0.0, 0.3),  # opposite: wrap gives -pi -> turn left
])
def test_yaw_rate_by_hand(desired, est, want):
    got = yaw_rate(desired, est, CP)
    assert got == pytest.approx(want, abs=1e-12) and type(got) is float


@pytest.mark.parametrize("err_deg", range(-360, 361, 15))
def test_yaw_rate_over_the_whole_range_of_heading_errors(err_deg):
    """omega = clip(lambda wrap(desired - est)), the sign of the shorter turn; at exactly
    180 deg both turns are as short and wrap's [-pi, pi) picks the left one."""
    err = math.radians(err_deg)
    r = err_deg % 360
    for est in (-2.5, 0.0, 1.0, 3.1):
        got = yaw_rate(est + err, est, CP)
        if r == 180:  # both turns as short: saturated either way
            assert abs(got) == pytest.approx(0.3)
            continue
        theta_d = _wrap(est - (est + err))
        assert got == pytest.approx(max(-0.3, min(0.3, -0.5 * theta_d)), abs=1e-12)
        if r:
            assert np.sign(got) == (1 if r < 180 else -1)  # towards the shorter side
        if r in (15, 345):
            assert abs(got) == pytest.approx(0.5 * math.radians(15))  # linear, unsaturated
        if 60 <= r <= 300:
            assert abs(got) == pytest.approx(0.3)  # |error| >= 0.6 rad: saturated


def _near_pi(a):
    return abs(abs(_wrap(a)) - math.pi) < 1e-6


@settings(max_examples=300, deadline=None)
@given(desired=angles, est=angles, alpha=angles)
def test_yaw_rate_is_the_saturated_law_and_ignores_a_rotation_of_the_world(desired, est, alpha):
    assume(not _near_pi(est - desired))  # +-pi: both turns as short, rounding picks one
    got = yaw_rate(desired, est, CP)
    want = max(-0.3, min(0.3, -0.5 * _wrap(est - desired)))
    assert got == pytest.approx(want, abs=1e-9)
    assert abs(got) <= 0.3
    assert yaw_rate(desired + alpha, est + alpha, CP) == pytest.approx(got, abs=1e-9)


def test_yaw_rate_uses_its_own_gain_and_limit():
    cp = ControlParams(lam_theta=2.0, omega_max=1.0)
    assert yaw_rate(0.25, 0.0, cp) == pytest.approx(0.5)
    assert yaw_rate(0.75, 0.0, cp) == pytest.approx(1.0)
    assert yaw_rate(-0.75, 0.0, cp) == pytest.approx(-1.0)


# --------------------------------------------------------------------------- headings

def test_centroid_heading_by_hand():
    pts = np.array([[1.0, 1.0, 0.3], [3.0, 1.0, 2.0], [2.0, 4.0, 1.0]])  # centroid (2, 2)
    assert centroid_heading(pts, (0.0, 0.0, 1.0)) == pytest.approx(math.pi / 4)
    assert centroid_heading(pts, (2.0, 0.0, -2.0)) == pytest.approx(math.pi / 2)
    assert centroid_heading(pts, (4.0, 2.0, 0.0)) == pytest.approx(math.pi)  # behind: +pi
    assert centroid_heading(pts, (2.0, 3.0, 0.0)) == pytest.approx(-math.pi / 2)
    assert type(centroid_heading(pts, (0, 0, 0))) is float


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 10_000), alpha=angles)
def test_rotating_the_world_rotates_the_centroid_heading(seed, alpha):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-5, 5, (12, 3))
    pose = np.array([*rng.uniform(-1, 1, 2), rng.uniform(-3, 3)])
    h = centroid_heading(pts, pose)
    R = _rot(alpha)
    pr = pts.copy()
    pr[:, :2] = pts[:, :2] @ R.T
    posr = np.array([*(R @ pose[:2]), pose[2] + alpha])
    assert _wrap(centroid_heading(pr, posr) - (h + alpha)) == pytest.approx(0.0, abs=1e-9)


def test_persistent_heading_is_the_best_direction_of_the_evaluation():
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(0, 8, 80), rng.uniform(3, 6, 80), rng.uniform(0, 2, 80)])
    pose = np.array([4.0, 1.0, 1.4])
    h, ev = persistent_heading(pts, pose, NAO, 0.7)
    ref = evaluate_pose(pts, pose, NAO, 0.7)
    assert h == ref.best_heading == ev.best_heading and ev.best == ref.best
    np.testing.assert_array_equal(ev.view_poses, ref.view_poses)  # horizon passed through
    assert not np.allclose(evaluate_pose(pts, pose, NAO, 2.0).view_poses, ev.view_poses)


# --------------------------------------------------------------------------- tasks

def test_task_kinds_and_targets():
    t = Task("reach", target=(1.0, 2.0))
    np.testing.assert_array_equal(t.target_at((9.0, 9.0)), [1.0, 2.0])
    assert (Task("reach").ahead, Task("reach").laps, Task("reach").radius,
            Task("reach").open_distance) == (pytest.approx(math.radians(3)), 1.0, 1.0, 1.0)
    c = Task("circle", centre=(1.0, 1.0), radius=2.0, ahead=math.radians(90))
    np.testing.assert_allclose(c.target_at((4.0, 1.0)), [1.0, 3.0], atol=1e-12)  # 0 + 90 deg
    np.testing.assert_allclose(c.target_at((1.0, 5.0)), [-1.0, 1.0], atol=1e-12)  # 90 + 90
    c3 = Task("circle", radius=1.5)
    a = math.radians(3.0)
    np.testing.assert_allclose(c3.target_at((0.0, -7.0)),
                               [1.5 * math.cos(-math.pi / 2 + a), 1.5 * math.sin(-math.pi / 2 + a)])
    Task("straight")
    with pytest.raises(ValueError, match=r"^kind: expected 'reach', 'circle' or 'straight', "
                                         r"got 'walk'$"):
        Task("walk")


# --------------------------------------------------------------------------- the loop

class ScriptedWalker:
    """A walker that lands every ``every`` samples, moves its true camera pose by ``move``
    per sample (world frame) and its odometry by ``odo_move``, and records the references."""

    def __init__(self, pose, odo=(0.0, 0.0, 0.0), every=1, move=(0.01, 0.0, 0.0),
                 odo_move=(0.01, 0.0, 0.0), dt=0.1):
        self.pose = np.asarray(pose, float)
        self.odo = np.asarray(odo, float)
        self.every, self.move, self.odo_move, self.dt = every, np.array(move), np.array(
            odo_move), dt
        self.t, self.k, self.calls = 0.0, 0, []

    @property
    def camera_pose(self):
        return self.pose.copy()

    @property
    def odometry_pose(self):
        return self.odo.copy()

    def step(self, v, omega, rng):
        self.calls.append((np.array(v, float), float(omega)))
        self.pose = self.pose + self.move
        self.odo = self.odo + self.odo_move
        self.t += self.dt
        self.k += 1
        return self.k % self.every == 0


def _loc(pose, lost=False, reason="", est=None):
    p = np.asarray(pose if est is None else est, float)
    return Localization(lost, reason, 30, 0 if lost else 30,
                        np.full(3, np.nan) if lost else p, 0.5, 0.0)


@pytest.fixture
def scripted(monkeypatch):
    """``scripted(walker)``: run() uses that walker."""

    def use(walker):
        monkeypatch.setattr(C.Walker, "start", classmethod(lambda cls, *a, **k: walker))
        return walker

    return use


def _run(task, controller, pose, localizer, **kw):
    pts = np.array([[0.0, 5.0, 1.0], [2.0, 5.0, 1.0], [1.0, 6.0, 0.5]])
    return run(task, controller, None, pts, pose, NAO, np.random.default_rng(0),
               localizer=localizer, **kw)


def test_unknown_controller_is_one_error():
    with pytest.raises(ValueError, match=r"^controller: expected one of .*, got 'pid'$"):
        run(Task("reach"), "pid", None, np.zeros((3, 3)), (0, 0, 0), NAO, None)


def test_centroid_loop_commands_by_hand(scripted):
    """One step: est (1, 0, 0.7), odometry (0.5, 0, 0.2), target (1, 1): v_world = (0, 0.1)
    (clipped), horizon 0.1 * 10 = 1 m, heading to the centroid (1, 16/3) from (1, 0) is
    pi/2, omega = -0.5 wrap(0.7 - pi/2) = 0.4354 clipped to 0.3, and the WPG gets v_world
    in its odometry frame: rot(0.7 - 0.2)^T v_world."""
    w = scripted(ScriptedWalker((1.0, 0.0, 0.7), odo=(0.5, 0.0, 0.2)))
    cp = ControlParams(max_time=0.1)
    r = _run(Task("reach", target=(1.0, 1.0)), "centroid", (1.0, 0.0, 0.7), _loc, cp=cp)
    assert r.outcome == "timeout" and len(w.calls) == 1
    v, om = w.calls[0]
    np.testing.assert_allclose(v, _rot(0.5).T @ [0.0, 0.1], atol=1e-15)
    assert om == pytest.approx(0.3)
    rec = r.steps[0]
    assert rec["heading"] == pytest.approx(math.pi / 2)
    assert rec["horizon"] == pytest.approx(1.0) and rec["omega"] == pytest.approx(0.3)
    assert (rec["target_x"], rec["target_y"]) == (1.0, 1.0)
    assert (rec["est_x"], rec["est_y"], rec["est_theta"]) == (1.0, 0.0, 0.7)
    assert (rec["x"], rec["y"], rec["theta"], rec["lost"], rec["n_visible"]) == (
        1.0, 0.0, 0.7, False, 30)
    assert rec["t"] == 0.0 and rec["distance"] == 0.0 and "best" not in rec


def test_the_frame_transform_uses_the_estimate_not_the_truth(scripted):
    """slip_est = est o odometry^-1: with the estimate off by 0.3 rad the command turns by
    0.3 rad too (the robot acts on what it estimates)."""
    w = scripted(ScriptedWalker((0.0, 0.0, 0.0), odo=(0.3, -0.2, 0.4)))
    est = np.array([0.0, 0.0, 1.0])
    r = _run(Task("reach", target=(-1.0, 0.0)), "centroid", (0, 0, 0),
             lambda pose: _loc(pose, est=est), cp=ControlParams(max_time=0.1))
    v, _ = w.calls[0]
    np.testing.assert_allclose(v, _rot(1.0 - 0.4).T @ [-0.1, 0.0], atol=1e-15)
    assert r.steps[0]["est_theta"] == 1.0 and r.steps[0]["theta"] == 0.0


def test_references_are_held_between_landings_and_localization_runs_at_landings(scripted):
    w = scripted(ScriptedWalker((0.0, 0.0, 0.0), every=3))
    seen = []

    def loc(pose):
        seen.append(np.array(pose))
        return _loc(pose)

    cp = ControlParams(max_time=0.75)
    r = _run(Task("reach", target=(5.0, 0.0)), "centroid", (0, 0, 0), loc, cp=cp)
    assert len(w.calls) == 8  # t = 0.1 .. 0.8 >= 0.75 (floating point: 0.7999)
    assert len(seen) == 3 and len(r.steps) == 3  # at t = 0, after samples 3 and 6
    np.testing.assert_allclose([p[0] for p in seen], [0.0, 0.03, 0.06], atol=1e-12)
    assert [s["t"] for s in r.steps] == pytest.approx([0.0, 0.3, 0.6])
    v0 = w.calls[0][0]
    for k in (1, 2):
        np.testing.assert_array_equal(w.calls[k][0], v0)
    assert r.distance == pytest.approx(0.08) and r.t == pytest.approx(0.8)
    assert [s["distance"] for s in r.steps] == pytest.approx([0.0, 0.03, 0.06])


def test_reached_when_the_estimate_is_within_the_tolerance(scripted):
    scripted(ScriptedWalker((0.0, 0.0, 0.0), move=(0.01, 0.0, 0.0)))
    r = _run(Task("reach", target=(0.1, 0.0)), "centroid", (0, 0, 0), _loc)
    assert r.outcome == "reached" and r.reason == ""
    # 0.1 - x <= 0.05 first at x = 0.05 (floating point may need one more sample)
    assert r.steps[-1]["x"] in (pytest.approx(0.05), pytest.approx(0.06))
    assert "heading" not in r.steps[-1] and "est_x" in r.steps[-1]
    assert math.isnan(r.lost_distance)
    r2 = _run(Task("reach", target=(0.1, 0.0)), "centroid", (0.051, 0, 0),
              lambda p: _loc(p, est=(0.0501, 0, 0)))
    assert r2.outcome == "reached" and len(r2.steps) == 1  # exactly at 0.0499 m: reached


def test_lost_stops_a_closed_loop_at_once(scripted):
    w = scripted(ScriptedWalker((1.0, 1.0, math.pi / 2)))
    n = [0]

    def loc(pose):
        n[0] += 1
        return _loc(pose, lost=n[0] > 2, reason="too few")

    r = _run(Task("reach", target=(5.0, 5.0)), "persistent", (0.0, 1.0, 0.0), loc,
             cp=ControlParams(horizon_time=1.0))
    assert r.outcome == "lost" and r.reason == "too few" and len(r.steps) == 3
    assert r.steps[-1]["lost"] and "est_x" not in r.steps[-1]
    assert len(w.calls) == 2
    assert r.lost_distance == pytest.approx(1.02)  # true pose (1.02, 1) from the start (0, 1)


def test_open_loop_walks_straight_to_the_odometry_distance(scripted):
    w = scripted(ScriptedWalker((0.0, 0.0, 0.0), odo_move=(0.25, 0.0, 0.0)))
    r = _run(Task("straight", open_distance=1.0), "open-loop", (0, 0, 0), _loc)
    assert r.outcome == "completed" and len(w.calls) == 4  # odometry 0, .25, .5, .75, 1.0
    for v, om in w.calls:
        np.testing.assert_array_equal(v, [0.1, 0.0])
        assert om == 0.0
    assert len(r.steps) == 5 and "heading" not in r.steps[0]


def test_open_loop_completion_has_a_rounding_margin(scripted):
    w = scripted(ScriptedWalker((0.0, 0.0, 0.0), odo_move=(1.0 - 1e-10, 0.0, 0.0)))
    r = _run(Task("straight", open_distance=1.0), "open-loop", (0, 0, 0), _loc)
    assert r.outcome == "completed" and len(w.calls) == 1


def test_open_loop_records_the_first_loss_and_keeps_walking_when_asked(scripted):
    n = [0]

    def loc(pose):
        n[0] += 1
        return _loc(pose, lost=n[0] in (2, 4), reason="dark")

    w = scripted(ScriptedWalker((0.0, 0.0, 0.0), move=(0.0, 0.5, 0.0),
                                odo_move=(0.25, 0.0, 0.0)))
    r = _run(Task("straight", open_distance=1.0), "open-loop", (0, 0, 0), loc,
             stop_when_lost=False)
    assert r.outcome == "completed" and len(w.calls) == 4
    assert r.lost_distance == pytest.approx(0.5)  # the first loss, not the second (1.5 m)
    assert [s["lost"] for s in r.steps] == [False, True, False, True, False]
    n[0] = 0
    w2 = scripted(ScriptedWalker((0.0, 0.0, 0.0), move=(0.0, 0.5, 0.0),
                                 odo_move=(0.25, 0.0, 0.0)))
    r2 = _run(Task("straight", open_distance=1.0), "open-loop", (0, 0, 0), loc)
    assert r2.outcome == "lost" and r2.reason == "dark" and len(w2.calls) == 1


def test_circle_completes_after_the_laps_less_the_look_ahead(scripted):
    """The estimate goes round the centre in 10-degree steps; progress is the wrapped angle
    summed, so crossing +-pi does not count as a jump, and the walk ends at 360 - 3 deg."""
    k = [0]

    def loc(pose):
        a = math.radians(-175 + 10 * k[0])
        k[0] += 1
        return _loc(pose, est=(2 * math.cos(a), 2 * math.sin(a), a + math.pi / 2))

    w = scripted(ScriptedWalker((0.0, 0.0, 0.0)))
    r = _run(Task("circle", radius=2.0), "centroid", (0, 0, 0), loc)
    assert r.outcome == "completed"
    assert len(r.steps) == 37 and len(w.calls) == 36  # 36 x 10 deg = 360 >= 357
    k[0] = 0
    w = scripted(ScriptedWalker((0.0, 0.0, 0.0)))
    r = _run(Task("circle", radius=2.0, laps=0.5), "centroid", (0, 0, 0), loc)
    assert len(r.steps) == 19  # 18 x 10 = 180 >= 177


def test_persistent_records_the_chosen_direction(scripted):
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(0, 8, 60), rng.uniform(3, 6, 60), rng.uniform(0, 2, 60)])
    w = scripted(ScriptedWalker((4.0, 1.0, 1.5)))
    r = run(Task("reach", target=(4.0, 1.8)), "persistent", None, pts, (4.0, 1.0, 1.5), NAO,
            np.random.default_rng(0), localizer=_loc, cp=ControlParams(max_time=0.1))
    rec = r.steps[0]
    ev = evaluate_pose(pts, np.array([4.0, 1.0, 1.5]), NAO, rec["horizon"])
    assert rec["best"] == ev.best and rec["heading"] == ev.best_heading
    assert rec["horizon"] == pytest.approx(1.0)
    assert w.calls[0][1] == pytest.approx(yaw_rate(ev.best_heading, 1.5, ControlParams()))


def test_the_default_localizer_and_parameters(monkeypatch, scripted):
    """Without a localizer, run() tracks with the controller's pixel noise and threshold."""
    got = {}

    class FakeTracker:
        def __init__(self, world, points, camera, rng, *, sigma_px, min_points):
            got.update(world=world, sigma_px=sigma_px, min_points=min_points, camera=camera)

        def __call__(self, pose):
            return _loc(pose, lost=True, reason="r")

    monkeypatch.setattr(C, "Tracker", FakeTracker)
    scripted(ScriptedWalker((0.0, 0.0, 0.0)))
    r = run(Task("reach"), "centroid", "W", np.zeros((3, 3)), (0, 0, 0), NAO,
            np.random.default_rng(0), cp=ControlParams(sigma_px=2.5, min_points=33))
    assert r.outcome == "lost"
    assert got == {"world": "W", "sigma_px": 2.5, "min_points": 33, "camera": NAO}
