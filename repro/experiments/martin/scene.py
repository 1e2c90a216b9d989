"""The simulated office of the Martín et al. reproduction: the robot, its walk, its cameras.

* :class:`OfficeSim` -- the office world (``data/worlds/martin_office.json``) with people
  walking the corridors and doors that open and close (Poisson), and the legged robot moving
  in it: each action's outcome comes from Table 1 (drawn by the trials), the walk has
  odometry noise and slip (:class:`~repro.world.robot.OdometryNoise`), the head sweeps
  [-90, 90] deg at 1 Hz and the infrared on the head keeps the robot centred (sec 3.2);
* :func:`render`, :func:`cameras` -- the ahead and side cameras;
* :func:`sensations` -- the three sensations of eq 9 from the images, through the OpenCV
  detectors of :mod:`repro.sensors.detectors_martin`.

The configuration (:class:`~repro.experiments.martin.trials.MartinConfig`) and the trials that
drive the robot are in :mod:`repro.experiments.martin.trials`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from repro.estimation.topomap import TopoMap, dir_to_heading, heading_to_dir
from repro.experiments.martin.map import topomap_from_spec
from repro.sensors import Camera, Infrared
from repro.sensors.detectors_martin import (
    classify_side,
    detect_ceiling_lights,
    detect_doors,
)
from repro.world import OdometryNoise, Robot, wrap_angle
from repro.world import load_world as _load_world

if TYPE_CHECKING:
    from repro.experiments.martin.trials import MartinConfig

SENSATIONS = ("ceiling lights", "doors ahead", "nearby landmarks")


# --------------------------------------------------------------------------- rendering


def render(cam: Camera, world, pose, pan: float = 0.0, eye_height: float = 0.3) -> np.ndarray:
    """One image from the foundation :class:`~repro.sensors.Camera` (RGB uint8)."""
    return cam.render(world, np.asarray(pose, float), eye_height=eye_height, pan=pan)


def cameras(cfg: MartinConfig) -> tuple[Camera, Camera]:
    w, h, f = cfg.ahead_cam
    ws, hs, fs = cfg.side_cam
    return Camera(int(w), int(h), float(f)), Camera(int(ws), int(hs), float(fs))


def detect_counts(ahead_img) -> tuple[int, int]:
    """(ceiling lights, doors) detected in the image ahead, not clipped."""
    return detect_ceiling_lights(ahead_img).count, detect_doors(ahead_img).count


def sensations(cfg: MartinConfig, ahead_img, left_img, right_img,
               counts: tuple[int, int] | None = None) -> tuple[int, int, int]:
    """The three sensations of eq 9 from the images: (lights, doors, landmark code).

    Counts are clipped to ``max_lights`` / ``max_doors``; the landmark code is
    ``3 * left + right`` with WALL 0, DOOR 1, OPEN 2 (9 values). ``counts`` may pass
    :func:`detect_counts` of ``ahead_img`` if already computed.
    """
    n_l, n_d = detect_counts(ahead_img) if counts is None else counts
    return (min(n_l, cfg.max_lights), min(n_d, cfg.max_doors),
            3 * classify_side(left_img) + classify_side(right_img))


def n_values(cfg: MartinConfig) -> tuple[int, int, int]:
    return cfg.max_lights + 1, cfg.max_doors + 1, 9


# --------------------------------------------------------------------------- the office sim


def corridor_rects(spec) -> list[tuple[float, float, float, float]]:
    return [tuple(c["rect"]) for c in spec["meta"]["martin"]["corridors"]]


def random_corridor_point(rng, rect, margin=0.5):
    x0, y0, x1, y1 = rect
    return np.array([rng.uniform(x0 + margin, x1 - margin), rng.uniform(y0 + margin, y1 - margin)])


class OfficeSim:
    """The office world with people and doors, and the legged robot moving in it."""

    def __init__(self, cfg: MartinConfig, rng: np.random.Generator, pose):
        self.cfg = cfg
        self.rng = rng
        self.world = _load_world(cfg.world, seed=int(rng.integers(2**31)))
        self.tm: TopoMap = topomap_from_spec(self.world.spec)
        for d in self.world.doors:
            self.world.set_door(d.name, bool(rng.random() < cfg.p_door_open))
        rects = corridor_rects(self.world.spec)
        for i in range(cfg.n_people):
            rect = rects[int(rng.integers(len(rects)))]
            goals = [random_corridor_point(rng, rect) for _ in range(3)]
            self.world.add_person(goals[-1], goals, speed=float(rng.uniform(0.7, 1.2)),
                                  name=f"walker{i}")
        self.robot = Robot(pose=np.asarray(pose, float),
                           noise=OdometryNoise(cfg.sigma_d, cfg.sigma_theta, cfg.slip))
        self.ir = Infrared(angles_deg=(0.0,), max_range=cfg.ir_range, sigma=0.005)
        self.ahead_cam, self.side_cam = cameras(cfg)
        self.t = 0.0
        self.ir_side = {+1: None, -1: None}
        self.door_rate_open = cfg.door_close_rate * cfg.p_door_open / max(
            1e-9, 1.0 - cfg.p_door_open)

    # ----------------------------------------------------------------- time
    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass: people walk, doors open and close (Poisson)."""
        n = max(1, int(round(dt / self.world.dt)))
        self.world.step(n)
        self.t += n * self.world.dt
        for d in self.world.doors:
            rate = self.cfg.door_close_rate if d.is_open else self.door_rate_open
            if self.rng.random() < rate * n * self.world.dt:
                self.world.set_door(d.name, not d.is_open)

    # ----------------------------------------------------------------- sensing
    @property
    def pose(self) -> np.ndarray:
        return self.robot.pose.copy()

    def side_image(self, side: int) -> np.ndarray:
        """Image with the head at +90 deg (side=+1, left) or -90 deg (side=-1, right)."""
        pan = side * np.radians(90.0 - self.rng.uniform(0, self.cfg.side_zone_deg))
        return render(self.side_cam, self.world, self.robot.pose, pan, self.cfg.eye_height)

    def ahead_image(self) -> np.ndarray:
        return render(self.ahead_cam, self.world, self.robot.pose, 0.0, self.cfg.eye_height)

    def ir_read(self, pan: float) -> float:
        p = self.robot.pose.copy()
        p[2] += pan
        return float(self.ir.read(self.world, p, self.rng)[0])

    def observe(self) -> tuple[int, int, int]:
        """One head sweep at rest: left image, ahead image, right image -> eq 9 sensations."""
        left = self.side_image(+1)
        ahead = self.ahead_image()
        right = self.side_image(-1)
        self.advance(1.0 / self.cfg.sweep_hz)
        return sensations(self.cfg, ahead, left, right)

    # ----------------------------------------------------------------- motion
    def turn(self, quarter_turns: int) -> None:
        """Turn in place by ``quarter_turns`` x 90 deg (positive: left), with noise."""
        if quarter_turns:
            self.robot.move(0.0, quarter_turns * np.pi / 2, self.rng)
            self.advance(abs(quarter_turns) * 2.0)  # a legged 90 deg turn takes ~2 s

    def walk(self, distance: float, on_tick=None, stop=None) -> None:
        """Walk ``distance`` metres (by odometry) along the corridor, centred by infrared.

        Each tick lasts half a head sweep; the head is alternately at the left and right end
        of its arc, where the infrared reads the side wall, and passes the middle, where it
        reads ahead. ``on_tick(sim, side)`` is called with the side the head is at;
        ``stop(sim)`` ends the walk early when it returns True.
        """
        cfg = self.cfg
        tick = 0.5 / cfg.sweep_hz
        step = cfg.speed * tick
        remaining = float(distance)
        side = +1
        waited = 0
        while remaining > 1e-9:
            self.ir_side[side] = self.ir_read(side * np.pi / 2)
            if on_tick is not None:
                on_tick(self, side)
                if stop is not None and stop(self):
                    return
            side = -side
            if self.ir_read(0.0) < cfg.obstacle_dist and waited < 20:
                waited += 1
                self.advance(tick)
                continue
            waited = 0
            d = min(step, remaining)
            theta = self.robot.pose[2]
            axis = dir_to_heading(heading_to_dir(theta))
            e = self._lateral_error()
            want = axis + np.clip(cfg.centring_gain * e, -0.35, 0.35)
            self.robot.move(d, float(wrap_angle(want - theta)), self.rng)
            remaining -= d
            self.advance(tick)

    def _lateral_error(self) -> float:
        """How far right of the corridor centre the robot is (m), from the side infrared."""
        dl, dr = self.ir_side[+1], self.ir_side[-1]
        r = self.cfg.ir_range - 1e-6
        w = self.cfg.corridor_width
        if dl is None or dr is None:
            return 0.0
        if dl < r and dr < r:
            return (dl - dr) / 2
        if dl < r:
            return dl - w / 2
        if dr < r:
            return w / 2 - dr
        return 0.0

    # ----------------------------------------------------------------- topological moves
    def forward_distance(self, n_nodes: int) -> float:
        """Distance to walk to be ``stop_into_node`` m inside the node ``n_nodes`` ahead."""
        tm = self.tm
        pose = self.robot.pose
        d = heading_to_dir(pose[2])
        k = tm.node_at(pose[:2])
        target = k
        for _ in range(n_nodes):
            nxt = tm.neighbors[target, d]
            if nxt < 0 or tm.nodes[nxt].kind == "room":
                break
            target = nxt
        if target == k:
            return 0.0
        ax = 1 if d in (0, 2) else 0
        sgn = 1.0 if d in (0, 1) else -1.0
        r = tm.nodes[target].rect
        lo, hi = (r[ax], r[ax + 2]) if sgn > 0 else (-r[ax + 2], -r[ax])
        length = hi - lo
        pos = sgn * pose[ax]
        stop_at = lo + min(self.cfg.stop_into_node, 0.5 * length)
        if tm.neighbors[target, d] < 0:  # dead end: keep clear of the end wall
            stop_at = max(stop_at, min(lo + 0.5 * length, hi - 0.6))
        return max(0.0, stop_at - pos)


