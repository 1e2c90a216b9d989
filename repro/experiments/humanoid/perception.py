"""Persistent visual localization of a humanoid (Martínez, Castelán, Arechavaleta), part 1.

Scenes, trials and analyses for the perception items: PnP localization (H-M1), promising
directions in two scenarios (H-F2), the weight-selection approach (H-F3), Table 1 recomputed
from the paper's printed criteria and on our scenarios (H-T1), and the predicted views (H-F4).
The notebook ``05_humanoid_persistent_localization`` and the tests call these.

Scenes
------
``data/worlds/humanoid_room.json``: the Fig. 6 setting: a wall 4 m ahead of the robot with two
clusters of mapped points (posters, a cabinet, a box). Scenario 1 is the Fig. 1 map, the
room's left cluster (``scenario_map='fig1'``; ``'room'``: both clusters); scenario 2 adds 100
random points towards the right (``meta.scenario2``, drawn from its own seed).
``data/worlds/humanoid_object.json``: the Fig. 3 setting: a cloud of points on an object that
the camera walks towards, lifted so that its centroid is at the camera's height
(``object_height='eye'``: the optical axis through the centroid) or on the floor.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pandas as pd

from repro.humanoid.camera import NAO, HumanoidCamera
from repro.humanoid.criteria import WEIGHTS, goodness, view_criteria
from repro.humanoid.directions import promising_directions, walking_plane
from repro.humanoid.evaluate import SIDES, evaluate_pose
from repro.humanoid.localization import localize, pose_error
from repro.humanoid.views import project_views, view_matrices
from repro.paths import DATA
from repro.world import load_world

__all__ = [
    "HumanoidConfig", "default_config", "room", "object_world", "start_pose", "scenario_points",
    "situations", "point_sources", "cluster_bearings", "directions_in_scenarios",
    "evaluate_scenarios", "fig1_points", "S2_BOXES", "PAPER_TABLE1", "recompute_table1",
    "single_entry_fixes",
    "approach", "approach_summary", "trial", "pnp_noise_sweep",
]


@dataclass(frozen=True)
class HumanoidConfig:
    """Parameters (the paper's where it gives them, ours otherwise; see the notebook).

    Attributes
    ----------
    world, object_world : world specs relative to ``data/worlds``.
    camera : the NAO top camera (:mod:`repro.humanoid.camera`).
    horizon : translation of the synthetic views, m (paper, sec. 5.2: 1 m).
    weights : (w_e, w_d, w_p) (paper, sec. 5.1: 0.5, 0.4, 0.1).
    walk_m : distance walked straight ahead for the second situation of Fig. 2 (paper: ~1 m).
    sigma_px : pixel noise of the observations; sigmas : the noise sweep of H-M1.
    scenario_map : "fig1" (scenario 1 = the Fig. 1 map, the left cluster) or "room".
    s2_box : where scenario 2's 100 points lie (a key of :data:`S2_BOXES`).
    directions : "eq1" (eqs 1-3) or "random" (three random directions in front, a negative
        control drawn from ``random_seed``).
    object_height : "eye" (the cloud's centroid ``object_offset_m`` below the optical axis)
        or "floor" (the object on the floor; H-F3).
    image_bounds : count only points inside the image (sec. 5); False for a control.
    dispersion : "scatter" (eq 6 as printed, U^T U) or "covariance" (U^T U / n, a control).
    """

    world: str = "humanoid_room.json"
    object_world: str = "humanoid_object.json"
    camera: HumanoidCamera = NAO
    horizon: float = 1.0
    weights: tuple = WEIGHTS
    walk_m: float = 1.0
    sigma_px: float = 1.0
    sigmas: tuple = field(default=(0.0, 0.5, 1.0, 2.0, 4.0))
    scenario_map: str = "fig1"
    s2_box: str = "ours"
    directions: str = "eq1"
    random_seed: int = 0
    object_height: str = "eye"
    object_offset_m: float = 0.0
    image_bounds: bool = True
    dispersion: str = "scatter"

    def __post_init__(self):
        for name, ok in (("scenario_map", ("fig1", "room")), ("s2_box", tuple(S2_BOXES)),
                         ("directions", ("eq1", "random")),
                         ("object_height", ("eye", "floor")),
                         ("dispersion", ("scatter", "covariance"))):
            if getattr(self, name) not in ok:
                raise ValueError(f"{name}: expected one of {ok}, got {getattr(self, name)!r}")


def default_config() -> HumanoidConfig:
    return HumanoidConfig()


@lru_cache(maxsize=4)
def room(name: str = HumanoidConfig.world):
    """The two-cluster room (built once per process; its map points are fixed by its seed)."""
    return load_world(DATA / "worlds" / name)


@lru_cache(maxsize=4)
def object_world(name: str = HumanoidConfig.object_world):
    return load_world(DATA / "worlds" / name)


def start_pose(world) -> np.ndarray:
    """The robot's initial camera base pose (``meta.start_pose``)."""
    return np.array(world.spec["meta"]["start_pose"], float)


#: where scenario 2's points may lie (x, y ranges, m): ours (``meta.scenario2``) and the
#: variants of H-T1-sim's deciding experiment, nearer the robot and nearer the wall
S2_BOXES = {"ours": None, "near": ((5.0, 7.8), (2.5, 4.0)), "far": ((5.0, 7.8), (4.0, 5.8))}


def fig1_points(world) -> np.ndarray:
    """The Fig. 1 map: the map points of the room's left cluster."""
    walls = world.spec["meta"]["clusters"]["left"]
    return world.map_points[np.isin(point_sources(world), walls)]


def scenario_points(world, scenario: int, base: str = "room", box: str = "ours") -> np.ndarray:
    """Map points of scenario 1 (``base``: the room's map, or ``'fig1'`` its left cluster) or
    2 (plus ``meta.scenario2``'s random points, in ``S2_BOXES[box]`` if given)."""
    pts = fig1_points(world) if base == "fig1" else world.map_points
    if scenario == 1:
        return pts
    if scenario != 2:
        raise ValueError(f"scenario: expected 1 or 2, got {scenario!r}")
    s = dict(world.spec["meta"]["scenario2"])
    if S2_BOXES[box] is not None:
        s["x"], s["y"] = S2_BOXES[box]
    rng = np.random.default_rng(s["seed"])
    extra = np.column_stack([rng.uniform(*s[k], s["count"]) for k in ("x", "y", "z")])
    return np.vstack([pts, extra])


def situations(cfg: HumanoidConfig, world) -> dict[str, np.ndarray]:
    """The two situations of Fig. 2: at the start and after walking ``walk_m`` straight ahead."""
    p = start_pose(world)
    walked = p + np.array([cfg.walk_m * np.cos(p[2]), cfg.walk_m * np.sin(p[2]), 0.0])
    return {"start": p, "walked": walked}


def point_sources(world) -> np.ndarray:
    """For each map point of the world, the wall it was generated on ("" for listed points)."""
    names = []
    for m in world.spec["map_points"]:
        names += [m["wall"]] * m["count"] if "wall" in m else [""] * len(m["points"])
    return np.array(names)


def cluster_bearings(world, pose, eye_height: float) -> dict[str, tuple[float, float]]:
    """Walking-plane angle interval (min, max, rad) of each cluster of ``meta.clusters``."""
    src = point_sources(world)
    out = {}
    for name, walls in world.spec["meta"]["clusters"].items():
        X, _ = walking_plane(world.map_points[np.isin(src, walls)], pose, eye_height)
        th = np.arctan2(X[:, 1], X[:, 0])
        out[name] = (float(th.min()), float(th.max())) if len(th) else (np.nan, np.nan)
    return out


def directions_in_scenarios(cfg: HumanoidConfig) -> pd.DataFrame:
    """theta_l, theta_m, theta_r (deg) per scenario and situation, with the cluster tests
    (``directions='random'``: three random angles in (0, 180) deg instead, sorted)."""
    w = room(cfg.world)
    rng = np.random.default_rng(cfg.random_seed)
    rows = []
    for sit, pose in situations(cfg, w).items():
        bear = cluster_bearings(w, pose, cfg.camera.eye_height)
        for sc in (1, 2):
            X, _ = walking_plane(scenario_points(w, sc, cfg.scenario_map, cfg.s2_box), pose,
                                 cfg.camera.eye_height)
            th = promising_directions(X).thetas if cfg.directions == "eq1" else \
                np.sort(rng.uniform(0.0, np.pi, 3))[::-1]
            rows.append({
                "situation": sit, "scenario": sc, "n_front": len(X),
                **{f"theta_{k}_deg": float(np.degrees(t)) for k, t in zip("lmr", th,
                                                                          strict=True)},
                "l_in_left": bool(bear["left"][0] <= th[0] <= bear["left"][1]),
                "r_in_right": bool(bear["right"][0] <= th[2] <= bear["right"][1]),
            })
    return pd.DataFrame(rows)


def evaluate_scenarios(cfg: HumanoidConfig, situation: str = "start") -> dict:
    """:func:`repro.humanoid.evaluate.evaluate_pose` for both scenarios in one situation."""
    w = room(cfg.world)
    pose = situations(cfg, w)[situation]
    return {sc: evaluate_pose(scenario_points(w, sc, cfg.scenario_map, cfg.s2_box), pose,
                              cfg.camera, cfg.horizon, cfg.weights) for sc in (1, 2)}


# --------------------------------------------------------------------------- Table 1

# The paper's Table 1 as printed: (e, d, p, goodness) per scenario and direction. These are
# the paper's data, used only as the input of the recomputation (H-T1) and for comparison.
PAPER_TABLE1 = {
    1: {"left": (162, 1.71, 39, 0.51), "middle": (245, 2.67, 49, 0.76),
        "right": (156, 0.84, 34, 0.38)},
    2: {"left": (233, 2.69, 49, 0.69), "middle": (154, 1.44, 32, 0.39),
        "right": (175, 2.93, 71, 0.62)},
}
# half of the last printed digit: e in whole pixels, d to 0.01, p exact counts, f to 0.01
ROUNDING = np.array([0.5, 0.005, 0.0])
F_ROUNDING = 0.005


def _goodness_bounds(C: np.ndarray, weights) -> tuple[np.ndarray, np.ndarray]:
    """Min and max of each f_i over inputs within C +- ROUNDING.

    f_i increases with its own row's entries and decreases with the other rows' (the column
    norms grow), so the extremes are at those corners of the rounding box.
    """
    lo, hi = [], []
    for i in range(len(C)):
        a = C + ROUNDING
        a[i] = C[i] - ROUNDING
        b = C - ROUNDING
        b[i] = C[i] + ROUNDING
        lo.append(goodness(np.clip(a, 0, None), weights)[i])
        hi.append(goodness(np.clip(b, 0, None), weights)[i])
    return np.array(lo), np.array(hi)


def recompute_table1(weights=WEIGHTS, table=None) -> pd.DataFrame:
    """Goodness of Table 1 recomputed from its printed (e, d, p) with eq 7 (per scenario).

    Columns: printed and recomputed f, the range of f over inputs within their rounding, and
    whether the printed f follows (exactly after rounding, or within the rounding range).
    """
    table = PAPER_TABLE1 if table is None else table
    rows = []
    for sc, entries in table.items():
        C = np.array([entries[s][:3] for s in SIDES], float)
        printed = np.array([entries[s][3] for s in SIDES], float)
        f = goodness(C, weights)
        lo, hi = _goodness_bounds(C, weights)
        for k, side in enumerate(SIDES):
            rows.append({
                "scenario": sc, "direction": side, "e": C[k, 0], "d": C[k, 1], "p": C[k, 2],
                "f_printed": printed[k], "f_recomputed": f[k], "f_min": lo[k], "f_max": hi[k],
                "follows_rounded": bool(round(f[k], 2) == printed[k]),
                "follows_within_rounding": bool(lo[k] <= printed[k] + F_ROUNDING
                                                and hi[k] >= printed[k] - F_ROUNDING),
                "winner_printed": SIDES[int(np.argmax(printed))],
                "winner_recomputed": SIDES[int(np.argmax(f))],
            })
    return pd.DataFrame(rows)


def single_entry_fixes(scenario: int, weights=WEIGHTS, table=None) -> list[dict]:
    """Single printed inputs which, changed alone, would make all three printed f follow.

    Searches every (direction, criterion) of the scenario over a grid (e: 0-500 px by 0.5;
    d: 0-10 by 0.005; p: 0-300 by 1) and returns the entries with the value range that works.
    """
    table = PAPER_TABLE1 if table is None else table
    C = np.array([table[scenario][s][:3] for s in SIDES], float)
    printed = np.array([table[scenario][s][3] for s in SIDES], float)
    grids = (np.arange(0, 500.25, 0.5), np.arange(0, 10.0025, 0.005), np.arange(0, 301.0))
    out = []
    for i, side in enumerate(SIDES):
        for k, name in enumerate(("e", "d", "p")):
            ok = []
            for v in grids[k]:
                C2 = C.copy()
                C2[i, k] = v
                if np.all(np.abs(goodness(C2, weights) - printed) <= F_ROUNDING + 1e-12):
                    ok.append(v)
            if ok:
                out.append({"direction": side, "criterion": name, "printed": C[i, k],
                            "works_from": min(ok), "works_to": max(ok)})
    return out


# --------------------------------------------------------------------------- weights (Fig. 3)

def approach(cfg: HumanoidConfig) -> tuple[pd.DataFrame, np.ndarray, list]:
    """Fig. 3: the camera walks towards the object cloud's centroid in 1 cm steps.

    Returns a frame with one row per pose (horizontal distance to the centroid, e, d, p, the
    unit-length normalised criteria as in eq 7 and the weighted ones), the cloud, and the
    pixels of every view.
    """
    w = object_world(cfg.object_world)
    a = w.spec["meta"]["approach"]
    pts = w.map_points.copy()
    if cfg.object_height == "eye":  # the optical axis through (or above) the centroid
        pts[:, 2] += cfg.camera.eye_height - cfg.object_offset_m - pts[:, 2].mean()
    centroid = pts.mean(axis=0)
    n = int(a["n_poses"])
    dist = a["start_m"] - a["step_m"] * np.arange(n)  # 2.00, 1.99, ..., 0.21: 180 poses
    poses = np.column_stack([np.full(n, centroid[0]), centroid[1] - dist,
                             np.full(n, np.pi / 2)])
    mats = np.concatenate([view_matrices(p, [p[2]], 0.0, cfg.camera.K, cfg.camera.eye_height)
                           for p in poses])
    views = project_views(pts, mats, cfg.camera.image_size) if cfg.image_bounds else \
        _project_in_front(pts, mats)
    C = np.array([view_criteria(uv, cfg.camera.image_size) for uv in views])
    norms = np.sqrt((C ** 2).sum(axis=0))
    Cn = C / np.where(norms > 0, norms, 1.0)
    df = pd.DataFrame({"distance_m": dist, "e": C[:, 0], "d": C[:, 1], "p": C[:, 2],
                       "e_n": Cn[:, 0], "d_n": Cn[:, 1], "p_n": Cn[:, 2]})
    for k, name in enumerate(("e", "d", "p")):
        df[f"{name}_w"] = cfg.weights[k] * df[f"{name}_n"]
    return df, pts, views


def _project_in_front(points, mats) -> list[np.ndarray]:
    """Pixels of every point in front of each camera, inside the image or not (a control:
    sec. 5 counts only the points inside the image)."""
    X = np.column_stack([points, np.ones(len(points))])
    out = []
    for m in mats:
        q = X @ m.T
        front = q[:, 2] > 1e-6
        out.append(q[front, :2] / q[front, 2:3])
    return out


def approach_summary(df: pd.DataFrame) -> dict:
    """Peaks of e and d, their crossing, and when the population falls (H-F3)."""
    ie, id_ = int(df["e"].idxmax()), int(df["d"].idxmax())
    lo, hi = sorted((ie, id_))
    diff = (df["e_n"] - df["d_n"]).to_numpy()
    seg = np.arange(lo, hi + 1)
    ic = int(seg[np.argmin(np.abs(diff[seg]))])
    p = df["p"].to_numpy()
    falls = np.flatnonzero(p < p.max())
    first_fall = int(falls[falls > int(np.argmax(p))][0]) if np.any(falls > np.argmax(p)) \
        else len(p) - 1
    return {
        "n_poses": len(df), "dist_e_peak": float(df["distance_m"][ie]),
        "dist_d_peak": float(df["distance_m"][id_]), "dist_crossing": float(df["distance_m"][ic]),
        "i_e_peak": ie, "i_d_peak": id_, "i_crossing": ic,
        "p_max": float(p.max()), "p_at_d_peak_frac": float(p[id_] / p.max()),
        "p_last_over_d_peak": float(p[-1] / max(p[id_], 1)),
        "dist_p_falls": float(df["distance_m"][first_fall]),
    }


# --------------------------------------------------------------------------- PnP (H-M1)

def trial(config: HumanoidConfig, seed: int) -> list[dict]:
    """PnP at the start pose of scenario 1 at each noise level of ``config.sigmas``.

    The levels share one draw of standard-normal pixel noise (scaled by sigma) and one RANSAC
    seed, so the rows of a trial differ only by the noise level (common random numbers).
    """
    w = room(config.world)
    pose = start_pose(w)
    rows = []
    for s in config.sigmas:
        loc = localize(w, w.map_points, pose, config.camera, np.random.default_rng(seed),
                       sigma_px=s)
        pos, head = pose_error(loc.pose, pose) if not loc.lost else (np.nan, np.nan)
        rows.append({"sigma_px": s, "lost": loc.lost, "n_visible": loc.n_visible,
                     "n_inliers": loc.n_inliers, "pos_err_m": pos, "head_err_deg":
                     np.degrees(head), "height_err_m": abs(loc.height - config.camera.eye_height),
                     "rms_px": loc.rms_px})
    return rows


def pnp_noise_sweep(cfg: HumanoidConfig, n_trials: int, root_seed: int = 0) -> pd.DataFrame:
    """:func:`trial` over ``n_trials`` seeds (SeedSequence children of ``root_seed``)."""
    seeds = np.random.SeedSequence(root_seed).spawn(n_trials)
    rows = []
    for k, ss in enumerate(seeds):
        for r in trial(cfg, int(ss.generate_state(1)[0])):
            rows.append({"trial": k, **r})
    return pd.DataFrame(rows)
