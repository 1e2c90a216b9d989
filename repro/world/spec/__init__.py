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
- ``meta``: any JSON object with finite numbers, integers within +-2**63, nested at most 64
  deep.

The package: :mod:`~repro.world.spec.reading` turns a file into parsed JSON,
:mod:`~repro.world.spec.checks` holds the bounds, the messages and the typed field checks,
:mod:`~repro.world.spec.sections` validates each section; this module puts them together.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from repro.world.spec import checks, sections
from repro.world.spec.checks import (  # noqa: F401  (the public names of the package)
    COORD_MAX,
    HEIGHT_MAX,
    MIN_LENGTH,
    OBJECT_KINDS,
    RADIUS_MAX,
    SIZE_MAX,
    SPEED_MAX,
    TEXTURES,
    WorldSpecError,
    gc_paused,
    one_line,
    show,
)
from repro.world.spec.reading import parse_json, read_spec_file  # noqa: F401
from repro.world.spec.sections import default_map_z  # noqa: F401


def validate_object(raw: Any, taken=(), source: str = "<object>") -> dict:
    """Validate one ``objects`` entry whose name must not be in ``taken`` (for World.add_object).

    Raises
    ------
    WorldSpecError
        One line ``source: objects[0].field: problem``.
    """
    c = checks.Checker(one_line(str(source)))
    c.names = dict.fromkeys(taken, "another item of the world")
    return sections.objects(c, {"objects": [raw]})[0]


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
    c = checks.Checker(one_line(str(source)))
    if not isinstance(raw, dict):
        c.fail("<top>", f"expected a JSON object, got {checks.describe(raw)}")
    for key in raw:
        if key not in checks.TOP_KEYS:
            c.fail(checks.key_text(key),
                   f"unknown top-level field (allowed: {', '.join(sorted(checks.TOP_KEYS))})")
    stem = Path(str(source)).stem
    default_name = stem if 1 <= len(stem) <= checks.NAME_MAX and stem.isprintable() else "world"
    spec: dict[str, Any] = {"name": c.name(raw.get("name", default_name), "name")}
    spec["dt"] = c.number(raw.get("dt", 0.05), "dt", 0.0, checks.DT_MAX, lo_open=True)
    spec["ceiling_height"] = sections.check_height(c, raw.get("ceiling_height", 2.5),
                                                   "ceiling_height")
    spec["wall_height"] = sections.check_height(
        c, raw.get("wall_height", spec["ceiling_height"]), "wall_height")
    spec["light_radius"] = c.number(raw.get("light_radius", 0.2), "light_radius", 0.0,
                                    RADIUS_MAX, lo_open=True)
    spec["floor_color"] = c.color(raw.get("floor_color", [120, 110, 100]), "floor_color")
    spec["ceiling_color"] = c.color(raw.get("ceiling_color", [200, 200, 205]), "ceiling_color")
    spec["seed"] = c.whole(raw.get("seed", 0), "seed", 0, checks.SEED_MAX)
    defaults = {"wall_color": [205, 200, 185], "wall_height": spec["wall_height"]}
    spec["walls"] = sections.walls(c, raw, defaults)
    spec["doors"] = sections.doors(c, raw, spec["wall_height"])
    spec["lights"] = [c.point(p, f"lights[{i}]")
                      for i, p in enumerate(c.listof(raw.get("lights", []), "lights",
                                                     checks.ITEMS_MAX))]
    spec["posters"] = sections.posters(c, raw)
    spec["objects"] = sections.objects(c, raw)
    spec["map_points"] = sections.map_points(c, raw, spec["walls"], spec["ceiling_height"])
    spec["people"] = sections.people(c, raw)
    spec["meta"] = sections.meta(c, raw.get("meta", {}))
    return spec


def load_spec(path: str | Path) -> dict:
    """Read and validate a world spec file. Raises :class:`WorldSpecError` on any problem."""
    with gc_paused():
        return validate_spec(read_spec_file(path), str(path))


def dump_spec(spec: dict) -> str:
    """A validated spec as JSON text that :func:`load_spec` reads back equal."""
    return json.dumps(spec, indent=1, allow_nan=False) + "\n"
