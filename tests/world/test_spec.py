"""World specs: the shipped worlds load; each malformed file gets its own one-line error."""

import json
import subprocess
import sys

import pytest

from repro.world import WorldSpecError, load_world
from repro.world.spec import load_spec, validate_spec

WALL = {"a": [0, 0], "b": [4, 0]}


@pytest.mark.parametrize("name", ["corridor", "room", "station"])
def test_shipped_worlds_load(worlds_dir, name):
    w = load_world(worlds_dir / f"{name}.json")
    assert len(w.segments()) > 0
    assert w.dt > 0


MALFORMED = [
    ("not an object", [1, 2, 3], "<top>", "expected a JSON object"),
    ("unknown top field", {"wals": []}, "wals", "unknown top-level field"),
    ("dt negative", {"dt": -0.1}, "dt", "must be > 0"),
    ("dt text", {"dt": "fast"}, "dt", "expected a number"),
    ("wall missing b", {"walls": [{"a": [0, 0]}]}, "walls[0].b", "missing required field"),
    ("wall zero length", {"walls": [{"a": [1, 1], "b": [1, 1]}]}, "walls[0]", "zero length"),
    ("wall point 3 numbers", {"walls": [{"a": [0, 0, 0], "b": [1, 0]}]}, "walls[0].a",
     "list of 2 numbers"),
    ("colour out of range", {"walls": [dict(WALL, color=[0, 300, 0])]}, "walls[0].color[1]",
     "0..255"),
    ("bad texture", {"walls": [dict(WALL, texture="marble")]}, "walls[0].texture",
     "must be one of"),
    ("bottom above top", {"walls": [dict(WALL, bottom=3.0, height=2.0)]}, "walls[0].bottom",
     "must be below"),
    ("door open not bool", {"doors": [{"a": [0, 0], "b": [1, 0], "open": "yes"}]},
     "doors[0].open", "true or false"),
    ("box without size", {"objects": [{"center": [1, 1]}]}, "objects[0].size", "needs size"),
    ("unknown shape", {"objects": [{"center": [1, 1], "shape": "star"}]}, "objects[0].shape",
     "must be one of"),
    ("circle without radius", {"objects": [{"center": [1, 1], "shape": "circle"}]},
     "objects[0].radius", "needs a radius"),
    ("map points unknown wall", {"walls": [WALL], "map_points": [{"wall": "nope"}]},
     "map_points[0].wall", "no wall named"),
    ("person without start", {"people": [{"name": "a"}]}, "people[0].start",
     "missing required field"),
    ("duplicate person", {"people": [{"name": "a", "start": [0, 0]},
                                     {"name": "a", "start": [1, 1]}]},
     "people[1].name", "duplicate"),
    ("NaN coordinate", {"lights": [[float("nan"), 1.0]]}, "lights[0][0]", "finite"),
    ("polyline one point", {"polylines": [{"points": [[0, 0]]}]}, "polylines[0].points",
     "at least 2"),
    ("walls not a list", {"walls": {"a": [0, 0]}}, "walls", "expected a list"),
]


@pytest.mark.parametrize("label,raw,field,problem", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_spec_names_field_and_problem(label, raw, field, problem):
    with pytest.raises(WorldSpecError) as exc:
        validate_spec(raw, "bad.json")
    msg = str(exc.value)
    assert msg.startswith(f"bad.json: {field}: "), msg
    assert problem in msg
    assert "\n" not in msg


def test_invalid_json_reports_line(tmp_path):
    p = tmp_path / "broken.json"
    p.write_text('{"walls": [\n  {"a": [0, 0], "b": [1, 0]},\n]}')
    with pytest.raises(WorldSpecError, match=r"broken.json: <json>: not valid JSON at line 3"):
        load_spec(p)


def test_missing_file(tmp_path):
    with pytest.raises(WorldSpecError, match="cannot read"):
        load_spec(tmp_path / "nope.json")


def test_validated_spec_revalidates_unchanged(worlds_dir):
    spec = load_spec(worlds_dir / "room.json")
    assert validate_spec(json.loads(json.dumps(spec)), "again") == spec


def test_cli_world_check(tmp_path, worlds_dir):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"doors": [{"a": [0, 0], "b": [1, 0], "color": "red"}]}))
    r = subprocess.run([sys.executable, "-m", "repro", "world", "check", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0
    assert "doors[0].color" in r.stderr and "Traceback" not in r.stderr
    ok = subprocess.run([sys.executable, "-m", "repro", "world", "check",
                         str(worlds_dir / "corridor.json")], capture_output=True, text=True)
    assert ok.returncode == 0 and ": ok:" in ok.stdout
