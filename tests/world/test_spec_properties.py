"""Properties of world specs over generated inputs.

- Any valid spec round-trips: validate -> dump -> load gives an equal spec, and validating the
  normalised spec again changes nothing; it builds and steps with finite positions.
- Any single invalid field in a valid spec makes ``repro world check`` print exactly one line
  ``file: field: problem`` on stderr, naming the field, and exit with status 2.
"""

import contextlib
import copy
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.cli import main
from repro.world import World
from repro.world.lint import suspicious
from repro.world.spec import (
    COORD_MAX,
    OBJECT_KINDS,
    TEXTURES,
    dump_spec,
    load_spec,
    validate_spec,
)

NAME_CHARS = st.characters(categories=("L", "N", "P", "S"), exclude_characters=".") | st.just(" ")
names = st.text(NAME_CHARS, min_size=1, max_size=12)
coord = st.one_of(st.integers(-50, 50), st.floats(-50, 50, allow_nan=False),
                  st.floats(-COORD_MAX, COORD_MAX, allow_nan=False))
point = st.lists(coord, min_size=2, max_size=2)
color = st.lists(st.integers(0, 255), min_size=3, max_size=3)
height = st.floats(0.01, 100.0)
meta_values = st.recursive(
    st.none() | st.booleans() | st.integers(-2**63 + 1, 2**63 - 1)
    | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=8),
    lambda kids: st.lists(kids, max_size=3) | st.dictionaries(st.text(max_size=6), kids,
                                                               max_size=3),
    max_leaves=8)


def _far(a, b) -> bool:
    return math.hypot(float(b[0]) - float(a[0]), float(b[1]) - float(a[1])) >= 1e-3


@st.composite
def segment_item(draw, name, extra=()):
    a = draw(point)
    b = draw(point.filter(lambda q: _far(a, q)))
    item = {"a": a, "b": b}
    if name is not None:
        item["name"] = name
    for key, strategy in extra:
        if draw(st.booleans()):
            item[key] = draw(strategy)
    return item


@st.composite
def span(draw, item, top_key="height", default_bottom=0.0):
    """Optionally a vertical span [bottom, top] with bottom < top."""
    if draw(st.booleans()):
        top = draw(st.floats(0.01, 100.0))
        item[top_key] = top
        if draw(st.booleans()) or top <= default_bottom:
            item["bottom"] = draw(st.floats(0.0, top, exclude_max=True))
    return item


@st.composite
def valid_specs(draw):
    n = draw(st.lists(st.integers(0, 3), min_size=6, max_size=6))
    pool = draw(st.lists(names, min_size=sum(n) + 1, max_size=sum(n) + 1, unique=True))
    take = iter(pool)
    raw = {}
    for key, strategy in (("dt", st.floats(1e-3, 1.0)), ("ceiling_height", height),
                          ("light_radius", st.floats(0.01, 50.0)), ("floor_color", color),
                          ("ceiling_color", color), ("seed", st.integers(0, 2**63 - 1)),
                          ("name", names), ("meta", st.dictionaries(st.text(max_size=6),
                                                                    meta_values, max_size=3))):
        if draw(st.booleans()):
            raw[key] = draw(strategy)
    raw["wall_height"] = draw(height)  # walls default to it; keeps spans consistent
    surface = (("color", color), ("texture", st.sampled_from(TEXTURES)),
               ("kind", st.just("wall")))
    walls = []
    for _ in range(n[0]):
        w = draw(segment_item(next(take), surface))
        walls.append(draw(span(w)))
    raw["walls"] = walls
    polylines = []
    for _ in range(n[1]):
        closed = draw(st.booleans())
        pts = [draw(point)]
        for _ in range(draw(st.integers(2 + closed, 4)) - 1):
            pts.append(draw(point.filter(lambda q, p=pts[-1]: _far(p, q))))
        if closed and not _far(pts[-1], pts[0]):
            pts[-1] = [pts[0][0] + 1.0 if pts[0][0] < 0 else pts[0][0] - 1.0, pts[0][1]]
        pl = {"points": pts, "name": next(take)}
        if closed or draw(st.booleans()):
            pl["closed"] = closed
        polylines.append(draw(span(pl)))
    if polylines:
        raw["polylines"] = polylines
    raw["doors"] = [draw(segment_item(next(take), (("open", st.booleans()), ("color", color),
                                                   ("height", height))))
                    for _ in range(n[2])]
    raw["posters"] = [draw(span(draw(segment_item(next(take), (
        ("color", color), ("texture", st.sampled_from(TEXTURES)), ("kind", st.just("poster"))))),
        "top", default_bottom=0.9)) for _ in range(n[3])]
    objects = []
    for _ in range(n[4]):
        o = {"name": next(take), "center": draw(point)}
        if draw(st.booleans()):
            o["shape"] = "circle"
            o["radius"] = draw(st.floats(0.01, 50.0))
        else:
            o["size"] = draw(st.lists(st.floats(0.01, 100.0), min_size=2, max_size=2))
        for key, strategy in (("angle", st.floats(-6.28, 6.28)), ("color", color),
                              ("movable", st.booleans()), ("kind", st.sampled_from(OBJECT_KINDS)),
                              ("texture", st.sampled_from(TEXTURES))):
            if draw(st.booleans()):
                o[key] = draw(strategy)
        objects.append(draw(span(o)))
    raw["objects"] = objects
    raw["lights"] = draw(st.lists(point, max_size=3))
    map_points = []
    for w in walls:
        if draw(st.booleans()):
            lo, hi = w.get("bottom", 0.0), w.get("height", raw["wall_height"])
            m = {"wall": w["name"], "count": draw(st.integers(0, 30))}
            if draw(st.booleans()):
                z0 = draw(st.floats(lo, hi))
                m["z"] = [z0, draw(st.floats(z0, hi))]
            map_points.append(m)
    if draw(st.booleans()):
        ceiling = raw.get("ceiling_height", 2.5)
        map_points.append({"points": draw(st.lists(st.tuples(coord, coord, st.floats(0, ceiling))
                                                   .map(list), max_size=4))})
    raw["map_points"] = map_points
    raw["people"] = [{"name": next(take), "start": draw(point),
                      "goals": draw(st.lists(point, max_size=3)),
                      "speed": draw(st.floats(0.0, 10.0)), "radius": draw(st.floats(0.05, 2.0)),
                      "standing": draw(st.booleans()), "color": draw(color),
                      "height": draw(height)} for _ in range(n[5])]
    for key in ("walls", "doors", "posters", "objects", "lights", "map_points", "people"):
        if not raw[key] and draw(st.booleans()):
            del raw[key]
    return raw


@settings(max_examples=150, deadline=None)
@given(raw=valid_specs())
def test_any_valid_spec_round_trips(raw):
    spec = validate_spec(raw, "gen.json")
    assert validate_spec(copy.deepcopy(spec), "gen.json") == spec
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "gen.json"
        path.write_text(dump_spec(spec))
        assert load_spec(path) == spec
        path.write_text(json.dumps(raw))
        assert load_spec(path) == spec


@settings(max_examples=40, deadline=None)
@given(raw=valid_specs())
def test_any_valid_spec_builds_steps_and_lints(raw):
    spec = validate_spec(raw, "gen.json")
    for field, problem in suspicious(spec):
        assert isinstance(field, str) and isinstance(problem, str)
    world = World(spec)
    world.step(3)
    pos = np.array([p.body.position for p in world.people], float).reshape(-1, 2)
    assert np.all(np.isfinite(pos))
    assert len(world.segments()) >= len(world.spec["walls"])


# ---------------------------------------------------------------------------- mutations
NAN, INF = float("nan"), float("inf")
BAD = {
    "number": ["1", True, False, None, [], {}, NAN, INF, -INF, 1e308, -1e308, 10**400,
               -(10**400)],
    "whole": [-1, 0.5, "3", True, None, [], NAN, INF, 1e308, 10**400],
    "bool": ["no", "false", "true", 0, 1, 0.0, None, [], {}],
    "name": [1, 0.5, None, True, [], {}, "", "a\nb", "x" * 101, "\ud800", "tab\there"],
    "point": ["0,0", 0, None, {}, [0], [0, 0, 0], [NAN, 0], [0, INF], ["1", 0], [True, 0],
              [None, 0], [2e4, 0], [0, -1e308], [10**400, 0]],
    "point3": [[0, 0], [0, 0, 0, 0], [0, 0, -1], [0, 0, 1e308], [NAN, 0, 0], "xyz"],
    "color": ["red", [0, 0], [0, 0, 0, 0], [256, 0, 0], [-1, 0, 0], [0.5, 0, 0], [None, 0, 0],
              [True, 0, 0], [NAN, 0, 0], None],
    "texture": ["marble", "", 1, None, ["plain"]],
    "wall_kind": ["poster", "window", "door", "", 5, None, ["wall"]],
    "poster_kind": ["wall", "object", 1, None],
    "object_kind": ["person", "poster", "wall", "door", "spaceship", 0, None],
    "shape": ["star", "", 1, None],
    "size": [[0, 1], [1], [1, 1, 1], "1x1", [1e308, 1], [NAN, 1], [-1, 1], None],
    "z": [[-1, 1], [2, 1], [0, 1e308], "low", [0], [NAN, 1], [0, 200]],
    "wall_ref": ["no.such.wall", 1, None, [], {}],
    "meta": [[], "x", 1, None, True, {"x": NAN}, {"x": [INF]}],
    "list": [{}, "x", 1, True],
    "top": [[], "world", 3, None, True],
}
TOP_NUMBERS = ("dt", "ceiling_height", "wall_height", "light_radius")
ITEM_FIELDS = {
    "walls": {"a": "point", "b": "point", "color": "color", "height": "number",
              "bottom": "number", "texture": "texture", "name": "name", "kind": "wall_kind"},
    "polylines": {"closed": "bool", "color": "color", "height": "number", "bottom": "number",
                  "texture": "texture", "name": "name", "kind": "wall_kind"},
    "doors": {"a": "point", "b": "point", "color": "color", "open": "bool", "height": "number",
              "name": "name"},
    "posters": {"a": "point", "b": "point", "color": "color", "top": "number",
                "bottom": "number", "texture": "texture", "name": "name",
                "kind": "poster_kind"},
    "objects": {"center": "point", "size": "size", "radius": "number", "angle": "number",
                "height": "number", "bottom": "number", "color": "color", "movable": "bool",
                "kind": "object_kind", "texture": "texture", "shape": "shape", "name": "name"},
    "map_points": {"wall": "wall_ref", "count": "whole", "z": "z"},
    "people": {"start": "point", "speed": "number", "radius": "number", "height": "number",
               "standing": "bool", "color": "color", "name": "name"},
}
REQUIRED = {"walls": ("a", "b"), "polylines": ("points",), "doors": ("a", "b"),
            "posters": ("a", "b"), "objects": ("center",), "people": ("start",)}


def _path(keys) -> str:
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else k)
    return out


def _sites(raw: dict) -> list[tuple[tuple, str]]:
    """Every place a single invalid value can go: (path of keys, category of bad value)."""
    sites = [((), "top")]
    for key in TOP_NUMBERS:
        sites.append(((key,), "number"))
    sites += [(("seed",), "whole"), (("floor_color",), "color"), (("ceiling_color",), "color"),
              (("name",), "name"), (("meta",), "meta"), (("<unknown>",), "unknown")]
    for section, fields in ITEM_FIELDS.items():
        items = raw.get(section)
        if items is None:
            continue
        sites.append(((section,), "list"))
        for i, item in enumerate(items):
            if section == "map_points" and "points" in item:
                sites += [((section, i, "points", j), "point3") for j in range(len(item["points"]))]
                continue
            for key, cat in fields.items():
                if key in item or key not in ("radius", "size"):  # shape-specific keys only
                    sites.append(((section, i, key), cat))
            sites += [((section, i, key), "delete") for key in REQUIRED.get(section, ())]
            sites.append(((section, i, "<unknown>"), "unknown"))
            if section == "polylines":
                sites += [((section, i, "points", j), "point") for j in range(len(item["points"]))]
            if section == "people":
                sites += [((section, i, "goals", j), "point") for j in range(len(item["goals"]))]
    sites += [(("lights", j), "point") for j in range(len(raw.get("lights", [])))]
    named = [(s, i) for s in ("walls", "polylines", "doors", "posters", "objects", "people")
             for i in range(len(raw.get(s, [])))]
    sites += [(("dup", a, b), "duplicate") for a in named for b in named if a < b]
    return sites


ORDER = ("walls", "polylines", "doors", "posters", "objects", "people")


def _mutate(raw: dict, site: tuple, cat: str, bad) -> tuple[object, str]:
    """Apply one invalid change; return the new document and the field the error must name."""
    raw = copy.deepcopy(raw)
    if cat == "top":
        return bad, "<top>"
    if cat == "duplicate":
        (_, (sa, ia), (sb, ib)) = site
        first, second = sorted([(sa, ia), (sb, ib)], key=lambda x: (ORDER.index(x[0]), x[1]))
        raw[second[0]][second[1]]["name"] = raw[first[0]][first[1]]["name"]
        return raw, f"{second[0]}[{second[1]}].name"
    *parent_keys, last = site
    parent = raw
    for k in parent_keys:
        parent = parent[k]
    if cat == "unknown":
        parent["bogus_field"] = 1
        return raw, _path([*parent_keys, "bogus_field"])
    if cat == "delete":
        del parent[last]
        return raw, _path(site)
    if cat == "meta":
        raw["meta"] = bad
        return raw, "meta"
    parent[last] = bad
    if last == "top" and "height" in parent:  # a poster may carry its top as "height"
        del parent["height"]
    return raw, _path(site)


@st.composite
def mutated_specs(draw):
    """One valid spec and, for every kind of mistake its fields allow, one single-field
    mutation of it (a site and a bad value of that kind): every kind equally often."""
    raw = draw(valid_specs())
    by_cat: dict[str, list[tuple]] = {}
    for site, cat in _sites(raw):
        by_cat.setdefault(cat, []).append(site)
    cases = []
    for cat in sorted(by_cat):
        site = draw(st.sampled_from(by_cat[cat]))
        bad = draw(st.sampled_from(BAD[cat])) if cat in BAD else None
        cases.append((raw, site, cat, bad))
    return cases


def _check_cli(*paths: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["world", "check", *map(str, paths)])
    return rc, out.getvalue(), err.getvalue()


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases=mutated_specs())
def test_any_single_invalid_field_is_one_line_and_exit_2(cases):
    """Each mutated spec in its own file, all files of one generated spec in one call of
    ``repro world check`` (one line per file, in order): 30 specs with every kind of mistake
    their fields allow, 8-21 each (about 500 invalid specs in all)."""
    docs = [_mutate(*case) for case in cases]
    with tempfile.TemporaryDirectory() as d:
        paths = [Path(d) / f"w{k}.json" for k in range(len(docs))]
        for path, (doc, _) in zip(paths, docs, strict=True):
            path.write_text(json.dumps(doc))  # NaN/Infinity become JSON literals
        rc, out, err = _check_cli(*paths)
    assert rc == 2, (cases, out)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == len(docs) and err.endswith("\n"), err
    for line, path, (_, field), (_, site, cat, bad) in zip(lines, paths, docs, cases,
                                                           strict=True):
        assert line.isprintable()
        assert line.startswith(f"{path}: {field}"), (line, field, site, cat, bad)
        assert len(line) < 500
