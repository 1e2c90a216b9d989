"""World loading benchmarks: checking and loading worlds with very many walls.

``repro world check`` on a 100,000-wall file reads the JSON, validates it, builds the
:class:`repro.world.World` (pymunk space deferred until a physics step or ray query needs it)
and looks for suspicious features. The baseline fills the pymunk space at load, as the
builder did before the space was deferred. The second pair shows why that matters: pymunk's
bounding-box tree degenerates for many collinear segments inserted in order (zero-area
boxes), so filling the space for one long corridor grows quadratically.
"""

from __future__ import annotations

import json

from repro.bench import BenchRow, timed_row
from repro.world import World
from repro.world.lint import suspicious
from repro.world.spec import parse_json, validate_spec


def rooms_spec(n_walls: int, size: float = 3.0) -> dict:
    """A grid of square rooms (closed 4-piece polylines), ``n_walls`` walls in all."""
    k = int((n_walls / 4) ** 0.5 + 1)
    s = size - 0.5
    return {"polylines": [
        {"points": [[x, y], [x + s, y], [x + s, y + s], [x, y + s]], "closed": True,
         "name": f"room{i}"}
        for i in range(n_walls // 4)
        for x, y in [((i % k) * size, (i // k) * size)]]}


def corridor_spec(n_walls: int, piece: float = 0.1) -> dict:
    """One straight corridor wall made of ``n_walls`` collinear pieces."""
    x0 = -n_walls * piece / 2
    return {"walls": [{"a": [x0 + i * piece, 0.0], "b": [x0 + (i + 1) * piece, 0.0]}
                      for i in range(n_walls)]}


def check(data: bytes, fill_space: bool = False) -> World:
    """What ``repro world check`` does with one file's bytes (optionally filling pymunk)."""
    spec = validate_spec(parse_json(data, "bench.json"), "bench.json")
    world = World(spec)
    world.segments()
    world.circles()
    suspicious(spec)
    if fill_space:
        _ = world.space
    return world


def rows(quick: bool = False):
    """Each check against the same check filling the pymunk space, in alternating rounds
    (each call takes seconds: one call per round)."""
    check(json.dumps(rooms_spec(400)).encode(), fill_space=True)  # warm up imports and caches
    rooms = json.dumps(rooms_spec(100_000)).encode()
    corridor = json.dumps(corridor_spec(20_000)).encode()
    rounds = 2 if quick else 3
    yield timed_row("world check, 100,000 walls (25,000 rooms)", lambda: check(rooms),
                    "same, pymunk space filled at load", lambda: check(rooms, fill_space=True),
                    target_s=10.0, rounds=rounds, min_time=0.0)
    yield timed_row("world check, 20,000 collinear wall pieces", lambda: check(corridor),
                    "same, pymunk space filled at load",
                    lambda: check(corridor, fill_space=True), rounds=rounds, min_time=0.0)


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))
