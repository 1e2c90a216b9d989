"""Every field of repro.experiments.porta.PortaConfig reaches the output.

Rendering the 352-image training set takes tens of seconds, so the episode-level fields are
checked on a synthetic appearance: the rendered training and test images are replaced (for
this module only) by small images that are a smooth function of the camera pose, and
everything downstream (PCA, sensor model, entropy, filter, policy) is the real code.  The
fields that only configure rendering (world, width, height, fov_deg, colour) are checked where
they enter: the camera, the pixel conversion and the world loaded."""

import dataclasses
import json

import numpy as np
import pytest

from repro.experiments import porta as P
from repro.experiments.porta import scene


def _fake_image(pose):
    x, y, th = pose
    k = np.arange(1, 9)
    return (100 + 30 * np.cos(k * th + 0.5 * x) + 20 * np.sin(k * 0.7 * th - y)
            + 10 * np.cos(k * x - th)).reshape(2, 4)


def _fake_training_set(key):
    g = P._grid(key)
    poses, robot = [], []
    for x, y in g["positions"]:
        for p in g["pans"]:
            poses.append((x, y, float(np.angle(np.exp(1j * (g["heading"] + p))))))
            robot.append((x, y, g["heading"]))
    poses = np.array(poses)
    return np.array([_fake_image(p) for p in poses]), poses, np.array(robot)


def _fake_test_images(key, pose, changed):
    pose = np.asarray(pose, float)
    shift = 25.0 if changed else 0.0
    return np.array([_fake_image((pose[0], pose[1], pose[2] + p)) + shift
                     for p in P._grid(key)["pans"]])


@pytest.fixture(autouse=True)
def synthetic(monkeypatch):
    monkeypatch.setattr(scene, "_training_set", _fake_training_set)
    monkeypatch.setattr(scene, "_test_images", _fake_test_images)
    scene._appearance.cache_clear()
    yield
    scene._appearance.cache_clear()


BASE = P.PortaConfig(n_particles=30, n_images=4, trigger_var=1e-9)

CHANGES = {
    "n_features": 2,
    "n_neighbours": 3,
    "n_particles": 25,
    "n_images": 3,
    "policy": "random",
    "variant": "snapped",
    "test_index": 1,
    "initial_pan_deg": (30.0, -110.0, -37.0, -110.0),
    "pixel_noise": 15.0,
    "sigma_xy": 0.8,
    "sigma_theta_deg": 20.0,
    "trigger_var": 1e9,
    "fixed_stride": 3,
    "desk_changed": False,
    "collapse_floor": 0.5,
    "merge_duplicates": True,
    "proposal": "action",
    "pan_sigma_xy": 0.2,
    "pan_sigma_deg": 3.0,
    "test_offset_scale": 0.0,
    "swap_images": True,
}
#: fixed_stride acts under the fixed policy only; merging identical particles needs identical
#: particles, which the filter proposing from the sensor mixture rarely makes in four images
CONTEXT = {"fixed_stride": {"policy": "fixed"}, "merge_duplicates": {"proposal": "action"}}
RENDERING = {"world", "width", "height", "fov_deg", "colour", "room"}
#: read by the item functions only (tests/experiments/test_porta_items.py)
ITEM_ONLY = {"deciding"}


def test_every_field_is_covered():
    names = {f.name for f in dataclasses.fields(P.PortaConfig)}
    assert names == set(CHANGES) | RENDERING | ITEM_ONLY


def _episode(cfg):
    out = P.run_episode(cfg, 3)
    return {k: v for k, v in out.items() if k not in ("particles", "weights")}


@pytest.mark.parametrize("field", sorted(CHANGES))
def test_changing_a_field_changes_the_episode(field, same_output):
    ctx = CONTEXT.get(field, {})
    base = dataclasses.replace(BASE, **ctx)
    cfg = dataclasses.replace(base, **{field: CHANGES[field]})
    a, b = _episode(base), _episode(cfg)
    assert not same_output(a, b), field


def test_rendering_fields_reach_the_camera_and_the_pixels():
    cam = P.camera(dataclasses.replace(BASE, width=40, height=30, fov_deg=60.0))
    assert (cam.width, cam.height, cam.fov_deg) == (40, 30, 60.0)
    img = np.random.default_rng(0).integers(0, 256, (3, 4, 3), dtype=np.uint8)
    grey = P._pixels(BASE, img)
    assert grey.shape == (3, 4)
    np.testing.assert_allclose(grey, img @ np.array([0.299, 0.587, 0.114]))
    colour = P._pixels(dataclasses.replace(BASE, colour=True), img)
    np.testing.assert_array_equal(colour, img.astype(float))
    # every rendering field is part of the key of the cached training set
    for make_key in (P._data_key, scene._image_key):
        key = make_key(dataclasses.replace(BASE, width=40, height=30, fov_deg=60.0,
                                           colour=True, world="other.json", room="distinct"))
        assert (key.width, key.height, key.fov_deg, key.colour, key.world, key.room) == (
            40, 30, 60.0, True, "other.json", "distinct")


def test_world_field_selects_the_spec(tmp_path, same_output):
    spec = json.loads((P.ROOT / BASE.world).read_text())
    spec["meta"]["test_poses"][0][0] += 0.5
    path = tmp_path / "room.json"
    path.write_text(json.dumps(spec))
    cfg = dataclasses.replace(BASE, world=str(path))
    np.testing.assert_allclose(P.test_robot_pose(cfg)[0], P.test_robot_pose(BASE)[0] + 0.5)
    assert not same_output(_episode(cfg), _episode(BASE))


def test_room_recolours_the_repeated_items_only():
    plain = scene.room_spec(BASE.world, "aliased")
    distinct = scene.room_spec(BASE.world, "distinct")
    changed = {item["name"] for kind in ("posters", "objects")
               for item, orig in zip(distinct[kind], plain[kind], strict=True) if item != orig}
    assert changed == {"poster_n2", "window_s2", "window_s3", "bookshelf2"}
    assert distinct["meta"] == plain["meta"]
    with pytest.raises(ValueError, match="room must be"):
        P.PortaConfig(room="plain")
