"""The scene of the Kluge 2002 experiments: a wheelchair with a laser among walking people.

The wheelchair is a kinematic pymunk disc (people bump into it) carrying a SICK-like laser
(180 deg, 361 beams, 0.5 deg).  Each control cycle (3 Hz by default, the paper's serial-link
limit) the scene scans, extracts objects, updates one tracker per correspondence method and
lets the flow tracker drive the robot (guide following by velocity obstacles, section 4.2).
Every random draw comes from generators seeded by ``seed``.

What the robot knows comes from its own tracker only.  The ground truth of the simulation is
logged for scoring, and used by the controller in one place: the user's indication of the
guide at the start ("it is sufficient to indicate the guiding person", section 4.2).  A lost
guide is re-acquired from the tracker's last estimate of it, never from the truth.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
import pymunk

from repro.experiments.kluge.worlds import STATION
from repro.geometry import wrap_angle
from repro.sensors import Laser
from repro.tracking.association import gate_radius
from repro.tracking.obstruction import ObstructionMonitor
from repro.tracking.scoring import clear_mot
from repro.tracking.segmentation import segment_scan
from repro.tracking.tracker import Tracker
from repro.tracking.velocity_obstacles import VOParams, choose_velocity, guide_goal_velocity

__all__ = ["SceneConfig", "CycleLog", "Scene"]


@dataclass(frozen=True)
class SceneConfig:
    """Parameters of a tracking run (paper values where the paper gives them)."""

    world: str = str(STATION)
    n_people: int = 20  # pedestrians besides the guide (sets the objects per scan)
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
    robot_radius: float = 0.35  # m, the wheelchair's disc (contacts are counted against it)
    guide: bool = True
    guide_speed: float = 0.6  # m/s
    guide_offset: tuple = (-0.6, -1.0)  # desired robot position in the guide's frame
    guide_stops_at_end: bool = True  # the guide stands still at the last waypoint
    guide_indicate_radius: float = 0.6  # m: the user's indication picks a track this close
    guide_reacquire: bool = True  # re-acquire a lost guide from the tracker's estimate
    reacquire_radius: float = 1.0  # m around the predicted position of the lost guide
    reacquire_timeout: float = 3.0  # s after the last estimate; then the guide is lost
    randomize_people: bool = True  # draw pedestrians from the seed (else the spec's people)
    record_points: bool = False  # keep scan points (for the animation)
    vo: VOParams = field(default_factory=VOParams)
    crowd_sees_robot: bool = False  # pedestrians steer around the wheelchair (T-A2)
    keep_guide_in_view: bool = True  # turn toward the guide when it is > 60 deg off the heading

    @property
    def gate(self) -> float:
        return gate_radius(1.0 / self.scan_hz, self.v_obj_max, self.gate_margin)


@dataclass
class CycleLog:
    """What happened in one cycle: robot pose, ground truth, extracted objects, track ids."""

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
    cost: dict | None = None  # seconds spent per part of the cycle (see Scene.step_cycle)


def _point_segment_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


class Scene:
    """A world, a laser-carrying wheelchair, trackers and (optionally) a guide."""

    def __init__(self, cfg: SceneConfig, spec: dict, seed: int, robot_pose, guide_route=None):
        from repro.world import build_world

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
        self.world.space.add(self.body, pymunk.Circle(self.body, cfg.robot_radius))
        if cfg.crowd_sees_robot:  # the pedestrians see the wheelchair and steer around it
            self.world.crowd_avoids.append((self.body, cfg.robot_radius))
        steps = 1.0 / (cfg.scan_hz * self.world.dt)
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ValueError(f"scan_hz={cfg.scan_hz} is not a whole number of world steps "
                             f"(dt={self.world.dt})")
        self.steps_per_cycle = int(round(steps))
        self.trackers = {m: Tracker(m, cfg.gate) for m in cfg.methods}
        self.lead_method = "flow" if "flow" in self.trackers else cfg.methods[0]
        self.guide = None
        self.guide_track = -1
        self.guide_est: tuple | None = None  # (position, velocity, time) from the tracker
        self.guide_events: list[dict] = []
        if guide_route is not None:
            start = np.asarray(guide_route[0], dtype=float)
            self.guide = self.world.add_person(start, guide_route[1:], speed=cfg.guide_speed,
                                               name="guide", color=(200, 40, 40))
            self.guide_final = np.asarray(guide_route[-1], dtype=float)
        self.n_segments = len(self.world.segments())
        seg = self.world.segments()
        self._walls = (seg.a.copy(), seg.b.copy(), list(seg.name))
        self.contacts: list[dict] = []  # every world step in which the robot touches something
        self._prev_centres: np.ndarray | None = None  # circle centres one world step ago
        self.log: list[CycleLog] = []
        self.cycle = 0
        self.monitor: ObstructionMonitor | None = None
        self.stop_until = -1.0
        self.goal_dir: np.ndarray | None = None  # drive direction when not following a guide

    @property
    def n_reacquired(self) -> int:
        return sum(1 for e in self.guide_events if e["kind"] == "reacquired")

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
    def _indicate_guide(self, ids, cog):
        """The user indicates the guide: the track nearest the person they point at."""
        if len(ids) == 0:
            return -1
        d = np.linalg.norm(cog - self.guide.position, axis=1)
        j = int(np.argmin(d))
        return int(ids[j]) if d[j] < self.cfg.guide_indicate_radius else -1

    def _reacquire_guide(self, ids, objects, tracker, t):
        """A track born after the guide's last estimate, nearest the estimate extrapolated
        with the estimated velocity, within ``reacquire_radius``; -1 if there is none."""
        pos, vel, t0 = self.guide_est
        pred = pos + vel * (t - t0)
        born = np.array([tracker.tracks[int(i)].t[0] > t0 for i in ids], dtype=bool)
        cand = born & (objects.extent < 1.0)
        if not cand.any():
            return -1
        d = np.where(cand, np.linalg.norm(objects.cog - pred, axis=1), np.inf)
        j = int(np.argmin(d))
        return int(ids[j]) if d[j] <= self.cfg.reacquire_radius else -1

    def _update_guide(self, ids, objects, tracker, t):
        alive = set(ids.tolist())
        if self.guide_track >= 0 and self.guide_track not in alive:
            self.guide_events.append({"cycle": self.cycle, "kind": "lost",
                                      "track": self.guide_track})
            self.guide_track = -1
        if self.guide_track < 0:
            if self.guide_est is None:  # not yet indicated (e.g. not yet in view)
                tid = self._indicate_guide(ids, objects.cog)
                kind = "indicated"
            elif self.cfg.guide_reacquire and t - self.guide_est[2] <= self.cfg.reacquire_timeout:
                tid = self._reacquire_guide(ids, objects, tracker, t)
                kind = "reacquired"
            else:
                tid = -1
                if self.guide_events[-1]["kind"] != "given_up":
                    self.guide_events.append({"cycle": self.cycle, "kind": "given_up",
                                              "track": -1})
            if tid >= 0:
                self.guide_track = tid
                ev = {"cycle": self.cycle, "kind": kind, "track": tid}
                if self.guide_est is not None:
                    ev["gap_s"] = t - self.guide_est[2]
                self.guide_events.append(ev)
        if self.guide_track >= 0:
            tr = tracker.tracks[self.guide_track]
            self.guide_est = (tr.position.copy(), tr.velocity(), t)

    # -- control
    def _obstacles(self, objects, ids, tracker):
        """Scan points of every tracked object with its track's velocity.  The guide is an
        obstacle like any other (CV: collisions with all moving and static obstacles); it
        enters the choice of v only through v_g."""
        pts, vel = objects.points, np.zeros_like(objects.points)
        for k, tid in enumerate(ids):
            tr = tracker.tracks[int(tid)]
            if objects.extent[k] < 1.0:  # walls do not move; their cog drifts with perspective
                vel[objects.labels == k] = tr.velocity()
        return pts, vel

    def control(self, objects, ids, tracker):
        p = self.cfg.vo
        pos = self.pose[:2]
        goal_v = np.zeros(2)  # no guide track (lost, not yet re-acquired): wait
        if self.guide is not None and self.guide_track >= 0:
            tr = tracker.tracks[self.guide_track]
            goal_v = guide_goal_velocity(tr.position, tr.velocity(), pos, self.cfg.guide_offset,
                                         p)
        elif self.goal_dir is not None:
            goal_v = self.goal_dir * p.v_max * 0.7
        if self.world.time < self.stop_until:
            goal_v = np.zeros(2)
        pts, vel = self._obstacles(objects, ids, tracker)
        v, info = choose_velocity(self.vel, goal_v, pos, pts, vel,
                                  replace(p, dt=1 / self.cfg.scan_hz))
        self.vel = v
        info = dict(info, v_goal=goal_v, v=v.copy(),
                    obst_pts=pts if self.cfg.record_points else None)
        return goal_v, info

    def _heading_update(self, dt):
        sp = np.linalg.norm(self.vel)
        target = self.pose[2]
        if sp > 0.15:
            target = np.arctan2(self.vel[1], self.vel[0])
        if self.cfg.keep_guide_in_view and self.guide is not None and self.guide_track >= 0:
            tr = self.trackers[self.lead_method].tracks.get(self.guide_track)
            if tr is not None:
                g = tr.position - self.pose[:2]
                rel = float(wrap_angle(np.arctan2(g[1], g[0]) - target))
                lim = np.radians(60.0)
                if abs(rel) > lim:  # keep the guide well inside the 180 deg field of view
                    target = np.arctan2(g[1], g[0]) - np.sign(rel) * lim
        err = float(wrap_angle(target - self.pose[2]))
        w_max = np.radians(90.0)
        self.pose[2] += float(np.clip(err, -w_max * dt, w_max * dt))

    def _guide_wait(self):
        """The simulated guide waits while the wheelchair is more than 3 m behind, and stops at
        the end of its route (the guide's behaviour, not the robot's knowledge)."""
        if self.guide is None:
            return
        far = np.linalg.norm(self.guide.position - self.pose[:2]) > 3.0
        self.guide.override = np.zeros(2) if far else None
        if self.cfg.guide_stops_at_end and (
                np.linalg.norm(self.guide.position - self.guide_final) < 0.5):
            self.guide.standing = True

    def _record_contacts(self):
        """Ground truth: every person, pillar, wall or box the wheelchair's disc overlaps.

        Each record has the wheelchair's velocity component toward the object (``toward``)
        and the object's toward the wheelchair (``obj_toward``, from its displacement over
        this world step, i.e. before pymunk's contact response; 0 for walls), so that a
        contact can be told by who moved into whom."""
        pos = self.pose[:2]
        c = self.world.circles()
        prev = self._prev_centres
        if prev is None or prev.shape != c.center.shape:
            prev = c.center
        self._prev_centres = c.center.copy()
        d = np.linalg.norm(c.center - pos, axis=1) - c.radius - self.cfg.robot_radius
        a, b, names = self._walls
        dw = _point_segment_dist(pos, a, b) - self.cfg.robot_radius
        sp = float(np.linalg.norm(self.vel))
        for k in np.flatnonzero(d < 0):
            u = (c.center[k] - pos) / max(np.linalg.norm(c.center[k] - pos), 1e-9)
            v_obj = (c.center[k] - prev[k]) / self.world.dt
            self.contacts.append({"t": self.world.time, "name": c.name[k], "kind": c.kind[k],
                                  "clearance": float(d[k]), "toward": float(u @ self.vel),
                                  "speed": sp, "obj_toward": float(-(u @ v_obj))})
        for k in np.flatnonzero(dw < 0):
            self.contacts.append({"t": self.world.time, "name": names[k], "kind": "wall",
                                  "clearance": float(dw[k]), "toward": sp, "speed": sp,
                                  "obj_toward": 0.0})

    # -- one cycle
    def step_cycle(self, drive: bool = True):
        """Scan, extract, associate (every method), update the guide, control, step the
        world one cycle.  Returns (objects, ids per method, obstruction events).

        The cycle's log records the seconds spent (``CycleLog.cost``, wall-clock seconds of this
        cycle): ``scan`` (the laser), ``segmentation``, ``association`` (every tracker's
        update: assignment and track bookkeeping), ``world`` (the crowd's social forces and
        the pymunk step, every world step of the cycle) and ``total`` (the whole call,
        including ground truth, logging and the controller)."""
        clock = time.perf_counter
        t_start = clock()
        ranges, angles, circ = self.scan()
        t_scan = clock()
        t = self.world.time
        objects = segment_scan(ranges, angles, self.pose, max_range=self.cfg.max_range,
                               split_dist=self.cfg.split_dist)
        t_seg = clock()
        ids = {m: tr.update(objects, t) for m, tr in self.trackers.items()}
        t_assoc = clock()
        names, centres, visible, _ = self.ground_truth(circ)
        lead = ids[self.lead_method]
        lead_tracker = self.trackers[self.lead_method]
        if self.guide is not None:
            self._update_guide(lead, objects, lead_tracker, t)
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
        t_world = 0.0
        for _ in range(self.steps_per_cycle):
            self.body.velocity = (float(self.vel[0]), float(self.vel[1]))
            t0 = clock()
            self.world.step()
            t_world += clock() - t0
            self.pose[:2] = np.array(self.body.position)
            self._heading_update(dt)
            self._record_contacts()
        self.cycle += 1
        self.log[-1].cost = {"scan": t_scan - t_start, "segmentation": t_seg - t_scan,
                             "association": t_assoc - t_seg, "world": t_world,
                             "total": clock() - t_start}
        return objects, ids, events

    # -- scoring
    def mot(self, method: str) -> dict:
        """CLEAR-MOT of ``method``'s person-sized tracks against the visible people/pillars."""
        frames = []
        for c in self.log:
            keep = c.gt_visible
            ids = c.ids[method]
            small = c.extent <= self.cfg.hyp_max_extent
            frames.append(([n for n, k in zip(c.gt_names, keep, strict=True) if k],
                           c.gt_pos[keep], ids[small], c.cog[small]))
        return clear_mot(frames, self.cfg.mot_max_dist)
