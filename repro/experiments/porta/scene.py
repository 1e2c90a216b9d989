"""The scene of the Porta et al. (2003) experiment: the room, the 2 x 8 training grid with 22
pans (352 images), the appearance model (PCA, eq. 5, the entropy tables) and the test images.

Everything here is deterministic and cached per config key (:func:`_data_key`): the fields the
training set and model depend on.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass

import numpy as np

from repro.active.entropy import EntropyModel
from repro.appearance.pca import PCA, fit_pca
from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.experiments.porta.config import PortaConfig
from repro.geometry import wrap_angle
from repro.reference import ROOT
from repro.sensors import Camera, to_grey
from repro.world import build_world, load_spec

__all__ = ["Appearance", "appearance", "camera", "closest_grid_position",
           "closest_training_pose", "config_space", "make_world", "pans", "room_spec",
           "test_images", "test_robot_pose", "training_set"]


@functools.lru_cache(maxsize=4)
def _spec(world: str) -> dict:
    return load_spec(ROOT / world)


#: the de-aliased room (``room="distinct"``): the second and third of each repeated item get
#: their own colour and texture (the lights' regular pattern stays)
DISTINCT = {
    "posters": {"poster_n2": {"color": [170, 50, 50], "texture": "checker"},
                "window_s2": {"color": [230, 200, 160]},
                "window_s3": {"color": [190, 170, 230]}},
    "objects": {"bookshelf2": {"color": [60, 100, 130], "texture": "noise"}},
}


@functools.lru_cache(maxsize=8)
def room_spec(world: str, room: str = "aliased") -> dict:
    """The world spec, as specified (``"aliased"``) or with the repeated items made distinct
    (``"distinct"``, :data:`DISTINCT`); cached, treat as read-only."""
    spec = copy.deepcopy(_spec(world))
    if room == "distinct":
        for kind, changes in DISTINCT.items():
            for item in spec[kind]:
                item.update(changes.get(item["name"], {}))
    elif room != "aliased":
        raise ValueError(f"room must be 'aliased' or 'distinct', got {room!r}")
    return spec


def _grid(cfg: PortaConfig) -> dict:
    g = _spec(cfg.world)["meta"]["training_grid"]
    pans = np.deg2rad(np.linspace(g["pan_deg"][0], g["pan_deg"][1], int(g["n_pan"])))
    xs, ys = np.asarray(g["x"], float), np.asarray(g["y"], float)
    positions = np.array([(x, y) for y in ys for x in xs])  # row-major: 2 x 8
    return {"positions": positions, "pans": pans, "heading": float(g["heading"]),
            "xs": xs, "ys": ys}


def pans(cfg: PortaConfig) -> np.ndarray:
    """The 22 pan angles (rad), which are also the candidate actions."""
    return _grid(cfg)["pans"]


def _pixels(cfg: PortaConfig, img: np.ndarray) -> np.ndarray:
    return img.astype(np.float64) if cfg.colour else to_grey(img)


def make_world(cfg: PortaConfig, changed: bool):
    """The room as at training time, or with the desk objects moved (test time)."""
    spec = copy.deepcopy(room_spec(cfg.world, cfg.room))
    world = build_world(spec, seed=0, source=cfg.world)
    if changed:
        for name, centre in spec["meta"]["test_moves"].items():
            world.move_object(name, centre)
    return world


def camera(cfg: PortaConfig) -> Camera:
    return Camera(width=cfg.width, height=cfg.height, fov_deg=cfg.fov_deg)


def _eye(cfg: PortaConfig) -> float:
    return float(_spec(cfg.world)["meta"].get("eye_height", 1.0))


def _image_key(cfg: PortaConfig) -> PortaConfig:
    """The fields the rendered images depend on."""
    return PortaConfig(world=cfg.world, width=cfg.width, height=cfg.height, fov_deg=cfg.fov_deg,
                       colour=cfg.colour, room=cfg.room)


def _data_key(cfg: PortaConfig) -> PortaConfig:
    """The fields the training set and appearance model depend on."""
    return PortaConfig(world=cfg.world, width=cfg.width, height=cfg.height, fov_deg=cfg.fov_deg,
                       n_features=cfg.n_features, n_neighbours=cfg.n_neighbours,
                       sigma_xy=cfg.sigma_xy, sigma_theta_deg=cfg.sigma_theta_deg,
                       colour=cfg.colour, room=cfg.room)


@functools.lru_cache(maxsize=4)
def _training_set(key: PortaConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    g = _grid(key)
    world = make_world(key, changed=False)
    cam, eye = camera(key), _eye(key)
    imgs, poses, robot = [], [], []
    for x, y in g["positions"]:
        for p in g["pans"]:
            img = cam.render(world, (x, y, g["heading"]), eye_height=eye, pan=p)
            imgs.append(_pixels(key, img))
            poses.append((x, y, wrap_angle(g["heading"] + p)))
            robot.append((x, y, g["heading"]))
    return np.array(imgs), np.array(poses), np.array(robot)


def training_set(cfg: PortaConfig) -> tuple[np.ndarray, np.ndarray]:
    """352 grey training images (N, H, W) and camera poses (N, 3), index = position * 22 + pan."""
    imgs, poses, _ = _training_set(_image_key(cfg))
    return imgs, poses


@dataclass(frozen=True)
class Appearance:
    pca: PCA
    sensor: NearestNeighbourSensorModel
    entropy: EntropyModel
    features: np.ndarray


@functools.lru_cache(maxsize=8)
def _appearance(key: PortaConfig) -> Appearance:
    imgs, poses = training_set(key)
    pca = fit_pca(imgs, key.n_features)
    feats = pca.transform(imgs)
    sig = [key.sigma_xy, key.sigma_xy, np.deg2rad(key.sigma_theta_deg)]
    sensor = NearestNeighbourSensorModel.fit(feats, poses, key.n_neighbours, pose_sigma=sig,
                                             periodic=[False, False, True])
    g = _grid(key)
    scale = [g["xs"][1] - g["xs"][0], g["ys"][1] - g["ys"][0], g["pans"][1] - g["pans"][0]]
    return Appearance(pca, sensor, EntropyModel.build(sensor, scale), feats)


def appearance(cfg: PortaConfig) -> Appearance:
    """PCA, sensor model and entropy tables for this config (cached)."""
    return _appearance(_data_key(cfg))


def _world_test_pose(cfg: PortaConfig, index: int) -> np.ndarray:
    return np.asarray(_spec(cfg.world)["meta"]["test_poses"][index], float)


def closest_training_pose(cfg: PortaConfig, pose) -> np.ndarray:
    """The robot pose (x, y, heading) of the training point closest to ``pose``."""
    g = _grid(cfg)
    xy = g["positions"][closest_grid_position(cfg, pose)]
    return np.array([xy[0], xy[1], g["heading"]])


def test_robot_pose(cfg: PortaConfig, index: int | None = None) -> np.ndarray:
    """The robot pose at test pose ``index`` (default ``cfg.test_index``), moved toward its
    closest training point by ``cfg.test_offset_scale`` (1: as in the world spec)."""
    pose = _world_test_pose(cfg, cfg.test_index if index is None else index)
    s = float(cfg.test_offset_scale)
    if s == 1.0:
        return pose
    near = closest_training_pose(cfg, pose)
    d = pose - near
    d[2] = wrap_angle(d[2])
    out = near + s * d
    out[2] = wrap_angle(out[2])
    return out


@functools.lru_cache(maxsize=16)
def _test_images(key: PortaConfig, pose: tuple, changed: bool) -> np.ndarray:
    world = make_world(key, changed=changed)
    cam, eye = camera(key), _eye(key)
    return np.array([_pixels(key, cam.render(world, np.asarray(pose), eye_height=eye, pan=p))
                     for p in _grid(key)["pans"]])


def test_images(cfg: PortaConfig, index: int | None = None) -> np.ndarray:
    """Noise-free grey test images (22, H, W) at test pose ``index`` (default
    ``cfg.test_index``; :func:`test_robot_pose`), one per pan."""
    pose = tuple(float(v) for v in test_robot_pose(cfg, index))
    return _test_images(_image_key(cfg), pose, cfg.desk_changed)


def closest_grid_position(cfg: PortaConfig, xy) -> int:
    """Index of the training position closest to (x, y) (for the success criterion of P-C1)."""
    pos = _grid(cfg)["positions"]
    return int(np.argmin(((pos - np.asarray(xy, float)[:2]) ** 2).sum(axis=1)))


def config_space(cfg: PortaConfig) -> tuple[np.ndarray, np.ndarray]:
    """Box of the configuration space for the uniform p(x_0): the grid +- half a spacing."""
    g = _grid(cfg)
    dx, dy = g["xs"][1] - g["xs"][0], g["ys"][1] - g["ys"][0]
    low = np.array([g["xs"][0] - dx / 2, g["ys"][0] - dy / 2, -np.pi])
    high = np.array([g["xs"][-1] + dx / 2, g["ys"][-1] + dy / 2, np.pi])
    return low, high
