"""Declarative world specifications: read, validate, fill defaults.

A world spec is a JSON object describing a flat 2-D floor plan with vertical extent:

```
{
  "name": "corridor", "dt": 0.05, "ceiling_height": 2.5, "light_radius": 0.2,
  "walls":    [{"a": [x, y], "b": [x, y], "color": [r, g, b], "height": 2.5,
                "bottom": 0.0, "texture": "plain", "name": "w0", "kind": "wall"}],
  "polylines":[{"points": [[x, y], ...], "closed": false, ...same optional fields as walls}],
  "doors":    [{"name": "d1", "a": [x, y], "b": [x, y], "color": [r, g, b], "open": false,
                "height": 2.0}],
  "lights":   [[x, y], ...],
  "posters":  [{"a": [x, y], "b": [x, y], "bottom": 0.8, "top": 1.6, "color": [...],
                "texture": "stripes", "name": "p1"}],
  "objects":  [{"name": "mug", "shape": "box" | "circle", "center": [x, y], "size": [w, d],
                "radius": r, "angle": 0.0, "height": 0.9, "bottom": 0.0, "color": [...],
                "movable": true, "kind": "object", "texture": "plain"}],
  "map_points": [{"wall": "w0", "count": 40, "z": [0.3, 2.0]}, {"points": [[x, y, z], ...]}],
  "people":   [{"name": "p1", "start": [x, y], "goals": [[x, y], ...], "speed": 1.2,
                "radius": 0.25, "standing": false, "color": [...], "height": 1.75}],
  "meta": {}
}
```

Rules
-----
Every problem is reported as one :class:`WorldSpecError` line ``file: field: problem`` (the
first problem found), before any pymunk object is built. That includes every way reading the
file can fail: a missing file, a directory, more than 256 MB, bytes that are not UTF-8,
invalid JSON, JSON nested too deeply for the parser, number literals longer than Python's
int-string limit, and duplicate keys in one object. ``NaN`` and ``Infinity`` literals are
read as non-finite numbers and refused at the field where they appear.

Types. Numbers are JSON numbers, never booleans or strings. ``open``, ``closed``, ``movable``
and ``standing`` are JSON ``true``/``false`` (``"no"``, ``0`` and ``null`` are errors).
``seed`` and ``count`` are whole numbers. Colours are three whole numbers in 0..255. Unknown
fields are errors (``meta`` is the free-form place for anything else).

Names are strings of 1 to 100 printable characters, unique across walls, polylines (and their
pieces ``<name>.<j>``), doors, posters, objects and people, and also across the names of the
surfaces the builder derives from them (a door's frame posts ``<door>.frame``, a box's faces
``<object>.0`` .. ``<object>.3``).

Kinds. A wall (or polyline) has kind ``"wall"``; a poster ``"poster"``; an object one of
:data:`OBJECT_KINDS`. Posters are drawn on walls: they have no pymunk shape (bodies pass, as the
wall they hang on stops them), the laser and infrared rays ignore them, people do not steer
around them, and only the camera sees them. A wall therefore cannot be kind ``"poster"`` (pymunk
would collide with something the laser cannot see): put it under ``posters``.

Bounds (metres, seconds, radians):

- every x or y coordinate (walls, polylines, doors, posters, lights, object centres, people's
  starts and goals, map points): ``|v| <= 1e4`` (:data:`COORD_MAX`);
- every wall, polyline piece, door and poster at least ``1e-6`` m long (:data:`MIN_LENGTH`);
- heights: ``ceiling_height``, ``wall_height`` and every ``height``/``top`` in (0, 100]; every
  ``bottom`` in [0, height) (:data:`HEIGHT_MAX`);
- radii (round objects, people, ``light_radius``) in (0, 50] (:data:`RADIUS_MAX`); box sizes in
  (0, 100] (:data:`SIZE_MAX`); object ``angle`` with ``|angle| <= 2 pi``;
- ``speed`` in [0, 10] m/s (:data:`SPEED_MAX`); ``dt`` in (0, 1] s; ``seed`` in [0, 2**63);
- map points: ``count`` in [0, 100000] per wall, at most 1,000,000 in all; a wall's ``z`` range
  ``[low, high]`` within that wall's span ``[bottom, height]`` (the default [0.2, 2.0] is
  clipped to the span, or is the whole span when they do not overlap); explicit points
  ``[x, y, z]`` with ``0 <= z <= ceiling_height``;
- at most 1,000,000 walls (after expanding polylines) and polyline points, 100,000 doors,
  posters, objects and lights, 10,000 people, 1,000 goals per person;
- ``meta``: any JSON object with finite numbers, nested at most 64 deep.
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import numbers
import re
import stat
from pathlib import Path
from typing import Any

TEXTURES = ("plain", "stripes", "checker", "noise", "bricks")
SHAPES = ("box", "circle")
WALL_KINDS = ("wall",)
POSTER_KINDS = ("poster",)
OBJECT_KINDS = ("object", "box", "pillar", "car", "desk", "table", "chair", "shelf", "cabinet",
                "plant", "kiosk", "bench")
TOP_KEYS = {
    "name", "dt", "ceiling_height", "light_radius", "wall_height", "walls", "polylines", "doors",
    "lights", "posters", "objects", "map_points", "people", "meta", "floor_color",
    "ceiling_color", "seed",
}

COORD_MAX = 1e4
MIN_LENGTH = 1e-6
HEIGHT_MAX = 100.0
RADIUS_MAX = 50.0
SIZE_MAX = 100.0
ANGLE_MAX = 2 * math.pi
SPEED_MAX = 10.0
DT_MAX = 1.0
SEED_MAX = 2**63 - 1
COUNT_MAX = 100_000
MAP_POINTS_MAX = 1_000_000
WALLS_MAX = 1_000_000
ITEMS_MAX = 100_000
PEOPLE_MAX = 10_000
GOALS_MAX = 1_000
NAME_MAX = 100
META_DEPTH_MAX = 64
FILE_BYTES_MAX = 256 * 2**20
DEFAULT_MAP_Z = (0.2, 2.0)


class WorldSpecError(ValueError):
    """A world specification is malformed; the message is one line: ``file: field: problem``."""


@contextlib.contextmanager
def gc_paused():
    """Pause Python's cyclic garbage collector while a large world is read or built.

    Bulk loading allocates hundreds of thousands of objects that all stay alive; every
    collection the allocations trigger walks them again, which was half the time of loading
    a world with 100,000 walls. Only the timing changes, never a result.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


# ------------------------------------------------------------------------------ messages
def one_line(text: str) -> str:
    """``text`` with every non-printable character (newlines, surrogates ...) escaped."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


def _jtype(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if value is None:
        return "null"
    if isinstance(value, str):
        return "string"
    if isinstance(value, numbers.Real):
        return "number"
    if isinstance(value, list | tuple):
        return "list"
    if isinstance(value, dict):
        return "object"
    return type(value).__name__


def show(value: Any, limit: int = 60) -> str:
    """A short, one-line, JSON-like rendering of ``value`` for error messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, numbers.Integral) and int(value).bit_length() > 200:
        try:
            return f"an integer of {len(str(abs(int(value))))} digits"
        except ValueError:  # beyond Python's int-string conversion limit
            return f"an integer of about {int(int(value).bit_length() * 0.30103) + 1} digits"
    if isinstance(value, float):
        text = repr(value)
    elif isinstance(value, list | tuple) and len(value) > 8:
        return f"a list of {len(value)} items"
    elif isinstance(value, dict) and len(value) > 8:
        return f"an object with {len(value)} fields"
    else:
        try:
            text = json.dumps(value, default=repr)
        except (ValueError, TypeError, RecursionError):
            text = f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _what(value: Any) -> str:
    return "null" if value is None else f"{_jtype(value)} {show(value)}"


def _key(key: Any) -> str:
    if isinstance(key, str) and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]{0,39}", key):
        return key
    return show(key, 40)


# ------------------------------------------------------------------------------ checker
class _Checker:
    """Typed field checks; each failure raises one :class:`WorldSpecError` line."""

    def __init__(self, source: str):
        self.source = source
        self.names: dict[str, str] = {}

    def fail(self, field: str, problem: str):
        raise WorldSpecError(one_line(f"{self.source}: {field}: {problem}"))

    def number(self, value: Any, field: str, lo: float | None = None, hi: float | None = None,
               *, lo_open: bool = False) -> float:
        kind = type(value)
        if kind is not float and kind is not int:  # (exact types first: ABC checks are slow)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                self.fail(field, f"expected a number, got {_what(value)}")
            value = int(value) if isinstance(value, numbers.Integral) else float(value)
        if type(value) is int:
            if abs(value) > 2**53:  # too large for the checks below (and for a float)
                self.fail(field, f"must be in [{lo:g}, {hi:g}], got {show(value)}")
        elif not math.isfinite(value):
            self.fail(field, f"expected a finite number, got {show(value)}")
        if lo is not None and (value <= lo if lo_open else value < lo):
            self.fail(field, f"must be {'>' if lo_open else '>='} {lo:g}, got {show(value)}")
        if hi is not None and value > hi:
            self.fail(field, f"must be <= {hi:g}, got {show(value)}")
        return float(value)

    def whole(self, value: Any, field: str, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or (
                not isinstance(value, numbers.Integral)
                and not (math.isfinite(value) and value == int(value))):
            self.fail(field, f"expected a whole number, got {_what(value)}")
        if not lo <= value <= hi:
            self.fail(field, f"must be a whole number in [{lo}, {hi}], got {show(value)}")
        return int(value)

    def boolean(self, value: Any, field: str) -> bool:
        if not isinstance(value, bool):
            self.fail(field, f"expected true or false, got {_what(value)}")
        return value

    def name(self, value: Any, field: str) -> str:
        if not isinstance(value, str):
            self.fail(field, f"expected a name (a string), got {_what(value)}")
        if not 1 <= len(value) <= NAME_MAX or not value.isprintable():
            self.fail(field, f"a name must be 1 to {NAME_MAX} printable characters, "
                             f"got {show(value)}")
        return value

    def register(self, name: str, field: str, owner: str, given: bool = True,
                 derived: str = "") -> None:
        """Claim ``name`` for ``owner``; names are unique across all kinds of item.

        ``derived`` describes a name the builder makes from the entry's (e.g. "of its face").
        """
        prev = self.names.get(name)
        if prev is not None:
            self.fail(field, f"duplicate name {show(name)}{' ' + derived if derived else ''} "
                             f"(already used by {prev})"
                             + ("" if given else "; this entry has it by default, name it"))
        self.names[name] = owner

    def point(self, value: Any, field: str, dim: int = 2) -> list[float]:
        if (type(value) is not list and not isinstance(value, list | tuple)) or len(value) != dim:
            self.fail(field, f"expected a list of {dim} numbers, got {_what(value)}")
        out = []
        for v in value:  # fast path for plain numbers in range (NaN fails the comparison)
            if (type(v) is float or type(v) is int) and -COORD_MAX <= v <= COORD_MAX:
                out.append(float(v))
            else:
                return [self.number(v, f"{field}[{i}]", -COORD_MAX, COORD_MAX)
                        for i, v in enumerate(value)]
        return out

    def color(self, value: Any, field: str) -> list[int]:
        if not isinstance(value, list | tuple) or len(value) != 3:
            self.fail(field, f"expected [r, g, b] with whole numbers 0..255, got {_what(value)}")
        out = []
        for i, v in enumerate(value):
            if type(v) is int and 0 <= v <= 255:
                out.append(v)
                continue
            if (isinstance(v, bool) or not isinstance(v, numbers.Real)
                    or not (isinstance(v, numbers.Integral) or math.isfinite(v))
                    or not 0 <= v <= 255 or v != int(v)):
                self.fail(f"{field}[{i}]",
                          f"colour channel must be a whole number in 0..255, got {_what(v)}")
            out.append(int(v))
        return out

    def listof(self, value: Any, field: str, max_len: int) -> list:
        if not isinstance(value, list | tuple):
            self.fail(field, f"expected a list, got {_what(value)}")
        if len(value) > max_len:
            self.fail(field, f"at most {max_len} entries, got {len(value)}")
        return value

    def obj(self, value: Any, field: str, allowed: set[str], required: tuple[str, ...] = ()
            ) -> dict:
        if not isinstance(value, dict):
            self.fail(field, f"expected an object, got {_what(value)}")
        for key in value:
            if key not in allowed:
                self.fail(f"{field}.{_key(key)}",
                          f"unknown field (allowed: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.fail(f"{field}.{key}", "missing required field")
        return value

    def choice(self, value: Any, field: str, options: tuple[str, ...]) -> str:
        if not isinstance(value, str) or value not in options:
            self.fail(field, f"must be one of {', '.join(options)}, got {_what(value)}")
        return value

    def segment(self, a: list[float], b: list[float], field: str) -> None:
        if math.hypot(b[0] - a[0], b[1] - a[1]) < MIN_LENGTH:
            self.fail(field, f"segment has zero length (a == b, or closer than {MIN_LENGTH:g} m)")

    def span(self, bottom: float, height: float, field: str, top: str = "height") -> None:
        if bottom >= height:
            self.fail(f"{field}.bottom", f"bottom {bottom:g} must be below {top} {height:g}")


def _height(c: _Checker, value: Any, field: str) -> float:
    return c.number(value, field, 0.0, HEIGHT_MAX, lo_open=True)


def _bottom(c: _Checker, value: Any, field: str) -> float:
    return c.number(value, field, 0.0, HEIGHT_MAX)


def _angle(c: _Checker, value: Any, field: str) -> float:
    if (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and (isinstance(value, numbers.Integral) or math.isfinite(value))
            and abs(value) > ANGLE_MAX):
        c.fail(field, f"an angle in radians with |angle| <= 2 pi, got {show(value)} "
                      "(degrees?)")
    return c.number(value, field, -ANGLE_MAX, ANGLE_MAX)


def _kind(c: _Checker, value: Any, field: str, kinds: tuple[str, ...], what: str) -> str:
    if value == "poster" and "poster" not in kinds:
        c.fail(field, f"{what} cannot be kind \"poster\": posters are drawn on walls and do not "
                      "collide, so list it under posters")
    return c.choice(value, field, kinds)


_SURFACE_KEYS = {"color", "height", "bottom", "texture", "name", "kind"}
_WALL_KEYS = _SURFACE_KEYS | {"a", "b"}


def _surface(c: _Checker, w: dict, field: str, defaults: dict) -> dict:
    """Colour, vertical span, texture and kind shared by walls and polylines."""
    out = {
        "color": c.color(w.get("color", defaults["wall_color"]), f"{field}.color"),
        "height": _height(c, w.get("height", defaults["wall_height"]), f"{field}.height"),
        "bottom": _bottom(c, w.get("bottom", 0.0), f"{field}.bottom"),
        "texture": c.choice(w.get("texture", "plain"), f"{field}.texture", TEXTURES),
        "kind": _kind(c, w.get("kind", "wall"), f"{field}.kind", WALL_KINDS, "a wall"),
    }
    c.span(out["bottom"], out["height"], field)
    return out


def _walls(c: _Checker, raw: dict, defaults: dict) -> list[dict]:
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


def _doors(c: _Checker, raw: dict, wall_height: float) -> list[dict]:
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
            "height": _height(c, d.get("height", min(2.0, wall_height)), f"{field}.height"),
        })
    return doors


def _posters(c: _Checker, raw: dict) -> list[dict]:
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
            "bottom": _bottom(c, p.get("bottom", 0.9), f"{field}.bottom"),
            "height": _height(c, p.get(top_key, 1.6), f"{field}.{top_key}"),
            "texture": c.choice(p.get("texture", "stripes"), f"{field}.texture", TEXTURES),
        }
        c.span(poster["bottom"], poster["height"], field, top="top")
        posters.append(poster)
    return posters


def _objects(c: _Checker, raw: dict) -> list[dict]:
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
            "height": _height(c, o.get("height", 0.75), f"{field}.height"),
            "bottom": _bottom(c, o.get("bottom", 0.0), f"{field}.bottom"),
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
                c.fail(f"{field}.size", f"expected [width, depth], got {_what(size)}")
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


def _map_points(c: _Checker, raw: dict, walls: list[dict], ceiling: float) -> list[dict]:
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
            c.fail(f"{field}.wall", f"expected a wall name (a string), got {_what(wall_name)}")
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
                c.fail(f"{field}.z", f"expected [low, high], got {_what(zv)}")
            z = [_bottom(c, v, f"{field}.z[{j}]") for j, v in enumerate(zv)]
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


def _people(c: _Checker, raw: dict) -> list[dict]:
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
            "height": _height(c, p.get("height", 1.75), f"{field}.height"),
        })
    return people


def _meta(c: _Checker, meta: Any) -> dict:
    """``meta`` is free-form but must be plain JSON (finite numbers, bounded depth)."""
    if not isinstance(meta, dict):
        c.fail("meta", f"expected an object, got {_what(meta)}")
    stack = [(meta, "meta", 1)]
    while stack:
        value, field, depth = stack.pop()
        if depth > META_DEPTH_MAX:
            c.fail("meta", f"nested more than {META_DEPTH_MAX} levels deep "
                           f"(at {field[:60]}...)")
        if isinstance(value, dict):
            for k, v in value.items():
                if not isinstance(k, str):
                    c.fail(field, f"keys must be strings, got {_what(k)}")
                stack.append((v, f"{field}.{_key(k)}", depth + 1))
        elif isinstance(value, list | tuple):
            stack.extend((v, f"{field}[{j}]", depth + 1) for j, v in enumerate(value))
        elif isinstance(value, float) and not math.isfinite(value):
            c.fail(field, f"expected a finite number, got {show(value)}")
        elif isinstance(value, numbers.Integral) and not isinstance(value, bool) and abs(
                value) > SEED_MAX:
            c.fail(field, f"integer out of range, got {show(value)}")
        elif not (value is None or isinstance(value, str | bool | int | float)):
            c.fail(field, f"expected plain JSON, got {_what(value)}")
    return meta


def validate_object(raw: Any, taken=(), source: str = "<object>") -> dict:
    """Validate one ``objects`` entry whose name must not be in ``taken`` (for World.add_object).

    Raises
    ------
    WorldSpecError
        One line ``source: objects[0].field: problem``.
    """
    c = _Checker(one_line(str(source)))
    c.names = dict.fromkeys(taken, "another item of the world")
    return _objects(c, {"objects": [raw]})[0]


def validate_spec(raw: Any, source: str = "<spec>") -> dict:
    """Validate a raw spec (parsed JSON) and return a normalised copy with defaults filled.

    The rules and bounds are listed in the module docstring. The result is itself a valid
    spec: validating it again (also after a JSON round trip) returns an equal dict.

    Raises
    ------
    WorldSpecError
        One line ``source: field: problem`` for the first problem found.
    """
    with gc_paused():
        return _validate(raw, source)


def _validate(raw: Any, source: str) -> dict:
    c = _Checker(one_line(str(source)))
    if not isinstance(raw, dict):
        c.fail("<top>", f"expected a JSON object, got {_what(raw)}")
    for key in raw:
        if key not in TOP_KEYS:
            c.fail(_key(key),
                   f"unknown top-level field (allowed: {', '.join(sorted(TOP_KEYS))})")
    stem = Path(str(source)).stem
    default_name = stem if 1 <= len(stem) <= NAME_MAX and stem.isprintable() else "world"
    spec: dict[str, Any] = {"name": c.name(raw.get("name", default_name), "name")}
    spec["dt"] = c.number(raw.get("dt", 0.05), "dt", 0.0, DT_MAX, lo_open=True)
    spec["ceiling_height"] = _height(c, raw.get("ceiling_height", 2.5), "ceiling_height")
    spec["wall_height"] = _height(c, raw.get("wall_height", spec["ceiling_height"]),
                                  "wall_height")
    spec["light_radius"] = c.number(raw.get("light_radius", 0.2), "light_radius", 0.0,
                                    RADIUS_MAX, lo_open=True)
    spec["floor_color"] = c.color(raw.get("floor_color", [120, 110, 100]), "floor_color")
    spec["ceiling_color"] = c.color(raw.get("ceiling_color", [200, 200, 205]), "ceiling_color")
    spec["seed"] = c.whole(raw.get("seed", 0), "seed", 0, SEED_MAX)
    defaults = {"wall_color": [205, 200, 185], "wall_height": spec["wall_height"]}
    spec["walls"] = _walls(c, raw, defaults)
    spec["doors"] = _doors(c, raw, spec["wall_height"])
    spec["lights"] = [c.point(p, f"lights[{i}]")
                      for i, p in enumerate(c.listof(raw.get("lights", []), "lights",
                                                     ITEMS_MAX))]
    spec["posters"] = _posters(c, raw)
    spec["objects"] = _objects(c, raw)
    spec["map_points"] = _map_points(c, raw, spec["walls"], spec["ceiling_height"])
    spec["people"] = _people(c, raw)
    spec["meta"] = _meta(c, raw.get("meta", {}))
    return spec


# ------------------------------------------------------------------------------ reading
class _DuplicateKey(Exception):
    pass


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict:
    out = dict(pairs)
    if len(out) != len(pairs):
        seen = set()
        for key, _ in pairs:
            if key in seen:
                raise _DuplicateKey(key)
            seen.add(key)
    return out


def _line_col(data: bytes | str, offset: int) -> str:
    nl = b"\n" if isinstance(data, bytes) else "\n"
    line = data.count(nl, 0, offset) + 1
    return f"line {line} column {offset - (data.rfind(nl, 0, offset) + 1) + 1}"


def parse_json(data: bytes, source: str) -> Any:
    """Decode UTF-8 JSON ``data``; every failure is one :class:`WorldSpecError` line."""
    src = one_line(str(source))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise WorldSpecError(f"{src}: <file>: not UTF-8 text (byte 0x{data[exc.start]:02x} at "
                             f"{_line_col(data, exc.start)})") from None
    text = text.removeprefix("\ufeff")
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys,
                          parse_constant=float)
    except json.JSONDecodeError as exc:
        problem = f"not valid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
    except _DuplicateKey as exc:
        problem = f"duplicate key {show(exc.args[0])} in one object"
    except RecursionError:
        problem = "nested too deeply for the JSON parser"
    except ValueError:  # Python's int-string conversion limit
        m = re.search(r"\d{1000,}", text)
        where = f" at {_line_col(text, m.start())}" if m else ""
        problem = f"a number literal{where} has too many digits"
    raise WorldSpecError(one_line(f"{src}: <json>: {problem}"))


def read_spec_file(path: str | Path) -> Any:
    """Read and parse a spec file (not yet validated); one-line errors for every failure."""
    path = Path(path)
    src = one_line(str(path))
    problem = None
    try:
        st = path.stat()
        if stat.S_ISDIR(st.st_mode):
            problem = "cannot read (it is a directory)"
        elif not stat.S_ISREG(st.st_mode):
            problem = "cannot read (not a regular file)"
        elif st.st_size > FILE_BYTES_MAX:
            problem = f"{st.st_size} bytes, more than the {FILE_BYTES_MAX // 2**20} MB limit"
        else:
            data = path.read_bytes()
    except OSError as exc:
        problem = f"cannot read ({exc.strerror or type(exc).__name__})"
    except ValueError as exc:  # e.g. a NUL byte in the path
        problem = f"cannot read ({exc})"
    if problem is not None:
        raise WorldSpecError(one_line(f"{src}: <file>: {problem}"))
    return parse_json(data, str(path))


def load_spec(path: str | Path) -> dict:
    """Read and validate a world spec file. Raises :class:`WorldSpecError` on any problem."""
    with gc_paused():
        return validate_spec(read_spec_file(path), str(path))


def dump_spec(spec: dict) -> str:
    """A validated spec as JSON text that :func:`load_spec` reads back equal."""
    return json.dumps(spec, indent=1, allow_nan=False) + "\n"
