"""Motion coordination with a guide by velocity obstacles (Kluge 2002, section 4.2).

At each cycle the set RV of dynamically reachable velocities is computed; the velocities CV that
cause collisions with moving and static obstacles are removed; from RAV = RV \\ CV the velocity
``v`` with the smallest ``||v - v_g||`` is chosen, where ``v_g`` is the guide's velocity plus a
correction toward a desired position relative to the guide (Fiorini & Shiller 1998, ref. [3];
Prassler et al. 2001, ref. [9]).

Obstacles are point sets (the tracked objects' scan points) each moving with its track's
velocity.  A candidate ``v`` collides with a point ``p`` moving at ``u`` within the horizon
``T`` iff the relative trajectory ``p - x_r - (v - u) t`` comes closer than the robot radius for
some ``t in [0, T]`` (the velocity-obstacle cone of the point, truncated at ``T``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "VOParams",
    "reachable_velocities",
    "colliding_velocities",
    "guide_goal_velocity",
    "choose_velocity",
]


@dataclass(frozen=True)
class VOParams:
    """Parameters of the velocity-obstacle controller (our choices; the paper gives none)."""

    v_max: float = 1.0  # m/s, wheelchair top speed
    a_max: float = 1.0  # m/s^2
    dt: float = 1.0 / 3.0  # control cycle (s), the paper's 3 Hz
    horizon: float = 2.0  # s, collision horizon of the truncated velocity obstacles
    robot_radius: float = 0.45  # m, wheelchair half-width plus safety margin
    n_grid: int = 15  # grid points per axis over the reachable disc
    gain: float = 0.8  # 1/s, correction toward the desired relative position
    avoid: bool = True  # False: CV is ignored (a controller without velocity obstacles)


#: metres of slack in the pruning of far obstacle points (rounding of the distances is ~1e-14)
PRUNE_MARGIN = 1e-6


def reachable_velocities(v_current, p: VOParams) -> np.ndarray:
    """RV: a grid over ``{v : ||v - v_c|| <= a_max dt, ||v|| <= v_max}`` plus ``v_c`` and the
    nearest-to-zero reachable velocity (braking), (K, 2)."""
    vc = np.asarray(v_current, dtype=float)
    rad = p.a_max * p.dt
    s = np.linspace(-rad, rad, p.n_grid)
    gx, gy = np.meshgrid(s, s)
    cand = np.column_stack([gx.ravel(), gy.ravel()])
    cand = cand[np.einsum("ij,ij->i", cand, cand) <= rad * rad + 1e-12] + vc
    sp = np.linalg.norm(cand, axis=1)
    over = sp > p.v_max
    cand[over] *= (p.v_max / sp[over])[:, None]
    nv = np.linalg.norm(vc)
    brake = vc * max(0.0, nv - rad) / nv if nv > 0 else vc.copy()
    return np.unique(np.vstack([cand, vc[None], brake[None]]), axis=0)


def colliding_velocities(cand, robot_pos, obst_pts, obst_vel, radius: float, horizon: float):
    """CV membership of every candidate: True where moving at ``cand[k]`` for ``horizon``
    seconds brings the robot within ``radius`` of any obstacle point.

    Parameters
    ----------
    cand : (K, 2) candidate velocities
    robot_pos : (2,)
    obst_pts : (P, 2) obstacle points; obst_vel : (P, 2) their velocities
    """
    cand = np.asarray(cand, dtype=float).reshape(-1, 2)
    pts = np.asarray(obst_pts, dtype=float).reshape(-1, 2)
    vel = np.asarray(obst_vel, dtype=float).reshape(-1, 2)
    if pts.shape[0] == 0:
        return np.zeros(cand.shape[0], dtype=bool)
    d = pts - np.asarray(robot_pos, dtype=float)  # (P,2) relative position
    # a point further than radius + (|v|max + |v_p|) horizon can be reached by no candidate
    # within the horizon (|d - w t| >= |d| - |w| t): leaving it out changes no answer
    reach = (np.sqrt(np.max(np.sum(cand * cand, axis=1), initial=0.0))
             + np.sqrt(np.sum(vel * vel, axis=1))) * horizon
    near = np.sqrt(np.sum(d * d, axis=1)) - reach <= radius + PRUNE_MARGIN
    d, vel = d[near], vel[near]
    w = cand[:, None, :] - vel[None, :, :]  # (K,P,2) relative velocity
    ww = np.einsum("kpi,kpi->kp", w, w)
    dw = np.einsum("kpi,pi->kp", w, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        tstar = np.where(ww > 0, dw / ww, 0.0)
    tstar = np.clip(tstar, 0.0, horizon)
    closest = d[None, :, :] - w * tstar[..., None]
    dist2 = np.einsum("kpi,kpi->kp", closest, closest)
    return (dist2 < radius * radius).any(axis=1)


def guide_goal_velocity(guide_pos, guide_vel, robot_pos, offset, p: VOParams) -> np.ndarray:
    """``v_g = v_guide + gain * (x_guide + R(phi_guide) offset - x_robot)``, limited to v_max.

    ``offset`` is the desired robot position in the guide's frame (x along the guide's walking
    direction, y to its left); ``phi_guide`` is the direction of the guide's velocity (the
    world x axis while the guide stands).
    """
    gv = np.asarray(guide_vel, dtype=float)
    sp = np.linalg.norm(gv)
    phi = np.arctan2(gv[1], gv[0]) if sp > 0.1 else 0.0
    c, s = np.cos(phi), np.sin(phi)
    off = np.asarray(offset, dtype=float)
    target = np.asarray(guide_pos, dtype=float) + np.array(
        [c * off[0] - s * off[1], s * off[0] + c * off[1]]
    )
    vg = gv + p.gain * (target - np.asarray(robot_pos, dtype=float))
    n = np.linalg.norm(vg)
    if n > p.v_max:
        vg *= p.v_max / n
    return vg


def choose_velocity(v_current, v_goal, robot_pos, obst_pts, obst_vel, p: VOParams):
    """Pick ``v in RAV = RV \\ CV`` minimising ``||v - v_g||``.

    With ``p.avoid`` false the velocity obstacles are ignored (CV empty): the reachable
    velocity closest to ``v_g`` (the negative control of T-A2).

    Returns
    -------
    v : (2,) chosen velocity
    info : dict with ``rv`` (K, 2), ``cv`` (K,) bool mask, ``rav_empty`` bool.
        Fallback when RAV is empty (the robot is already too close to something): the
        reachable velocity of smallest speed (brake as hard as possible), flagged by
        ``rav_empty``.
    """
    rv = reachable_velocities(v_current, p)
    if p.avoid:
        cv = colliding_velocities(rv, robot_pos, obst_pts, obst_vel, p.robot_radius,
                                  p.horizon)
    else:
        cv = np.zeros(len(rv), dtype=bool)
    rav = ~cv
    if rav.any():
        k = np.flatnonzero(rav)
        j = k[np.argmin(np.linalg.norm(rv[k] - np.asarray(v_goal, dtype=float), axis=1))]
        return rv[j].copy(), {"rv": rv, "cv": cv, "rav_empty": False}
    j = int(np.argmin(np.linalg.norm(rv, axis=1)))
    return rv[j].copy(), {"rv": rv, "cv": cv, "rav_empty": True}
