"""A literal per-pixel renderer: the readable reference for :class:`repro.sensors.Camera`.

For every pixel it intersects the column's ray with every surface in plain Python, keeps the
nearest surface whose vertical span covers the pixel, compares it with the ceiling or floor
plane, and shades it with the same rules as the vectorised renderer. It is slow (seconds for
a 64 x 48 image) and exists for tests and as the benchmark baseline.
"""

from __future__ import annotations

import math

import numpy as np

from repro.sensors.camera import LIGHT_COLOR, Camera, _texture
from repro.sensors.raycast import EPS


def _ray_hits(o, d, world):
    """All (t, s, bottom, height, color, texture, shade_cos, is_circle) along one ray.

    Surfaces the origin lies on (within ``EPS``) are hit at t = 0, as in
    :func:`repro.sensors.raycast.intersect_all`; from inside a circle, its exit point; a ray
    passing within ``EPS`` beyond a segment's end meets it there unless it meets another
    surface at that distance.
    """
    hits, ends = [], []
    seg = world.segments()
    for i in range(len(seg)):
        ax, ay = seg.a[i]
        ex, ey = seg.b[i] - seg.a[i]
        length = math.hypot(ex, ey)
        nx, ny = (-ey / length, ex / length) if length > 0 else (0.0, 0.0)
        shade = abs(d[0] * nx + d[1] * ny)
        aox, aoy = ax - o[0], ay - o[1]
        # the origin on the segment: nearest point at offset w (0..1)
        w = min(max((-aox * ex - aoy * ey) / (length * length), 0.0), 1.0) if length else 0.0
        if math.hypot(aox + w * ex, aoy + w * ey) <= EPS:
            hits.append((0.0, w * length, seg.bottom[i], seg.height[i], seg.color[i],
                         seg.texture[i], shade, False))
            continue
        denom = d[0] * ey - d[1] * ex
        if abs(denom) <= EPS:
            continue
        t = (aox * ey - aoy * ex) / denom
        u = (aox * d[1] - aoy * d[0]) / denom
        if t > 0 and 0 <= u <= 1:
            hits.append((t, u * length, seg.bottom[i], seg.height[i], seg.color[i],
                         seg.texture[i], shade, False))
        elif t > 0 and -EPS / length <= u <= 1 + EPS / length:
            ends.append((t, (1.0 if u > 1 else 0.0) * length, seg.bottom[i], seg.height[i],
                         seg.color[i], seg.texture[i], shade, False))
    cir = world.circles()
    for k in range(len(cir)):
        cx, cy = cir.center[k]
        r = cir.radius[k]
        ocx, ocy = o[0] - cx, o[1] - cy
        if abs(math.hypot(ocx, ocy) - r) <= EPS:  # touching: the surface is right here
            s = (math.atan2(ocy, ocx) + math.pi) * r
            hits.append((0.0, s, cir.bottom[k], cir.height[k], cir.color[k], "plain", None, True))
            continue
        b = ocx * d[0] + ocy * d[1]
        disc = b * b - (ocx * ocx + ocy * ocy - r * r)
        if disc < 0:
            continue
        t0, t1 = -b - math.sqrt(disc), -b + math.sqrt(disc)
        if t1 <= 0:
            continue
        t = t0 if t0 > 0 else t1  # from inside: where the ray leaves the circle
        hx, hy = o[0] + t * d[0] - cx, o[1] + t * d[1] - cy
        s = (math.atan2(hy, hx) + math.pi) * r
        hits.append((t, s, cir.bottom[k], cir.height[k], cir.color[k], "plain", None, True))
    return hits + [h for h in ends if not any(abs(h[0] - g[0]) <= EPS for g in hits)]


def render_reference(camera: Camera, world, pose, eye_height: float = 0.3,
                     pan: float = 0.0) -> np.ndarray:
    """Render like ``camera.render(world, pose, eye_height, pan)``, one pixel at a time."""
    W, H = int(camera.width), int(camera.height)
    alpha = camera.column_angles()
    f = camera._focal_v()
    cy = (H - 1) / 2
    hc = world.ceiling_height
    img = np.zeros((H, W, 3), np.uint8)
    for u in range(W):
        az = pose[2] + pan + alpha[u]
        d = (math.cos(az), math.sin(az))
        cosa = 1.0 if camera.panoramic else math.cos(alpha[u])
        hits = _ray_hits(pose[:2], d, world)
        for v in range(H):
            best = None
            for h in hits:
                D = h[0] * cosa
                if D == 0:  # the eye on the surface: it fills the rows of its height span
                    covered = h[2] < eye_height < h[3]
                else:
                    top = cy - f * (h[3] - eye_height) / D
                    bottom = cy - f * (h[2] - eye_height) / D
                    covered = top - 0.5 <= v <= bottom + 0.5
                if covered and (best is None or D < best[0]):
                    best = (D, h)
            vv = v - cy
            if vv < 0:
                d_plane = (hc - eye_height) * f / -vv
            elif vv > 0:
                d_plane = eye_height * f / vv
            else:
                d_plane = 1e9
            if best is not None and best[0] < d_plane:
                D, h = best
                z = eye_height + (cy - v) * D / f
                tex = _texture([h[5]], np.zeros(1, int), np.array([h[1]]), np.array([z]))[0]
                orient = 0.9 if h[7] else 0.6 + 0.4 * h[6]
                color = h[4].astype(float) * (tex * orient / (1.0 + 0.06 * D))
            else:
                t = d_plane / cosa
                px, py = pose[0] + t * d[0], pose[1] + t * d[1]
                if vv < 0:
                    lit = any((px - lx) ** 2 + (py - ly) ** 2 <= world.light_radius ** 2
                              for lx, ly in world.lights)
                    color = (LIGHT_COLOR if lit else
                             world.ceiling_color.astype(float) / (1.0 + 0.04 * d_plane))
                else:
                    tile = (math.floor(px / 0.5) + math.floor(py / 0.5)) % 2
                    color = world.floor_color.astype(float) * (
                        (0.85 + 0.15 * tile) / (1.0 + 0.04 * d_plane))
            img[v, u] = np.clip(np.rint(color), 0, 255).astype(np.uint8)
    return img
