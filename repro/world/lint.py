"""Warnings for world specs that are valid but probably not what their author meant.

:func:`suspicious` reads a validated spec (from :func:`repro.world.spec.validate_spec`) and
returns ``(field, problem)`` pairs; ``python -m repro world check`` prints them as
``file: field: warning: problem`` without failing. The checks:

- no walls at all;
- ``meta.robot_start`` or ``meta.start_pose`` (a pose ``[x, y]`` or ``[x, y, theta]``, the
  conventions of the shipped worlds), a person's start or a walking person's goal outside
  every room: one of :data:`N_RAYS` rays from it leaves the world without meeting a wall or
  a door;
- a person's start or goal inside a box or round object, or a goal that a walking person
  cannot reach: the crowd model steers straight at the current goal
  (:mod:`repro.world.crowd`), so a wall or a closed door on the straight line from the
  previous goal (or the start) stops the person there;
- a poster not hanging on a wall or door (an end farther than :data:`POSTER_GAP` from every one).
"""

from __future__ import annotations

import math

import numpy as np

ROBOT_START_KEYS = ("robot_start", "start_pose")  # the shipped worlds' names in meta
N_RAYS = 16
POSTER_GAP = 0.1  # m
_CHUNK = 2_000_000  # rays x segments per block of the enclosure test


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _segments(spec: dict, closed_doors_only: bool) -> tuple[np.ndarray, np.ndarray, list[str]]:
    rows = [(w["a"], w["b"], f"wall {w['name']!r}") for w in spec["walls"]]
    rows += [(d["a"], d["b"], f"door {d['name']!r}") for d in spec["doors"]
             if not (closed_doors_only and d["open"])]
    a = np.array([r[0] for r in rows], float).reshape(-1, 2)
    b = np.array([r[1] for r in rows], float).reshape(-1, 2)
    return a, b, [r[2] for r in rows]


def escapes(points: np.ndarray, a: np.ndarray, b: np.ndarray, n_rays: int = N_RAYS
            ) -> np.ndarray:
    """(P,) True where some of ``n_rays`` rays from a point meet none of the segments a-b."""
    points = np.asarray(points, float).reshape(-1, 2)
    ang = (np.arange(n_rays) + 0.5) * (2 * math.pi / n_rays) + 0.1234  # avoid axis-aligned gaps
    d = np.column_stack([np.cos(ang), np.sin(ang)])
    out = np.zeros(len(points), bool)
    if len(a) == 0:
        out[:] = True
        return out
    e = b - a
    denom = _cross(d[:, None, :], e[None, :, :])  # (R, N)
    step = max(1, _CHUNK // max(1, n_rays * len(a)))
    for s in range(0, len(points), step):
        p = points[s: s + step]
        ap = a[None, :, :] - p[:, None, :]  # (P, N, 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = _cross(ap[:, None], e[None, None]) / denom[None]  # (P, R, N)
            u = _cross(ap[:, None], d[None, :, None, :]) / denom[None]
        hit = (np.abs(denom)[None] > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        out[s: s + step] = ~hit.any(axis=2).all(axis=1)
    return out


def first_crossing(p, q, a: np.ndarray, b: np.ndarray) -> int:
    """Index of the segment a-b nearest to ``p`` that the straight walk p -> q crosses, or -1."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    if len(a) == 0:
        return -1
    d, e, ap = q - p, b - a, a - p
    denom = _cross(d[None], e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross(ap, e) / denom
        u = _cross(ap, d[None]) / denom
    hit = (np.abs(denom) > 1e-12) & (t > 0) & (t <= 1) & (u >= 0) & (u <= 1)
    if not hit.any():
        return -1
    return int(np.flatnonzero(hit)[np.argmin(t[hit])])


def _inside_object(pt, obj: dict) -> bool:
    c = np.asarray(obj["center"], float)
    if obj["shape"] == "circle":
        return bool(np.hypot(*(np.asarray(pt) - c)) < obj["radius"])
    ca, sa = math.cos(obj["angle"]), math.sin(obj["angle"])
    dx, dy = pt[0] - c[0], pt[1] - c[1]
    lx, ly = ca * dx + sa * dy, -sa * dx + ca * dy
    return abs(lx) < obj["size"][0] / 2 and abs(ly) < obj["size"][1] / 2


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    e = b - a
    t = np.clip(((p - a) * e).sum(1) / np.maximum((e * e).sum(1), 1e-300), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * e - p).T)


def _fmt(p) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def suspicious(spec: dict) -> list[tuple[str, str]]:
    """Warnings ``(field, problem)`` for a validated spec; empty when nothing looks wrong."""
    out: list[tuple[str, str]] = []
    if not spec["walls"]:
        out.append(("walls", "no walls: nothing bounds the world, people and rays leave it"))
    ea, eb, _ = _segments(spec, closed_doors_only=False)  # room boundaries: walls and doors
    ba, bb, blockers = _segments(spec, closed_doors_only=True)  # what stops a walking person

    checks: list[tuple[str, list[float], str]] = []  # field, point, what
    for key in ROBOT_START_KEYS:
        start = spec["meta"].get(key)
        if start is None:
            continue
        if (not isinstance(start, list | tuple) or len(start) not in (2, 3)
                or not all(isinstance(v, int | float) and not isinstance(v, bool)
                           and math.isfinite(v) for v in start)):
            out.append((f"meta.{key}", "not a pose [x, y] or [x, y, theta]"))
        else:
            checks.append((f"meta.{key}", list(start[:2]), "the robot start"))
    for i, p in enumerate(spec["people"]):
        checks.append((f"people[{i}].start", p["start"], "the start"))
        if not p["standing"]:
            checks += [(f"people[{i}].goals[{j}]", g, "the goal") for j, g in enumerate(p["goals"])]
    if checks and len(ea):
        outside = escapes(np.array([c[1] for c in checks]), ea, eb)
        for (field, pt, what), esc in zip(checks, outside, strict=True):
            if esc:
                out.append((field, f"{what} {_fmt(pt)} is outside every room (a ray from it "
                                   "meets no wall or door)"))

    objects = spec["objects"]
    for i, p in enumerate(spec["people"]):
        inside = next((o["name"] for o in objects if _inside_object(p["start"], o)), None)
        if inside is not None:
            out.append((f"people[{i}].start", f"the start {_fmt(p['start'])} is inside object "
                                              f"{inside!r}"))
        if p["standing"] or not p["goals"]:
            continue
        goals = p["goals"]
        legs = [(p["start"], goals[0], 0)]
        legs += [(goals[j - 1], goals[j], j) for j in range(1, len(goals))]
        if len(goals) > 1:
            legs.append((goals[-1], goals[0], 0))
        for j, g in enumerate(goals):
            for o in objects:
                if _inside_object(g, o):
                    out.append((f"people[{i}].goals[{j}]", f"the goal {_fmt(g)} is inside "
                                                          f"object {o['name']!r}"))
                    break
        for frm, to, j in legs:
            k = first_crossing(frm, to, ba, bb)
            if k >= 0:
                out.append((f"people[{i}].goals[{j}]",
                            f"unreachable: the straight walk {_fmt(frm)} -> {_fmt(to)} crosses "
                            f"{blockers[k]} (people steer straight at their goals)"))

    for i, p in enumerate(spec["posters"]):
        if not len(ea):
            out.append((f"posters[{i}]", "not on a wall (there are no walls or doors)"))
            continue
        gap = max(float(_segment_distance(np.asarray(p[k], float), ea, eb).min())
                  for k in ("a", "b"))
        if gap > POSTER_GAP:
            out.append((f"posters[{i}]", f"not on a wall: an end is {gap:.2f} m from every wall "
                                         "and door (posters are drawn on walls)"))
    return out
