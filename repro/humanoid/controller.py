"""Algorithm 1 (target-driven framework with persistent localization) and the centroid
baseline (sec. 6-7 of the paper).

At every step (a foot landing) the robot localizes (PnP, :mod:`repro.humanoid.localization`)
and, while it is not lost and the target is not reached (line 2):

* line 3: ``xdot_r = -lambda (x_CoM - x_t)`` from the *estimated* CoM (the camera position on
  the floor), clipped to the robot's top speed;
* line 4: horizon ``h = || integral of xdot_r dt ||`` over a fixed time ``horizon_time``;
* lines 5-8: the promising directions and the goodness of their synthetic views at ``h``
  (:func:`repro.humanoid.evaluate.evaluate_pose`);
* line 9: the WPG (:mod:`repro.humanoid.walk`) with ``xdot_r`` and the winning direction:
  the turn ``theta_d = pi/2 - theta`` of that direction is regulated by ``e' = -lambda e``,
  i.e. the yaw rate ``omega = -lambda_theta theta_d``, clipped to ``omega_max``.

The **centroid** controller (sec. 7) is the same loop with the direction replaced by the
bearing of the centroid of the map points projected on the floor; the **target** controller
(a negative control that ignores the points) by the bearing of the current target.

Open details of line 9 (options of :class:`ControlParams`, the printed rule by default):
``commitment`` keeps the candidate nearest the previous heading unless the winner's goodness
exceeds its goodness by that fraction of it (0: ``max(f_l, f_m, f_r)`` at every step, as
printed);
``iso_hold`` keeps the previous heading while the eigenvalue ratio of eq 1 is at least that
value (1: never, as printed); ``weights`` are eq 7's.

Both controllers act only on what the robot estimates; the true pose is logged for the plots.
Between steps the reference velocity and yaw rate are held (the WPG runs at its period T).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from repro.geometry import wrap_angle
from repro.humanoid.camera import HumanoidCamera
from repro.humanoid.criteria import WEIGHTS
from repro.humanoid.evaluate import evaluate_pose
from repro.humanoid.localization import LOST_MIN_POINTS, PIXEL_SIGMA, Tracker
from repro.humanoid.qp import WPGParams, rot
from repro.humanoid.walk import Slippage, Walker, compose, inverse

CONTROLLERS = ("persistent", "centroid", "target", "open-loop")


@dataclass(frozen=True)
class ControlParams:
    """Gains and limits of Algorithm 1 (the paper gives none; ours, see the notebook).

    Attributes
    ----------
    lam : position gain lambda of line 3 (1/s); v_max : top CoM speed (m/s).
    lam_theta : heading gain of e' = -lambda e (1/s); omega_max : top yaw rate (rad/s).
    horizon_time : fixed time over which xdot_r is integrated into the horizon (s).
    reach_tol : the target counts as reached within this distance (m).
    max_time : simulated time limit (s).
    sigma_px, min_points : pixel noise and the lost threshold (part 1).
    commitment : keep the direction nearest the previous heading unless the best goodness
        exceeds its goodness by this fraction (0: the printed rule).
    iso_hold : keep the previous heading while lambda_2 / lambda_1 of eq 1 >= this (1: never).
    weights : (w_e, w_d, w_p) of eq 7.
    """

    lam: float = 2.0
    v_max: float = 0.1
    lam_theta: float = 0.5
    omega_max: float = 0.3
    horizon_time: float = 10.0
    reach_tol: float = 0.05
    max_time: float = 150.0
    sigma_px: float = PIXEL_SIGMA
    min_points: int = LOST_MIN_POINTS
    commitment: float = 0.0
    iso_hold: float = 1.0
    weights: tuple = WEIGHTS

    def __post_init__(self):
        for name in ("lam", "v_max", "lam_theta", "omega_max", "horizon_time", "reach_tol",
                     "max_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        if not self.commitment >= 0:
            raise ValueError(f"commitment: must be >= 0, got {self.commitment!r}")
        if not 0 < self.iso_hold <= 1:
            raise ValueError(f"iso_hold: must be in (0, 1], got {self.iso_hold!r}")


def reference_velocity(est_xy, target, cp: ControlParams) -> np.ndarray:
    """Line 3: ``-lambda (x_CoM - x_t)``, its norm clipped to ``v_max``."""
    v = -cp.lam * (np.asarray(est_xy, float) - np.asarray(target, float))
    n = float(np.hypot(*v))
    return v * (cp.v_max / n) if n > cp.v_max else v


def yaw_rate(desired_heading: float, est_heading: float, cp: ControlParams) -> float:
    """``omega = -lambda theta_d`` with ``theta_d = heading - desired`` (= pi/2 - theta)."""
    theta_d = wrap_angle(est_heading - desired_heading)
    return float(np.clip(-cp.lam_theta * theta_d, -cp.omega_max, cp.omega_max))


def persistent_heading(points, est_pose, camera: HumanoidCamera, horizon: float,
                       weights=WEIGHTS):
    """Lines 5-8: the world heading of the best promising direction (and the evaluation)."""
    ev = evaluate_pose(points, est_pose, camera, horizon, weights)
    return ev.best_heading, ev


def committed_heading(ev, previous: float | None, cp: ControlParams) -> tuple[float, int]:
    """Line 9's choice with the open details of :class:`ControlParams` applied: the heading
    and the index (l, m, r) of the direction taken, -1 when ``iso_hold`` kept ``previous``."""
    if previous is None:
        return ev.best_heading, int(ev.best)
    lam = ev.directions.eigenvalues
    if cp.iso_hold < 1 and lam[0] > 0 and lam[1] / lam[0] >= cp.iso_hold:
        return previous, -1
    if cp.commitment > 0:
        ok = np.isfinite(ev.headings)
        gap = np.where(ok, np.abs(wrap_angle(np.where(ok, ev.headings, 0.0) - previous)),
                       np.inf)
        cur = int(np.argmin(gap))
        if not ev.f[ev.best] > ev.f[cur] + cp.commitment * abs(ev.f[cur]):
            return float(ev.headings[cur]), cur
    return ev.best_heading, int(ev.best)


def centroid_heading(points, est_pose) -> float:
    """The baseline: bearing of the centroid of the map points on the floor."""
    c = np.asarray(points, float)[:, :2].mean(axis=0)
    return float(np.arctan2(c[1] - est_pose[1], c[0] - est_pose[0]))


@dataclass(frozen=True)
class Task:
    """A fixed target (``kind='reach'``) or a circle followed 3 deg ahead (``'circle'``).

    ``target`` (2,) for reach; ``centre`` (2,), ``radius``, ``ahead`` (rad) and ``laps`` for
    the circle (counter-clockwise). ``open_distance`` for open-loop straight walks (m).
    """

    kind: str
    target: tuple = (0.0, 0.0)
    centre: tuple = (0.0, 0.0)
    radius: float = 1.0
    ahead: float = np.radians(3.0)
    laps: float = 1.0
    open_distance: float = 1.0

    def __post_init__(self):
        if self.kind not in ("reach", "circle", "straight"):
            raise ValueError(f"kind: expected 'reach', 'circle' or 'straight', got {self.kind!r}")

    def target_at(self, est_xy) -> np.ndarray:
        if self.kind == "reach":
            return np.asarray(self.target, float)
        c = np.asarray(self.centre, float)
        a = np.arctan2(est_xy[1] - c[1], est_xy[0] - c[0]) + self.ahead
        return c + self.radius * np.array([np.cos(a), np.sin(a)])


@dataclass
class Run:
    """Outcome and logs of one walk."""

    outcome: str  # "reached", "completed", "lost", "timeout"
    reason: str
    t: float
    distance: float  # true CoM path length (m)
    lost_distance: float  # true distance from the start at the first loss (NaN if never)
    steps: list  # per step: dict(t, true pose, estimate, n_visible, lost, heading, ...)
    walker: Walker


def run(task: Task, controller: str, world, points, start_pose, camera: HumanoidCamera,
        rng: np.random.Generator, *, wpg: WPGParams | None = None,
        cp: ControlParams | None = None, slippage: Slippage | None = None,
        localizer: Callable | None = None, stop_when_lost: bool = True) -> Run:
    """Walk ``task`` with ``controller`` ('persistent', 'centroid' or 'open-loop').

    'open-loop' walks straight ahead at ``v_max`` for ``task.open_distance`` (odometry) with
    no feedback, localizing at each step only to record when it is lost (H-F1); with
    ``stop_when_lost`` False it keeps walking after a loss. The closed-loop controllers stop
    when lost (Algorithm 1, line 2).
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller: expected one of {CONTROLLERS}, got {controller!r}")
    wpg = wpg or WPGParams()
    cp = cp or ControlParams()
    slippage = slippage or Slippage()
    # PnP from the previous estimate, the map checked once (localization.Tracker)
    localizer = localizer or Tracker(world, points, camera, rng, sigma_px=cp.sigma_px,
                                     min_points=cp.min_points)
    walker = Walker.start(wpg, start_pose, slippage)
    steps, dist, lost_at = [], 0.0, float("nan")
    prev_xy = walker.camera_pose[:2]
    v_odo, omega = np.zeros(2), 0.0
    outcome, reason = "timeout", ""
    progress, prev_angle = 0.0, None
    chosen = None
    landed = True
    while walker.t < cp.max_time:
        if landed:
            truth = walker.camera_pose
            loc = localizer(truth)
            rec = {"t": walker.t, "x": truth[0], "y": truth[1], "theta": truth[2],
                   "lost": loc.lost, "n_visible": loc.n_visible, "distance": dist}
            if loc.lost:
                if np.isnan(lost_at):
                    lost_at = float(np.hypot(*(truth[:2] - np.asarray(start_pose)[:2])))
                if controller != "open-loop" or stop_when_lost:
                    steps.append(rec)
                    outcome, reason = "lost", loc.reason
                    break
            est = loc.pose if not loc.lost else None
            if controller == "open-loop":
                if walker.odometry_pose[0] >= task.open_distance - 1e-9:
                    steps.append(rec)
                    outcome = "completed"
                    break
                v_odo, omega = np.array([cp.v_max, 0.0]), 0.0
            else:
                rec.update(est_x=est[0], est_y=est[1], est_theta=est[2])
                if task.kind == "reach":
                    if np.hypot(*(est[:2] - np.asarray(task.target))) <= cp.reach_tol:
                        steps.append(rec)
                        outcome = "reached"
                        break
                else:
                    c = np.asarray(task.centre, float)
                    ang = float(np.arctan2(est[1] - c[1], est[0] - c[0]))
                    if prev_angle is not None:
                        progress += wrap_angle(ang - prev_angle)
                    prev_angle = ang
                    if progress >= 2 * np.pi * task.laps - task.ahead:
                        steps.append(rec)
                        outcome = "completed"
                        break
                target = task.target_at(est[:2])
                v_world = reference_velocity(est[:2], target, cp)
                horizon = float(np.hypot(*v_world)) * cp.horizon_time
                if controller == "persistent":
                    _, ev = persistent_heading(points, est, camera, horizon, cp.weights)
                    heading, taken = committed_heading(ev, chosen, cp)
                    chosen = heading
                    lam = ev.directions.eigenvalues
                    rec.update(best=int(ev.best), taken=taken,
                               eig_ratio=float(lam[1] / lam[0]) if lam[0] > 0 else 1.0)
                elif controller == "target":
                    heading = float(np.arctan2(target[1] - est[1], target[0] - est[0]))
                else:
                    heading = centroid_heading(points, est)
                omega = yaw_rate(heading, est[2], cp)
                # the estimated odometry -> world transform turns world references into the
                # WPG's frame
                slip_est = compose(est, inverse(walker.odometry_pose))
                v_odo = rot(slip_est[2]).T @ v_world
                rec.update(heading=heading, omega=omega, horizon=horizon,
                           target_x=target[0], target_y=target[1])
            steps.append(rec)
        landed = walker.step(v_odo, omega, rng)
        xy = walker.camera_pose[:2]
        dist += float(np.hypot(*(xy - prev_xy)))
        prev_xy = xy
    return Run(outcome=outcome, reason=reason, t=walker.t, distance=dist, lost_distance=lost_at,
               steps=steps, walker=walker)
