"""Validation of each section of a world spec (walls, doors, posters, objects, ...)."""

from __future__ import annotations

import math
import numbers
from typing import Any

from repro.world.spec.checks import (
    ANGLE_MAX,
    COUNT_MAX,
    DEFAULT_MAP_Z,
    GOALS_MAX,
    HEIGHT_MAX,
    ITEMS_MAX,
    MAP_POINTS_MAX,
    META_DEPTH_MAX,
    OBJECT_KINDS,
    PEOPLE_MAX,
    POSTER_KINDS,
    RADIUS_MAX,
    SEED_MAX,
    SHAPES,
    SIZE_MAX,
    SPEED_MAX,
    TEXTURES,
    WALL_KINDS,
    WALLS_MAX,
    Checker,
    describe,
    key_text,
    show,
)


def check_height(c: Checker, value: Any, field: str) -> float:
    return c.number(value, field, 0.0, HEIGHT_MAX, lo_open=True)


def check_bottom(c: Checker, value: Any, field: str) -> float:
    return c.number(value, field, 0.0, HEIGHT_MAX)


def _angle(c: Checker, value: Any, field: str) -> float:
    if (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and (isinstance(value, numbers.Integral) or math.isfinite(value))
            and abs(value) > ANGLE_MAX):
        c.fail(field, f"an angle in radians with |angle| <= 2 pi, got {show(value)} "
                      "(degrees?)")
    return c.number(value, field, -ANGLE_MAX, ANGLE_MAX)


def _kind(c: Checker, value: Any, field: str, kinds: tuple[str, ...], what: str) -> str:
    if value == "poster" and "poster" not in kinds:
        c.fail(field, f"{what} cannot be kind \"poster\": posters are drawn on walls and do not "
                      "collide, so list it under posters")
    return c.choice(value, field, kinds)


_SURFACE_KEYS = {"color", "height", "bottom", "texture", "name", "kind"}
_WALL_KEYS = _SURFACE_KEYS | {"a", "b"}


def _surface(c: Checker, w: dict, field: str, defaults: dict) -> dict:
    """Colour, vertical span, texture and kind shared by walls and polylines."""
    out = {
        "color": c.color(w.get("color", defaults["wall_color"]), f"{field}.color"),
        "height": check_height(c, w.get("height", defaults["wall_height"]), f"{field}.height"),
        "bottom": check_bottom(c, w.get("bottom", 0.0), f"{field}.bottom"),
        "texture": c.choice(w.get("texture", "plain"), f"{field}.texture", TEXTURES),
        "kind": _kind(c, w.get("kind", "wall"), f"{field}.kind", WALL_KINDS, "a wall"),
    }
    c.span(out["bottom"], out["height"], field)
    return out


def walls(c: Checker, raw: dict, defaults: dict) -> list[dict]:
    walls = []
    for i, w in enumerate(c.listof(raw.get("walls", []), "walls", WALLS_MAX)):
        field = f"walls[{i}]"
        c.obj(w, field, _WALL_KEYS, ("a", "b"))
        a, b = c.point(w["a"], f"{field}.a"), c.point(w["b"], f"{field}.b")
        c.segment(a, b, field)
        name = c.name(w.get("name", f"wall{i}"), f"{field}.name")
        c.register(name, f"{field}.name", field, "name" in w)
        walls.append({"a": a, "b": b, "name": name, **_surface(c, w, field, defaults)})
    n_points = 0
    for i, pl in enumerate(c.listof(raw.get("polylines", []), "polylines", ITEMS_MAX)):
        field = f"polylines[{i}]"
        c.obj(pl, field, _SURFACE_KEYS | {"points", "closed"}, ("points",))
        pts = c.listof(pl["points"], f"{field}.points", WALLS_MAX)
        closed = c.boolean(pl.get("closed", False), f"{field}.closed")
        if len(pts) < 2 + closed:
            c.fail(f"{field}.points", f"need at least {2 + closed} points for "
                                      f"{'a closed' if closed else 'a'} polyline, got {len(pts)}")
        n_points += len(pts)
        if n_points > WALLS_MAX or len(walls) + len(pts) > WALLS_MAX:
            c.fail(f"{field}.points", f"more than {WALLS_MAX} walls and polyline points in all")
        pts = [c.point(p, f"{field}.points[{j}]") for j, p in enumerate(pts)]
        if closed:
            pts.append(pts[0])
        base = c.name(pl.get("name", f"poly{i}"), f"{field}.name")
        c.register(base, f"{field}.name", field, "name" in pl)
        props = _surface(c, pl, field, defaults)
        for j in range(len(pts) - 1):
            c.segment(pts[j], pts[j + 1], f"{field}.points[{(j + 1) % (len(pts) - closed)}]")
            name = f"{base}.{j}"
            c.register(name, f"{field}.name", f"{field} (its piece {name})", "name" in pl,
                       "of a piece of the polyline")
            walls.append({"a": pts[j], "b": pts[j + 1], "name": name, **props})
    return walls


def doors(c: Checker, raw: dict, wall_height: float) -> list[dict]:
    doors = []
    for i, d in enumerate(c.listof(raw.get("doors", []), "doors", ITEMS_MAX)):
        field = f"doors[{i}]"
        c.obj(d, field, {"name", "a", "b", "color", "open", "height"}, ("a", "b"))
        a, b = c.point(d["a"], f"{field}.a"), c.point(d["b"], f"{field}.b")
        c.segment(a, b, field)
        name = c.name(d.get("name", f"door{i}"), f"{field}.name")
        c.register(name, f"{field}.name", field, "name" in d)
        c.register(f"{name}.frame", f"{field}.name", f"{field} (its frame {name}.frame)",
                   derived="of the door's frame posts")
        doors.append({
            "name": name, "a": a, "b": b, "open": c.boolean(d.get("open", False), f"{field}.open"),
            "color": c.color(d.get("color", [150, 75, 30]), f"{field}.color"),
            "height": check_height(c, d.get("height", min(2.0, wall_height)), f"{field}.height"),
        })
    return doors


def posters(c: Checker, raw: dict) -> list[dict]:
    posters = []
    for i, p in enumerate(c.listof(raw.get("posters", []), "posters", ITEMS_MAX)):
        field = f"posters[{i}]"
        c.obj(p, field, {"a", "b", "bottom", "top", "height", "color", "texture", "name", "kind"},
              ("a", "b"))
        if "top" in p and "height" in p:
            c.fail(f"{field}.top", "give top or height (the same thing), not both")
        a, b = c.point(p["a"], f"{field}.a"), c.point(p["b"], f"{field}.b")
        c.segment(a, b, field)
        name = c.name(p.get("name", f"poster{i}"), f"{field}.name")
        c.register(name, f"{field}.name", field, "name" in p)
        top_key = "top" if "top" in p else "height"
        poster = {
            "a": a, "b": b, "name": name,
            "kind": _kind(c, p.get("kind", "poster"), f"{field}.kind", POSTER_KINDS, "a poster"),
            "color": c.color(p.get("color", [40, 90, 160]), f"{field}.color"),
            "bottom": check_bottom(c, p.get("bottom", 0.9), f"{field}.bottom"),
            "height": check_height(c, p.get(top_key, 1.6), f"{field}.{top_key}"),
            "texture": c.choice(p.get("texture", "stripes"), f"{field}.texture", TEXTURES),
        }
        c.span(poster["bottom"], poster["height"], field, top="top")
        posters.append(poster)
    return posters


def objects(c: Checker, raw: dict) -> list[dict]:
    objects = []
    for i, o in enumerate(c.listof(raw.get("objects", []), "objects", ITEMS_MAX)):
        field = f"objects[{i}]"
        c.obj(o, field, {"name", "shape", "center", "size", "radius", "angle", "height", "bottom",
                         "color", "movable", "texture", "kind"}, ("center",))
        shape = c.choice(o.get("shape", "box"), f"{field}.shape", SHAPES)
        name = c.name(o.get("name", f"object{i}"), f"{field}.name")
        c.register(name, f"{field}.name", field, "name" in o)
        obj = {
            "name": name, "shape": shape,
            "center": c.point(o["center"], f"{field}.center"),
            "angle": _angle(c, o.get("angle", 0.0), f"{field}.angle"),
            "height": check_height(c, o.get("height", 0.75), f"{field}.height"),
            "bottom": check_bottom(c, o.get("bottom", 0.0), f"{field}.bottom"),
            "color": c.color(o.get("color", [90, 60, 40]), f"{field}.color"),
            "movable": c.boolean(o.get("movable", False), f"{field}.movable"),
            "kind": _kind(c, o.get("kind", "object"), f"{field}.kind", OBJECT_KINDS,
                          "an object"),
            "texture": c.choice(o.get("texture", "plain"), f"{field}.texture", TEXTURES),
        }
        if shape == "box":
            if "size" not in o:
                c.fail(f"{field}.size", "a box needs size [width, depth]")
            if "radius" in o:
                c.fail(f"{field}.radius", "a box has a size, not a radius (use shape \"circle\")")
            size = o["size"]
            if not isinstance(size, list | tuple) or len(size) != 2:
                c.fail(f"{field}.size", f"expected [width, depth], got {describe(size)}")
            obj["size"] = [c.number(v, f"{field}.size[{j}]", 0.0, SIZE_MAX, lo_open=True)
                           for j, v in enumerate(size)]
            for j in range(4):
                c.register(f"{name}.{j}", f"{field}.name", f"{field} (its face {name}.{j})",
                           derived="of a face of the box")
        else:
            if "radius" not in o:
                c.fail(f"{field}.radius", "a circle needs a radius")
            if "size" in o:
                c.fail(f"{field}.size", "a circle has a radius, not a size (use shape \"box\")")
            obj["radius"] = c.number(o["radius"], f"{field}.radius", 0.0, RADIUS_MAX,
                                     lo_open=True)
        c.span(obj["bottom"], obj["height"], field)
        objects.append(obj)
    return objects


def default_map_z(bottom: float, height: float) -> list[float]:
    """The default height range of map points on a wall spanning [bottom, height]."""
    low, high = max(DEFAULT_MAP_Z[0], bottom), min(DEFAULT_MAP_Z[1], height)
    return [low, high] if low <= high else [bottom, height]


def map_points(c: Checker, raw: dict, walls: list[dict], ceiling: float) -> list[dict]:
    by_name = {w["name"]: w for w in walls}
    out, total = [], 0
    for i, m in enumerate(c.listof(raw.get("map_points", []), "map_points", ITEMS_MAX)):
        field = f"map_points[{i}]"
        c.obj(m, field, {"wall", "count", "z", "points"})
        if "points" in m:
            for key in ("wall", "count", "z"):
                if key in m:
                    c.fail(f"{field}.{key}", "give either points or wall (with count and z), "
                                             "not both")
            pts = c.listof(m["points"], f"{field}.points", MAP_POINTS_MAX)
            total += len(pts)
            if total > MAP_POINTS_MAX:
                c.fail(f"{field}.points", f"more than {MAP_POINTS_MAX} map points in all")
            rows = []
            for j, p in enumerate(pts):
                q = c.point(p, f"{field}.points[{j}]", 3)
                if not 0.0 <= q[2] <= ceiling:
                    c.fail(f"{field}.points[{j}][2]",
                           f"height z must be in [0, ceiling_height {ceiling:g}], got {q[2]:g}")
                rows.append(q)
            out.append({"points": rows})
            continue
        if "wall" not in m:
            c.fail(field, "needs either 'points' or 'wall'")
        wall_name = m["wall"]
        if not isinstance(wall_name, str):
            c.fail(f"{field}.wall", f"expected a wall name (a string), got {describe(wall_name)}")
        w = by_name.get(wall_name)
        if w is None:
            other = c.names.get(wall_name, "")
            if other.startswith("polylines[") and other.endswith("]"):
                hint = f" ({show(wall_name)} is {other}: name one of its pieces, e.g. " \
                       f"{show(wall_name + '.0')})"
            else:
                hint = f" ({show(wall_name)} is {other}: map points lie on walls)" if other else ""
            c.fail(f"{field}.wall", f"no wall named {show(wall_name)}{hint}")
        count = c.whole(m.get("count", 20), f"{field}.count", 0, COUNT_MAX)
        total += count
        if total > MAP_POINTS_MAX:
            c.fail(f"{field}.count", f"more than {MAP_POINTS_MAX} map points in all")
        if "z" in m:
            zv = m["z"]
            if not isinstance(zv, list | tuple) or len(zv) != 2:
                c.fail(f"{field}.z", f"expected [low, high], got {describe(zv)}")
            z = [check_bottom(c, v, f"{field}.z[{j}]") for j, v in enumerate(zv)]
            if z[0] > z[1]:
                c.fail(f"{field}.z", f"range must be [low, high], got [{z[0]:g}, {z[1]:g}]")
            if z[0] < w["bottom"] or z[1] > w["height"]:
                c.fail(f"{field}.z", f"[{z[0]:g}, {z[1]:g}] is not within the span "
                                     f"[{w['bottom']:g}, {w['height']:g}] of wall "
                                     f"{show(wall_name)}")
        else:
            z = default_map_z(w["bottom"], w["height"])
        out.append({"wall": wall_name, "count": count, "z": z})
    return out


def people(c: Checker, raw: dict) -> list[dict]:
    people = []
    for i, p in enumerate(c.listof(raw.get("people", []), "people", PEOPLE_MAX)):
        field = f"people[{i}]"
        c.obj(p, field, {"name", "start", "goals", "speed", "radius", "standing", "color",
                         "height"}, ("start",))
        name = c.name(p.get("name", f"person{i}"), f"{field}.name")
        c.register(name, f"{field}.name", field, "name" in p)
        goals = c.listof(p.get("goals", []), f"{field}.goals", GOALS_MAX)
        people.append({
            "name": name, "start": c.point(p["start"], f"{field}.start"),
            "goals": [c.point(g, f"{field}.goals[{j}]") for j, g in enumerate(goals)],
            "speed": c.number(p.get("speed", 1.2), f"{field}.speed", 0.0, SPEED_MAX),
            "radius": c.number(p.get("radius", 0.25), f"{field}.radius", 0.0, RADIUS_MAX,
                               lo_open=True),
            "standing": c.boolean(p.get("standing", False), f"{field}.standing"),
            "color": c.color(p.get("color", [60, 60, 140]), f"{field}.color"),
            "height": check_height(c, p.get("height", 1.75), f"{field}.height"),
        })
    return people


def meta(c: Checker, meta: Any) -> dict:
    """``meta`` is free-form but must be plain JSON (finite numbers, bounded depth)."""
    if not isinstance(meta, dict):
        c.fail("meta", f"expected an object, got {describe(meta)}")
    stack = [(meta, "meta", 1)]
    while stack:
        value, field, depth = stack.pop()
        if depth > META_DEPTH_MAX:
            c.fail("meta", f"nested more than {META_DEPTH_MAX} levels deep "
                           f"(at {field[:60]}...)")
        if isinstance(value, dict):
            for k, v in value.items():
                if not isinstance(k, str):
                    c.fail(field, f"keys must be strings, got {describe(k)}")
                stack.append((v, f"{field}.{key_text(k)}", depth + 1))
        elif isinstance(value, list | tuple):
            stack.extend((v, f"{field}[{j}]", depth + 1) for j, v in enumerate(value))
        elif isinstance(value, float) and not math.isfinite(value):
            c.fail(field, f"expected a finite number, got {show(value)}")
        elif isinstance(value, numbers.Integral) and not isinstance(value, bool) and abs(
                value) > SEED_MAX:
            c.fail(field, f"integer out of range, got {show(value)}")
        elif not (value is None or isinstance(value, str | bool | int | float)):
            c.fail(field, f"expected plain JSON, got {describe(value)}")
    return meta
