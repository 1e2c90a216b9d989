"""A ray-cast camera that renders real RGB images of a 2-D world with vertical extent.

One ray is cast per image column (:func:`repro.sensors.raycast.intersect_all`); every surface
the ray crosses spans a range of rows given by its bottom and top heights and its depth. A
z-buffer over the surfaces, the ceiling and the floor picks what each pixel sees. Walls carry
their colour and texture, shaded by distance and orientation; doors show in their colour;
ceiling lights are bright discs on the ceiling plane.

Pinhole geometry follows OpenCV: ``K = [[f, 0, cx], [0, f, cy], [0, 0, 1]]`` with
``f = (W / 2) / tan(fov / 2)``, ``cx = (W - 1) / 2``, ``cy = (H - 1) / 2``; column u looks
along ``(u - cx) / f`` to the right of the optical axis. The panoramic camera is cylindrical:
column u looks at azimuth ``(cx - u) 2 pi / W`` left of the heading.

:meth:`Camera.render` casts the rays and forms the per-column quantities in numpy and the
pixels in compiled code (:mod:`repro.sensors.render_kernel`); :func:`render_numpy` is the
array form it equals bit for bit.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from repro.checks import as_bool, as_int, as_pose, as_real
from repro.sensors.raycast import _check_world, intersect_all
from repro.sensors.render_kernel import OK, render_pixels

LIGHT_COLOR = np.array([255, 255, 235], float)
#: pixels per image side at most (a typo such as 10**6 would otherwise exhaust memory)
MAX_SIDE = 10_000


def camera_matrix(width: int, height: int, fov_deg: float) -> np.ndarray:
    """OpenCV intrinsic matrix of a pinhole camera with horizontal field of view ``fov_deg``.

    ``width`` and ``height`` are whole pixel counts in [1, 10000]; ``fov_deg`` in (0, 180).
    """
    width = as_int("width", width, lo=1, hi=MAX_SIDE)
    height = as_int("height", height, lo=1, hi=MAX_SIDE)
    fov_deg = as_real("pinhole fov_deg", fov_deg, lo=0, hi=180, lo_open=True, hi_open=True)
    f = (width / 2) / np.tan(np.radians(fov_deg) / 2)
    return np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1]], float)


def to_grey(img: np.ndarray) -> np.ndarray:
    """An RGB image (``Camera.render``'s uint8 ``(h, w, 3)``) as grey floats: the ITU-R
    BT.601 luma 0.299 R + 0.587 G + 0.114 B, the grey level both appearance papers use."""
    return img.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


#: the textures that change a surface's brightness (any other name is plain)
TEXTURES = ("stripes", "checker", "bricks", "noise")


def _texture(names: list[str], idx: np.ndarray, s: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Brightness factor in (0, 1] of each pixel's surface texture at (s along, z up)."""
    out = np.ones(idx.shape)
    if not len(names):
        return out
    # each pixel's texture as its number in TEXTURES (-1: plain), gathered from the surfaces
    tex = np.array([TEXTURES.index(n) if n in TEXTURES else -1 for n in names])[idx]
    m = tex == 0
    out[m] = np.where(np.floor(s[m] / 0.12) % 2 == 0, 1.0, 0.45)
    m = tex == 1
    out[m] = np.where((np.floor(s[m] / 0.2) + np.floor(z[m] / 0.2)) % 2 == 0, 1.0, 0.5)
    m = tex == 2
    row = np.floor(z[m] / 0.15)
    out[m] = np.where((z[m] % 0.15 < 0.02) | ((s[m] + 0.15 * (row % 2)) % 0.3 < 0.02), 0.55, 1.0)
    m = tex == 3
    cell = (np.floor(s[m] / 0.08).astype(np.int64) * 73856093) ^ (
        np.floor(z[m] / 0.08).astype(np.int64) * 19349663)
    out[m] = 0.55 + 0.45 * ((cell % 1000) / 999.0)
    return out


def _candidates(D: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(W, K) surface indices per column that can be the nearest covered surface of one of
    its pixels: in index order, then the others (also in index order) up to K = the largest
    count of candidates in a column.

    Surface m covers the rows r of column w with ``lo[w, m] <= r <= hi[w, m]`` at depth
    ``D[w, m]``. A surface is no candidate when its depth is infinite (its ray misses it), or
    when it lies strictly behind the column's nearest surface o and covers no row that o does
    not (``lo[o] <= lo[m]`` and ``hi[m] <= hi[o]``): in each row it covers, o is nearer. The
    nearest covered surface of a pixel is then found among K surfaces instead of all M, with
    the same result (among equal depths the lowest index still comes first, and a surface
    left out, also as padding, is never the nearest). A pixel that no surface covers gets the
    column's first listed surface instead of surface 0; its colour is the plane's either way.
    """
    if not D.shape[1]:
        return np.zeros((len(D), 0), dtype=np.intp)
    finite = np.isfinite(D)
    w = np.arange(len(D))
    o = np.argmin(D, axis=1)  # nearest surface (lowest index among equal depths)
    with np.errstate(invalid="ignore"):
        behind = ((D > D[w, o][:, None]) & (lo >= lo[w, o][:, None])
                  & (hi <= hi[w, o][:, None]))
    keep = finite & ~behind
    k = int(keep.sum(axis=1).max())
    return np.argsort(~keep, axis=1, kind="stable")[:, :max(k, 1)]


@dataclass(frozen=True)
class Camera:
    """Image renderer.

    Parameters
    ----------
    width, height : image size in pixels (integers in [2, 10000]).
    fov_deg : horizontal field of view of the pinhole camera, in (0, 180) (ignored when
        panoramic, but still a finite number).
    panoramic : True for a 360 deg cylindrical panorama (omnidirectional camera).
    vfov_deg : vertical field of view of the panorama, in (0, 180) (pinhole: follows from fov
        and aspect; ignored, but still a finite number).
    """

    width: int = 64
    height: int = 48
    fov_deg: float = 90.0
    panoramic: bool = False
    vfov_deg: float = 60.0

    def __post_init__(self):
        for name in ("width", "height"):
            as_int(f"Camera.{name}", getattr(self, name), lo=2, hi=MAX_SIDE)
        pano = as_bool("Camera.panoramic", self.panoramic)
        for name, used in (("fov_deg", not pano), ("vfov_deg", pano)):
            bounds = dict(lo=0, hi=180, lo_open=True, hi_open=True) if used else {}
            as_real(f"Camera.{name}", getattr(self, name), **bounds)

    @property
    def K(self) -> np.ndarray:
        if self.panoramic:
            raise ValueError("a panoramic camera has no pinhole matrix K")
        return camera_matrix(self.width, self.height, self.fov_deg)

    def column_angles(self) -> np.ndarray:
        """Azimuth of each column relative to the optical axis, positive to the left."""
        cx = (self.width - 1) / 2
        u = np.arange(self.width)
        if self.panoramic:
            return (cx - u) * 2 * np.pi / self.width
        return np.arctan((cx - u) / self.K[0, 0])

    def _focal_v(self) -> float:
        if self.panoramic:
            return (self.height / 2) / np.tan(np.radians(self.vfov_deg) / 2)
        return float(self.K[1, 1])

    def render(self, world, pose, eye_height: float = 0.3, pan: float = 0.0,
               depth: bool = False):
        """Render the view from ``pose`` (x, y, theta) with the camera panned by ``pan`` rad.

        Returns
        -------
        image : np.uint8 array (height, width, 3), RGB.
        depth : (height, width) distance along the optical axis (if ``depth=True``).

        ``eye_height`` must lie strictly between the floor and the ceiling, ``pan`` be finite.
        A camera on or inside a surface sees that surface in every pixel it spans.

        The rays and the per-column quantities are formed in numpy, the pixels by the
        compiled :func:`repro.sensors.render_kernel.render_pixels`: the same bits as the
        array form :func:`render_numpy`.
        """
        pose, eye_height, pan, depth = _render_args(world, pose, eye_height, pan, depth)
        return _render_compiled(self, world, pose, eye_height, pan, depth)

    @staticmethod
    def _orientation_shade(world, hits, az: np.ndarray) -> np.ndarray:
        """Lambert-like factor (W, M): surfaces facing the viewer look brighter."""
        seg = world.segments()
        e = seg.b - seg.a
        normal = np.column_stack([-e[:, 1], e[:, 0]]) / np.maximum(
            np.linalg.norm(e, axis=1, keepdims=True), 1e-12)
        view = np.column_stack([np.cos(az), np.sin(az)])
        cos_seg = np.abs(view @ normal.T)  # (W, N)
        n_circ = hits.t.shape[1] - hits.n_segments
        shade = np.hstack([0.6 + 0.4 * cos_seg, np.full((len(az), n_circ), 0.9)])
        return shade


def _render_args(world, pose, eye_height, pan, depth):
    """The checked arguments of :meth:`Camera.render`: pose (3,) float64, eye height, pan
    and depth flag (the world is only checked)."""
    _check_world(world)
    pose = as_pose("pose", pose)
    hc = world.ceiling_height
    eye_height = as_real("eye_height", eye_height, lo=0, hi=hc, lo_open=True,
                         hi_open=True)
    pan = as_real("pan", pan)
    depth = as_bool("depth", depth)
    return pose, eye_height, pan, depth


def render_numpy(camera: Camera, world, pose, eye_height: float = 0.3, pan: float = 0.0,
                 depth: bool = False):
    """:meth:`Camera.render` with (H, W, K) arrays: the vectorised z-buffer over each
    column's candidate surfaces (:func:`_candidates`), the planes, textures, shading and
    lights as whole-image array expressions. The reference the compiled path must equal,
    bit for bit (``tests/sensors/test_render_kernel.py``), and its fallback."""
    pose, eye_height, pan, depth = _render_args(world, pose, eye_height, pan, depth)
    return _render_numpy(camera, world, pose, eye_height, pan, depth)


def _columns(camera: Camera, world, pose, eye_height: float, pan: float) -> tuple:
    """What both forms of the renderer compute per column: the image size W, H, each column's
    azimuth and its cosine and sine, the hits of its ray (:func:`intersect_all`), the cosine of
    its angle to the optical axis (1 for the panorama), the vertical focal length and centre
    row, and each surface's depth along the optical axis D and rows covered lo .. hi (W, M)."""
    W, H = int(camera.width), int(camera.height)
    alpha = camera.column_angles()
    heading = pose[2] + pan
    az = heading + alpha
    cos_az, sin_az = np.cos(az), np.sin(az)
    hits = intersect_all(world, pose[:2], np.column_stack([cos_az, sin_az]))
    cosa = np.ones(W) if camera.panoramic else np.cos(alpha)
    f = camera._focal_v()
    cy = (H - 1) / 2
    D = hits.t * cosa[:, None]  # (W, M) depth used for the vertical projection
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = (cy - f * (hits.height - eye_height) / D) - 0.5  # rows covered: lo .. hi
        hi = (cy - f * (hits.bottom - eye_height) / D) + 0.5
    return W, H, az, cos_az, sin_az, hits, cosa, f, cy, D, lo, hi


def _render_numpy(camera: Camera, world, pose, eye_height: float, pan: float, depth: bool):
    """:func:`render_numpy` on checked arguments."""
    hc = world.ceiling_height
    W, H, az, _, _, hits, cosa, f, cy, D, lo, hi = _columns(camera, world, pose, eye_height,
                                                             pan)
    # per column only the surfaces that can be nearest in one of its pixels (in index
    # order, then the others as padding, which are never the nearest)
    order = _candidates(D, lo, hi)  # (W, K)
    Dk = np.take_along_axis(D, order, axis=1)
    rows = np.arange(H, dtype=float)[:, None, None]
    covered = ((rows >= np.take_along_axis(lo, order, axis=1)[None])
               & (rows <= np.take_along_axis(hi, order, axis=1)[None]))
    zb = np.where(covered, Dk[None, :, :], np.inf)  # (H, W, K)
    if zb.shape[2]:
        k = np.argmin(zb, axis=2)
        d_surf = np.take_along_axis(zb, k[..., None], axis=2)[..., 0]
        idx = order[np.arange(W)[None, :], k]  # (H, W) surface index
    else:
        idx = np.zeros((H, W), int)
        d_surf = np.full((H, W), np.inf)
    # ceiling above the horizon, floor below
    vv = np.arange(H, dtype=float)[:, None] - cy
    with np.errstate(divide="ignore"):
        d_plane = np.where(vv < 0, (hc - eye_height) * f / -vv, eye_height * f / vv)
    d_plane = np.broadcast_to(np.where(np.isfinite(d_plane), d_plane, 1e9), (H, W))
    use_surface = d_surf < d_plane
    d_pix = np.where(use_surface, d_surf, d_plane)
    z_pix = eye_height + (cy - np.arange(H, dtype=float))[:, None] * d_pix / f

    surf = None
    if zb.shape[2]:
        s_pix = hits.s[np.arange(W)[None, :], idx]
        base = hits.color.astype(float)[idx]
        tex = _texture(hits.texture, idx, s_pix, z_pix)
        normal_shade = camera._orientation_shade(world, hits, az)[np.arange(W)[None, :], idx]
        shade = tex * normal_shade / (1.0 + 0.06 * d_pix)
        surf = base * shade[..., None]
    # planes: ceiling with lights, floor with tiles
    t_ray = d_plane / cosa[None, :]
    px = pose[0] + t_ray * np.cos(az)[None, :]
    py = pose[1] + t_ray * np.sin(az)[None, :]
    ceiling = np.broadcast_to(vv < 0, (H, W))
    plane = np.where((vv < 0)[..., None], world.ceiling_color.astype(float),
                     world.floor_color.astype(float))  # (H, 1, 3): one colour per row
    tiles = (np.floor(px / 0.5) + np.floor(py / 0.5)) % 2
    plane_shade = np.where(ceiling, 1.0, 0.85 + 0.15 * tiles) / (1.0 + 0.04 * d_plane)
    plane = plane * plane_shade[..., None]
    if len(world.lights):
        shown = ceiling & ~use_surface  # the ceiling pixels no surface hides
        lit = np.zeros((H, W), bool)
        dl = np.min((px[shown][:, None] - world.lights[:, 0]) ** 2
                    + (py[shown][:, None] - world.lights[:, 1]) ** 2, axis=-1,
                    initial=np.inf)
        lit[shown] = dl <= world.light_radius ** 2
        plane = np.where(lit[..., None], LIGHT_COLOR, plane)
    # no surface is nearer than a plane where there is none (d_surf = inf)
    img = plane if surf is None else np.where(use_surface[..., None], surf, plane)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if depth:
        return out, d_pix
    return out


@functools.lru_cache(maxsize=64)
def _texture_numbers(names: tuple[str, ...]) -> np.ndarray:
    """Each surface's texture as its number in TEXTURES (-1: plain), as :func:`_texture`
    numbers them (kept for the last few surface lists: a world's change only with its
    surfaces; the kernel only reads them)."""
    return np.array([TEXTURES.index(n) if n in TEXTURES else -1 for n in names], dtype=np.int64)


def _render_compiled(camera: Camera, world, pose, eye_height: float, pan: float, depth: bool):
    """:meth:`Camera.render` on checked arguments: the rays and the per-column quantities as
    in :func:`_render_numpy` (the same numpy expressions), the pixels by
    :func:`repro.sensors.render_kernel.render_pixels`; an image with a pixel whose conversion
    numpy leaves to the platform (see there) is rendered by :func:`_render_numpy`."""
    hc = world.ceiling_height
    W, H, az, cos_az, sin_az, hits, cosa, f, cy, D, lo, hi = _columns(camera, world, pose,
                                                                       eye_height, pan)
    # ceiling above the horizon, floor below: one depth per row
    vv = np.arange(H, dtype=float) - cy
    with np.errstate(divide="ignore"):
        d_plane = np.where(vv < 0, (hc - eye_height) * f / -vv, eye_height * f / vv)
    d_plane = np.where(np.isfinite(d_plane), d_plane, 1e9)
    M = D.shape[1]
    shade = camera._orientation_shade(world, hits, az) if M else np.zeros((W, 0))
    tex = _texture_numbers(tuple(hits.texture))
    lights = world.lights
    light_r2 = float(world.light_radius ** 2) if len(lights) else 0.0
    img, d_pix, status = render_pixels(
        np.ascontiguousarray(D), np.ascontiguousarray(lo), np.ascontiguousarray(hi),
        np.ascontiguousarray(hits.s, dtype=float), np.ascontiguousarray(shade, dtype=float),
        np.ascontiguousarray(hits.color, dtype=float).reshape(M, 3), tex, d_plane, cosa,
        cos_az, sin_az, float(pose[0]), float(pose[1]), float(eye_height), float(f),
        float(cy), world.ceiling_color.astype(float), world.floor_color.astype(float),
        np.ascontiguousarray(lights, dtype=float).reshape(-1, 2), light_r2, LIGHT_COLOR)
    if status != OK:
        return _render_numpy(camera, world, pose, eye_height, pan, depth)
    if depth:
        return img, d_pix
    return img
