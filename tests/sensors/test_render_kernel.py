"""The compiled renderer (:meth:`repro.sensors.Camera.render`, whose pixels
:func:`repro.sensors.render_kernel.render_pixels` forms) against the array form
:func:`repro.sensors.camera.render_numpy`, bit for bit: the uint8 image and the float64
depths, for pinhole and panoramic cameras of every size, pan and eye height, on every shipped
world (with its people after a few steps), from free points, from points on walls (at their
ends and along them) and inside and on circles; on made-up ray hits (equal depths, zero and
infinite depths, row bounds on whole rows and NaN bounds, every texture); and in the edge
cases by hand: worlds without surfaces, segments or lights, columns that hit nothing, the
horizon row, coincident walls, a camera on a wall at its top height and inside a circle, a
ceiling pixel exactly on a light's rim, and the images whose conversion numpy leaves to the
platform (rendered by the array form); and the kernel's pieces (numpy's float remainder, the
textures, the uint8 rounding) value by value."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors import Camera
from repro.sensors import camera as camera_module
from repro.sensors import render_kernel as rk
from repro.sensors.camera import LIGHT_COLOR, TEXTURES, _texture, render_numpy
from repro.sensors.raycast import Hits
from repro.world import World, build_world, load_world

WORLDS = sorted((Path(__file__).resolve().parents[2] / "data" / "worlds").glob("*.json"))
_LOADED: dict[str, World] = {}


def _world(path: Path) -> World:
    if path.name not in _LOADED:
        w = load_world(path)
        w.step(5)  # the people off their start points
        _LOADED[path.name] = w
    return _LOADED[path.name]


def _same(cam, world, pose, eye, pan):
    """Camera.render and render_numpy give the same bits (image and depth); returns them."""
    img, d = cam.render(world, pose, eye, pan, depth=True)
    ref, ref_d = render_numpy(cam, world, pose, eye, pan, depth=True)
    assert img.dtype == ref.dtype == np.uint8 and img.shape == ref.shape
    assert img.tobytes() == ref.tobytes(), f"{int((img != ref).any(axis=2).sum())} pixels differ"
    assert d.dtype == ref_d.dtype and d.shape == ref_d.shape
    assert d.tobytes() == ref_d.tobytes(), f"{int((d != ref_d).sum())} depths differ"
    assert cam.render(world, pose, eye, pan).tobytes() == ref.tobytes()  # depth=False
    return img, d


_sizes = st.sampled_from([(48, 36), (120, 90), (256, 64), (2, 2), (3, 7), (31, 17)])
_pinhole = st.builds(lambda wh, fov: Camera(wh[0], wh[1], fov_deg=fov),
                     st.one_of(_sizes, st.tuples(st.integers(2, 96), st.integers(2, 72))),
                     st.one_of(st.just(90.0), st.floats(0.5, 179.5)))
_panoramic = st.builds(lambda wh, vfov: Camera(wh[0], wh[1], panoramic=True, vfov_deg=vfov),
                       st.one_of(_sizes, st.tuples(st.integers(2, 160), st.integers(2, 64))),
                       st.one_of(st.just(60.0), st.floats(0.5, 179.5)))
CAMERAS = st.one_of(_pinhole, _panoramic)


def _pose(rng, world, placement, theta):
    """A camera position: free, on a wall (an end or along it), inside or on a circle."""
    seg = world.segments()
    if placement == "wall":
        i = rng.integers(len(seg))
        xy = seg.a[i] + rng.choice([0.0, 1.0, rng.uniform()]) * (seg.b[i] - seg.a[i])
    elif placement == "circle" and len(world.circles()):
        cir = world.circles()
        k = rng.integers(len(cir))
        ang = rng.uniform(-np.pi, np.pi)
        xy = cir.center[k] + rng.choice([0.0, 0.5, 1.0]) * cir.radius[k] * np.array(
            [np.cos(ang), np.sin(ang)])
    else:
        xy = rng.uniform(seg.a.min(axis=0) - 0.5, seg.a.max(axis=0) + 0.5)
    return np.array([xy[0], xy[1], theta])


def _eye(rng, world, kind, frac):
    """An eye height strictly between floor and ceiling: anywhere, or at a surface's top or
    bottom (a camera on that surface then has NaN row bounds for it)."""
    hc = world.ceiling_height
    if kind == "surface":
        seg, cir = world.segments(), world.circles()
        levels = [v for v in np.concatenate([seg.height, seg.bottom, cir.height])
                  if 0 < v < hc]
        if levels:
            return float(rng.choice(levels))
    return float(np.clip(frac * hc, 1e-3 * hc, (1 - 1e-3) * hc))


@settings(max_examples=300, deadline=None)
@given(path=st.sampled_from(WORLDS), cam=CAMERAS, seed=st.integers(0, 2**32 - 1),
       placement=st.sampled_from(["free", "wall", "circle"]),
       theta=st.floats(-7.0, 7.0), pan=st.one_of(st.just(0.0), st.floats(-7.0, 7.0)),
       eye_kind=st.sampled_from(["any", "surface"]), frac=st.floats(0.0, 1.0))
def test_the_compiled_renderer_gives_the_bits_of_the_array_form(path, cam, seed, placement,
                                                                theta, pan, eye_kind, frac):
    world = _world(path)
    rng = np.random.default_rng(seed)
    _same(cam, world, _pose(rng, world, placement, theta), _eye(rng, world, eye_kind, frac),
          pan)


# ------------------------------------------------------------- made-up ray hits

def _four_walls(**spec):
    return build_world({"name": "box", "walls": [
        {"a": [0, 0], "b": [4, 0]}, {"a": [4, 0], "b": [4, 3]},
        {"a": [4, 3], "b": [0, 3]}, {"a": [0, 3], "b": [0, 0]}], **spec})


_BOX = _four_walls(lights=[[1.0, 1.0], [3.0, 2.0], [2.0, 1.5]], light_radius=0.4)


@settings(max_examples=200, deadline=None)
@given(cam=CAMERAS, seed=st.integers(0, 2**32 - 1), n_circ=st.integers(0, 4),
       eye=st.sampled_from([0.3, 1.0, 1.25, 2.0]), pan=st.floats(-4.0, 4.0))
def test_made_up_hits_give_the_bits_of_the_array_form(cam, seed, n_circ, eye, pan):
    """Depths from a few values (ties, 0, inf) and depths that put a row bound on a whole
    row, surface spans ending at the eye height (NaN bounds at depth 0), every texture at
    positions of either sign: what the z-buffer, the texture and the shading meet."""
    rng = np.random.default_rng(seed)
    W, n_seg = cam.width, len(_BOX.segments())
    M = n_seg + n_circ
    levels = np.array([0.0, 0.3, 0.5, 1.0, 1.25, 2.0, 2.4])
    bottom = rng.choice(levels[:-1], M)
    height = np.array([rng.choice(levels[levels > b]) for b in bottom])
    t = rng.choice([0.0, 0.5, 1.0, 1.0, 2.0, 3.7, 25.0, np.inf], (W, M))
    # f (top - eye) / D a power of two: the bound lands on a whole row (exactly, for the
    # panorama, whose D is t) when cy is a half row
    f = cam._focal_v()
    exact = f * (np.where(rng.random(M) < 0.5, height, bottom) - eye) / rng.choice([1.0, 2.0,
                                                                                    4.0], M)
    t = np.where((rng.random((W, M)) < 0.3) & (exact > 0), exact[None, :], t)
    s = rng.choice([-0.37, -0.0, 0.0, 0.05, 0.12, 0.15, 0.2999, 0.3, 1.234, 7.9], (W, M))
    names = list(TEXTURES) + ["marble"]
    hits = Hits(t=t, s=s, bottom=bottom, height=height,
                color=rng.integers(0, 256, (M, 3)).astype(np.uint8),
                texture=[names[i] for i in rng.integers(len(names), size=M)],
                kind=["wall"] * M, name=[f"m{i}" for i in range(M)], n_segments=n_seg)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(camera_module, "intersect_all", lambda *a, **k: hits)
        _same(cam, _BOX, (2.0, 1.5, 0.2), eye, pan)


# ------------------------------------------------------------- edge cases by hand

PINHOLES = [Camera(48, 36), Camera(120, 90), Camera(31, 17, fov_deg=170.0),
            Camera(9, 5, fov_deg=3.0)]
PANORAMAS = [Camera(256, 64, panoramic=True), Camera(64, 33, panoramic=True, vfov_deg=150.0)]


@pytest.mark.parametrize("cam", PINHOLES + PANORAMAS, ids=repr)
def test_worlds_without_surfaces_or_segments_with_and_without_lights(cam):
    empty = build_world({"name": "empty"})
    img, d = _same(cam, empty, (0.0, 0.0, 0.4), 1.2, 0.0)
    assert np.all(d > 0)
    lit = build_world({"name": "lights", "lights": [[1.0, 0.0], [-2.0, 1.0], [0.0, 3.0]],
                       "light_radius": 0.5})
    img, _ = _same(cam, lit, (0.0, 0.0, 0.0), 1.2, 0.3)
    if cam.panoramic:
        assert (img == LIGHT_COLOR.astype(np.uint8)).all(axis=2).any()
    # circles only (no segments): a pillar and a person, the camera inside the pillar too
    round_only = build_world({"name": "round", "objects": [
        {"name": "pillar", "shape": "circle", "center": [2.0, 0.5], "radius": 0.4,
         "height": 2.5, "color": [120, 100, 80]}],
        "people": [{"name": "p", "start": [-1.5, -0.5], "goals": [[3, 3]]}],
        "lights": [[1.0, -1.0]]})
    round_only.step(3)
    for xy in ((0.0, 0.0), (2.0, 0.5), (2.0, 0.9)):
        _same(cam, round_only, (*xy, 0.2), 1.0, 0.0)


@pytest.mark.parametrize("cam", PINHOLES + PANORAMAS, ids=repr)
def test_columns_that_hit_nothing_and_the_horizon_row(cam):
    # one short wall: most columns miss every surface; an odd height has a horizon row
    # (no plane there: depth 1e9)
    w = build_world({"walls": [{"a": [3, -0.5], "b": [3, 0.5], "texture": "bricks"}],
                     "lights": [[2, 0.3]]})
    _same(cam, w, (0.0, 0.0, 0.0), 0.7, 0.0)
    _, d = _same(cam, w, (0.0, 0.0, np.pi), 0.7, 0.0)  # facing away from it
    if cam.height % 2:
        assert np.any(d[cam.height // 2] == 1e9)


@pytest.mark.parametrize("cam", PINHOLES + PANORAMAS, ids=repr)
def test_every_texture_from_near_and_far(cam):
    walls = [{"a": [np.cos(a), np.sin(a)], "b": [np.cos(a + 1.0), np.sin(a + 1.0)],
              "texture": tex, "bottom": b, "height": 2.0, "color": [200, 150 - 20 * i, 90]}
             for i, (a, tex, b) in enumerate(zip(np.arange(6) * 1.05, TEXTURES + ("plain", "noise"),
                                                 [0.0, 0.1, 0.0, 0.45, 0.0, 1.3],
                                                 strict=True))]
    spec = {"walls": [{**w, "a": list(3 * np.array(w["a"])), "b": list(3 * np.array(w["b"]))}
                      for w in walls],
            "objects": [{"name": "box", "shape": "box", "center": [0.8, -0.2], "size": [0.3, 0.5],
                         "angle": 0.4, "height": 0.8, "bottom": 0.2, "texture": "checker",
                         "color": [90, 200, 90]},
                        {"name": "pillar", "shape": "circle", "center": [-0.9, 0.6],
                         "radius": 0.25, "height": 1.5, "color": [60, 60, 200]}],
            "lights": [[0.5, 0.5], [-1, -1]]}
    w = build_world(spec)
    for pose, eye in (((0.0, 0.0, 0.0), 1.0), ((0.2, -0.3, 2.0), 0.25), ((1.5, 1.0, -2.5), 2.2)):
        _same(cam, w, pose, eye, 0.6)


@pytest.mark.parametrize("cam", PINHOLES + PANORAMAS, ids=repr)
def test_a_camera_on_or_inside_a_surface(cam):
    w = _four_walls(ceiling_height=3.0, wall_height=2.5,
                    objects=[{"name": "c", "shape": "circle", "center": [2.0, 1.5],
                              "radius": 0.5, "height": 1.0, "color": [90, 90, 90],
                              "texture": "noise"}])
    for xy in ((2.0, 0.0), (0.0, 0.0), (4.0, 3.0), (2.0, 1e-10), (2.0, 1.5), (2.5, 1.5),
               (2.2, 1.4)):
        for eye in (1.0, 2.5, 0.3):  # 1.0: the circle's top; 2.5: the walls' top
            _same(cam, w, (*xy, 0.7), eye, 0.0)


def test_a_ceiling_pixel_exactly_on_a_lights_rim_is_lit():
    # the centre column of an odd-width camera at heading 0 looks along (1, 0) exactly
    # (arctan 0, cos 0, sin 0 are exact), so a ceiling pixel there reads the ceiling at
    # (d, 0), d its depth; a light at (d + 0.5, 0) with radius |d - (d + 0.5)| (exact) has
    # that point on its rim: squared distance = radius ** 2, which counts as lit (<=)
    cam = Camera(21, 16, fov_deg=80.0)
    _, depth = render_numpy(cam, build_world({"name": "empty"}), (0.0, 0.0, 0.0), 0.9, 0.0,
                            depth=True)
    rows = []
    for r in range(cam.height // 2):
        d = float(depth[r, 10])
        dx = d - (d + 0.5)
        if dx * dx == abs(dx) ** 2:
            rows.append((r, d + 0.5, abs(dx)))
    assert rows
    r, x, radius = rows[0]
    w = build_world({"name": "rim", "lights": [[x, 0.0]], "light_radius": radius})
    img, _ = _same(cam, w, (0.0, 0.0, 0.0), 0.9, 0.0)
    assert img[r, 10].tolist() == LIGHT_COLOR.astype(np.uint8).tolist()


def test_coincident_walls_show_the_first():
    # two walls on the same line: equal depths everywhere, the lower index is shown
    w = build_world({"walls": [{"a": [3, -2], "b": [3, 2], "color": [250, 0, 0]},
                               {"a": [3, -2], "b": [3, 2], "color": [0, 0, 250]}],
                     "ceiling_height": 3.0})
    img, _ = _same(Camera(48, 36), w, (0.0, 0.0, 0.0), 1.0, 0.0)
    assert img[18, 24, 0] > 100 and img[18, 24, 2] == 0


def test_an_image_numpy_would_convert_by_the_platform_is_rendered_by_the_array_form():
    # a vertical focal length near the float maximum: floor tiles at depth ~1e308 are NaN,
    # and numpy's NaN -> uint8 is the platform's; the kernel says so and the array form runs
    w = build_world({"walls": [{"a": [4, -1], "b": [4, 1], "texture": "noise"}],
                     "lights": [[2, 0]]})
    cam = Camera(16, 8, panoramic=True, vfov_deg=1e-305)
    calls = []
    with pytest.MonkeyPatch.context() as mp:
        real = camera_module._render_numpy
        mp.setattr(camera_module, "_render_numpy", lambda *a: calls.append(a) or real(*a))
        with np.errstate(all="ignore"):
            img = cam.render(w, (0.0, 0.0, 0.3), 1.0, 0.0)
        assert len(calls) == 1
    with np.errstate(all="ignore"):
        assert img.tobytes() == render_numpy(cam, w, (0.0, 0.0, 0.3), 1.0, 0.0).tobytes()


# ------------------------------------------------------------- the kernel's pieces

_TRICKY = np.array([0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 0.02, 0.15, 0.3, -0.15,
                    -0.3, 0.29999999999999993, -0.29999999999999993, 1.0, 2.0, 3.0, -1.0,
                    -2.0, -3.0, 0.45, -0.45, 1e-17, -1e-17, 7.5, -7.5, 1e16, -1e16, 1e300,
                    -1e300, np.inf, -np.inf, np.nan, 2.0**53, -(2.0**53) - 2.0])


@pytest.mark.parametrize("b", [2.0, 0.15, 0.3])
def test_remainder_is_numpys(b):
    got = np.array([rk.remainder(a, b) for a in _TRICKY])
    with np.errstate(invalid="ignore"):
        assert got.tobytes() == np.remainder(_TRICKY, b).tobytes()


@pytest.mark.parametrize("name", list(TEXTURES) + ["marble"])
def test_texture_is_the_array_forms(name):
    s = np.concatenate([np.linspace(-0.7, 1.9, 131), [-0.0, 0.08, -0.08, 0.12, 0.3, 1e5]])
    z = np.concatenate([np.linspace(-0.3, 2.4, 97), [-0.0, 0.15, -0.15, 0.02, 0.3, 99.9]])
    ss, zz = (a.ravel() for a in np.meshgrid(s, z))
    ref = _texture([name], np.zeros(len(ss), int), ss, zz)
    kind = TEXTURES.index(name) if name in TEXTURES else -1
    got = [rk.texture(kind, a, b) for a, b in zip(ss, zz, strict=True)]
    assert all(ok for _, ok in got)
    assert np.array([v for v, _ in got]).tobytes() == ref.tobytes()


def test_noise_beyond_the_int64_safe_cells_is_not_formed():
    assert rk.noise_texture(0.08 * 2.0**32, 1.0) == (1.0, False)
    assert rk.noise_texture(1.0, -0.08 * 2.0**32) == (1.0, False)
    assert rk.noise_texture(np.nan, 1.0) == (1.0, False)
    assert rk.noise_texture(0.08 * 2.0**30, -0.08 * 2.0**30)[1]


def test_uint8_conversion_is_numpys():
    x = np.array([-1e300, -np.inf, -3.2, -0.5, -0.0, 0.0, 0.49999999999999994, 0.5, 1.5,
                  2.5, 3.5, 127.5, 128.5, 253.5, 254.49, 254.5, 254.51, 255.0, 255.5, 256.4,
                  1e300, np.inf])
    ref = np.clip(np.rint(x), 0, 255).astype(np.uint8)
    assert np.array([rk._to_uint8(v) for v in x], np.uint8).tobytes() == ref.tobytes()


def test_the_kernel_reports_a_nan_colour():
    W, H = 3, 4
    args = (np.full((W, 1), np.inf), np.zeros((W, 1)), np.zeros((W, 1)), np.zeros((W, 1)),
            np.ones((W, 1)), np.ones((1, 3)), np.array([-1]), np.array([1e9, 1.0, 1.0, 1e9]),
            np.ones(W), np.ones(W), np.zeros(W), 0.0, 0.0, 1.0, 2.0, 1.5,
            np.full(3, 200.0), np.array([100.0, np.nan, 100.0]), np.zeros((0, 2)), 0.0,
            LIGHT_COLOR)
    assert rk.render_pixels(*args)[2] == rk.PLATFORM_DEFINED
    ok = args[:17] + (np.full(3, 100.0),) + args[18:]
    img, d, status = rk.render_pixels(*ok)
    assert status == rk.OK and img.shape == (H, W, 3) and d.shape == (H, W)
