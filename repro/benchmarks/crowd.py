"""Crowd benchmarks: one social-force step, array version against the reference loop.

The scene (:func:`crowd_world`) is an open hall whose area grows with the number of people so
that the density stays that of a busy station concourse (one person per 4 m^2 by default),
with a few free-standing walls; people walk between random goals.  The timed call is
:func:`repro.world.crowd.crowd_velocities` (or its reference) on the world after a short
warm-up walk, i.e. the steering of one :meth:`World.step` without the pymunk step.
"""

from __future__ import annotations

import numpy as np

from repro.bench import BenchRow, per_call, timed_row
from repro.world import build_world
from repro.world.crowd import crowd_velocities, crowd_velocities_reference

AREA_PER_PERSON = 4.0  # m^2


def crowd_world(n_people: int, seed: int = 0, area_per_person: float = AREA_PER_PERSON,
                n_goals: int = 3):
    """A square hall holding ``n_people`` walking people at a fixed density.

    Parameters
    ----------
    n_people : number of people (>= 1).
    seed : seed of the generator drawing starts and goals, and of the world.
    area_per_person : hall area per person, m^2 (> 0).
    n_goals : goals per person, visited in a loop.
    """
    if int(n_people) < 1:
        raise ValueError(f"n_people must be >= 1, got {n_people}")
    if not area_per_person > 0:
        raise ValueError(f"area_per_person must be > 0, got {area_per_person}")
    rng = np.random.default_rng(seed)
    side = float(np.sqrt(n_people * area_per_person))
    corners = [[0, 0], [side, 0], [side, side], [0, side]]
    # a few free-standing walls (kiosks, benches) inside the hall
    walls = [{"a": [side * fx, side * fy], "b": [side * fx + 1.5, side * fy]}
             for fx in (0.25, 0.75) for fy in (0.25, 0.75)]
    starts = rng.uniform(0.5, side - 0.5, (n_people, 2))
    goals = rng.uniform(0.5, side - 0.5, (n_people, n_goals, 2))
    people = [{"name": f"p{i}", "start": starts[i].tolist(), "goals": goals[i].tolist(),
               "speed": float(rng.uniform(0.9, 1.4)), "radius": 0.25}
              for i in range(n_people)]
    return build_world({"name": f"hall{n_people}", "seed": seed, "walls": walls,
                        "polylines": [{"points": corners, "closed": True}],
                        "people": people})


def _step_timer(world, fn):
    segs = world.segments()

    def call():
        fn(world.people, segs, world.rng, world.dt)

    return call


def growth_timings(sizes=(10, 20, 50, 100, 200, 500, 1000, 2000), *, reference_max: int = 500,
                   min_time: float = 0.1, seed: int = 0) -> dict[str, np.ndarray]:
    """Seconds per crowd step for each size: array version (all sizes) and reference loop
    (sizes up to ``reference_max``; NaN above, where it takes seconds).

    Returns ``{"n": sizes, "vectorised": s, "reference": s}`` (median of 3 repeats each).
    """
    sizes = np.asarray(sizes, dtype=int)
    vec, ref = np.full(len(sizes), np.nan), np.full(len(sizes), np.nan)
    for k, n in enumerate(sizes):
        w = crowd_world(int(n), seed=seed)
        w.step(5)
        vec[k] = per_call(_step_timer(w, crowd_velocities), min_time=min_time, repeats=3)
        if n <= reference_max:
            ref[k] = per_call(_step_timer(w, crowd_velocities_reference), min_time=min_time,
                              repeats=3)
    return {"n": sizes, "vectorised": vec, "reference": ref}


def rows(quick: bool = False):
    """One steering step (arrays, k-d tree) against the reference loop at 40 and 200 people,
    and at 2000 people against the whole world step (steering + pymunk) of the same crowd,
    each pair in alternating rounds. The world walks on between rounds (every call steps it
    or steers its current state): the same crowd for both sides of a row."""
    rounds = 3 if quick else 7
    for n in (40, 200, 2000):
        w = crowd_world(n, seed=0)
        w.step(5)
        if n <= 200:
            yield timed_row(f"crowd step, {n} people (arrays, k-d tree)",
                            _step_timer(w, crowd_velocities),
                            f"crowd step, {n} people (reference loop)",
                            _step_timer(w, crowd_velocities_reference),
                            target_ratio=10.0 if n == 200 else None, rounds=rounds)
        else:
            yield timed_row(f"crowd step, {n} people (arrays, k-d tree)",
                            _step_timer(w, crowd_velocities),
                            f"World.step, {n} people (steering + pymunk)", lambda w=w: w.step(1),
                            rounds=rounds, note="ratio: whole world step over its steering part")


def run(quick: bool = False) -> list[BenchRow]:
    return list(rows(quick))
