"""Ray casting against a world's geometry.

:func:`intersect_all` intersects every ray with every surface at once (numpy broadcasting),
which the laser, the camera and the visibility test share. :func:`cast_rays_pymunk` is the
plain per-ray ``Space.segment_query_first`` loop, kept as the obviously-correct reference for
tests and as the benchmark baseline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

EPS = 1e-9


@dataclass(frozen=True)
class Hits:
    """Distances of every ray to every surface.

    t : (R, N + K) distance along each (unit) ray, ``inf`` where the ray misses; the first N
        columns are the world's segments, the next K its circles.
    s : (R, N + K) position of the hit along the surface in metres (segment length from ``a``,
        or arc length on a circle), for textures.
    bottom, height : (N + K,) vertical extent of each surface.
    color : (N + K, 3) uint8 colour of each surface.
    texture : list of N + K texture names.
    kind, name : lists of N + K labels.
    n_segments : N.
    """

    t: np.ndarray
    s: np.ndarray
    bottom: np.ndarray
    height: np.ndarray
    color: np.ndarray
    texture: list[str]
    kind: list[str]
    name: list[str]
    n_segments: int


def _ray_segments(o: np.ndarray, d: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance t (R, N) along rays o + t d to segments a-b, and the hit offset s (R, N)."""
    e = b - a  # (N, 2)
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # cross(d, e)
    ao = a[None, :, :] - o[:, None, :]  # (R, N, 2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (ao[..., 0] * e[None, :, 1] - ao[..., 1] * e[None, :, 0]) / denom
        u = (ao[..., 0] * d[:, None, 1] - ao[..., 1] * d[:, None, 0]) / denom
    ok = (np.abs(denom) > EPS) & (u >= 0) & (u <= 1) & (t > EPS)
    length = np.linalg.norm(e, axis=1)
    return np.where(ok, t, np.inf), np.where(ok, u, 0.0) * length[None, :]


def _ray_circles(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: np.ndarray):
    """Distance t (R, K) along rays to circles (first entry point), and arc position s."""
    oc = o[:, None, :] - c[None, :, :]  # (R, K, 2)
    bq = np.einsum("rkj,rj->rk", oc, d)
    cq = np.einsum("rkj,rkj->rk", oc, oc) - r[None, :] ** 2
    disc = bq * bq - cq
    with np.errstate(invalid="ignore"):
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    t0, t1 = -bq - sq, -bq + sq
    t = np.where(t0 > EPS, t0, np.where(t1 > EPS, t1, np.nan))  # origin inside: exit point
    t = np.where(np.isfinite(t), t, np.inf)
    hit = o[:, None, :] + np.where(np.isfinite(t), t, 0.0)[..., None] * d[:, None, :]
    ang = np.arctan2(hit[..., 1] - c[None, :, 1], hit[..., 0] - c[None, :, 0])
    return t, np.where(np.isfinite(t), (ang + np.pi) * r[None, :], 0.0)


def intersect_all(world, origins, directions, *, include_circles: bool = True) -> Hits:
    """Intersect rays with every surface of ``world`` (segments, then circles).

    Parameters
    ----------
    world : :class:`repro.world.World`
    origins : (R, 2) or (2,) ray origins.
    directions : (R, 2) directions (normalised here).
    include_circles : False ignores people and round objects.
    """
    d = np.atleast_2d(np.asarray(directions, float))
    o = np.broadcast_to(np.asarray(origins, float), d.shape)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    seg = world.segments()
    t_s, s_s = _ray_segments(o, d, seg.a, seg.b)
    parts_t, parts_s = [t_s], [s_s]
    bottom, height, color = [seg.bottom], [seg.height], [seg.color]
    texture, kind, name = list(seg.texture), list(seg.kind), list(seg.name)
    if include_circles:
        cir = world.circles()
        if len(cir):
            t_c, s_c = _ray_circles(o, d, cir.center, cir.radius)
            parts_t.append(t_c)
            parts_s.append(s_c)
            bottom.append(cir.bottom)
            height.append(cir.height)
            color.append(cir.color)
            texture += ["plain"] * len(cir)
            kind += cir.kind
            name += cir.name
    return Hits(np.hstack(parts_t), np.hstack(parts_s), np.concatenate(bottom),
                np.concatenate(height), np.vstack(color), texture, kind, name, len(seg))


def cast_rays(world, origins, directions, max_range: float, *, z: float | None = None,
              include_circles: bool = True, ignore_kinds: tuple[str, ...] = ("poster",)):
    """First hit along each ray.

    Parameters
    ----------
    world : the world.
    origins, directions : (R, 2) each (origins may be a single (2,) point).
    max_range : rays that hit nothing nearer return ``max_range``.
    z : if given, only surfaces whose vertical span contains this height are hit (a laser
        mounted at height z passes over low objects).
    include_circles : include people and round objects.
    ignore_kinds : surface kinds that never stop a ray (posters lie flat on walls).

    Returns
    -------
    dist : (R,) distance to the first hit, or ``max_range``.
    hit : (R,) index of the surface hit (segments first, then circles), -1 for none.
    """
    if not np.isfinite(max_range) or max_range <= 0:
        raise ValueError(f"max_range must be a positive finite number, got {max_range!r}")
    h = intersect_all(world, origins, directions, include_circles=include_circles)
    t = h.t.copy()
    mask = np.array([k in ignore_kinds for k in h.kind], bool)
    if z is not None:
        mask |= (h.bottom > z) | (h.height < z)
    t[:, mask] = np.inf
    if t.shape[1] == 0:
        return np.full(len(t), float(max_range)), np.full(len(t), -1)
    idx = np.argmin(t, axis=1)
    dist = t[np.arange(len(t)), idx]
    miss = dist > max_range
    return np.where(miss, float(max_range), dist), np.where(miss, -1, idx)


def cast_rays_pymunk(world, origins, directions, max_range: float) -> np.ndarray:
    """Reference: one ``Space.segment_query_first`` per ray (physical shapes only).

    Posters and door frames have no pymunk shape, so this sees walls, closed doors, objects
    and people: the same geometry as ``cast_rays(..., ignore_kinds=("poster", "door_frame"))``.
    """
    d = np.atleast_2d(np.asarray(directions, float))
    o = np.broadcast_to(np.asarray(origins, float), d.shape)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    out = np.full(len(d), float(max_range))
    flt = pymunk.ShapeFilter()
    for i in range(len(d)):
        start = (float(o[i, 0]), float(o[i, 1]))
        end = (float(o[i, 0] + d[i, 0] * max_range), float(o[i, 1] + d[i, 1] * max_range))
        q = world.space.segment_query_first(start, end, 0.0, flt)
        if q is not None:
            out[i] = q.alpha * max_range
    return out
