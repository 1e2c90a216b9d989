"""Experiments of Kluge 2002: tracking people in a station with a wheelchair's laser.

The wheelchair is a kinematic pymunk disc (people bump into it) carrying a SICK-like laser
(180 deg, 361 beams, 0.5 deg).  Each control cycle (3 Hz by default, the paper's serial-link
limit) the scene scans, extracts objects, updates one tracker per correspondence method, scores
against ground truth and lets the flow tracker drive the robot (guide following by velocity
obstacles, section 4.2).  Every random draw comes from generators seeded by ``seed``.

Functions ``trial_*`` are top-level so that :func:`repro.runner.run_trials` can pickle them.
"""

from __future__ import annotations

import copy
import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pymunk

from repro.sensors import Laser
from repro.tracking.association import gate_radius, merge_hints, weighted_flow
from repro.tracking.obstruction import ObstructionMonitor, ObstructionParams
from repro.tracking.scoring import clear_mot
from repro.tracking.segmentation import segment_scan
from repro.tracking.tracker import Tracker
from repro.tracking.velocity_obstacles import VOParams, choose_velocity, guide_goal_velocity
from repro.world import build_world, load_spec

ROOT = Path(__file__).resolve().parents[2]
STATION = ROOT / "data" / "worlds" / "kluge_station.json"

__all__ = [
    "SceneConfig",
    "Scene",
    "station_spec",
    "parking_spec",
    "run_station",
    "trial_tc1",
    "trial_guide",
    "run_obstruction",
    "failure_occlusion",
    "failure_shift",
    "failure_merge",
    "following_stats",
    "person_tracks",
    "config_dict",
]


@dataclass(frozen=True)
class SceneConfig:
    """Parameters of a tracking run (paper values where the paper gives them)."""

    world: str = str(STATION)
    n_people: int = 20  # pedestrians besides the guide ("ten to twenty objects per scan")
    standing_every: int = 7  # every k-th pedestrian stands still
    scan_hz: float = 3.0  # paper: three cycles per second (serial link)
    n_cycles: int = 150
    fov_deg: float = 180.0  # SICK LMS: 180 deg,
    n_beams: int = 361  # 361 beams, 0.5 deg apart
    max_range: float = 10.0  # our choice
    sigma: float = 0.01  # m, range noise
    split_dist: float = 0.3  # m, range-discontinuity threshold (reconstruction)
    v_obj_max: float = 2.0  # m/s, fastest object, sets the local-search radius
    gate_margin: float = 0.3  # m
    methods: tuple = ("flow", "greedy")
    hyp_max_extent: float = 1.2  # m: tracks wider than this (walls) are not scored
    mot_max_dist: float = 0.5  # m: CLEAR-MOT matching threshold
    guide: bool = True
    guide_speed: float = 0.6  # m/s
    guide_offset: tuple = (-0.6, -1.0)  # desired robot position in the guide's frame
    guide_stops_at_end: bool = True  # the guide stands still at the last waypoint
    randomize_people: bool = True  # draw pedestrians from the seed (else the spec's people)
    record_points: bool = False  # keep scan points (for the animation)
    vo: VOParams = field(default_factory=VOParams)

    @property
    def gate(self) -> float:
        return gate_radius(1.0 / self.scan_hz, self.v_obj_max, self.gate_margin)


# ------------------------------------------------------------------------------- worlds
def _free_point(rng, lo, hi, avoid, clearance):
    for _ in range(1000):
        p = rng.uniform(lo, hi)
        if all(np.linalg.norm(p - np.asarray(c)) >= r for c, r in avoid):
            return [round(float(p[0]), 3), round(float(p[1]), 3)]
    raise RuntimeError("could not place a pedestrian: world too crowded")


def _people(rng, n, lo, hi, avoid, standing_every, speed=(0.8, 1.4)):
    out = []
    for i in range(n):
        st = standing_every > 0 and i % standing_every == standing_every - 1
        start = _free_point(rng, lo, hi, avoid, 0)
        avoid = avoid + [(start, 0.7)]
        out.append({
            "name": f"ped{i:02d}",
            "start": start,
            "goals": [] if st else [_free_point(rng, lo, hi, avoid[:-1], 0) for _ in range(3)],
            "speed": round(float(rng.uniform(*speed)), 3),
            "radius": 0.25,
            "standing": bool(st),
            "color": [int(c) for c in rng.integers(40, 200, 3)],
        })
    return out


def station_spec(cfg: SceneConfig, seed: int) -> dict:
    """The station spec; with ``randomize_people`` its pedestrians are redrawn from ``seed``."""
    spec = copy.deepcopy(load_spec(cfg.world))
    if cfg.randomize_people:
        rng = np.random.default_rng([seed, 17])
        avoid = [(o["center"], 1.5) for o in spec["objects"]]
        avoid += [((0.0, 0.0), 2.5)] + [(tuple(p), 1.0) for p in spec["meta"]["guide_route"]]
        spec["people"] = _people(rng, cfg.n_people, [-4, -16], [38, 6], avoid,
                                 cfg.standing_every)
    else:
        spec["people"] = spec["people"][: cfg.n_people]
    return spec


def parking_spec(seed: int, n_people: int = 6) -> dict:
    """Outdoor parking place in front of the lab (Fig. 3): open area, parked cars, a building
    front; few passers-by.  Built in code (the paper gives no plan)."""
    rng = np.random.default_rng([seed, 31])
    objects = []
    k = 0
    for x in np.arange(-3.0, 19.0, 2.5):
        if rng.random() < 0.75:
            objects.append({"name": f"car{k}", "shape": "box", "center": [float(x), 12.0],
                            "size": [1.8, 4.4], "angle": 0.0, "height": 1.5,
                            "color": [int(c) for c in rng.integers(30, 220, 3)],
                            "kind": "car"})
            k += 1
    avoid = [(o["center"], 3.0) for o in objects] + [((0.0, 0.0), 3.0)]
    people = _people(rng, n_people, [-10, -4], [30, 28], avoid, standing_every=0,
                     speed=(0.9, 1.4))
    return {
        "name": "kluge_parking",
        "dt": 1 / 15,
        "ceiling_height": 10.0,
        "wall_height": 8.0,
        "polylines": [{"points": [[-14, -8], [34, -8], [34, 32], [-14, 32]], "closed": True,
                       "name": "lab_front", "color": [170, 160, 150]}],
        "objects": objects,
        "people": people,
        "meta": {"description": "parking place in front of the lab (T-F3)"},
    }


# Guide route on the parking place: a counter-clockwise tour with a small loop (T-F3).
PARKING_ROUTE = [
    [3.0, 0.0], [22.0, 0.0], [26.0, 6.0], [24.0, 18.0], [21.0, 19.5], [19.5, 17.5],
    [21.5, 16.0], [23.0, 18.5], [20.0, 19.0], [10.0, 18.5], [-4.0, 18.5], [-10.0, 10.0],
    [-7.0, 2.0], [3.0, 0.0],
]


# ------------------------------------------------------------------------------- scene
@dataclass
class CycleLog:
    t: float
    pose: np.ndarray
    gt_names: list
    gt_pos: np.ndarray
    gt_visible: np.ndarray
    cog: np.ndarray
    extent: np.ndarray
    ids: dict
    guide_track: int
    points: np.ndarray | None = None
    vel: np.ndarray | None = None  # robot velocity commanded in this cycle
    vo: dict | None = None  # the velocity-obstacle decision of this cycle (T-A2)


class Scene:
    """A world, a laser-carrying wheelchair, trackers and (optionally) a guide."""

    def __init__(self, cfg: SceneConfig, spec: dict, seed: int, robot_pose, guide_route=None):
        self.cfg = cfg
        self.world = build_world(spec, seed=int(seed))
        self.rng = np.random.default_rng([seed, 5])
        self.laser = Laser(fov_deg=cfg.fov_deg, n_beams=cfg.n_beams, max_range=cfg.max_range,
                           sigma=cfg.sigma)
        self.pose = np.asarray(robot_pose, dtype=float).copy()
        self.vel = np.zeros(2)
        # the wheelchair: a kinematic disc, so pedestrians collide with it
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.body.position = (float(self.pose[0]), float(self.pose[1]))
        shape = pymunk.Circle(self.body, 0.35)
        self.world.space.add(self.body, shape)
        steps = 1.0 / (cfg.scan_hz * self.world.dt)
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ValueError(f"scan_hz={cfg.scan_hz} is not a whole number of world steps "
                             f"(dt={self.world.dt})")
        self.steps_per_cycle = int(round(steps))
        self.trackers = {m: Tracker(m, cfg.gate) for m in cfg.methods}
        self.guide = None
        self.guide_track = -1
        self.n_reindicate = 0
        if guide_route is not None:
            start = np.asarray(guide_route[0], dtype=float)
            self.guide = self.world.add_person(start, guide_route[1:], speed=cfg.guide_speed,
                                               name="guide", color=(200, 40, 40))
            self.guide_final = np.asarray(guide_route[-1], dtype=float)
        circ = self.world.circles()
        self.n_segments = len(self.world.segments())
        self.circle_names = list(circ.name)
        self.log: list[CycleLog] = []
        self.cycle = 0
        self.monitor: ObstructionMonitor | None = None
        self.stop_until = -1.0
        self.goal_dir: np.ndarray | None = None  # drive direction when not following a guide

    # -- sensing
    def scan(self):
        """(ranges, angles, hit) with hit = circle index or -1, like Laser.scan plus hits."""
        dist, ang, hit = self.laser.scan(self.world, self.pose, self.rng, return_hits=True)
        circ = np.where(hit >= self.n_segments, hit - self.n_segments, -1)
        return dist, ang, circ

    def ground_truth(self, circ_hit):
        """Names, true centres and visibility (>= 2 beams) of every person and pillar."""
        c = self.world.circles()
        counts = np.bincount(circ_hit[circ_hit >= 0], minlength=len(c))
        return list(c.name), c.center.copy(), counts >= 2, counts

    # -- guide handling
    def _pick_guide_track(self, ids, cog):
        """Indicate the guide: the track nearest the guide (as a user would point at it)."""
        if self.guide is None or len(ids) == 0:
            return -1
        d = np.linalg.norm(cog - self.guide.position, axis=1)
        j = int(np.argmin(d))
        return int(ids[j]) if d[j] < 0.6 else -1

    # -- control
    def _obstacles(self, objects, ids, tracker):
        pts, vel = objects.points, np.zeros_like(objects.points)
        for k, tid in enumerate(ids):
            tr = tracker.tracks[int(tid)]
            if objects.extent[k] < 1.0:  # walls do not move; their cog drifts with perspective
                vel[objects.labels == k] = tr.velocity()
        keep = np.ones(len(pts), dtype=bool)
        if self.guide_track >= 0 and self.guide_track in set(ids.tolist()):
            k = int(np.flatnonzero(ids == self.guide_track)[0])
            keep &= objects.labels != k  # the guide is followed, not avoided
        return pts[keep], vel[keep]

    def control(self, objects, ids, tracker):
        p = self.cfg.vo
        pos = self.pose[:2]
        goal_v = np.zeros(2)
        if self.guide is not None and self.guide_track >= 0:
            tr = tracker.tracks[self.guide_track]
            goal_v = guide_goal_velocity(tr.position, tr.velocity(), pos, self.cfg.guide_offset,
                                         p)
        elif self.goal_dir is not None:
            goal_v = self.goal_dir * p.v_max * 0.7
        if self.world.time < self.stop_until:
            goal_v = np.zeros(2)
        pts, vel = self._obstacles(objects, ids, tracker)
        v, info = choose_velocity(self.vel, goal_v, pos, pts, vel, replace(p, dt=1 / self.cfg.
                                                                            scan_hz))
        self.vel = v
        info = dict(info, v_goal=goal_v, v=v.copy(), obst_pts=pts if self.cfg.record_points
                    else None)
        return goal_v, info

    def _heading_update(self, dt):
        sp = np.linalg.norm(self.vel)
        target = self.pose[2]
        if sp > 0.15:
            target = np.arctan2(self.vel[1], self.vel[0])
        if self.guide is not None and self.guide_track >= 0:
            tr = self.trackers["flow"].tracks.get(self.guide_track) if "flow" in self.trackers \
                else None
            if tr is not None:
                g = tr.position - self.pose[:2]
                bearing = np.arctan2(g[1], g[0])
                rel = np.angle(np.exp(1j * (bearing - target)))
                lim = np.radians(60.0)
                if abs(rel) > lim:  # keep the guide well inside the 180 deg field of view
                    target = bearing - np.sign(rel) * lim
        err = np.angle(np.exp(1j * (target - self.pose[2])))
        w_max = np.radians(90.0)
        self.pose[2] += float(np.clip(err, -w_max * dt, w_max * dt))

    def _guide_wait(self):
        if self.guide is None:
            return
        far = np.linalg.norm(self.guide.position - self.pose[:2]) > 3.0
        self.guide.override = np.zeros(2) if far else None
        if self.cfg.guide_stops_at_end and (
                np.linalg.norm(self.guide.position - self.guide_final) < 0.5):
            self.guide.standing = True

    # -- one cycle
    def step_cycle(self, drive: bool = True):
        ranges, angles, circ = self.scan()
        t = self.world.time
        objects = segment_scan(ranges, angles, self.pose, max_range=self.cfg.max_range,
                               split_dist=self.cfg.split_dist)
        ids = {m: tr.update(objects, t) for m, tr in self.trackers.items()}
        names, centres, visible, _ = self.ground_truth(circ)
        lead = ids.get("flow", next(iter(ids.values())))
        lead_tracker = self.trackers.get("flow", next(iter(self.trackers.values())))
        if self.guide is not None:
            if self.guide_track not in set(lead.tolist()):
                if self.cycle > 0 and self.guide_track >= 0:
                    self.n_reindicate += 1
                self.guide_track = self._pick_guide_track(lead, objects.cog)
        self.log.append(CycleLog(t, self.pose.copy(), names, centres, visible, objects.cog,
                                 objects.extent, {m: v.copy() for m, v in ids.items()},
                                 self.guide_track,
                                 objects.points.copy() if self.cfg.record_points else None))
        events = []
        if self.monitor is not None:
            tr = lead_tracker
            vel = np.array([tr.tracks[int(i)].velocity() for i in lead]).reshape(-1, 2)
            d = self.goal_dir if self.goal_dir is not None else self.vel
            small = objects.extent < 1.0
            events = self.monitor.update(t, self.pose, d, lead[small], objects.cog[small],
                                         vel[small])
        if drive:
            _, self.log[-1].vo = self.control(objects, lead, lead_tracker)
        self.log[-1].vel = self.vel.copy()
        self._guide_wait()
        dt = self.world.dt
        for _ in range(self.steps_per_cycle):
            self.body.velocity = (float(self.vel[0]), float(self.vel[1]))
            self.world.step()
            self.pose[:2] = np.array(self.body.position)
            self._heading_update(dt)
        self.cycle += 1
        return objects, ids, events

    # -- scoring
    def mot(self, method: str, kinds=("person", "pillar")) -> dict:
        frames = []
        for c in self.log:
            keep = c.gt_visible
            ids = c.ids[method]
            small = c.extent <= self.cfg.hyp_max_extent
            frames.append(([n for n, k in zip(c.gt_names, keep, strict=True) if k],
                           c.gt_pos[keep], ids[small], c.cog[small]))
        return clear_mot(frames, self.cfg.mot_max_dist)


# ------------------------------------------------------------------------------- runs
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
    """T-C1 trial: the same scans tracked by every method, scored with CLEAR-MOT."""
    sc = run_station(cfg, seed)
    n_obj = [len(c.cog) for c in sc.log]
    out = []
    for m in cfg.methods:
        r = {"method": m, "scan_hz": cfg.scan_hz, **sc.mot(m)}
        r["objects_per_scan"] = float(np.mean(n_obj))
        out.append(r)
    return out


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
    rel = np.angle(np.exp(1j * (np.arctan2(g[1], g[0]) - c.pose[2])))
    return abs(rel) <= np.radians(cfg.fov_deg / 2) and np.linalg.norm(g) < cfg.max_range


def trial_guide(cfg: SceneConfig, seed: int, max_cycles: int = 1500) -> dict:
    """T-F3: follow a guide on the parking place until its track is lost (or max_cycles).

    The guide is indicated once at the start; the run ends at the first cycle in which the
    guide's track has no correspondent, and the cause is read from the ground truth.
    """
    spec = parking_spec(seed, n_people=cfg.n_people)
    cfg = replace(cfg, guide_stops_at_end=False)  # the tour is a loop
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


# ------------------------------------------------------------------------------- T-A1
def run_obstruction(mode: str, seed: int, n_cycles: int = 150,
                    params: ObstructionParams | None = None):
    """T-A1 scenario in an empty part of the concourse.

    ``mode="blocker"``: one pedestrian deliberately keeps stepping into the robot's way.
    ``mode="passers"``: pedestrians cross the robot's path at their own pace.
    The robot drives east; it stops for 5 s on "stop_and_ask" and ends the run on "give_up".
    Returns a dict with the events (object id -> person name) and a per-cycle log.
    """
    if mode not in ("blocker", "passers"):
        raise ValueError(f"mode must be 'blocker' or 'passers', got {mode!r}")
    cfg = SceneConfig(methods=("flow",), guide=False, n_people=0)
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
        sc.circle_names = list(sc.world.circles().name)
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


# ------------------------------------------------------------------------------- T-C3
def _bare_spec(people, objects=()) -> dict:
    spec = copy.deepcopy(load_spec(STATION))
    spec["objects"] = list(objects)
    spec["people"] = people
    return spec


def _person(name, start, goals=(), speed=1.0, standing=False):
    return {"name": name, "start": list(start), "goals": [list(g) for g in goals],
            "speed": speed, "radius": 0.25, "standing": standing, "color": [80, 80, 160]}


def failure_occlusion(seed: int = 0, n_cycles: int = 24) -> dict:
    """A pedestrian walks between the laser and a standing person: the person is hidden for
    one scan and its track is lost (no coasting)."""
    cfg = SceneConfig(methods=("flow", "greedy"), guide=False, n_people=0)
    people = [_person("target", (4.0, 0.0), standing=True),
              _person("crosser", (1.5, -6.0), [(1.5, 6.0)], speed=1.6)]
    sc = Scene(cfg, _bare_spec(people), seed, (0.0, 0.0, 0.0))
    return _follow_named(sc, "target", n_cycles)


def _follow_named(sc: Scene, name: str, n_cycles: int, method: str = "flow") -> dict:
    """Run without driving; record the id of the track nearest the named person per cycle."""
    rows = []
    for _ in range(n_cycles):
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        gi = c.gt_names.index(name)
        vis = bool(c.gt_visible[gi])
        tid = -1
        if len(objects) and vis:
            d = np.linalg.norm(objects.cog - c.gt_pos[gi], axis=1)
            j = int(np.argmin(d))
            if d[j] < 0.5:
                tid = int(ids[method][j])
        rows.append({"cycle": sc.cycle - 1, "visible": vis, "track": tid,
                     "n_objects": len(objects)})
    tracks = [r["track"] for r in rows if r["track"] >= 0]
    return {"rows": rows, "n_track_ids": len(set(tracks)),
            "hidden_cycles": sum(1 for r in rows if not r["visible"]), "scene": sc}


def failure_shift(seed: int = 0, gate: float | None = None, n_cycles: int = 4) -> dict:
    """Objects standing on a half circle around the robot, which turns by one angular spacing
    per scan: at one edge of the field of view an object disappears while another appears at
    the other edge.  With the local-search radius larger than the spacing, the maximum flow
    shifts every assignment by one object (section 6); the greedy search does not."""
    n, radius = 14, 3.0
    spacing_ang = np.pi / (n - 3)  # about 11 objects visible at once
    people = [_person(f"p{i:02d}", (radius * np.cos(a), radius * np.sin(a)), standing=True)
              for i, a in enumerate(-np.pi / 2 - spacing_ang + spacing_ang * np.arange(n))]
    cfg = SceneConfig(methods=("flow", "greedy"), guide=False, n_people=0, sigma=0.0,
                      max_range=5.0)
    if gate is not None:
        cfg = replace(cfg, v_obj_max=0.0, gate_margin=gate)
    sc = Scene(cfg, _bare_spec(people), seed, (0.0, 0.0, -0.5 * spacing_ang))
    omega = spacing_ang * cfg.scan_hz  # one spacing per cycle
    out = []
    for _ in range(n_cycles):
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        # true identity of every object: the nearest person centre
        d = np.linalg.norm(objects.cog[:, None, :] - c.gt_pos[None, :, :], axis=2)
        who = [c.gt_names[j] if d[k, j] < 0.5 else "?" for k, j in
               enumerate(np.argmin(d, axis=1))]
        out.append({"who": who, "ids": {m: v.tolist() for m, v in ids.items()},
                    "cog": objects.cog.copy(), "pose": c.pose.copy()})
        sc.pose[2] += omega / cfg.scan_hz  # the robot turns in place between two scans
    # identity consistency: a track id should keep denoting the same person
    wrong = {}
    for m in cfg.methods:
        seen = {}
        bad = 0
        for fr in out:
            for tid, w in zip(fr["ids"][m], fr["who"], strict=True):
                if tid in seen and seen[tid] != w:
                    bad += 1
                seen.setdefault(tid, w)
        wrong[m] = bad
    return {"frames": out, "wrong_assignments": wrong, "gate": cfg.gate,
            "spacing": 2 * radius * np.sin(spacing_ang / 2), "scene": sc}


def failure_merge(seed: int = 0, n_cycles: int = 24) -> dict:
    """Two people approach each other and walk on together, one slightly behind the other, so
    that from the laser their outlines touch: object extraction merges them into one object and
    one of the two tracks is lost (section 6).  Their motion is scripted."""
    cfg = SceneConfig(methods=("flow",), guide=False, n_people=0)
    people = [_person("left", (3.0, 2.0)), _person("right", (3.3, -2.0))]
    sc = Scene(cfg, _bare_spec(people), seed, (0.0, 0.0, 0.0))
    a, b = sc.world.person("left"), sc.world.person("right")
    dtc = 1.0 / cfg.scan_hz

    def target(k):  # formation reached after 8 cycles, then both walk away along +x
        s = min(k / 8.0, 1.0)
        fwd = max(0.0, k - 10) * 0.6 * dtc
        ta = np.array([3.0 + fwd, 2.0 + s * (0.25 - 2.0)])
        tb = np.array([3.3 + fwd, -2.0 + s * (-0.15 + 2.0)])
        return ta, tb

    rows = []
    prev = None
    for k in range(n_cycles):
        ta, tb = target(k + 1)
        for pers, tt in ((a, ta), (b, tb)):
            pers.override = (tt - pers.position) / dtc
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        pos = {n: c.gt_pos[c.gt_names.index(n)] for n in ("left", "right")}
        gap = float(np.linalg.norm(pos["left"] - pos["right"]) - 0.5)
        near_j = [j for j in range(len(objects))
                  if min(np.linalg.norm(objects.cog[j] - p) for p in pos.values()) < 0.6]
        near = [int(ids["flow"][j]) for j in near_j]
        hint = False
        if prev is not None:
            # section 6's suggestion: with object sizes as capacities, a merged object
            # receives a significant flow from two predecessors
            f = weighted_flow(prev.cog, objects.cog, prev.n_points, objects.n_points, cfg.gate)
            hint = bool(set(merge_hints(f, objects.n_points).tolist()) & set(near_j))
        prev = objects
        rows.append({"cycle": sc.cycle - 1, "gap": gap, "objects_near": len(near),
                     "tracks": sorted(set(near)), "merge_hint": hint})
    return {"rows": rows, "scene": sc}


def config_dict(cfg: SceneConfig) -> dict:
    d = asdict(cfg)
    d["gate"] = cfg.gate
    return json.loads(json.dumps(d, default=str))


def following_stats(sc: Scene, robot_radius: float = 0.35) -> dict:
    """T-A2 summary of a guide-following run: clearance to every person and pillar (surface
    to surface, from the ground truth), contacts (cycle x person with negative clearance) and
    those in which the robot was moving toward the person at > 0.1 m/s, distance of the robot
    to the guide, and how often the guide had a track."""
    radii = dict(zip(sc.world.circles().name, sc.world.circles().radius, strict=True))
    clear, clear_front, dist_guide, tracked = [], [], [], 0
    contacts, robot_contacts = 0, 0
    for c in sc.log:
        r = np.array([radii[n] for n in c.gt_names])
        rel = c.gt_pos - c.pose[:2]
        d = np.linalg.norm(rel, axis=1) - r - robot_radius
        keep = np.array([n != "guide" for n in c.gt_names])
        front = keep & (rel @ np.array([np.cos(c.pose[2]), np.sin(c.pose[2])]) > 0)
        clear.append(float(d[keep].min()) if keep.any() else np.inf)
        clear_front.append(float(d[front].min()) if front.any() else np.inf)
        touch = keep & (d < 0)
        contacts += int(touch.sum())
        if touch.any() and c.vel is not None:
            u = rel[touch] / np.linalg.norm(rel[touch], axis=1, keepdims=True)
            robot_contacts += int((u @ c.vel > 0.1).sum())
        if "guide" in c.gt_names:
            dist_guide.append(float(np.linalg.norm(c.gt_pos[c.gt_names.index("guide")]
                                                   - c.pose[:2])))
        tracked += c.guide_track >= 0
    return {"min_clearance_m": float(np.min(clear)),
            "min_clearance_front_m": float(np.min(clear_front)),
            "contacts": contacts, "contacts_robot_moving_toward": robot_contacts,
            "median_guide_dist_m":
            float(np.median(dist_guide)) if dist_guide else float("nan"),
            "guide_tracked_frac": tracked / max(len(sc.log), 1),
            "reindications": sc.n_reindicate}


def person_tracks(sc: Scene, method: str = "flow", max_extent: float = 1.2, min_len: int = 3):
    """Number of person-sized tracks with at least ``min_len`` cycles."""
    return sum(1 for tr in sc.trackers[method].tracks.values()
               if len(tr) >= min_len and np.median(tr.extent) <= max_extent)
