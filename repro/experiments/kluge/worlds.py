"""Worlds of the Kluge 2002 experiments: the station (Fig. 4), the parking place (Fig. 3) and
bare scenes for the scripted failure cases (section 6).

The paper gives no plan of either place; both are stand-ins (see the notebook).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from repro.world import load_spec

ROOT = Path(__file__).resolve().parents[3]
STATION = ROOT / "data" / "worlds" / "kluge_station.json"

__all__ = ["ROOT", "STATION", "PARKING_ROUTE", "station_spec", "parking_spec", "bare_spec",
           "person_entry"]


def _free_point(rng, lo, hi, avoid):
    """A uniform point in the box [lo, hi] at least r from every (centre, r) of ``avoid``
    (rejection sampling, up to 1000 draws); the test runs over all of ``avoid`` at once, so
    placing hundreds of pedestrians stays cheap (same draws, same acceptances as a loop)."""
    centres = np.array([c for c, _ in avoid], dtype=float).reshape(-1, 2)
    radii = np.array([r for _, r in avoid], dtype=float)
    for _ in range(1000):
        p = rng.uniform(lo, hi)
        if np.all(np.sqrt(((p - centres) ** 2).sum(axis=1)) >= radii):
            return [round(float(p[0]), 3), round(float(p[1]), 3)]
    raise RuntimeError("could not place a pedestrian: world too crowded")


def _people(rng, n, lo, hi, avoid, standing_every, speed=(0.8, 1.4)):
    out = []
    for i in range(n):
        st = standing_every > 0 and i % standing_every == standing_every - 1
        start = _free_point(rng, lo, hi, avoid)
        avoid = avoid + [(start, 0.7)]
        out.append({
            "name": f"ped{i:02d}",
            "start": start,
            "goals": [] if st else [_free_point(rng, lo, hi, avoid[:-1]) for _ in range(3)],
            "speed": round(float(rng.uniform(*speed)), 3),
            "radius": 0.25,
            "standing": bool(st),
            "color": [int(c) for c in rng.integers(40, 200, 3)],
        })
    return out


def station_spec(cfg, seed: int) -> dict:
    """The station spec of ``cfg.world``; with ``cfg.randomize_people`` its ``cfg.n_people``
    pedestrians are redrawn from ``seed`` (every ``cfg.standing_every``-th stands still)."""
    spec = copy.deepcopy(load_spec(cfg.world))
    if cfg.randomize_people:
        rng = np.random.default_rng([seed, 17])
        avoid = [(o["center"], 1.5) for o in spec["objects"]]
        avoid += [((0.0, 0.0), 2.5)] + [(tuple(p), 1.0) for p in spec["meta"]["guide_route"]]
        spec["people"] = _people(rng, cfg.n_people, [-4, -16], [38, 6], avoid,
                                 cfg.standing_every)
    else:
        spec["people"] = spec["people"][: cfg.n_people]
    return spec


def parking_spec(seed: int, n_people: int = 6) -> dict:
    """Outdoor parking place in front of the lab (Fig. 3): open area, parked cars, a building
    front; few passers-by.  Built in code (the paper gives no plan)."""
    rng = np.random.default_rng([seed, 31])
    objects = []
    k = 0
    for x in np.arange(-3.0, 19.0, 2.5):
        if rng.random() < 0.75:
            objects.append({"name": f"car{k}", "shape": "box", "center": [float(x), 12.0],
                            "size": [1.8, 4.4], "angle": 0.0, "height": 1.5,
                            "color": [int(c) for c in rng.integers(30, 220, 3)],
                            "kind": "car"})
            k += 1
    avoid = [(o["center"], 3.0) for o in objects] + [((0.0, 0.0), 3.0)]
    people = _people(rng, n_people, [-10, -4], [30, 28], avoid, standing_every=0,
                     speed=(0.9, 1.4))
    return {
        "name": "kluge_parking",
        "dt": 1 / 15,
        "ceiling_height": 10.0,
        "wall_height": 8.0,
        "polylines": [{"points": [[-14, -8], [34, -8], [34, 32], [-14, 32]], "closed": True,
                       "name": "lab_front", "color": [170, 160, 150]}],
        "objects": objects,
        "people": people,
        "meta": {"description": "parking place in front of the lab (T-F3)"},
    }


#: Guide route on the parking place: a counter-clockwise tour with a small loop (T-F3).
PARKING_ROUTE = [
    [3.0, 0.0], [22.0, 0.0], [26.0, 6.0], [24.0, 18.0], [21.0, 19.5], [19.5, 17.5],
    [21.5, 16.0], [23.0, 18.5], [20.0, 19.0], [10.0, 18.5], [-4.0, 18.5], [-10.0, 10.0],
    [-7.0, 2.0], [3.0, 0.0],
]


def bare_spec(people, objects=()) -> dict:
    """The station's walls with only the given people and objects (scripted scenes)."""
    spec = copy.deepcopy(load_spec(STATION))
    spec["objects"] = list(objects)
    spec["people"] = people
    return spec


def person_entry(name, start, goals=(), speed=1.0, standing=False) -> dict:
    """A person entry of a world spec (radius 0.25 m)."""
    return {"name": name, "start": list(start), "goals": [list(g) for g in goals],
            "speed": speed, "radius": 0.25, "standing": standing, "color": [80, 80, 160]}
