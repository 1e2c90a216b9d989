"""Declarative world specifications: load, validate, fill defaults.

A world spec is a JSON object describing a flat 2-D floor plan with vertical extent:

```
{
  "name": "corridor", "dt": 0.05, "ceiling_height": 2.5, "light_radius": 0.2,
  "walls":    [{"a": [x, y], "b": [x, y], "color": [r, g, b], "height": 2.5,
                "bottom": 0.0, "texture": "plain", "name": "w0"}],
  "polylines":[{"points": [[x, y], ...], "closed": false, ...same optional fields as walls}],
  "doors":    [{"name": "d1", "a": [x, y], "b": [x, y], "color": [r, g, b], "open": false}],
  "lights":   [[x, y], ...],
  "posters":  [{"a": [x, y], "b": [x, y], "bottom": 0.8, "top": 1.6, "color": [...],
                "texture": "stripes"}],
  "objects":  [{"name": "mug", "shape": "box" | "circle", "center": [x, y], "size": [w, d],
                "radius": r, "angle": 0.0, "height": 0.9, "bottom": 0.0, "color": [...],
                "movable": true}],
  "map_points": [{"wall": "w0", "count": 40, "z": [0.3, 2.0]}, {"points": [[x, y, z], ...]}],
  "people":   [{"name": "p1", "start": [x, y], "goals": [[x, y], ...], "speed": 1.2,
                "radius": 0.25, "standing": false, "color": [...], "height": 1.75}],
  "meta": {}
}
```

Every problem is reported as one :class:`WorldSpecError` line naming the file, the field
and what is wrong, before any pymunk object is built.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

TEXTURES = ("plain", "stripes", "checker", "noise", "bricks")
SHAPES = ("box", "circle")
TOP_KEYS = {
    "name", "dt", "ceiling_height", "light_radius", "wall_height", "walls", "polylines", "doors",
    "lights", "posters", "objects", "map_points", "people", "meta", "floor_color",
    "ceiling_color", "seed",
}


class WorldSpecError(ValueError):
    """A world specification is malformed; the message is one line: ``file: field: problem``."""


class _Checker:
    def __init__(self, source: str):
        self.source = source

    def fail(self, field: str, problem: str) -> None:
        raise WorldSpecError(f"{self.source}: {field}: {problem}")

    def number(self, value: Any, field: str, *, minimum: float | None = None,
               positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(field, f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            self.fail(field, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            self.fail(field, f"must be > 0, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(field, f"must be >= {minimum}, got {value!r}")
        return float(value)

    def point(self, value: Any, field: str, dim: int = 2) -> list[float]:
        if not isinstance(value, list | tuple) or len(value) != dim:
            self.fail(field, f"expected a list of {dim} numbers, got {value!r}")
        return [self.number(v, f"{field}[{i}]") for i, v in enumerate(value)]

    def color(self, value: Any, field: str) -> list[int]:
        if not isinstance(value, list | tuple) or len(value) != 3:
            self.fail(field, f"expected [r, g, b] with 0..255, got {value!r}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 <= v <= 255:
                self.fail(f"{field}[{i}]", f"colour channel must be a number in 0..255, got {v!r}")
            out.append(int(round(v)))
        return out

    def listof(self, value: Any, field: str) -> list:
        if not isinstance(value, list):
            self.fail(field, f"expected a list, got {type(value).__name__}")
        return value

    def obj(self, value: Any, field: str, allowed: set[str], required: tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            self.fail(field, f"expected an object, got {type(value).__name__}")
        for key in value:
            if key not in allowed:
                self.fail(f"{field}.{key}",
                          f"unknown field (allowed: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.fail(f"{field}.{key}", "missing required field")
        return value

    def choice(self, value: Any, field: str, options: tuple[str, ...]) -> str:
        if value not in options:
            self.fail(field, f"must be one of {', '.join(options)}, got {value!r}")
        return value

    def segment(self, a: list[float], b: list[float], field: str) -> None:
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 1e-9:
            self.fail(field, "segment has zero length (a == b)")


_WALL_KEYS = {"a", "b", "color", "height", "bottom", "texture", "name", "kind"}


def _wall(c: _Checker, w: Any, field: str, defaults: dict, name: str) -> dict:
    c.obj(w, field, _WALL_KEYS, ("a", "b"))
    a, b = c.point(w["a"], f"{field}.a"), c.point(w["b"], f"{field}.b")
    c.segment(a, b, field)
    out = {
        "a": a, "b": b, "name": str(w.get("name", name)), "kind": str(w.get("kind", "wall")),
        "color": c.color(w.get("color", defaults["wall_color"]), f"{field}.color"),
        "height": c.number(w.get("height", defaults["wall_height"]), f"{field}.height",
                           positive=True),
        "bottom": c.number(w.get("bottom", 0.0), f"{field}.bottom", minimum=0.0),
        "texture": c.choice(w.get("texture", "plain"), f"{field}.texture", TEXTURES),
    }
    if out["bottom"] >= out["height"]:
        c.fail(f"{field}.bottom", f"bottom {out['bottom']} must be below height {out['height']}")
    return out


def validate_spec(raw: Any, source: str = "<spec>") -> dict:
    """Validate a raw spec (parsed JSON) and return a normalised copy with defaults filled.

    Raises
    ------
    WorldSpecError
        One line ``source: field: problem`` for the first problem found.
    """
    c = _Checker(source)
    if not isinstance(raw, dict):
        c.fail("<top>", f"expected a JSON object, got {type(raw).__name__}")
    for key in raw:
        if key not in TOP_KEYS:
            c.fail(key, f"unknown top-level field (allowed: {', '.join(sorted(TOP_KEYS))})")
    spec: dict[str, Any] = {"name": str(raw.get("name", Path(source).stem))}
    spec["dt"] = c.number(raw.get("dt", 0.05), "dt", positive=True)
    if spec["dt"] > 1.0:
        c.fail("dt", f"time step {spec['dt']} s is too large for the crowd model (max 1.0)")
    spec["ceiling_height"] = c.number(raw.get("ceiling_height", 2.5), "ceiling_height",
                                      positive=True)
    spec["wall_height"] = c.number(raw.get("wall_height", spec["ceiling_height"]), "wall_height",
                                   positive=True)
    spec["light_radius"] = c.number(raw.get("light_radius", 0.2), "light_radius", positive=True)
    spec["floor_color"] = c.color(raw.get("floor_color", [120, 110, 100]), "floor_color")
    spec["ceiling_color"] = c.color(raw.get("ceiling_color", [200, 200, 205]), "ceiling_color")
    spec["seed"] = int(c.number(raw.get("seed", 0), "seed", minimum=0))
    defaults = {"wall_color": [205, 200, 185], "wall_height": spec["wall_height"]}

    walls = []
    for i, w in enumerate(c.listof(raw.get("walls", []), "walls")):
        walls.append(_wall(c, w, f"walls[{i}]", defaults, f"wall{i}"))
    for i, pl in enumerate(c.listof(raw.get("polylines", []), "polylines")):
        field = f"polylines[{i}]"
        c.obj(pl, field, (_WALL_KEYS - {"a", "b"}) | {"points", "closed"}, ("points",))
        pts = c.listof(pl["points"], f"{field}.points")
        if len(pts) < 2:
            c.fail(f"{field}.points", f"need at least 2 points, got {len(pts)}")
        pts = [c.point(p, f"{field}.points[{j}]") for j, p in enumerate(pts)]
        if pl.get("closed", False):
            pts = pts + [pts[0]]
        base = pl.get("name", f"poly{i}")
        for j in range(len(pts) - 1):
            w = {k: v for k, v in pl.items() if k not in ("points", "closed", "name")}
            w.update(a=pts[j], b=pts[j + 1], name=f"{base}.{j}")
            walls.append(_wall(c, w, f"{field}.points[{j}]", defaults, f"{base}.{j}"))
    spec["walls"] = walls

    doors = []
    for i, d in enumerate(c.listof(raw.get("doors", []), "doors")):
        field = f"doors[{i}]"
        c.obj(d, field, {"name", "a", "b", "color", "open", "height"}, ("a", "b"))
        a, b = c.point(d["a"], f"{field}.a"), c.point(d["b"], f"{field}.b")
        c.segment(a, b, field)
        is_open = d.get("open", False)
        if not isinstance(is_open, bool):
            c.fail(f"{field}.open", f"expected true or false, got {is_open!r}")
        doors.append({
            "name": str(d.get("name", f"door{i}")), "a": a, "b": b, "open": is_open,
            "color": c.color(d.get("color", [150, 75, 30]), f"{field}.color"),
            "height": c.number(d.get("height", min(2.0, spec["wall_height"])), f"{field}.height",
                               positive=True),
        })
    spec["doors"] = doors

    spec["lights"] = [c.point(p, f"lights[{i}]")
                      for i, p in enumerate(c.listof(raw.get("lights", []), "lights"))]

    posters = []
    for i, p in enumerate(c.listof(raw.get("posters", []), "posters")):
        field = f"posters[{i}]"
        c.obj(p, field, {"a", "b", "bottom", "top", "height", "color", "texture", "name", "kind"},
              ("a", "b"))
        w = {"a": p["a"], "b": p["b"], "color": p.get("color", [40, 90, 160]),
             "bottom": p.get("bottom", 0.9), "height": p.get("top", p.get("height", 1.6)),
             "texture": p.get("texture", "stripes"), "name": p.get("name", f"poster{i}"),
             "kind": "poster"}
        posters.append(_wall(c, w, field, defaults, f"poster{i}"))
    spec["posters"] = posters

    objects = []
    for i, o in enumerate(c.listof(raw.get("objects", []), "objects")):
        field = f"objects[{i}]"
        c.obj(o, field, {"name", "shape", "center", "size", "radius", "angle", "height", "bottom",
                         "color", "movable", "texture", "kind"}, ("center",))
        shape = c.choice(o.get("shape", "box"), f"{field}.shape", SHAPES)
        obj = {
            "name": str(o.get("name", f"object{i}")), "shape": shape,
            "center": c.point(o["center"], f"{field}.center"),
            "angle": c.number(o.get("angle", 0.0), f"{field}.angle"),
            "height": c.number(o.get("height", 0.75), f"{field}.height", positive=True),
            "bottom": c.number(o.get("bottom", 0.0), f"{field}.bottom", minimum=0.0),
            "color": c.color(o.get("color", [90, 60, 40]), f"{field}.color"),
            "movable": bool(o.get("movable", False)), "kind": str(o.get("kind", "object")),
            "texture": c.choice(o.get("texture", "plain"), f"{field}.texture", TEXTURES),
        }
        if shape == "box":
            if "size" not in o:
                c.fail(f"{field}.size", "a box needs size [width, depth]")
            obj["size"] = c.point(o["size"], f"{field}.size")
            if min(obj["size"]) <= 0:
                c.fail(f"{field}.size", f"sizes must be > 0, got {obj['size']}")
        else:
            if "radius" not in o:
                c.fail(f"{field}.radius", "a circle needs a radius")
            obj["radius"] = c.number(o["radius"], f"{field}.radius", positive=True)
        if obj["bottom"] >= obj["height"]:
            c.fail(f"{field}.bottom",
                   f"bottom {obj['bottom']} must be below height {obj['height']}")
        objects.append(obj)
    spec["objects"] = objects

    wall_names = {w["name"] for w in walls}
    map_points = []
    for i, m in enumerate(c.listof(raw.get("map_points", []), "map_points")):
        field = f"map_points[{i}]"
        c.obj(m, field, {"wall", "count", "z", "points"}, ())
        if "points" in m:
            pts = c.listof(m["points"], f"{field}.points")
            map_points.append({"points": [c.point(p, f"{field}.points[{j}]", 3)
                                          for j, p in enumerate(pts)]})
        elif "wall" in m:
            if m["wall"] not in wall_names:
                c.fail(f"{field}.wall", f"no wall named {m['wall']!r}")
            count = m.get("count", 20)
            if isinstance(count, bool) or not isinstance(count, int) or count < 0:
                c.fail(f"{field}.count", f"expected a whole number >= 0, got {count!r}")
            z = c.point(m.get("z", [0.2, 2.0]), f"{field}.z")
            if z[0] > z[1]:
                c.fail(f"{field}.z", f"range must be [low, high], got {z}")
            map_points.append({"wall": m["wall"], "count": count, "z": z})
        else:
            c.fail(field, "needs either 'points' or 'wall'")
    spec["map_points"] = map_points

    people = []
    names = set()
    for i, p in enumerate(c.listof(raw.get("people", []), "people")):
        field = f"people[{i}]"
        c.obj(p, field, {"name", "start", "goals", "speed", "radius", "standing", "color",
                         "height"}, ("start",))
        name = str(p.get("name", f"person{i}"))
        if name in names:
            c.fail(f"{field}.name", f"duplicate person name {name!r}")
        names.add(name)
        people.append({
            "name": name, "start": c.point(p["start"], f"{field}.start"),
            "goals": [c.point(g, f"{field}.goals[{j}]")
                      for j, g in enumerate(c.listof(p.get("goals", []), f"{field}.goals"))],
            "speed": c.number(p.get("speed", 1.2), f"{field}.speed", minimum=0.0),
            "radius": c.number(p.get("radius", 0.25), f"{field}.radius", positive=True),
            "standing": bool(p.get("standing", False)),
            "color": c.color(p.get("color", [60, 60, 140]), f"{field}.color"),
            "height": c.number(p.get("height", 1.75), f"{field}.height", positive=True),
        })
    spec["people"] = people
    meta = raw.get("meta", {})
    if not isinstance(meta, dict):
        c.fail("meta", f"expected an object, got {type(meta).__name__}")
    spec["meta"] = meta
    return spec


def load_spec(path: str | Path) -> dict:
    """Read and validate a world spec file. Raises :class:`WorldSpecError` on any problem."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise WorldSpecError(f"{path}: <file>: cannot read ({exc.strerror})") from None
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        raise WorldSpecError(
            f"{path}: <json>: not valid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        ) from None
    return validate_spec(raw, str(path))
