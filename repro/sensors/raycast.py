"""Ray casting against a world's geometry.

:func:`intersect_all` intersects every ray with every surface at once (numpy broadcasting),
which the laser, the camera and the visibility test share. :func:`cast_rays_pymunk` is the
plain per-ray ``Space.segment_query_first`` loop, kept as the obviously-correct reference for
tests and as the benchmark baseline.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pymunk

from repro.checks import MAX_COORD, as_array, as_bool, as_real
from repro.sensors.first_hit import first_hits, segment_constants

#: metres: an origin this close to a surface is on it, and a segment's ends are this long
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


def _ray_segments(o: np.ndarray, d: np.ndarray, a: np.ndarray, b: np.ndarray,
                  o_rows: np.ndarray):
    """Distance t (R, N) along rays o + t d to segments a-b, the hit offset s (R, N), and the
    hits (t, s) within ``EPS`` beyond a segment's ends (inf / 0 elsewhere).

    The end hits let a ray aimed at the corner two walls share meet one of them despite
    rounding (see :func:`_join_ends`). An origin within ``EPS`` of a segment (on it, at its
    end, or 1e-12 m beside it) is on that surface: every ray from it reads 0 there.
    ``o_rows`` are the distinct origins: (1, 2) when every ray starts at one point, else ``o``.
    """
    e = b - a  # (N, 2)
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # cross(d, e)
    # a - o once per distinct origin ((1, N, 2) for one origin), broadcast over the rays
    ao = a[None, :, :] - o_rows[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (ao[..., 0] * e[None, :, 1] - ao[..., 1] * e[None, :, 0]) / denom
        u = (ao[..., 0] * d[:, None, 1] - ao[..., 1] * d[:, None, 0]) / denom
    length = np.linalg.norm(e, axis=1)
    slack = EPS / np.where(length > 0, length, np.inf)
    ahead = (np.abs(denom) > EPS) & (t > 0)
    ok = ahead & (u >= 0) & (u <= 1)
    t_hit = np.where(ok, t, np.inf)
    s_hit = np.where(ok, u, 0.0) * length[None, :]
    end = ahead & ~ok & (u >= -slack) & (u <= 1 + slack)
    on, u_on = _on_segments(o_rows, a, e, length)
    if on.any():
        t_hit = np.where(on, 0.0, t_hit)
        s_hit = np.where(on, u_on * length[None, :], s_hit)
        end &= ~on
    t_end = np.where(end, t, np.inf)
    s_end = np.where(end & (u > 1), 1.0, 0.0) * length[None, :]
    return t_hit, s_hit, t_end, s_end


def _join_ends(t: np.ndarray, s: np.ndarray, t_end: np.ndarray, s_end: np.ndarray):
    """Add the segment-end hits to ``t``, ``s`` (R, N + K) where they close a gap.

    A ray through the point where two walls meet may, by rounding, pass just beyond the end
    of each; it then meets them at their ends. Where it does meet another surface at that
    distance (a door frame continuing the wall), that surface is what it sees and the end
    hit is dropped, so that only gaps change.
    """
    rows = np.flatnonzero(np.isfinite(t_end).any(axis=1))
    if rows.size == 0:
        return t, s
    te = t_end[rows]  # (k, N)
    with np.errstate(invalid="ignore"):  # inf - inf: no hit on either
        near = (np.abs(t[rows][:, None, :] - te[:, :, None]) <= EPS).any(axis=2)
    use = np.isfinite(te) & ~near
    if not use.any():
        return t, s
    t, s = t.copy(), s.copy()
    n = te.shape[1]
    t[rows, :n] = np.where(use, te, t[rows, :n])
    s[rows, :n] = np.where(use, s_end[rows], s[rows, :n])
    return t, s


def _on_segments(o: np.ndarray, a: np.ndarray, e: np.ndarray, length: np.ndarray):
    """(R, N): origin r within ``EPS`` of segment n, and the offset (0..1) nearest to it."""
    ao = o[:, None, :] - a[None, :, :]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        u = np.einsum("rnj,nj->rn", ao, e) / (length * length)[None, :]
        u = np.clip(np.where(np.isfinite(u), u, 0.0), 0.0, 1.0)
        gap = ao - u[..., None] * e[None, :, :]
        dist = np.hypot(gap[..., 0], gap[..., 1])
    return dist <= EPS, u


def _ray_circles(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: np.ndarray,
                 o_rows: np.ndarray, need_s: bool = True):
    """Distance t (R, K) along rays to circles (entry point), and arc position s.

    An origin within ``EPS`` of a circle (touching a person) is on that surface: every ray
    from it reads 0 there, as pymunk's segment query does. From further inside, a ray meets
    the circle where it leaves it (people are shells; pymunk would read 0): notebook 01 lets
    people walk through the robot, and its results depend on what the sensors see there.

    With one origin (``o_rows`` one row) o - c is formed once per circle, not once per ray;
    the arc position is computed for the hits only, and not at all with ``need_s=False``
    (``s`` is then zero): the same floating-point operations per element as the broadcast
    form, so the same bits (tests/sensors/test_raycast_circles.py).
    """
    # (1, K, 2) for one origin, (R, K, 2) for one origin per ray: broadcast over the rays
    oc_rows = o_rows[:, None, :] - c[None, :, :]
    with np.errstate(invalid="ignore", over="ignore"):  # far origins (1e300 m): no hit
        bq = d[:, None, 0] * oc_rows[..., 0] + d[:, None, 1] * oc_rows[..., 1]
        cq = oc_rows[..., 0] * oc_rows[..., 0] + oc_rows[..., 1] * oc_rows[..., 1] - r[None, :] ** 2
        disc = bq * bq - cq
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    t0, t1 = -bq - sq, -bq + sq
    t = np.where(t0 > 0, t0, np.where(t1 > 0, t1, np.inf))  # entry point; from inside: exit
    t[~np.isfinite(t)] = np.inf
    s = np.zeros(t.shape)
    if need_s:
        ri, ki = np.nonzero(np.isfinite(t))
        tk = t[ri, ki]
        ang = np.arctan2(o[ri, 1] + tk * d[ri, 1] - c[ki, 1], o[ri, 0] + tk * d[ri, 0] - c[ki, 0])
        s[ri, ki] = (ang + np.pi) * r[ki]
    on = np.abs(np.hypot(oc_rows[..., 0], oc_rows[..., 1]) - r[None, :]) <= EPS
    if on.any():
        on = np.broadcast_to(on, t.shape)
        t = np.where(on, 0.0, t)
        if need_s:
            ang_o = np.arctan2(oc_rows[..., 1], oc_rows[..., 0])
            s = np.where(on, (ang_o + np.pi) * r[None, :], s)
    return t, s


def _rays(origins, directions):
    """Checked ray origins (R, 2), unit directions (R, 2) and the distinct origins."""
    d = as_array("directions", directions)
    if d.ndim == 1:
        d = d[None, :]
    if d.ndim != 2 or d.shape[1] != 2:
        raise ValueError(f"directions must have shape (R, 2) or (2,), got {np.shape(directions)}")
    o = as_array("origins", origins)
    if o.size and np.abs(o).max() > MAX_COORD:
        raise ValueError(f"origins must lie within {MAX_COORD:g} m of the origin, got a "
                         f"coordinate of {float(np.abs(o).max()):g}")
    if o.shape in ((2,), (1, 2)):
        o_rows = o.reshape(1, 2)
    elif o.shape == d.shape:
        o_rows = o
    else:
        raise ValueError(f"origins must have shape (2,) or {d.shape} (one per direction), "
                         f"got {o.shape}")
    o = np.broadcast_to(o, d.shape)
    zero = ~np.any(d != 0, axis=1)
    if zero.any():
        raise ValueError(f"directions: ray {int(np.flatnonzero(zero)[0])} has direction (0, 0)")
    with np.errstate(over="ignore", under="ignore"):
        n = np.linalg.norm(d, axis=1, keepdims=True)
    # |d|^2 overflows, or underflows to a subnormal that has lost digits: scale first
    bad = ~np.isfinite(n[:, 0]) | (n[:, 0] < 1e-150) | (n[:, 0] > 1e150)
    if bad.any():
        big = np.max(np.abs(d[bad]), axis=1, keepdims=True)
        n = n.copy()
        d = d.copy()
        d[bad] = d[bad] / big
        n[bad] = np.linalg.norm(d[bad], axis=1, keepdims=True)
    return o, d / n, o_rows


def intersect_all(world, origins, directions, *, include_circles: bool = True) -> Hits:
    """Intersect rays with every surface of ``world`` (segments, then circles).

    Parameters
    ----------
    world : :class:`repro.world.World`
    origins : (2,) one origin for every ray, or (R, 2); finite, within 1e9 m of (0, 0).
    directions : (R, 2) or (2,) finite, non-zero directions (normalised here).
    include_circles : False ignores people and round objects.

    A ray starting on a surface (within ``EPS`` of a wall or a circle) meets it at t = 0, in
    every direction; from strictly inside a circle it meets the circle where it leaves it. A
    ray through the point two walls share meets them there (see :func:`_join_ends`).
    """
    h, t_end, s_end = _intersect(world, origins, directions, include_circles, True)
    t, s = _join_ends(h.t, h.s, t_end, s_end)
    return replace(h, t=t, s=s)


def _intersect(world, origins, directions, include_circles, need_s: bool):
    """:func:`intersect_all` before the segment-end hits are joined in, and those hits
    (without the circles' arc positions if not ``need_s``: they are zero then)."""
    _check_world(world)
    o, d, o_rows = _rays(origins, directions)
    include_circles = as_bool("include_circles", include_circles)
    seg = world.segments()
    t_s, s_s, t_end, s_end = _ray_segments(o, d, seg.a, seg.b, o_rows)
    parts_t, parts_s = [t_s], [s_s]
    bottom, height, color = [seg.bottom], [seg.height], [seg.color]
    texture, kind, name = list(seg.texture), list(seg.kind), list(seg.name)
    if include_circles:
        cir = world.circles()
        if len(cir):
            t_c, s_c = _ray_circles(o, d, cir.center, cir.radius, o_rows, need_s)
            parts_t.append(t_c)
            parts_s.append(s_c)
            bottom.append(cir.bottom)
            height.append(cir.height)
            color.append(cir.color)
            texture += ["plain"] * len(cir)
            kind += cir.kind
            name += cir.name
    hits = Hits(np.hstack(parts_t), np.hstack(parts_s), np.concatenate(bottom),
                np.concatenate(height), np.vstack(color), texture, kind, name, len(seg))
    return hits, t_end, s_end


def _check_world(world) -> None:
    if not (callable(getattr(world, "segments", None)) and callable(getattr(world, "circles",
                                                                            None))):
        raise TypeError(f"world must be a repro.world.World, got {type(world).__name__}")


def cast_rays(world, origins, directions, max_range: float, *, z: float | None = None,
              include_circles: bool = True, ignore_kinds: tuple[str, ...] = ("poster",)):
    """First hit along each ray.

    Parameters
    ----------
    world : the world.
    origins, directions : (R, 2) each (origins may be a single (2,) point); directions finite
        and non-zero.
    max_range : rays that hit nothing nearer return ``max_range`` (positive, finite).
    z : if given, only surfaces whose vertical span contains this height are hit (a laser
        mounted at height z passes over low objects).
    include_circles : include people and round objects.
    ignore_kinds : surface kinds that never stop a ray (posters lie flat on walls).

    Returns
    -------
    dist : (R,) distance to the first hit, or ``max_range``; 0 for a ray starting on a
        surface (within ``EPS`` of a wall or a circle), whatever its direction, as pymunk reads
        it; from strictly inside a circle, the distance to where the ray leaves it.
    hit : (R,) index of the surface hit (segments first, then circles), -1 for none.

    The loop over the rays is compiled (:func:`repro.sensors.first_hit.first_hits`); it gives
    the same bits as the array form :func:`cast_rays_numpy`.
    """
    max_range, z, ignore_kinds = _cast_args(max_range, z, ignore_kinds)
    _check_world(world)
    _, d, o_rows = _rays(origins, directions)
    include_circles = as_bool("include_circles", include_circles)
    return _first_hit(world, o_rows, d, max_range, z, include_circles, ignore_kinds)


def cast_beams(world, position: np.ndarray, directions: np.ndarray, max_range: float,
               z: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`cast_rays` for a range sensor that has checked its arguments once: ``position``
    a finite (2,) point within ``MAX_COORD`` (a checked pose's first two entries),
    ``directions`` (R, 2) rows ``(cos a, sin a)`` of finite angles, ``max_range`` and ``z``
    the sensor's checked floats; people and round objects included, posters ignored.

    The directions are normalised as :func:`cast_rays` does (``(cos a, sin a)`` is a unit
    vector only to rounding), so the result has the same bits; the checks of the public
    function but the world's are what this skips (about 60 us of a 361-beam scan's 130 us)."""
    _check_world(world)
    with np.errstate(over="ignore", under="ignore"):
        n = np.linalg.norm(directions, axis=1, keepdims=True)
    return _first_hit(world, position.reshape(1, 2), directions / n, max_range, z, True,
                      _POSTERS)


_POSTERS = ("poster",)


def _first_hit(world, o_rows, d, max_range, z, include_circles, ignore_kinds):
    """The first hit of each ray from checked origins ``o_rows`` ((1, 2) or (R, 2)) along unit
    directions ``d`` (R, 2) (the compiled loop, then ``max_range`` for the misses)."""
    seg = world.segments()
    a, e, length, slack, seg_off = _segment_terms(seg, z, ignore_kinds)
    if include_circles:
        cir = world.circles()
        c = np.ascontiguousarray(cir.center, dtype=float).reshape(-1, 2)
        rad = np.ascontiguousarray(cir.radius, dtype=float)
        cir_off = _off(cir.kind, cir.bottom, cir.height, z, ignore_kinds)
    else:
        c, rad, cir_off = _NO_CIRCLES
    t, idx = first_hits(np.ascontiguousarray(o_rows, dtype=float), np.ascontiguousarray(d),
                        a, e, length, slack, seg_off, c, rad, cir_off, EPS)
    if len(seg.a) + len(rad) == 0:
        return np.full(len(t), float(max_range)), np.full(len(t), -1)
    miss = t > max_range
    return np.where(miss, float(max_range), t), np.where(miss, -1, idx)


_NO_CIRCLES = (np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=bool))


def _cast_args(max_range, z, ignore_kinds):
    max_range = as_real("max_range", max_range, lo=0, lo_open=True)
    if z is not None:
        z = as_real("z", z)
    if isinstance(ignore_kinds, str) or not all(isinstance(k, str) for k in ignore_kinds):
        raise TypeError(f"ignore_kinds must be a tuple of surface kinds (strings), "
                        f"got {ignore_kinds!r}")
    return max_range, z, tuple(ignore_kinds)


def _off(kinds, bottom, height, z, ignore_kinds) -> np.ndarray:
    """Surfaces a ray passes through: an ignored kind, or not spanning the height ``z``."""
    off = np.array([k in ignore_kinds for k in kinds], bool)
    if z is not None:
        off |= (np.asarray(bottom) > z) | (np.asarray(height) < z)
    return off


def _segment_terms(seg, z, ignore_kinds):
    """Starts, edge vectors, lengths, end slack and the ignored segments of a segment set,
    kept on the set for each (z, ignore_kinds): a world builds a new set when a door opens or
    closes or an object moves, and no set is changed in place."""
    store = getattr(seg, "__dict__", None)
    cache = store.setdefault("_cast_terms", {}) if store is not None else {}
    key = (z, ignore_kinds)
    terms = cache.get(key)
    if terms is None:
        a = np.ascontiguousarray(seg.a, dtype=float).reshape(-1, 2)
        e, length, slack = segment_constants(a, np.asarray(seg.b, float).reshape(-1, 2), EPS)
        terms = (a, e, length, slack, _off(seg.kind, seg.bottom, seg.height, z, ignore_kinds))
        cache[key] = terms
    return terms


def cast_rays_numpy(world, origins, directions, max_range: float, *, z: float | None = None,
                    include_circles: bool = True, ignore_kinds: tuple[str, ...] = ("poster",)):
    """:func:`cast_rays` with (R, N + K) arrays (:func:`intersect_all`'s distances, the
    ignored surfaces removed, the segment-end hits joined, ``argmin``): the form the compiled
    loop must equal, bit for bit."""
    max_range, z, ignore_kinds = _cast_args(max_range, z, ignore_kinds)
    h, t_end, s_end = _intersect(world, origins, directions, include_circles, False)
    t = h.t.copy()
    mask = np.array([k in ignore_kinds for k in h.kind], bool)
    if z is not None:
        mask |= (h.bottom > z) | (h.height < z)
    t[:, mask] = np.inf
    t_end = np.where(mask[None, :h.n_segments], np.inf, t_end)  # ignored walls have no ends
    t, _ = _join_ends(t, h.s, t_end, s_end)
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
    pymunk reads 0 for a ray starting on a segment or inside a circle.
    """
    _check_world(world)
    max_range = as_real("max_range", max_range, lo=0, lo_open=True)
    o, d, _ = _rays(origins, directions)
    out = np.full(len(d), float(max_range))
    flt = pymunk.ShapeFilter()
    for i in range(len(d)):
        start = (float(o[i, 0]), float(o[i, 1]))
        end = (float(o[i, 0] + d[i, 0] * max_range), float(o[i, 1] + d[i, 1] * max_range))
        q = world.space.segment_query_first(start, end, 0.0, flt)
        if q is not None:
            out[i] = q.alpha * max_range
    return out
