"""Part 2 of the humanoid paper: walking and Algorithm 1 (H-F1, H-F7, H-C1, H-WPG).

Scenes are those of part 1 (``data/worlds/humanoid_room.json``):

* H-F1 (Fig. 1): the robot starts at the room's start pose facing the wall (parallel to the
  y axis, as in sec. 3) and walks 1 m straight ahead open loop. Its map is the **left
  cluster** only: the paper's Fig. 1 map has its points on the left ("discarding any
  orientations related to the right side of the y-axis", sec. 4, scenario 1).
  With ``f1_map='ptam'`` the map is PTAM's first map instead: every point of the room seen
  from both initial views (the start pose and 10 cm to the side, sec. 3).
* H-F7 / H-C1 (Figs. 6-7): the whole two-cluster map; the robot starts 4 m from the wall
  between the clusters, initialised facing the left or the right cluster; tasks: reach a
  target ``target_wall_m`` before the wall, straight ahead of the start (:func:`target_of`),
  and follow a circle (``CIRCLE``) whose immediate target is 3 deg ahead; controllers:
  Algorithm 1 ('persistent'), the centroid one and, as a negative control, one that turns to
  the target ('target').

The open choices of the closed loop that the paper does not fix are config fields (the
robustness study varies them): the target's distance to the wall, the gap between the two
clusters (``cluster_shift``), map points in that gap (``gap_points``), the orientation of
the eccentricity term (``eccentricity``), and in ``control`` the commitment between steps,
the isotropy hold, the lost threshold and the turning gains.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from repro.experiments.humanoid.perception import fig1_points, point_sources, room, start_pose
from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.controller import CONTROLLERS, ControlParams, Run, Task, run
from repro.humanoid.localization import observe
from repro.humanoid.preview import footstep_zmp_reference, preview_gains, track
from repro.humanoid.qp import WPGParams, zmp_margin
from repro.humanoid.walk import NO_SLIP, Slippage, Walker

__all__ = [
    "WalkConfig", "walk_config", "left_cluster_points", "ptam_map_points", "f1_points",
    "closed_loop_points", "init_pose", "target_of", "far_wall_y", "CIRCLE", "CIRCLE_MAX_TIME",
    "ECCENTRICITY", "ISOTROPIC", "JUMP_DEG", "task_of", "control_of", "loss_attribution",
    "open_loop_trial", "closed_loop_trial", "closed_loop_example", "summarise_f1", "wpg_demo",
    "preview_demo",
]

CIRCLE = {"centre": (4.0, 3.0), "radius": 1.0}  # through the start pose (our choice)
# a lap takes a few minutes: the robot walks partly sideways (it faces the map points, not
# the tangent), and sideways NAO steps are short
CIRCLE_MAX_TIME = 300.0
#: sign of the eccentricity weight: eq 7 as printed rewards it (Table 1 follows only so)
ECCENTRICITY = {"reward": 1.0, "penalise": -1.0}
GAP_SEED = 11  # the points of ``gap_points`` (their own seed)


@dataclass(frozen=True)
class WalkConfig:
    """Configuration of one walk (H-F1 open loop, or a closed-loop task of H-F7/H-C1)."""

    world: str = "humanoid_room.json"
    camera: HumanoidCamera = NAO
    wpg: WPGParams = field(default_factory=WPGParams)
    control: ControlParams = field(default_factory=ControlParams)
    slippage: Slippage = field(default_factory=Slippage)
    task: str = "straight"  # "straight" (H-F1), "reach" or "circle"
    controller: str = "open-loop"  # or "persistent", "centroid"
    init: str = "middle"  # initial heading: "middle" (start pose), "left", "right", "alternate"
    distance: float = 1.0  # open-loop walk length (m)
    target_wall_m: float = 2.0  # reach target: this far before the far wall, ahead of the start
    cluster_shift: float = 0.0  # each cluster moved this far away from the middle (m)
    gap_points: int = 0  # map points added on the wall between the clusters
    eccentricity: str = "reward"  # or "penalise" (the sign of w_e in eq 7)
    f1_map: str = "left"  # H-F1's map: the left cluster, or "ptam" (both initial views)
    compare: tuple = ("persistent", "centroid")  # H-C1/H-F7: the controller tested, baseline

    def __post_init__(self):
        if self.eccentricity not in ECCENTRICITY:
            raise ValueError(f"eccentricity: expected one of {tuple(ECCENTRICITY)}, got "
                             f"{self.eccentricity!r}")
        if self.f1_map not in ("left", "ptam"):
            raise ValueError(f"f1_map: expected 'left' or 'ptam', got {self.f1_map!r}")
        if not 0 < self.target_wall_m < 4:
            raise ValueError(f"target_wall_m: must be in (0, 4) m, got {self.target_wall_m!r}")
        if self.gap_points < 0:
            raise ValueError(f"gap_points: must be >= 0, got {self.gap_points!r}")
        if len(self.compare) != 2 or not set(self.compare) <= set(CONTROLLERS):
            raise ValueError(f"compare: expected two of {CONTROLLERS}, got {self.compare!r}")


def walk_config(**kw) -> WalkConfig:
    return replace(WalkConfig(), **kw)


def left_cluster_points(world) -> np.ndarray:
    """The Fig. 1 map: the map points of the left cluster."""
    return fig1_points(world)


def ptam_map_points(world, camera: HumanoidCamera = NAO, baseline: float = 0.10) -> np.ndarray:
    """PTAM's first map (sec. 3): the room's points seen from both initial views, the start
    pose and the pose ``baseline`` m to its side (a simulated stereo pair)."""
    p = start_pose(world)
    side = p + np.array([baseline * np.sin(p[2]), -baseline * np.cos(p[2]), 0.0])
    seen = [set(observe(world, world.map_points, q, camera, None, sigma_px=0.0)[0])
            for q in (p, side)]
    return world.map_points[sorted(seen[0] & seen[1])]


def f1_points(cfg, world) -> np.ndarray:
    """The map of H-F1's walks (``cfg.f1_map``)."""
    return ptam_map_points(world, cfg.camera) if cfg.f1_map == "ptam" else \
        left_cluster_points(world)


def far_wall_y(world) -> float:
    """y of the far wall (the polyline ``far``), which carries the posters."""
    ys = [q[1] for w in world.spec["walls"] if w["name"].startswith("far.")
          for q in (w["a"], w["b"])]
    return float(np.mean(ys))


def closed_loop_points(cfg, world) -> np.ndarray:
    """The map of H-F7/H-C1: the room's points, each cluster moved ``cluster_shift`` m away
    from the middle along the wall, plus ``gap_points`` points on the wall between them
    (uniform over the gap, at the posters' heights, from their own seed)."""
    pts = world.map_points.copy()
    src = point_sources(world)
    cl = world.spec["meta"]["clusters"]
    if cfg.cluster_shift:
        for name, sign in (("left", -1.0), ("right", 1.0)):
            pts[np.isin(src, cl[name]), 0] += sign * cfg.cluster_shift
    if cfg.gap_points:
        left = pts[np.isin(src, cl["left"]), 0].max()
        right = pts[np.isin(src, cl["right"]), 0].min()
        rng = np.random.default_rng(GAP_SEED)
        n = cfg.gap_points
        gap = np.column_stack([rng.uniform(left, right, n), np.full(n, far_wall_y(world)),
                               rng.uniform(0.3, 1.8, n)])
        pts = np.vstack([pts, gap])
    return pts


def target_of(cfg, world) -> tuple[float, float]:
    """The reach target: ``target_wall_m`` before the far wall, straight ahead of the start."""
    return (float(start_pose(world)[0]), far_wall_y(world) - cfg.target_wall_m)


def init_pose(world, init: str) -> np.ndarray:
    """Start pose facing the centroid of the ``init`` cluster ('middle': the start pose)."""
    p = start_pose(world)
    if init == "middle":
        return p
    if init not in ("left", "right"):
        raise ValueError(f"init: expected 'middle', 'left' or 'right', got {init!r}")
    pts = world.map_points[np.isin(point_sources(world), world.spec["meta"]["clusters"][init])]
    c = pts[:, :2].mean(axis=0)
    return np.array([p[0], p[1], float(np.arctan2(c[1] - p[1], c[0] - p[0]))])


def task_of(cfg: WalkConfig) -> Task:
    if cfg.task == "straight":
        return Task("straight", open_distance=cfg.distance)
    if cfg.task == "reach":
        return Task("reach", target=target_of(cfg, room(cfg.world)))
    if cfg.task == "circle":
        return Task("circle", centre=CIRCLE["centre"], radius=CIRCLE["radius"])
    raise ValueError(f"task: expected 'straight', 'reach' or 'circle', got {cfg.task!r}")


def _init(cfg: WalkConfig, seed: int) -> str:
    """'alternate': left for even seeds, right for odd ones."""
    if cfg.init == "alternate":
        return "left" if seed % 2 == 0 else "right"
    return cfg.init


def control_of(cfg: WalkConfig) -> ControlParams:
    """The controller's parameters: ``cfg.control`` with the eccentricity sign and, for the
    circle, its time limit."""
    w = cfg.control.weights
    cp = replace(cfg.control, weights=(ECCENTRICITY[cfg.eccentricity] * abs(w[0]), *w[1:]))
    return replace(cp, max_time=CIRCLE_MAX_TIME) if cfg.task == "circle" else cp


def _walk(cfg: WalkConfig, seed: int) -> tuple[Run, np.ndarray]:
    w = room(cfg.world)
    pts = f1_points(cfg, w) if cfg.task == "straight" else closed_loop_points(cfg, w)
    cp = control_of(cfg)
    return run(task_of(cfg), cfg.controller, w, pts, init_pose(w, _init(cfg, seed)), cfg.camera,
               np.random.default_rng(seed), wpg=cfg.wpg, cp=cp,
               slippage=cfg.slippage), pts


def _summary(r: Run, cfg: WalkConfig) -> dict:
    traj = np.array([[s["x"], s["y"]] for s in r.steps])
    start = traj[0]
    out = {"outcome": r.outcome, "n_visible_start": int(r.steps[0]["n_visible"]),
           "lost": r.outcome == "lost", "t": r.t, "steps": len(r.steps),
           "path_m": r.distance, "lost_distance_m": r.lost_distance,
           "final_x": traj[-1, 0], "final_y": traj[-1, 1],
           "net_m": float(np.hypot(*(traj[-1] - start)))}
    if cfg.task == "straight":
        heading0 = r.steps[0]["theta"]
        d = traj - start
        out["lateral_end_m"] = float(-np.sin(heading0) * d[-1, 0] + np.cos(heading0) * d[-1, 1])
        out["yaw_end_deg"] = float(np.degrees(r.steps[-1]["theta"] - heading0))
    elif cfg.task == "reach":
        target = target_of(cfg, room(cfg.world))
        out["target_err_m"] = float(np.hypot(*(traj[-1] - np.asarray(target))))
    return out


def open_loop_trial(cfg: WalkConfig, seed: int) -> dict:
    """H-F1: one open-loop straight walk of ``cfg.distance`` with slippage; whether and where
    it is first lost (it keeps walking after a loss, as in the paper's open-loop trials)."""
    w = room(cfg.world)
    pts = f1_points(cfg, w)
    r = run(task_of(cfg), "open-loop", w, pts, init_pose(w, cfg.init), cfg.camera,
            np.random.default_rng(seed), wpg=cfg.wpg, cp=cfg.control, slippage=cfg.slippage,
            stop_when_lost=False)
    out = _summary(r, cfg)
    out["localized"] = bool(np.isnan(r.lost_distance))
    return out


#: eq 1 is called nearly isotropic when lambda_2 / lambda_1 >= ISOTROPIC (the leading
#: eigenvector then turns by tens of degrees for a small change of the points)
ISOTROPIC = 0.8
#: a jump of the commanded heading by more than JUMP_DEG within the last 3 steps before a
#: loss counts as a change of direction that decided it
JUMP_DEG = 30.0


def loss_attribution(steps: list, outcome: str) -> dict:
    """What preceded a loss, from the recorded steps of a walk (Algorithm 1's log).

    ``loss``: "" when not lost; else "winner change" (the commanded heading jumped by more
    than :data:`JUMP_DEG` in the last 3 steps and the direction taken, left/middle/right,
    changed at the jump), "angle flip" (it jumped while the same direction stayed taken: the
    direction itself turned) or "points leaving" (no such jump: the points left the view
    while the robot held its course). ``iso_at_jump``: lambda_2 / lambda_1 of eq 1 at the
    jump (NaN without one); ``iso_frac``: share of the steps with a nearly isotropic eq 1.
    """
    ctl = [s for s in steps if "heading" in s]
    ratios = np.array([s["eig_ratio"] for s in ctl if "eig_ratio" in s])
    out = {"loss": "", "iso_at_jump": float("nan"),
           "iso_frac": float(np.mean(ratios >= ISOTROPIC)) if len(ratios) else float("nan")}
    if outcome != "lost":
        return out
    last = ctl[-4:]
    heads = np.array([s["heading"] for s in last])
    jumps = np.abs(np.angle(np.exp(1j * np.diff(heads)))) if len(heads) > 1 else np.zeros(0)
    if not len(jumps) or jumps.max() <= np.radians(JUMP_DEG):
        out["loss"] = "points leaving"
        return out
    k = int(np.argmax(jumps))
    before, after = last[k], last[k + 1]
    taken = [s.get("taken", s.get("best")) for s in (before, after)]
    out["loss"] = "winner change" if taken[0] != taken[1] else "angle flip"
    out["iso_at_jump"] = float(after.get("eig_ratio", np.nan))
    return out


def closed_loop_trial(cfg: WalkConfig, seed: int) -> dict:
    """H-F7/H-C1: one closed-loop task; success = reached / completed without being lost."""
    r, _ = _walk(cfg, seed)
    out = _summary(r, cfg)
    out["success"] = r.outcome in ("reached", "completed")
    out["init"] = _init(cfg, seed)
    # did the commanded heading jump by more than 30 deg in the last 3 steps before a loss
    # (the winning direction switching to the other cluster)?
    heads = [s["heading"] for s in r.steps if "heading" in s][-4:]
    jumps = np.abs(np.angle(np.exp(1j * np.diff(heads)))) if len(heads) > 1 else np.zeros(1)
    out["switch_before_loss"] = bool(r.outcome == "lost" and jumps.max() > np.radians(30))
    out.update(loss_attribution(r.steps, r.outcome))
    return out


def closed_loop_example(cfg: WalkConfig, seed: int) -> tuple[Run, np.ndarray]:
    """The :class:`~repro.humanoid.controller.Run` (with logs) and map of one walk."""
    if cfg.task == "straight":
        w = room(cfg.world)
        pts = f1_points(cfg, w)
        return run(task_of(cfg), "open-loop", w, pts, init_pose(w, cfg.init), cfg.camera,
                   np.random.default_rng(seed), wpg=cfg.wpg, cp=cfg.control,
                   slippage=cfg.slippage, stop_when_lost=False), pts
    return _walk(cfg, seed)


def summarise_f1(df, n_group: int = 8) -> dict:
    """Counts of H-F1: the first ``n_group`` walks, and all walks in groups of ``n_group``."""
    first = df.iloc[:n_group]
    lost1 = first[~first["localized"]]["lost_distance_m"]
    groups = np.arange(len(df)) // n_group
    per_group = df.groupby(groups)["localized"].sum()
    lost = df[~df["localized"]]["lost_distance_m"]
    return {
        "n_first": int(len(first)), "localized_first": int(first["localized"].sum()),
        "lost_mean_first_m": float(lost1.mean()) if len(lost1) else float("nan"),
        "lost_std_first_m": float(lost1.std(ddof=1)) if len(lost1) > 1 else float("nan"),
        "n_walks": int(len(df)), "n_groups": int(per_group.size),
        "frac_localized": float(df["localized"].mean()),
        "median_localized_per_8": float(per_group.median()),
        "lost_mean_m": float(lost.mean()) if len(lost) else float("nan"),
        "lost_std_m": float(lost.std(ddof=1)) if len(lost) > 1 else float("nan"),
        "lateral_end_mean_m": float(df["lateral_end_m"].mean()),
        "yaw_end_mean_deg": float(df["yaw_end_deg"].mean()),
        "frac_right": float((df["lateral_end_m"] < 0).mean()),
        "n_visible_start": int(df["n_visible_start"].median()),
        **persistence_vs_side(df, n_group),
    }


def persistence_vs_side(df, n_group: int = 8) -> dict:
    """Sec. 3: "the most successful attempt is the one oriented towards the left".

    The persistence of a walk is the distance walked localized (to the first loss, or the
    whole walk); ``longest_is_leftmost``: whether, among the first ``n_group`` walks, the
    most persistent one ends furthest to the left (a tie in persistence counts if any of
    the tied walks is the leftmost); ``rank_corr_left``: Spearman's correlation between the
    lateral end position (left positive) and the persistence over all walks.
    """
    pers = np.where(df["localized"], df["path_m"], df["lost_distance_m"])
    first, lat = pers[:n_group], df["lateral_end_m"].to_numpy()
    best = np.flatnonzero(first == first.max())
    left = int(np.argmax(lat[:n_group]))
    rank = pd.Series(pers).rank().corr(pd.Series(lat).rank())
    return {"longest_is_leftmost": bool(left in best), "rank_corr_left": float(rank)}


def wpg_demo(params: WPGParams | None = None, n_samples: int = 48, v=(0.1, 0.0),
             yaw_rate: float = 0.0) -> dict:
    """A few steps of the velocity-reference WPG without slippage: CoM, ZMP, footprints and
    the smallest ZMP slack of every QP solution (>= 0: inside its support polygon)."""
    params = params or WPGParams()
    w = Walker.start(params, (0.0, 0.0, 0.0), NO_SLIP)
    margins, zmp_plan = [], []
    for _ in range(n_samples):
        sup = w.support
        w.step(np.asarray(v, float), yaw_rate, None)
        margins.append(float(zmp_margin(params, w.last_plan, sup).min()))
        zmp_plan.append(w.last_plan.zmp[0])
    return {"com": np.array(w.log["com"]), "zmp": np.array(w.log["zmp"]),
            "footprints": np.array(w.footprints), "margins": np.array(margins),
            "t": np.array(w.log["t"]), "params": params}


def preview_demo(T: float = 0.01, h: float = 0.26, step_length: float = 0.08,
                 width: float = 0.05, n_steps: int = 6, step_time: float = 0.8,
                 preview_s: float = 1.6) -> dict:
    """Kajita's preview control on the ZMP reference of ``n_steps`` given footsteps."""
    from repro.humanoid.cart_table import CartTable
    model = CartTable(T, h)
    gains = preview_gains(model, int(round(preview_s / T)))
    feet = np.array([[k * step_length, width * (1 if k % 2 else -1)] for k in range(n_steps)])
    feet[0, 1] = 0.0
    feet = np.vstack([feet, [(n_steps - 1) * step_length, 0.0]])
    ref = footstep_zmp_reference(feet, int(round(step_time / T)), n_final=int(1.0 / T))
    out = {ax: track(model, gains, ref[:, i]) for i, ax in enumerate("xy")}
    return {"ref": ref, "x": out["x"], "y": out["y"], "T": T, "feet": feet, "gains": gains}
