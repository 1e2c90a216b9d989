"""Runs of the Kluge 2002 experiments: the station (T-C1, T-A2, T-F4), the parking place
(T-F3) and the obstruction scenarios (T-A1).

Functions ``trial_*`` are top-level so that :func:`repro.runner.run_trials` can pickle them.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np

from repro.experiments.kluge.analysis import (
    correspondence_errors,
    following_stats,
    person_tracks,
)
from repro.experiments.kluge.scene import CycleLog, Scene, SceneConfig
from repro.experiments.kluge.worlds import PARKING_ROUTE, parking_spec, station_spec
from repro.geometry import wrap_angle
from repro.tracking.association import cost_matrix
from repro.tracking.obstruction import ObstructionMonitor, ObstructionParams
from repro.world import load_spec

__all__ = ["run_station", "trial_tc1", "trial_following", "run_guide", "trial_guide",
           "GuideConfig", "run_obstruction",
           "COST_PARTS", "scale_config", "run_scale", "scale_summary", "trial_scale"]


def _station_scene(cfg: SceneConfig, seed: int) -> Scene:
    spec = station_spec(cfg, seed)
    meta = spec["meta"]
    route = meta["guide_route"] if cfg.guide else None
    return Scene(cfg, spec, seed, meta["robot_start"], guide_route=route)


def run_station(cfg: SceneConfig, seed: int, progress=None) -> Scene:
    """Run the station scene for ``cfg.n_cycles`` cycles; returns the scene with its log."""
    sc = _station_scene(cfg, seed)
    it = range(cfg.n_cycles)
    if progress is not None:
        it = progress(it)
    for _ in it:
        sc.step_cycle()
    return sc


def trial_tc1(cfg: SceneConfig, seed: int) -> list[dict]:
    """T-C1 trial: the same scans tracked by every method, scored with CLEAR-MOT and by the
    correspondence errors between consecutive scans
    (:func:`~repro.experiments.kluge.analysis.correspondence_errors`)."""
    sc = run_station(cfg, seed)
    n_obj = [len(c.cog) for c in sc.log]
    out = []
    for m in cfg.methods:
        r = {"method": m, "scan_hz": cfg.scan_hz, **sc.mot(m), **correspondence_errors(sc, m)}
        r["objects_per_scan"] = float(np.mean(n_obj))
        out.append(r)
    return out


#: The parts of a cycle whose cost the scale run reports (keys of ``CycleLog.cost``).
COST_PARTS = ("world", "scan", "segmentation", "association")


def scale_config(n_people: int = 500, n_cycles: int = 90) -> SceneConfig:
    """The station at scale (T-C2): ``n_people`` pedestrians, the flow tracker only, no
    guide; ``n_cycles`` at the paper's 3 Hz (90 cycles = 30 s, a T-C1 trial's length)."""
    return SceneConfig(n_people=n_people, n_cycles=n_cycles, methods=("flow",), guide=False)


def run_scale(cfg: SceneConfig, seed: int) -> Scene:
    """The station scene of ``cfg`` with the wheelchair standing at its start pose: each
    cycle steps the crowd, scans, extracts objects and tracks them (no controller, so the
    cycle's cost is the tracker's and the world's)."""
    sc = _station_scene(cfg, seed)
    for _ in range(cfg.n_cycles):
        sc.step_cycle(drive=False)
    return sc


def scale_summary(sc: Scene, method: str = "flow") -> dict:
    """Per-cycle cost (ms, median over the cycles, by part of :data:`COST_PARTS` and in
    total), objects per scan, the mean number of previous-scan objects inside the local
    search of an object (``gate_candidates``), the number of times a person came back into
    view after being hidden (``reappearances``) and CLEAR-MOT of ``method`` for a run of
    :func:`run_scale`."""
    log = sc.log
    cost = {f"{k}_ms": 1e3 * float(np.median([c.cost[k] for c in log]))
            for k in (*COST_PARTS, "total")}
    # people who come back into view after a gap: without coasting each gets a new track
    vis = np.array([c.gt_visible for c in log], dtype=bool)
    seen_before = np.maximum.accumulate(vis, axis=0)
    back = int((vis[1:] & ~vis[:-1] & seen_before[:-1]).sum())
    # how many objects of the previous scan lie within the local search of each object
    cand = [(cost_matrix(a.cog, b.cog) <= sc.cfg.gate).sum(axis=0)
            for a, b in zip(log[:-1], log[1:], strict=True) if len(a.cog) and len(b.cog)]
    return {"n_people": sc.cfg.n_people, "n_cycles": len(log),
            "objects_per_scan": float(np.mean([len(c.cog) for c in log])),
            "max_objects_per_scan": int(max(len(c.cog) for c in log)),
            "visible_per_scan": float(np.mean([c.gt_visible.sum() for c in log])),
            "gate_candidates": float(np.mean(np.concatenate(cand))) if cand else float("nan"),
            "reappearances": back,
            "person_tracks": person_tracks(sc, method), "tracks": len(sc.trackers[method].tracks),
            **cost, **sc.mot(method)}


def trial_scale(cfg: SceneConfig, seed: int) -> dict:
    """T-C2 at scale: :func:`run_scale` summarised by :func:`scale_summary`."""
    return scale_summary(run_scale(cfg, seed))


def trial_following(cfg: SceneConfig, seed: int) -> dict:
    """T-A2 trial: the station run of ``cfg`` (guide following), summarised by
    :func:`repro.experiments.kluge.analysis.following_stats`."""
    return following_stats(run_station(cfg, seed))


def _guide_loss_cause(sc: Scene, k: int) -> str:
    """Why the guide track ended at cycle k: the guide's visibility in that scan."""
    c = sc.log[k]
    gi = c.gt_names.index("guide")
    if not c.gt_visible[gi]:
        return "occluded" if _guide_in_fov(c, gi, sc.cfg) else "left field of view"
    # visible but matched to nothing / merged
    d = np.linalg.norm(c.cog - c.gt_pos[gi], axis=1)
    j = int(np.argmin(d)) if len(d) else -1
    if j >= 0 and c.extent[j] > 0.8:
        return "merged with another object"
    return "association error"


def _guide_in_fov(c: CycleLog, gi: int, cfg: SceneConfig) -> bool:
    g = c.gt_pos[gi] - c.pose[:2]
    rel = float(wrap_angle(np.arctan2(g[1], g[0]) - c.pose[2]))
    return abs(rel) <= np.radians(cfg.fov_deg / 2) and np.linalg.norm(g) < cfg.max_range


def run_guide(cfg: SceneConfig, seed: int, max_cycles: int = 1500) -> dict:
    """T-F3: follow a guide on the parking place until its track is lost (or max_cycles).

    The guide is indicated once at the start; the run ends at the first cycle in which the
    guide's track has no correspondent, and the cause is read from the ground truth.  Returns
    :func:`trial_guide`'s numbers and the ``scene`` (for the figure).
    """
    spec = parking_spec(seed, n_people=cfg.n_people)
    # the tour is a loop; the run ends with the first loss (no re-acquisition, as in Fig. 3)
    cfg = replace(cfg, guide_stops_at_end=False, guide_reacquire=False)
    sc = Scene(cfg, spec, seed, (0.0, -1.0, 0.0), guide_route=PARKING_ROUTE)
    first = None
    cause = "not lost"
    for k in range(max_cycles):
        before = sc.guide_track
        sc.step_cycle()
        if first is None and sc.guide_track >= 0:
            first = k
        if first is not None and before >= 0 and sc.guide_track != before:
            cause = _guide_loss_cause(sc, k)
            break
    n = sc.cycle - (first or 0) - (1 if cause != "not lost" else 0)
    return {"cycles_tracked": int(n), "cause": cause, "seconds": n / cfg.scan_hz,
            "scene": sc}


@dataclass(frozen=True)
class GuideConfig(SceneConfig):
    """A guide run on the parking place (:func:`trial_guide`): the scene's fields with its
    six passers-by, the flow tracker only, and ``max_cycles``, the cycle at which a run still
    tracking the guide is stopped."""

    n_people: int = 6
    methods: tuple = ("flow",)
    max_cycles: int = 1500


def trial_guide(cfg: SceneConfig, seed: int) -> dict:
    """T-F3 trial: :func:`run_guide` with ``cfg.max_cycles`` (1500 for a plain
    :class:`SceneConfig`): the cycles the guide was tracked, why the run ended and the seconds
    it lasted (plain numbers, so that a sweep can store them)."""
    r = run_guide(cfg, seed, max_cycles=getattr(cfg, "max_cycles", 1500))
    return {k: r[k] for k in ("cycles_tracked", "cause", "seconds")}


def run_obstruction(mode: str, seed: int, n_cycles: int = 150,
                    params: ObstructionParams | None = None, cfg: SceneConfig | None = None):
    """T-A1 scenario in an empty part of the concourse.

    ``mode="blocker"``: one pedestrian deliberately keeps stepping into the robot's way.
    ``mode="passers"``: pedestrians cross the robot's path at their own pace.
    The robot drives east; it stops for 5 s on "stop_and_ask" and ends the run on "give_up".
    ``cfg``: the scene's sensor and tracker settings (default :class:`SceneConfig`); its crowd,
    guide and methods are replaced (no crowd, no guide, the flow tracker).
    Returns a dict with the events (object id -> person name) and a per-cycle log.
    """
    if mode not in ("blocker", "passers"):
        raise ValueError(f"mode must be 'blocker' or 'passers', got {mode!r}")
    cfg = replace(cfg or SceneConfig(), methods=("flow",), guide=False, n_people=0)
    spec = copy.deepcopy(load_spec(cfg.world))
    spec["objects"] = [o for o in spec["objects"] if o["name"].startswith("pillar_n")]
    rng = np.random.default_rng([seed, 41])
    people = []
    if mode == "passers":
        # crossers walk back and forth across the robot's lane (y = -3) ...
        for i in range(10):
            x = 2.0 + 3.5 * i + rng.uniform(-0.5, 0.5)
            ya, yb = (0.0, -6.0) if i % 2 else (-6.0, 0.0)
            people.append({"name": f"crosser{i}", "start": [x, float(ya + rng.uniform(-2, 2))],
                           "goals": [[x + rng.uniform(-1, 1), yb], [x, ya]],
                           "speed": float(rng.uniform(0.9, 1.4)), "radius": 0.25,
                           "standing": False, "color": [60, 90, 160]})
        # ... two walk ahead of it in its direction ...
        for i, (x, y) in enumerate(((1.0, -3.3), (4.0, -2.7))):
            people.append({"name": f"walker{i}", "start": [x, y], "goals": [[34.0, y], [1.0, y]],
                           "speed": 1.1, "radius": 0.25, "standing": False,
                           "color": [60, 160, 160]})
        # a person standing in the robot's way: passively blocking, avoided by the controller
        people.append({"name": "stander", "start": [14.0, -3.2], "goals": [], "speed": 1.0,
                       "radius": 0.25, "standing": True, "color": [90, 160, 60]})
    spec["people"] = people
    sc = Scene(cfg, spec, seed, (-3.0, -3.0, 0.0))
    sc.goal_dir = np.array([1.0, 0.0])
    sc.monitor = ObstructionMonitor(params)
    blocker = None
    if mode == "blocker":
        blocker = sc.world.add_person((2.0, -1.0), (), speed=1.3, name="blocker",
                                      color=(220, 120, 0))
    log = []
    events = []
    entered: set = set()
    gave_up = False
    for _ in range(n_cycles):
        if blocker is not None:
            # deliberate obstruction: walk to a point 0.9 m in front of the robot, pause there
            front = sc.pose[:2] + 0.9 * np.array([np.cos(sc.pose[2]), np.sin(sc.pose[2])])
            d = front - blocker.position
            dist = np.linalg.norm(d)
            blocker.override = d / dist * min(1.3, 2.0 * dist) if dist > 0.1 else np.zeros(2)
        objects, ids, evs = sc.step_cycle()
        lead = ids["flow"]
        for e in evs:
            k = int(np.flatnonzero(lead == e.object_id)[0])
            pos = objects.cog[k]
            c = sc.world.circles()
            dd = np.linalg.norm(c.center - pos, axis=1)
            j = int(np.argmin(dd)) if len(dd) else -1
            who = c.name[j] if j >= 0 and dd[j] < 0.6 else "static/unknown"
            events.append({"t": round(e.t, 3), "track": e.object_id, "person": who,
                           "counter": e.counter, "level": e.level, "response": e.response})
            if e.response == "stop_and_ask":
                sc.stop_until = sc.world.time + 5.0
            if e.response == "give_up":
                gave_up = True
        c = sc.world.circles()
        inside = sc.monitor.in_area(sc.pose, c.center)
        entered.update(n for n, k, i in zip(c.name, c.kind, inside, strict=True)
                       if i and k == "person")
        log.append({"t": sc.world.time, "x": sc.pose[0], "y": sc.pose[1],
                    "v": float(np.linalg.norm(sc.vel))})
        if gave_up:
            break
    target = "blocker" if mode == "blocker" else None
    n_det = sum(1 for e in events if e["person"] == target)
    n_false = sum(1 for e in events if e["person"] != target)
    return {"mode": mode, "events": events, "detections": n_det, "false_alarms": n_false,
            "gave_up": gave_up, "log": log, "scene": sc,
            "people_in_area": sorted(entered)}
