"""The simulated scene for Kröse, Vlassis and Bunschoten (2002): world, training set, test runs.

* World ``data/worlds/krose_lab.json``: a lab, an office and a corridor (our own design).
* Training set: panoramic grey images at the points of a square grid (``meta.training_grid``)
  that keep a clearance from walls and furniture, no people, nothing moved (the default,
  ``cfg.train_disturbance = "none"``). For a deciding experiment the robot can instead tour
  the grid with the test's disturbances (``"test"``: the objects moved, walkers, pixel noise
  and compass error) or with the sensor's only (``"sensor"``: pixel noise and compass error).
* Test run (one per seed): the robot drives the path of ``meta.test_path`` in steps of
  ``cfg.step_m``, steering toward the next point on the path from its true pose (an operator
  drives it) while its motion has odometry noise; a few objects have been moved
  (``meta.test_moves``) and people walk between random goals.  At every step it takes one
  panoramic image; the odometry (commanded displacement, world frame from a compass) is kept
  for Markov localization.

Panoramas are aligned to the world x axis: the robot rotates each panorama by its compass
heading, so the image carries only the compass error (``cfg.heading_sigma_deg``).
"""

from __future__ import annotations

import copy
import functools

import numpy as np

from repro.estimation.grid_markov import PositionGrid
from repro.experiments.krose.config import KroseConfig
from repro.geometry import wrap_angle
from repro.paths import ROOT
from repro.sensors import Camera, to_grey
from repro.world import World, build_world, load_spec
from repro.world.robot import OdometryNoise, Robot

__all__ = [
    "spec", "make_world", "camera", "free_points", "training_positions", "training_set",
    "test_run", "position_grid", "normalise", "path_points",
]

ROBOT = "robot"


@functools.lru_cache(maxsize=4)
def _spec(world: str) -> dict:
    return load_spec(ROOT / world)


def spec(cfg: KroseConfig) -> dict:
    """The validated world spec (a copy)."""
    return copy.deepcopy(_spec(cfg.world))


def make_world(cfg: KroseConfig, moved: bool = False, seed: int = 0) -> World:
    """The world as at training time, or with the objects of ``meta.test_moves`` moved."""
    s = spec(cfg)
    world = build_world(s, seed=seed, source=cfg.world)
    if moved:
        for name, centre in s["meta"]["test_moves"].items():
            world.move_object(name, centre)
    return world


def camera(cfg: KroseConfig) -> Camera:
    """The omnidirectional camera: a 360 deg cylindrical panorama (d = width x height)."""
    return Camera(width=cfg.width, height=cfg.height, panoramic=True, vfov_deg=cfg.vfov_deg)


def _eye(cfg: KroseConfig) -> float:
    return float(_spec(cfg.world)["meta"]["eye_height"])


def _clearance(world: World, pts: np.ndarray) -> np.ndarray:
    """Distance (m) from each point to the nearest wall, door frame or piece of furniture."""
    seg = world.segments()
    keep = np.array([k != "poster" for k in seg.kind])
    a, b = seg.a[keep], seg.b[keep]
    ab = b - a
    t = np.clip(((pts[:, None, :] - a[None]) * ab[None]).sum(-1)
                / np.maximum((ab * ab).sum(-1), 1e-12)[None], 0.0, 1.0)
    near = a[None] + t[..., None] * ab[None]
    dist = np.linalg.norm(pts[:, None, :] - near, axis=-1).min(axis=1)
    cir = world.circles()
    static = np.array([k != "person" for k in cir.kind], bool)
    if static.any():
        dc = (np.linalg.norm(pts[:, None, :] - cir.center[static][None], axis=-1)
              - cir.radius[static][None])
        dist = np.minimum(dist, dc.min(axis=1))
    return dist


def _inside_rooms(s: dict, pts: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(pts), bool)
    for x0, y0, x1, y1 in s["meta"]["rooms"].values():
        inside |= ((pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0)
                   & (pts[:, 1] <= y1))
    return inside


def free_points(world: World, pts: np.ndarray, clearance: float) -> np.ndarray:
    """Mask of the points inside a room with at least ``clearance`` to any obstacle."""
    pts = np.asarray(pts, float).reshape(-1, 2)
    return _inside_rooms(world.spec, pts) & (_clearance(world, pts) >= clearance)


@functools.lru_cache(maxsize=4)
def _training_positions(world: str) -> np.ndarray:
    s = _spec(world)
    g = s["meta"]["training_grid"]
    w = build_world(s, seed=0, source=world)
    x0, y0, x1, y1 = w.bounds()
    sp = float(g["spacing"])
    ox, oy = g["origin"]
    xs = ox + sp * np.arange(int(np.floor((x1 - ox) / sp)) + 1)
    ys = oy + sp * np.arange(int(np.floor((y1 - oy) / sp)) + 1)
    pts = np.array([(x, y) for y in ys for x in xs])
    return pts[free_points(w, pts, float(g["clearance"]))]


def training_positions(cfg: KroseConfig) -> np.ndarray:
    """The training grid (N, 2): grid points with the spec's clearance, row-major in y."""
    return _training_positions(cfg.world).copy()


def normalise(grey: np.ndarray) -> np.ndarray:
    """Flatten grey images (M, H, W) to unit-length vectors (M, d): brightness normalisation."""
    z = np.asarray(grey, float).reshape(len(grey), -1)
    norm = np.linalg.norm(z, axis=1, keepdims=True)
    if np.any(norm <= 0):
        raise ValueError("an image is all black; cannot normalise it")
    return z / norm


@functools.lru_cache(maxsize=2)
def _training_set(cfg: KroseConfig) -> tuple[np.ndarray, np.ndarray]:
    if cfg.train_disturbance != "none":
        return _training_set_disturbed(cfg)
    world = make_world(cfg)
    cam, eye = camera(cfg), _eye(cfg)
    pos = training_positions(cfg)
    imgs = np.array([to_grey(cam.render(world, (x, y, 0.0), eye_height=eye)) for x, y in pos])
    return imgs, pos


def _training_set_disturbed(cfg: KroseConfig) -> tuple[np.ndarray, np.ndarray]:
    """The robot tours the grid row by row, one panorama per point, with the test's
    disturbances (``"test"``) or its sensor's only (``"sensor"``); see :func:`training_set`."""
    s_people, s_world, s_sensor = np.random.SeedSequence([cfg.train_seed, 2002]).spawn(3)
    rng_sensor = np.random.default_rng(s_sensor)
    pos = training_positions(cfg)
    full = cfg.train_disturbance == "test"
    world = make_world(cfg, moved=full, seed=int(s_world.generate_state(1)[0]))
    if full:
        _add_people(world, cfg, np.random.default_rng(s_people), pos[0])
    body = world.add_person(pos[0], [], radius=0.3, standing=True, name=ROBOT, height=0.05,
                            color=(20, 20, 20))
    steps = max(1, int(round(cfg.step_m / cfg.speed / world.dt)))
    cam, eye = camera(cfg), _eye(cfg)
    imgs = []
    for x, y in pos:
        body.body.position = (float(x), float(y))
        body.body.velocity = (0.0, 0.0)
        world.step(steps)  # the walkers move on (and step aside) while the robot drives
        body.body.position = (float(x), float(y))
        err = float(rng_sensor.normal(0.0, np.deg2rad(cfg.heading_sigma_deg)))
        img = to_grey(cam.render(world, (x, y, err), eye_height=eye))
        noisy = img + rng_sensor.normal(0.0, cfg.pixel_noise, img.shape)
        imgs.append(np.clip(noisy, 0.0, 255.0))
    return np.array(imgs), pos


def training_set(cfg: KroseConfig) -> tuple[np.ndarray, np.ndarray]:
    """Grey panoramas (N, H, W) at the training positions (N, 2).

    ``cfg.train_disturbance``: ``"none"`` (heading 0, nobody around, nothing moved, no noise;
    the default), ``"sensor"`` (the test's compass error and pixel noise) or ``"test"`` (also
    the test's moved objects and ``cfg.n_people`` walkers, who walk on while the robot tours
    the grid row by row, ``cfg.step_m / cfg.speed`` seconds per point; seeded by
    ``cfg.train_seed``, independent of the test runs' seeds).
    """
    imgs, pos = _training_set(cfg.data_key())
    return imgs, pos


def path_points(cfg: KroseConfig) -> np.ndarray:
    """Waypoints of the planned test path (closed loop)."""
    return np.asarray(_spec(cfg.world)["meta"]["test_path"], float)


def _along(path: np.ndarray, s: float) -> np.ndarray:
    seg = np.diff(path, axis=0)
    length = np.linalg.norm(seg, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(length)])
    s = float(np.clip(s, 0.0, cum[-1]))
    k = min(int(np.searchsorted(cum, s, side="right") - 1), len(seg) - 1)
    return path[k] + (s - cum[k]) / max(length[k], 1e-12) * seg[k]


def _add_people(world: World, cfg: KroseConfig, rng: np.random.Generator,
                avoid: np.ndarray) -> None:
    lo, hi = np.array(world.bounds()[:2]), np.array(world.bounds()[2:])

    def point(min_dist=0.0):
        for _ in range(1000):
            p = rng.uniform(lo, hi)
            if (free_points(world, p[None], 0.4)[0]
                    and np.linalg.norm(p - avoid) >= min_dist):
                return p
        raise RuntimeError("no free point found for a walker")

    for i in range(cfg.n_people):
        goals = [point() for _ in range(4)]
        world.add_person(point(1.5), goals, speed=float(rng.uniform(0.6, 1.2)),
                         name=f"walker{i}", radius=0.22)


def test_run(cfg: KroseConfig, seed: int) -> dict:
    """One test run: see the module docstring.  Cached per (config, seed).

    Returns
    -------
    dict with
        ``positions`` (T, 2) true positions where the images were taken;
        ``headings`` (T,) true headings; ``compass_error`` (T,) rad;
        ``odometry`` (T, 2) world-frame displacement reported for the step that led to image t
        (row 0 is zero); ``images`` (T, H, W) grey panoramas with pixel noise;
        for diagnostics the same views without noise: ``images_unchanged`` (no people, nothing
        moved), ``images_moved`` (objects moved), ``images_people`` (objects moved, people);
        ``people_change`` (T,) fraction of pixels that people change (> 8 grey levels) and
        ``moves_change`` (T,) the same for the moved objects; ``people`` (T, P, 2).
    """
    return _test_run(cfg.test_key(), int(seed))


@functools.lru_cache(maxsize=16)
def _test_run(cfg: KroseConfig, seed: int) -> dict:
    s_people, s_world, s_motion, s_sensor = np.random.SeedSequence(seed).spawn(4)
    rng_people = np.random.default_rng(s_people)
    rng_motion = np.random.default_rng(s_motion)
    rng_sensor = np.random.default_rng(s_sensor)
    path = path_points(cfg)
    start = path[0]
    heading0 = float(np.arctan2(*(path[1] - path[0])[::-1]))
    world = make_world(cfg, moved=True, seed=int(s_world.generate_state(1)[0]))
    static = make_world(cfg, moved=True)  # same objects, no people: for the diagnostics
    unmoved = make_world(cfg, moved=False)
    _add_people(world, cfg, rng_people, start)
    body = world.add_person(start, [], radius=0.3, standing=True, name=ROBOT, height=0.05,
                            color=(20, 20, 20))
    robot = Robot(pose=np.array([start[0], start[1], heading0]),
                  noise=OdometryNoise(cfg.sigma_d, cfg.sigma_theta, 0.0))
    cam, eye = camera(cfg), _eye(cfg)
    seg = np.diff(path, axis=0)
    total = float(np.linalg.norm(seg, axis=1).sum())
    n_steps = int(np.floor(total / cfg.step_m))
    steps_per_move = max(1, int(round(cfg.step_m / cfg.speed / world.dt)))
    out = {k: [] for k in ("positions", "headings", "compass_error", "odometry", "images",
                           "images_unchanged", "images_moved", "images_people", "people_change",
                           "moves_change", "people")}
    for k in range(n_steps + 1):
        if k > 0:
            target = _along(path, k * cfg.step_m)
            x, y, th = robot.pose
            dth = float(wrap_angle(np.arctan2(target[1] - y, target[0] - x) - th))
            dist = float(np.hypot(target[0] - x, target[1] - y))
            before = robot.pose.copy()
            after = robot.move(dist, dth, rng_motion)
            vel = (after[:2] - before[:2]) / (steps_per_move * world.dt)
            body.override = vel
            world.step(steps_per_move)
            body.override = None
            body.body.position = (float(after[0]), float(after[1]))
            body.body.velocity = (0.0, 0.0)
        else:
            dist = 0.0
        err = float(rng_sensor.normal(0.0, np.deg2rad(cfg.heading_sigma_deg)))
        # odometry: commanded distance along the compass heading (true heading + error)
        compass = robot.pose[2] + err
        u = dist * np.array([np.cos(compass), np.sin(compass)])
        pose = (robot.pose[0], robot.pose[1], err)
        img = to_grey(cam.render(world, pose, eye_height=eye))
        clean = to_grey(cam.render(static, pose, eye_height=eye))
        before_moves = to_grey(cam.render(unmoved, pose, eye_height=eye))
        noisy = img + rng_sensor.normal(0.0, cfg.pixel_noise, img.shape)
        out["positions"].append(robot.pose[:2].copy())
        out["headings"].append(float(robot.pose[2]))
        out["compass_error"].append(err)
        out["odometry"].append(u)
        out["images"].append(np.clip(noisy, 0.0, 255.0))
        out["images_unchanged"].append(before_moves)
        out["images_moved"].append(clean)
        out["images_people"].append(img)
        out["people_change"].append(float((np.abs(img - clean) > 8).mean()))
        out["moves_change"].append(float((np.abs(clean - before_moves) > 8).mean()))
        out["people"].append(np.array([p.position for p in world.people if p.name != ROBOT]))
    return {k: np.array(v) for k, v in out.items()}


@functools.lru_cache(maxsize=2)
def _position_grid(cfg: KroseConfig) -> PositionGrid:
    world = make_world(cfg)
    x0, y0, x1, y1 = world.bounds()
    c = cfg.markov_cell
    xs = np.arange(x0 + c / 2, x1, c)
    ys = np.arange(y0 + c / 2, y1, c)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    free = free_points(world, pts, cfg.markov_clearance).reshape(gx.shape)
    return PositionGrid(xs, ys, free)


def position_grid(cfg: KroseConfig) -> PositionGrid:
    """The Markov localization grid: free cells at ``cfg.markov_cell`` spacing."""
    return _position_grid(cfg.test_key())
