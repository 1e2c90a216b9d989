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
import time

from repro.bench import BenchRow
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


def _once(fn) -> float:
    """Seconds for one call (each takes seconds, so one call is measurement enough)."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def run() -> list[BenchRow]:
    check(json.dumps(rooms_spec(400)).encode(), fill_space=True)  # warm up imports and caches
    rooms = json.dumps(rooms_spec(100_000)).encode()
    corridor = json.dumps(corridor_spec(20_000)).encode()
    t_rooms = _once(lambda: check(rooms))
    t_rooms_eager = _once(lambda: check(rooms, fill_space=True))
    t_corr = _once(lambda: check(corridor))
    t_corr_eager = _once(lambda: check(corridor, fill_space=True))
    return [
        BenchRow("world check, 100,000 walls (25,000 rooms)", t_rooms,
                 "same, pymunk space filled at load", t_rooms_eager, target_s=10.0),
        BenchRow("world check, 20,000 collinear wall pieces", t_corr,
                 "same, pymunk space filled at load", t_corr_eager),
    ]
