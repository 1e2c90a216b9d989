"""Part 2 of the humanoid paper: walking and Algorithm 1 (H-F1, H-F7, H-C1, H-WPG).

Scenes are those of part 1 (``data/worlds/humanoid_room.json``):

* H-F1 (Fig. 1): the robot starts at the room's start pose facing the wall (parallel to the
  y axis, as in sec. 3) and walks 1 m straight ahead open loop. Its map is the **left
  cluster** only: the paper's Fig. 1 map has its points on the left ("discarding any
  orientations related to the right side of the y-axis", sec. 4, scenario 1).
* H-F7 / H-C1 (Figs. 6-7): the whole two-cluster map; the robot starts 4 m from the wall
  between the clusters, initialised facing the left or the right cluster; tasks: reach a
  target (``REACH_TARGET``) and follow a circle (``CIRCLE``) whose immediate target is 3 deg
  ahead; controllers: Algorithm 1 ('persistent') and the centroid one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from repro.experiments.humanoid.perception import point_sources, room, start_pose
from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.controller import ControlParams, Run, Task, run
from repro.humanoid.preview import footstep_zmp_reference, preview_gains, track
from repro.humanoid.qp import WPGParams, zmp_margin
from repro.humanoid.walk import NO_SLIP, Slippage, Walker

__all__ = [
    "WalkConfig", "walk_config", "left_cluster_points", "init_pose", "REACH_TARGET", "CIRCLE",
    "CIRCLE_MAX_TIME",
    "task_of", "open_loop_trial", "closed_loop_trial", "closed_loop_example", "summarise_f1",
    "wpg_demo", "preview_demo",
]

REACH_TARGET = (4.0, 4.5)  # 2.5 m ahead of the start, 1.5 m before the wall (our choice)
CIRCLE = {"centre": (4.0, 3.0), "radius": 1.0}  # through the start pose (our choice)
# a lap takes a few minutes: the robot walks partly sideways (it faces the map points, not
# the tangent), and sideways NAO steps are short
CIRCLE_MAX_TIME = 300.0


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


def walk_config(**kw) -> WalkConfig:
    return replace(WalkConfig(), **kw)


def left_cluster_points(world) -> np.ndarray:
    """The Fig. 1 map: the map points of the left cluster."""
    walls = world.spec["meta"]["clusters"]["left"]
    return world.map_points[np.isin(point_sources(world), walls)]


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
        return Task("reach", target=REACH_TARGET)
    if cfg.task == "circle":
        return Task("circle", centre=CIRCLE["centre"], radius=CIRCLE["radius"])
    raise ValueError(f"task: expected 'straight', 'reach' or 'circle', got {cfg.task!r}")


def _init(cfg: WalkConfig, seed: int) -> str:
    """'alternate': left for even seeds, right for odd ones."""
    if cfg.init == "alternate":
        return "left" if seed % 2 == 0 else "right"
    return cfg.init


def _walk(cfg: WalkConfig, seed: int) -> tuple[Run, np.ndarray]:
    w = room(cfg.world)
    pts = left_cluster_points(w) if cfg.task == "straight" else w.map_points
    cp = replace(cfg.control, max_time=CIRCLE_MAX_TIME) if cfg.task == "circle" else cfg.control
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
        out["target_err_m"] = float(np.hypot(*(traj[-1] - np.asarray(REACH_TARGET))))
    return out


def open_loop_trial(cfg: WalkConfig, seed: int) -> dict:
    """H-F1: one open-loop straight walk of ``cfg.distance`` with slippage; whether and where
    it is first lost (it keeps walking after a loss, as in the paper's open-loop trials)."""
    w = room(cfg.world)
    pts = left_cluster_points(w)
    r = run(task_of(cfg), "open-loop", w, pts, init_pose(w, cfg.init), cfg.camera,
            np.random.default_rng(seed), wpg=cfg.wpg, cp=cfg.control, slippage=cfg.slippage,
            stop_when_lost=False)
    out = _summary(r, cfg)
    out["localized"] = bool(np.isnan(r.lost_distance))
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
    return out


def closed_loop_example(cfg: WalkConfig, seed: int) -> tuple[Run, np.ndarray]:
    """The :class:`~repro.humanoid.controller.Run` (with logs) and map of one walk."""
    if cfg.task == "straight":
        w = room(cfg.world)
        pts = left_cluster_points(w)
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
    }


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
